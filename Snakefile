# sabp: training -> per-radius rollouts -> RSM/ESM -> the paper's figures (docs/workflow.md).
import os

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from sabp.config import (
    apply_seeds,
    check_config,
    check_yaml,
    coerce_numbers,
    config_schema,
    validate_config,
)
from sabp.workflow_grid.values import ConfigError

min_version("9.0")

# workflow/envs/sabp.yaml (--software-deployment-method conda) installs this repository from
# this variable, which pip expands: the Snakefile's folder, wherever the conda folder is.
os.environ.update(SABP_REPOSITORY=os.path.abspath(workflow.basedir))


# A --configfile that defines `studies` is a whole config (quick.yaml, tiny.yaml); otherwise
# the paper's config/config.yaml is loaded and --config/--configfile values overlay it.
if "studies" not in config:
    DEFAULT_CONFIG = os.path.join(workflow.basedir, "config", "config.yaml")
    try:
        check_yaml(DEFAULT_CONFIG)  # a syntax error names its line (Snakemake's does not)
    except ConfigError as err:
        raise WorkflowError(f"Error in config: {err}") from None

    configfile: DEFAULT_CONFIG


# YAML 1.1 reads 1e2 as a string; numbers in scientific notation become floats here. A
# top-level `seeds` list (--config 'seeds=[0,1,2,3,4]') replaces every study's seeds.
try:  # NaN, the schema, and the rules across keys (sabp.config.check_config)
    # config/schema.yaml with the physics and training sections generated from sabp.params
    SCHEMA = config_schema(os.path.join(workflow.basedir, "config", "schema.yaml"))
    _checked = apply_seeds(coerce_numbers(dict(config)))
    config.clear()
    config.update(_checked)
    check_config(config, lambda c: validate_config(c, SCHEMA))
except ConfigError as err:
    raise WorkflowError(f"Error in config: {err}") from None


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/rollout.smk"
include: "workflow/rules/astar.smk"
include: "workflow/rules/noise_optimum.smk"
include: "workflow/rules/metrics.smk"
include: "workflow/rules/plots.smk"
include: "workflow/rules/results.smk"


localrules:
    all,


rule all:
    default_target: True
    input:
        [f"results/figures/{f}.{ext}" for f in FIGURES for ext in ("png", "pdf")],
        [t for s in STUDY_NAMES for t in study_tables(s, "summary", "esm")],
        ["results/tables/optimality.csv"] if NOISE_FREE_RUNS else [],
        ["results/tables/claims.csv"] if CLAIM_STUDIES else [],
        ["results/tables/noise_optimum.csv"] if NOISE_OPTIMA else [],
        ["results/tables/claim6_dp.csv"] if CLAIM6 else [],
        ["results/tables/metric_sensitivity.csv"] if SENSITIVITY else [],
        [wg.paths_file(r) for r in RUNS],
        "results/results.md",
