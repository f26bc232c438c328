# Training: one A2C run per (omega, pe_train, seed); torch, one core.
# Bump TRAIN_CODE_VERSION to retrain everything after a change of sabp/training.py (or the
# script) that changes results: the workflow does not rerun on code edits (docs/workflow.md).
# 3: the float32 forward pass and the counter-based noise of the episodes (issue 23).
TRAIN_CODE_VERSION = 3


rule train:
    wildcard_constraints:
        seed=rf"[0-9]+({AXIS_FOLDER})*",  # ours: no learner key in the path
    output:
        pt="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.pt",
        npz="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.npz",
        train_log="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/train_log.parquet",
    params:
        physics=run_physics,
        training=run_training,
        code_version=TRAIN_CODE_VERSION,
    log:
        "logs/train/omega={omega}/pe_train={pe_train}/seed={seed}.log",
    benchmark:
        "logs/benchmarks/train/omega={omega}/pe_train={pe_train}/seed={seed}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=train_runtime,
    conda:
        CONDA_ENV
    script:
        "../scripts/train.py"


# stable-baselines3's learners (sabp.sb3; docs/workflow.md, "Learners"): the same outputs,
# the learner's key after the seed. Budget: training.sb3.total_timesteps decision steps, or
# (null, the default) those of our A2C's run of the same keys, read from its log.
SB3_CODE_VERSION = 1


rule train_sb3:
    wildcard_constraints:
        seed=rf"[0-9]+({AXIS_FOLDER})*",
        algorithm=r"sb3_[a-z0-9]+",
    input:
        ours_log=sb3_budget_input,
    output:
        pt="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/algorithm={algorithm}/policy.pt",
        npz="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/algorithm={algorithm}/policy.npz",
        train_log="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/algorithm={algorithm}/train_log.parquet",
    params:
        physics=run_physics,
        training=run_training,
        sb3=SB3,
        code_version=(TRAIN_CODE_VERSION, SB3_CODE_VERSION),
    log:
        "logs/train/omega={omega}/pe_train={pe_train}/seed={seed}/algorithm={algorithm}.log",
    benchmark:
        "logs/benchmarks/train/omega={omega}/pe_train={pe_train}/seed={seed}/algorithm={algorithm}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=train_runtime,
    conda:
        CONDA_ENV
    script:
        "../scripts/train_sb3.py"
