# The noise-aware optimum (sabp/noise_optimum.py, docs/noise_optimum.md): stochastic DP of the
# noisy training MDP per (omega, physics axes, noise reading, Pe), cached like the A*
# searches; its controllers and the noise-free A* path simulated by the simulation stage; the
# table results/tables/noise_optimum.csv. Only with a `noise_optimum` section in the config
# (and a noisy_training study): without it these rules make no jobs.
# NOISE_OPTIMUM_CODE_VERSION: sabp/versions.py.
NOISE_OPTIMUM = wg.canonical(config.get("noise_optimum") or {})
NOISE_OPTIMA = wg.noise_optimum_keys(config)
# the learners beside each optimum: the noisy_training runs of its A* search and reading, at
# its Pe, at the training radius (sabp.workflow_grid.noise_optimum_learners; the rollout
# rules make the files, as they are among ROLLOUTS)
NOISE_OPTIMUM_LEARNERS = wg.unique(wg.rollout_file(r) for rollouts in
                                   wg.noise_optimum_learners(config).values()
                                   for r in rollouts)
# the solver's settings (sabp.noise_optimum.NoiseOptimumSettings): the section without the
# Pe list and the simulation's settings
NOISE_OPTIMUM_SETTINGS = wg.noise_optimum_solver_settings(config)
NOISE_OPTIMUM_WILDCARD = rf"omega=[0-9][0-9.e+-]*({AXIS_FOLDER})*/noise_reading=[A-Za-z0-9_]+/pe=(inf|[0-9][0-9.e+-]*)"

# its input functions: noise_optimum_physics, noise_optimum_astar (common.smk)


rule noise_optimum:
    output:
        "results/noise_optimum/{noise_optimum}/solution.npz",
    wildcard_constraints:
        noise_optimum=NOISE_OPTIMUM_WILDCARD,
    params:
        physics=noise_optimum_physics,
        settings=NOISE_OPTIMUM_SETTINGS,
        a_p=TRAIN_A_P,
        code_version=NOISE_OPTIMUM_CODE_VERSION,
    log:
        "logs/noise_optimum/{noise_optimum}.log",
    benchmark:
        "logs/benchmarks/noise_optimum/{noise_optimum}.tsv"
    threads: 1
    resources:
        **job_resources("noise_optimum", noise_optimum_cost),
    conda:
        CONDA_ENV
    script:
        "../scripts/noise_optimum.py"


rule noise_optimum_rollouts:
    input:
        solution="results/noise_optimum/{noise_optimum}/solution.npz",
        astar=noise_optimum_astar,
    output:
        rollouts="results/noise_optimum/{noise_optimum}/rollouts.parquet",
        # the first n_paths trajectories of each controller (the noise_optimum figure)
        paths="results/noise_optimum/{noise_optimum}/paths.parquet",
    wildcard_constraints:
        noise_optimum=NOISE_OPTIMUM_WILDCARD,
    params:
        rollout={"trajectories": NOISE_OPTIMUM.get("trajectories", 10000),
                 "root_seed": ROLLOUT["root_seed"], "n_paths": ROLLOUT["n_paths"]},
        code_version=(NOISE_OPTIMUM_CODE_VERSION, ROLLOUT_CODE_VERSION),
    log:
        "logs/noise_optimum/{noise_optimum}.rollouts.log",
    benchmark:
        "logs/benchmarks/noise_optimum/{noise_optimum}.rollouts.tsv"
    threads: 1
    resources:
        **job_resources("noise_optimum_rollouts", fixed_cost(cost.dp_controllers(
            1, NOISE_OPTIMUM.get("trajectories", 10000), cost.NOISE_OPTIMUM_CONTROLLERS))),
    conda:
        CONDA_ENV
    script:
        "../scripts/noise_optimum_rollouts.py"


rule noise_optimum_table:
    input:
        optima=[f"{wg.noise_optimum_dir(k)}/rollouts.parquet" for k in NOISE_OPTIMA],
        learners=NOISE_OPTIMUM_LEARNERS,
    output:
        report("results/tables/noise_optimum.csv", category="Tables"),
    params:
        code_version=NOISE_OPTIMUM_CODE_VERSION,
    log:
        "logs/tables/noise_optimum.log",
    threads: 1
    resources:
        **job_resources("table", fixed_cost(cost.table())),
    conda:
        CONDA_ENV
    script:
        "../scripts/noise_optimum_table.py"


# Claim 6 (docs/noise_optimum.md, "Claim 6"): the DP's controllers solved at the training
# radius (the noise_optimum rule's solutions, at each Pe_design), simulated at Pe_sim over the
# noisy_training study's radii, their mean ESM beside the study's learners on common bins:
# results/tables/claim6_dp.csv. Only with noise_optimum.claim6 (no jobs without it).
CLAIM6 = wg.claim6_comparisons(config)
CLAIM6_SETTINGS = NOISE_OPTIMUM.get("claim6") or {}
CLAIM6_RUNGS = sorted({k for c in CLAIM6 for k in c.rungs})
CLAIM6_RADII = sorted({a for c in CLAIM6 for a in c.radii})
CLAIM6_LEARNERS = wg.unique(wg.rollout_file(k) for c in CLAIM6 for k in c.learners)

if CLAIM6:

    rule noise_optimum_claim6_rollouts:
        input:
            solution="results/noise_optimum/{noise_optimum}/solution.npz",
        output:
            [f"results/noise_optimum/{{noise_optimum}}/{wg.CLAIM6_PATTERN}/a_p={format_key(a)}/rollout.parquet"
             for a in CLAIM6_RADII],
        wildcard_constraints:
            noise_optimum=NOISE_OPTIMUM_WILDCARD,
            controller="|".join(wg.CLAIM6_CONTROLLERS),
        params:
            rollout={"trajectories": CLAIM6_SETTINGS.get("trajectories", 1000),
                     "root_seed": ROLLOUT["root_seed"]},
            code_version=(NOISE_OPTIMUM_CODE_VERSION, ROLLOUT_CODE_VERSION),
        log:
            f"logs/noise_optimum/{{noise_optimum}}/{wg.CLAIM6_PATTERN}.log",
        benchmark:
            f"logs/benchmarks/noise_optimum/{{noise_optimum}}/{wg.CLAIM6_PATTERN}.tsv"
        threads: 1
        resources:
            **job_resources("noise_optimum_claim6_rollouts", fixed_cost(cost.dp_controllers(
                len(CLAIM6_RADII), CLAIM6_SETTINGS.get("trajectories", 1000)))),
        conda:
            CONDA_ENV
        script:
            "../scripts/noise_optimum_claim6_rollouts.py"

    rule noise_optimum_claim6_table:
        input:
            dp=[wg.claim6_file(k, a) for k in CLAIM6_RUNGS for a in CLAIM6_RADII],
            learners=CLAIM6_LEARNERS,
        output:
            report("results/tables/claim6_dp.csv", category="Tables"),
        params:
            metrics={k: METRICS[k] for k in ("bins", "t_max", "early_arrivals")},
            a_p=TRAIN_A_P,
            code_version=NOISE_OPTIMUM_CODE_VERSION,
        log:
            "logs/tables/claim6_dp.log",
        threads: 1
        resources:
            **job_resources("table", fixed_cost(cost.table())),
        conda:
            CONDA_ENV
        script:
            "../scripts/noise_optimum_claim6.py"
