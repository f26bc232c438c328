"""Snakemake script of rule summary: per-radius statistics of one (run, pe_sim)."""
import sys

import pandas as pd

from sabp.io import write_parquet
from sabp.metrics import summary_table
from sabp.workflow_grid import key_columns

snakemake = globals()["snakemake"]
sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: SIM115

rollouts = pd.concat([pd.read_parquet(p).assign(a_p=key_columns(p)["a_p"])
                      for p in snakemake.input], ignore_index=True)
table = summary_table(rollouts, by=("a_p",))
write_parquet(table, snakemake.output[0], {
    "stage": "summary", "keys": key_columns(snakemake.output[0]),
    "code_version": snakemake.params.code_version})
