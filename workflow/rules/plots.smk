# The figures (seaborn), PNG and PDF, all in the report: one rule per entry of the registry
# workflow/figures.yaml (sabp.figures), for the figures whose studies the config has. Each
# rule gets the plot settings and the params its entry names. PLOTS_CODE_VERSION:
# sabp/versions.py (a bump redraws every figure; nothing upstream reruns).


FIGURE_REGISTRY = load_registry(os.path.join(workflow.basedir, "workflow", "figures.yaml"))
# Which figures a config draws: those whose studies it has (sabp.workflow_grid.drawn_figures)
DRAWN = wg.drawn_figures(FIGURE_REGISTRY, config)
FIGURES = [f.name for f in DRAWN]


for _figure in DRAWN:

    rule:
        name:
            _figure.rule
        input:
            **figure_inputs(_figure),
        output:
            **figure_outputs(_figure),
        params:
            settings=PLOTS,
            **figure_params(_figure),
            code_version=PLOTS_CODE_VERSION,
        log:
            f"logs/figures/{_figure.name}.log",
        benchmark:
            f"logs/benchmarks/figures/{_figure.name}.tsv"
        threads: 1
        resources:
            **job_resources("figure", fixed_cost(cost.figure(_figure.mem_mb))),
        conda:
            CONDA_ENV
        script:
            "../scripts/plot.py"
