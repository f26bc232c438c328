# Simulation stage: one Parquet file per radius, hive-style keys; torch-free. The noise-free
# greedy path per trained run (Fig. 3, Fig. 6a, the optimality table) is the `paths` rule.
# Bump ROLLOUT_CODE_VERSION after a change of sabp/rollout.py, sabp/env.py or sabp/physics.py
# that changes results (reruns rollouts, paths and everything downstream, never training).
ROLLOUT_CODE_VERSION = 2
# Bump PATHS_CODE_VERSION after a change of workflow/scripts/paths.py (reruns paths onward).
PATHS_CODE_VERSION = 2


rule rollout:
    input:
        npz="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.npz",
    output:
        "results/{rollouts}/omega={omega}/pe_train={pe_train}/seed={seed}/pe_sim={pe_sim}/a_p={a_p}/rollout.parquet",
    params:
        physics=rollout_physics,
        rollout={"trajectories": ROLLOUT["trajectories"], "root_seed": ROLLOUT["root_seed"]},
        code_version=ROLLOUT_CODE_VERSION,
    log:
        "logs/{rollouts}/omega={omega}/pe_train={pe_train}/seed={seed}/pe_sim={pe_sim}/a_p={a_p}.log",
    benchmark:
        "logs/benchmarks/{rollouts}/omega={omega}/pe_train={pe_train}/seed={seed}/pe_sim={pe_sim}/a_p={a_p}.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=2,  # minutes: 2-3 CPU s measured for 10,000 trajectories
    conda:
        CONDA_ENV
    script:
        "../scripts/rollout.py"


rule paths:
    input:
        npz="results/train/omega={omega}/pe_train={pe_train}/seed={seed}/policy.npz",
    output:
        "results/paths/omega={omega}/pe_train={pe_train}/seed={seed}/paths.parquet",
    params:
        physics=PHYSICS,
        paths={"n_paths": ROLLOUT["n_paths"], "root_seed": ROLLOUT["root_seed"], "a_p": TRAIN_A_P},
        code_version=(ROLLOUT_CODE_VERSION, PATHS_CODE_VERSION),
    log:
        "logs/paths/omega={omega}/pe_train={pe_train}/seed={seed}.log",
    benchmark:
        "logs/benchmarks/paths/omega={omega}/pe_train={pe_train}/seed={seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=2,
    conda:
        CONDA_ENV
    script:
        "../scripts/paths.py"
