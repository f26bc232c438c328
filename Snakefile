# sabp: training -> per-radius rollouts -> RSM/ESM -> the paper's figures (docs/workflow.md).
import os

from snakemake.utils import min_version, validate

from sabp.workflow_grid import coerce_numbers

min_version("9.0")


# A --configfile that defines `studies` is a whole config (quick.yaml, tiny.yaml); otherwise
# the paper's config/config.yaml is loaded and --config/--configfile values overlay it.
if "studies" not in config:

    configfile: os.path.join(workflow.basedir, "config", "config.yaml")


# YAML 1.1 reads 1e2 as a string; numbers in scientific notation become floats here.
_coerced = coerce_numbers(dict(config))
config.clear()
config.update(_coerced)
validate(config, os.path.join(workflow.basedir, "config", "schema.yaml"), set_default=True)


include: "workflow/rules/common.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/rollout.smk"
include: "workflow/rules/astar.smk"
include: "workflow/rules/metrics.smk"
include: "workflow/rules/plots.smk"


localrules:
    all,


rule all:
    default_target: True
    input:
        [f"results/figures/{f}.{ext}" for f in FIGURES for ext in ("png", "pdf")],
        [t for s in STUDY_NAMES for t in study_tables(s, "summary", "esm")],
        ["results/tables/optimality.csv"] if NOISE_FREE_RUNS else [],
        ["results/tables/claims.csv"] if CLAIM_STUDIES else [],
        [wg.paths_file(r) for r in RUNS],
