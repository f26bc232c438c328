# The results document (sabp/results_doc.py, its template sabp/templates/results.md.j2):
# the small tables of the run and the studies' ESM extract copied into results/document/
# with a manifest (commit, date, CPU, code versions, the jobs' time per study), then
# results/results.md rendered from that folder and its HTML in the report. docs/results.md
# is the render of such a folder committed as docs/results/ (docs/workflow.md, "The results
# document").
rule results_document:
    input:
        tables=results_tables(),
        esm=[wg.study_file(s, "esm") for s in STUDY_NAMES],
        figures=[f"results/figures/{f}.png" for f in FIGURES],
    output:
        folder=directory("results/document"),
        markdown="results/results.md",
        html=report("results/results.html", category="Results document",
                    caption="../report/results_document.rst"),
    params:
        studies=STUDY_NAMES,
        figures=FIGURES,
        benchmarks=study_benchmarks(),
        code_version=versions.RESULTS_DOC,
    log:
        "logs/tables/results_document.log",
    threads: 1
    resources:
        **job_resources("table", fixed_cost(cost.table())),
    conda:
        CONDA_ENV
    script:
        "../scripts/results_document.py"
