# Simulation stage: one job per (training run, Pe_sim) simulates all radii of that group in
# one process and writes one Parquet file per radius (hive-style keys; torch-free). A rule's
# outputs are fixed when the workflow is read, so there is one rollout rule per set of radii
# (sabp.workflow_grid.rollout_rule_name: `rollout_radii_0p1_to_5_by_0p1`, ...). Its `group`
# wildcard is any group folder (sabp.workflow_grid.GROUP_DIR_REGEX, a pattern of the folder's
# structure, so that finding a file's rule does not scan every group); a radius that two sets
# share is an output of both rules, and only the rule of the group's own set takes the policy
# as its input: the other's job lacks its input and Snakemake drops it. The outputs are
# `update`: Snakemake keeps them when the job reruns, and the job keeps every file that is
# already current (same provenance, not older than the policy: sabp.rollout.write_rollouts),
# so adding a radius simulates only the new one. docs/workflow.md, "Job sizes".
# The noise-free greedy path per trained run (Fig. 3, Fig. 6a, the optimality table) is the
# `paths` rule. ROLLOUT_CODE_VERSION, PATHS_CODE_VERSION: sabp/versions.py.


for _radii, _groups in wg.groups_by_radii(ROLLOUTS).items():

    rule:
        name:
            wg.rollout_rule_name(_radii)
        input:
            npz=rollout_policy(_radii),
        output:
            [update(f"results/{{group}}/a_p={format_key(a)}/rollout.parquet") for a in _radii],
        wildcard_constraints:
            group=wg.GROUP_DIR_REGEX,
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
            **job_resources("rollout", rollout_cost(len(_radii))),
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
    group:
        run_group_of
    threads: 1
    resources:
        **job_resources("paths", fixed_cost(cost.paths())),
    conda:
        CONDA_ENV
    script:
        "../scripts/paths.py"
