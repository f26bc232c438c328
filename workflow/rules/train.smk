# Training: one A2C run per (omega, pe_train, seed); torch, one core.
# Bump TRAIN_CODE_VERSION to retrain everything after a change of sabp/training.py (or the
# script) that changes results: the workflow does not rerun on code edits (docs/workflow.md).
TRAIN_CODE_VERSION = 2


rule train:
    output:
        pt="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.pt",
        npz="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.npz",
        train_log="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/train_log.parquet",
    params:
        physics=PHYSICS,
        training=TRAINING,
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
