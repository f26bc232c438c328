"""Snakemake script of rule rsm_esm: histograms, RSM and ESM of one (run, pe_sim)."""

import pandas as pd

from sabp.io import read_parquet, write_parquet
from sabp.metrics import metrics_by_group
from sabp.workflow_grid import key_columns, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

settings = snakemake.params.metrics
rollouts = pd.concat([read_parquet(p).assign(a_p=key_columns(p)["a_p"])
                      for p in snakemake.input], ignore_index=True)
t_min = settings["t_min"] if isinstance(settings["t_min"], str) else float(settings["t_min"])
m = metrics_by_group(rollouts, group_keys=[], t_min=t_min, t_max=float(settings["t_max"]),
                     bins=int(settings["bins"]),
                     early_arrivals=settings.get("early_arrivals", "clip"))
meta = {"stage": "rsm_esm", "keys": key_columns(snakemake.output.rsm), "metrics": settings,
        "code_version": snakemake.params.code_version}
write_parquet(m.rsm, snakemake.output.rsm, meta)
write_parquet(m.esm, snakemake.output.esm, meta)
write_parquet(m.histograms, snakemake.output.hist, meta)
