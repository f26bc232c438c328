"""Snakemake script of rule metric_sensitivity: results/tables/metric_sensitivity.csv, the
claims under each T_min and early-arrivals variant (sabp.sensitivity)."""

import pandas as pd

from sabp.claims import ClaimSettings
from sabp.io import atomic_write_text, script_log
from sabp.sensitivity import metric_sensitivity
from sabp.workflow_grid import read_study_rollouts, read_with_keys

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

rollouts = {s: read_study_rollouts(snakemake.input[s]) for s in snakemake.params.studies}
optimality = (pd.read_csv(snakemake.input.optimality[0]) if snakemake.input.optimality
              else None)
paths = read_with_keys(snakemake.input.paths) if snakemake.input.paths else None
table = metric_sensitivity(rollouts, optimality, paths, snakemake.params.metrics,
                           ClaimSettings.from_dict(snakemake.params.claims),
                           pe_sim_noisy=snakemake.params.pe_sim_noisy)
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
