# Metrics per (training run, pe_sim) over all radii simulated for it, then per study (the
# study's own radii) and aggregated over seeds. Bump METRICS_CODE_VERSION after a change of
# sabp/metrics.py or of these scripts that changes results.
METRICS_CODE_VERSION = 1
# The histograms' settings; early_arrivals only where not the default, so that results made
# before the setting existed stay up to date.
RSM_SETTINGS = {k: METRICS[k] for k in ("bins", "t_min", "t_max")}
if METRICS.get("early_arrivals", "clip") != "clip":
    RSM_SETTINGS["early_arrivals"] = METRICS["early_arrivals"]
# Bump CLAIMS_CODE_VERSION after a change of sabp/claims.py (reruns the claims table only).
# 3: columns seeds_holding and per_seed.
CLAIMS_CODE_VERSION = 3
# studies whose tables the claims of the paper are checked against (sabp/claims.py)
CLAIM_STUDIES = [s for s in wg.CLAIM_STUDIES if s in STUDY_NAMES]
# several cells of parameter axes in the claim studies (a readings study): the claims are
# decided per cell too (the readings figure and results/tables/readings.csv)
CLAIM_CELLS = any(r.axes for s in CLAIM_STUDIES for r in wg.run_keys(config, s))


# One job per (run, pe_sim) group: the per-radius summary and the histograms, RSM and ESM
# from one read of the group's rollout files (two jobs of about 1 CPU s each, mostly process
# start, until session 8; docs/workflow.md, "Job sizes"). The summary does not depend on the
# metrics settings, but a change of them recomputes it too (0.1 s).
rule group_metrics:
    input:
        rollouts_of_group,
    output:
        summary=f"results/{{metrics}}/summary/{wg.GROUP_PATTERN}/summary.parquet",
        rsm=f"results/{{metrics}}/rsm/{wg.GROUP_PATTERN}/rsm.parquet",
        esm=f"results/{{metrics}}/esm/{wg.GROUP_PATTERN}/esm.parquet",
        hist=f"results/{{metrics}}/hist/{wg.GROUP_PATTERN}/hist.parquet",
    params:
        metrics=RSM_SETTINGS,
        code_version=METRICS_CODE_VERSION,
    log:
        f"logs/{{metrics}}/group_metrics/{wg.GROUP_PATTERN}.log",
    benchmark:
        f"logs/benchmarks/{{metrics}}/group_metrics/{wg.GROUP_PATTERN}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=2,
    conda:
        CONDA_ENV
    script:
        "../scripts/group_metrics.py"


rule aggregate:
    input:
        # the study's rollout files name the rows it aggregates (read from their paths only)
        rollouts=lambda wc: study_rollout_files(wc.study),
        summary=lambda wc: study_metric_files(wc.study, "summary"),
        rsm=lambda wc: study_metric_files(wc.study, "rsm"),
        hist=lambda wc: study_metric_files(wc.study, "hist"),
    output:
        summary="results/studies/{study}/summary.parquet",
        rsm="results/studies/{study}/rsm.parquet",
        esm="results/studies/{study}/esm.parquet",
        hist="results/studies/{study}/hist.parquet",
        summary_seeds="results/studies/{study}/summary_over_seeds.parquet",
        esm_seeds="results/studies/{study}/esm_over_seeds.parquet",
    params:
        code_version=METRICS_CODE_VERSION,
    log:
        "logs/studies/{study}/aggregate.log",
    benchmark:
        "logs/benchmarks/studies/{study}/aggregate.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/aggregate.py"


rule optimality:
    input:
        paths=[wg.paths_file(r) for r in NOISE_FREE_RUNS],
        astar=wg.unique(wg.astar_file(r.astar) for r in NOISE_FREE_RUNS),
    output:
        report(
            "results/tables/optimality.csv",
            category="Tables",
            caption="../report/optimality.rst",
        ),
    params:
        goal=ASTAR["goal"],
        tolerance=METRICS["optimality_tolerance"],
        code_version=METRICS_CODE_VERSION,
    log:
        "logs/tables/optimality.log",
    benchmark:
        "logs/benchmarks/tables/optimality.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        CONDA_ENV
    script:
        "../scripts/optimality.py"


rule claims:
    input:
        tables=[t for s in CLAIM_STUDIES for t in study_tables(s, "summary", "esm", "rsm")],
        optimality=(
            ["results/tables/optimality.csv"] if NOISE_FREE_RUNS else []
        ),
        paths=study_paths_files("static") if "static" in STUDY_NAMES else [],
    output:
        "results/tables/claims.csv",
    params:
        pe_sim_noisy=100.0,  # the paper's noisy simulation (Fig. 4d-f, 5b-d)
        code_version=(METRICS_CODE_VERSION, CLAIMS_CODE_VERSION),
    log:
        "logs/tables/claims.log",
    benchmark:
        "logs/benchmarks/tables/claims.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    conda:
        CONDA_ENV
    script:
        "../scripts/claims.py"
