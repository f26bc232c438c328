# A* shortest-time path of the noise-free particle per omega and physics (Fig. 3, optimality
# table): the `astar` wildcard is the search's key folders, omega=<w>[/<physics axis>=<v>...].
# ASTAR_CODE_VERSION: sabp/versions.py.


rule astar:
    output:
        "results/astar/{astar}/path.parquet",
    params:
        physics=astar_physics,
        astar={**ASTAR, "a_p": TRAIN_A_P},
        code_version=ASTAR_CODE_VERSION,
    log:
        "logs/astar/{astar}.log",
    benchmark:
        "logs/benchmarks/astar/{astar}.tsv"
    threads: 1
    resources:
        **job_resources("astar", fixed_cost(cost.astar())),
    conda:
        CONDA_ENV
    script:
        "../scripts/astar.py"
