"""Snakemake script of rule results_document: the document's tables into results/document/
(sabp.results_doc.extract), then results/results.md and its HTML rendered from them."""

from sabp.io import script_log
from sabp.results_doc import extract, write_document

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

esm = dict(zip(snakemake.params.studies, snakemake.input.esm, strict=True))
extract(snakemake.input.tables, esm, snakemake.output.folder, snakemake.params.benchmarks,
        basedir=snakemake.scriptdir, figures=snakemake.params.figures,
        studies=sorted(snakemake.config.get("studies") or {}))
write_document(snakemake.output.folder, snakemake.output.markdown, snakemake.output.html,
               figures="figures")
