"""Snakemake script of rule summary: per-radius statistics of one (run, pe_sim)."""

import pandas as pd

from sabp.io import read_parquet, write_parquet
from sabp.metrics import summary_table
from sabp.workflow_grid import key_columns, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

rollouts = pd.concat([read_parquet(p).assign(a_p=key_columns(p)["a_p"])
                      for p in snakemake.input], ignore_index=True)
table = summary_table(rollouts, by=("a_p",))
write_parquet(table, snakemake.output[0], {
    "stage": "summary", "keys": key_columns(snakemake.output[0]),
    "code_version": snakemake.params.code_version})
