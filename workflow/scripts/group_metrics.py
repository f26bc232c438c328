"""Snakemake script of rule group_metrics: per-radius statistics, histograms, RSM and ESM
of one (run, pe_sim)."""

import pandas as pd

from sabp.io import read_parquet, write_parquet
from sabp.metrics import metrics_by_group, summary_table
from sabp.workflow_grid import key_columns, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

settings = snakemake.params.metrics
rollouts = pd.concat([read_parquet(p).assign(a_p=key_columns(p)["a_p"])
                      for p in snakemake.input], ignore_index=True)
keys = key_columns(snakemake.output.summary)
code_version = snakemake.params.code_version
write_parquet(summary_table(rollouts, by=("a_p",)), snakemake.output.summary,
              {"stage": "summary", "keys": keys, "code_version": code_version})
t_min = settings["t_min"] if isinstance(settings["t_min"], str) else float(settings["t_min"])
m = metrics_by_group(rollouts, group_keys=[], t_min=t_min, t_max=float(settings["t_max"]),
                     bins=int(settings["bins"]),
                     early_arrivals=settings.get("early_arrivals", "clip"))
meta = {"stage": "rsm_esm", "keys": keys, "metrics": settings, "code_version": code_version}
write_parquet(m.rsm, snakemake.output.rsm, meta)
write_parquet(m.esm, snakemake.output.esm, meta)
write_parquet(m.histograms, snakemake.output.hist, meta)
