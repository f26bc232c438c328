# Simulation stage: one job per (training run, Pe_sim) simulates all radii of that group in
# one process and writes one Parquet file per radius (hive-style keys; torch-free). A rule's
# outputs are fixed when the workflow is read, so there is one rollout rule per set of radii
# (`rollout_<n>r_<digest>`, sabp.workflow_grid.rollout_rule_name); its `group` wildcard is
# the group's folder, constrained to the groups with that set. The outputs are `update`:
# Snakemake keeps them when the job reruns, and the job keeps every file that is already
# current (same provenance, not older than the policy: sabp.rollout.write_rollouts), so
# adding a radius simulates only the new one. docs/workflow.md, "Job sizes".
# The noise-free greedy path per trained run (Fig. 3, Fig. 6a, the optimality table) is the
# `paths` rule.
# ROLLOUT_CODE_VERSION, PATHS_CODE_VERSION: sabp/versions.py.


for _radii, _groups in wg.groups_by_radii(ROLLOUTS).items():

    rule:
        name:
            wg.rollout_rule_name(_radii)
        input:
            npz=rollout_policy,
        output:
            [update(f"results/{{group}}/a_p={format_key(a)}/rollout.parquet") for a in _radii],
        wildcard_constraints:
            group="|".join(re.escape(wg.group_dir(g)) for g in _groups),
        params:
            physics=rollout_physics,
            rollout=rollout_settings,
            code_version=ROLLOUT_CODE_VERSION,
        log:
            "logs/{group}.log",
        benchmark:
            "logs/benchmarks/{group}.tsv"
        group:
            rollout_group
        threads: 1
        resources:
            mem_mb=1500,
            runtime=rollout_runtime(len(_radii)),
        conda:
            CONDA_ENV
        script:
            "../scripts/rollout.py"


rule paths:
    input:
        npz=f"results/train/{wg.RUN_PATTERN}/policy.npz",
    output:
        f"results/paths/{wg.RUN_PATTERN}/paths.parquet",
    params:
        physics=run_physics,
        paths={"n_paths": ROLLOUT["n_paths"], "root_seed": ROLLOUT["root_seed"], "a_p": TRAIN_A_P},
        code_version=(ROLLOUT_CODE_VERSION, PATHS_CODE_VERSION),
    log:
        f"logs/paths/{wg.RUN_PATTERN}.log",
    benchmark:
        f"logs/benchmarks/paths/{wg.RUN_PATTERN}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=2,
    conda:
        CONDA_ENV
    script:
        "../scripts/paths.py"
