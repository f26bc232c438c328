"""Snakemake script of rule rsm_esm: histograms, RSM and ESM of one (run, pe_sim)."""
import sys

import pandas as pd

from sabp.io import write_parquet
from sabp.metrics import metrics_by_group
from sabp.workflow_grid import key_columns

snakemake = globals()["snakemake"]
sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: SIM115

settings = snakemake.params.metrics
rollouts = pd.concat([pd.read_parquet(p).assign(a_p=key_columns(p)["a_p"])
                      for p in snakemake.input], ignore_index=True)
t_min = None if settings["t_min"] == "auto" else float(settings["t_min"])
m = metrics_by_group(rollouts, group_keys=[], t_min=t_min, t_max=float(settings["t_max"]),
                     bins=int(settings["bins"]))
meta = {"stage": "rsm_esm", "keys": key_columns(snakemake.output.rsm), "metrics": settings,
        "code_version": snakemake.params.code_version}
write_parquet(m.rsm, snakemake.output.rsm, meta)
write_parquet(m.esm, snakemake.output.esm, meta)
write_parquet(m.histograms, snakemake.output.hist, meta)
