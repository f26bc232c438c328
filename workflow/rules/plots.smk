# The figures (seaborn), PNG and PDF, all in the report. Each plot rule gets the plot settings
# only. Bump PLOTS_CODE_VERSION after a change of sabp/plots.py or workflow/scripts/plot.py to
# redraw every figure (nothing upstream reruns).
PLOTS_CODE_VERSION = 2


rule plot_fig3:
    input:
        paths=study_paths_files("trajectories"),
        astar=study_astar_files("trajectories"),
    output:
        **figure_outputs("fig3_trajectories", "Fig. 3: shortest-time trajectories"),
    params:
        settings=PLOTS,
        physics=PHYSICS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/fig3_trajectories.log",
    benchmark:
        "logs/benchmarks/figures/fig3_trajectories.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_fig4:
    input:
        summary=study_tables("sorting", "summary"),
        rsm=study_tables("sorting", "rsm"),
        rollouts=study_rollout_files("sorting", a_p=hist_radii()),
    output:
        **figure_outputs("fig4_sorting", "Fig. 4: wall-arrival times, histograms, RSM"),
    params:
        settings=PLOTS,
        metrics={k: METRICS[k] for k in ("bins", "t_min", "t_max")},
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/fig4_sorting.log",
    benchmark:
        "logs/benchmarks/figures/fig4_sorting.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_fig5:
    input:
        esm=study_tables("sorting", "esm") + study_tables("noisy_training", "esm"),
        summary=study_tables("sorting", "summary") + study_tables("noisy_training", "summary"),
    output:
        **figure_outputs("fig5_esm", "Fig. 5: ESM, lateral spread, noisy training"),
    params:
        settings=PLOTS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/fig5_esm.log",
    benchmark:
        "logs/benchmarks/figures/fig5_esm.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_fig6:
    input:
        paths=study_paths_files("static"),
        summary=study_tables("static", "summary"),
        esm=study_tables("static", "esm"),
    output:
        **figure_outputs("fig6_static", "Fig. 6: static barrier"),
    params:
        settings=PLOTS,
        physics=PHYSICS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/fig6_static.log",
    benchmark:
        "logs/benchmarks/figures/fig6_static.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_training_curves:
    input:
        logs=[wg.train_file(r, "train_log.parquet") for r in RUNS],
    output:
        **figure_outputs("training_curves", "Training curves"),
    params:
        settings=PLOTS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/training_curves.log",
    benchmark:
        "logs/benchmarks/figures/training_curves.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_optimality:
    input:
        table="results/tables/optimality.csv",
    output:
        **figure_outputs("optimality", "Optimality of every training"),
    params:
        settings=PLOTS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/optimality.log",
    benchmark:
        "logs/benchmarks/figures/optimality.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_esm_vs_omega:
    input:
        esm=study_tables("omega_scan", "esm"),
    output:
        **figure_outputs("esm_vs_omega", "Beyond the paper: mean ESM against omega"),
    params:
        settings=PLOTS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/esm_vs_omega.log",
    benchmark:
        "logs/benchmarks/figures/esm_vs_omega.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_noise_scaling:
    input:
        esm=study_tables("sorting", "esm") + study_tables("stokes_sorting", "esm"),
        summary=study_tables("sorting", "summary") + study_tables("stokes_sorting", "summary"),
    output:
        **figure_outputs("noise_scaling", "Beyond the paper: Stokes scaling of the rotational noise"),
    params:
        settings=PLOTS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/noise_scaling.log",
    benchmark:
        "logs/benchmarks/figures/noise_scaling.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_learners:
    input:
        table="results/tables/optimality.csv",
        # wall time: the training jobs' benchmarks (a run's own files stay deterministic)
        benchmarks=[wg.train_benchmark_file(r) for r in study_runs("learners")],
    output:
        **figure_outputs("learners", "Beyond the paper: our A2C against stable-baselines3"),
    params:
        settings=PLOTS,
        runs=[
            {"omega": r.omega, "pe_train": r.pe_train, "seed": r.seed, "algorithm": r.algorithm}
            for r in study_runs("learners")
        ],
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/learners.log",
    benchmark:
        "logs/benchmarks/figures/learners.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


rule plot_phase_diagram:
    input:
        summary=study_tables("phase_diagram", "summary"),
        esm=study_tables("phase_diagram", "esm"),
        astar=study_astar_files("phase_diagram"),
    output:
        **figure_outputs(
            "phase_diagram", "Beyond the paper: A*, a*_p and ESM over a parameter axis"
        ),
        table=report(
            "results/tables/phase_diagram.csv",
            category="Tables",
            caption="../report/phase_diagram.rst",
        ),
    params:
        settings=PLOTS,
        physics=PHYSICS,
        code_version=PLOTS_CODE_VERSION,
    log:
        "logs/figures/phase_diagram.log",
    benchmark:
        "logs/benchmarks/figures/phase_diagram.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        CONDA_ENV
    script:
        "../scripts/plot.py"


# Which figures a config can draw: those whose studies it has.
FIGURE_STUDIES = {
    "fig3_trajectories": ["trajectories"],
    "fig4_sorting": ["sorting"],
    "fig5_esm": ["sorting", "noisy_training"],
    "fig6_static": ["static"],
    "training_curves": [],
    "optimality": [],  # drawn when the config has noise-free trainings
    "esm_vs_omega": ["omega_scan"],
    "noise_scaling": ["sorting", "stokes_sorting"],
    "learners": ["learners"],
    "phase_diagram": ["phase_diagram"],
}
FIGURES = [
    f
    for f, need in FIGURE_STUDIES.items()
    if all(s in STUDY_NAMES for s in need) and (f != "optimality" or NOISE_FREE_RUNS)
]
