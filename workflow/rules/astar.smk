# A* shortest-time path of the noise-free particle per omega (Fig. 3, optimality table).
# Bump ASTAR_CODE_VERSION after a change of sabp/astar.py that changes results.
ASTAR_CODE_VERSION = 1


rule astar:
    output:
        "results/astar/omega={omega}/path.parquet",
    params:
        physics=PHYSICS,
        astar={**ASTAR, "a_p": TRAIN_A_P},
        code_version=ASTAR_CODE_VERSION,
    log:
        "logs/astar/omega={omega}.log",
    benchmark:
        "logs/benchmarks/astar/omega={omega}.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    conda:
        CONDA_ENV
    script:
        "../scripts/astar.py"
