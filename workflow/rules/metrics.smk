# Metrics per study from its rollout files: per-radius summaries, and the histograms, RSM and
# ESM of each (run, pe_sim) over the study's radii, every comparison of a seed on common bins
# (docs/metrics.md), then aggregated over seeds. METRICS_CODE_VERSION, CLAIMS_CODE_VERSION:
# sabp/versions.py.
# The histograms' settings; early_arrivals only where not the default, so that results made
# before the setting existed stay up to date.
RSM_SETTINGS = {k: METRICS[k] for k in ("bins", "t_min", "t_max")}
if METRICS.get("early_arrivals", "clip") != "clip":
    RSM_SETTINGS["early_arrivals"] = METRICS["early_arrivals"]
# the paper's noisy simulation (Fig. 4d-f, 5b-d), at which the claims read the noise
PE_SIM_NOISY = 100.0
# studies whose tables the claims of the paper are checked against (sabp/claims.py)
CLAIM_STUDIES = [s for s in wg.CLAIM_STUDIES if s in STUDY_NAMES]
# several cells of parameter axes in the claim studies (a readings study): the claims are
# decided per cell too (the readings figure and results/tables/readings.csv)
CLAIM_CELLS = any(r.axes for s in CLAIM_STUDIES for r in wg.run_keys(config, s))


rule aggregate:
    input:
        rollouts=lambda wc: study_rollout_files(wc.study),
    output:
        summary="results/studies/{study}/summary.parquet",
        rsm="results/studies/{study}/rsm.parquet",
        esm="results/studies/{study}/esm.parquet",
        hist="results/studies/{study}/hist.parquet",
        summary_seeds="results/studies/{study}/summary_over_seeds.parquet",
        esm_seeds="results/studies/{study}/esm_over_seeds.parquet",
    params:
        metrics=RSM_SETTINGS,
        code_version=METRICS_CODE_VERSION,
    log:
        "logs/studies/{study}/aggregate.log",
    benchmark:
        "logs/benchmarks/studies/{study}/aggregate.tsv"
    threads: 1
    resources:
        **job_resources("aggregate", files_cost(cost.aggregate, "rollouts")),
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
        **job_resources("table", fixed_cost(cost.table())),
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
        report("results/tables/claims.csv", category="Tables",
               caption="../report/claims.rst"),
    params:
        pe_sim_noisy=PE_SIM_NOISY,
        claims=CLAIMS,
        code_version=(METRICS_CODE_VERSION, CLAIMS_CODE_VERSION),
    log:
        "logs/tables/claims.log",
    benchmark:
        "logs/benchmarks/tables/claims.tsv"
    threads: 1
    resources:
        **job_resources("table", fixed_cost(cost.table())),
    conda:
        CONDA_ENV
    script:
        "../scripts/claims.py"


# The claims under each T_min and early-arrivals variant (sabp.sensitivity), from the default
# cell's rollouts of the claim studies: with metrics.sensitivity: true only.
SENSITIVITY = bool(METRICS.get("sensitivity")) and bool(CLAIM_STUDIES)


rule metric_sensitivity:
    input:
        # the default cell's rollouts of each claim study, by study
        **{s: [wg.rollout_file(k) for k in ROLLOUTS_OF_STUDY[s] if not k.group.run.axes]
           for s in CLAIM_STUDIES},
        optimality=(["results/tables/optimality.csv"] if NOISE_FREE_RUNS else []),
        paths=[wg.paths_file(r) for r in study_runs("static") if not r.axes],
    output:
        "results/tables/metric_sensitivity.csv",
    params:
        studies=CLAIM_STUDIES,
        pe_sim_noisy=PE_SIM_NOISY,
        metrics={k: METRICS[k] for k in ("bins", "t_max")},
        claims=CLAIMS,
        code_version=(METRICS_CODE_VERSION, CLAIMS_CODE_VERSION),
    log:
        "logs/tables/metric_sensitivity.log",
    benchmark:
        "logs/benchmarks/tables/metric_sensitivity.tsv"
    threads: 1
    resources:
        **job_resources("metric_sensitivity",
                        lambda wildcards, input: cost.metric_sensitivity(len(input))),
    conda:
        CONDA_ENV
    script:
        "../scripts/metric_sensitivity.py"
