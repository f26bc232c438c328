# Training: one run per (omega, pe_train, seed) and learner; one core. Rule train: ours (the
# registry's default learner, no learner key in its paths); rule train_learner: the others.
# TRAIN_CODE_VERSION (sabp/versions.py; a learner's own: sabp/learners.py): the workflow
# does not rerun on code edits (docs/workflow.md).


rule train:
    wildcard_constraints:
        seed=rf"[0-9]+({AXIS_FOLDER})*",  # ours: no learner key in the path
    output:
        pt=f"results/train/{wg.RUN_PATTERN}/policy.pt",
        npz=f"results/train/{wg.RUN_PATTERN}/policy.npz",
        train_log=f"results/train/{wg.RUN_PATTERN}/train_log.parquet",
    params:
        physics=run_physics,
        training=run_training,
        code_version=TRAIN_CODE_VERSION,
    log:
        f"logs/train/{wg.RUN_PATTERN}.log",
    benchmark:
        f"logs/benchmarks/train/{wg.RUN_PATTERN}.tsv"
    group:
        run_group_of
    threads: 1
    resources:
        **job_resources("train", train_cost),
    conda:
        CONDA_ENV
    script:
        "../scripts/train.py"


# Every other learner of the registry (sabp.learners.LEARNERS; docs/workflow.md, "Learners"):
# the same outputs, the learner's key after the seed; its settings section of `training`
# (sb3: training.sb3) and its code version as params. Budget: its own (training.sb3.
# total_timesteps), or, where that is null, the decision steps of our A2C's run of the same
# keys, read from that run's log (learner_budget_input). The same script: it dispatches
# through the registry.
rule train_learner:
    wildcard_constraints:
        seed=rf"[0-9]+({AXIS_FOLDER})*",
        algorithm=OTHER_LEARNERS,
    input:
        ours_log=learner_budget_input,
    output:
        pt=f"results/train/{wg.RUN_PATTERN}/{wg.LEARNER_PATTERN}/policy.pt",
        npz=f"results/train/{wg.RUN_PATTERN}/{wg.LEARNER_PATTERN}/policy.npz",
        train_log=f"results/train/{wg.RUN_PATTERN}/{wg.LEARNER_PATTERN}/train_log.parquet",
    params:
        physics=run_physics,
        training=run_training,
        settings=learner_settings,
        code_version=learner_code_version,
    log:
        f"logs/train/{wg.RUN_PATTERN}/{wg.LEARNER_PATTERN}.log",
    benchmark:
        f"logs/benchmarks/train/{wg.RUN_PATTERN}/{wg.LEARNER_PATTERN}.tsv"
    group:
        run_group_of
    threads: 1
    resources:
        **job_resources("train_learner", train_cost),
    conda:
        CONDA_ENV
    script:
        "../scripts/train.py"
