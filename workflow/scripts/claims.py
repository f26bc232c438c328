"""Snakemake script of rule claims: the paper's claims against the study tables."""
import sys
from pathlib import Path

import pandas as pd

from sabp.claims import StudyTables, claim_rows
from sabp.io import atomic_write_text

snakemake = globals()["snakemake"]
sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: SIM115

studies: dict[str, StudyTables] = {}
for path in map(Path, snakemake.input.tables):  # results/studies/<study>/<kind>.parquet
    setattr(studies.setdefault(path.parent.name, StudyTables()), path.stem,
            pd.read_parquet(path))
optimality = (pd.read_csv(snakemake.input.optimality[0]) if snakemake.input.optimality
              else None)
paths = None
if snakemake.input.paths:
    from sabp.workflow_grid import key_columns

    parts = []
    for p in snakemake.input.paths:
        df = pd.read_parquet(p)
        for k, v in key_columns(p).items():
            df[k] = v
        parts.append(df)
    paths = pd.concat(parts, ignore_index=True)
table = claim_rows(studies, optimality, paths, pe_sim_noisy=snakemake.params.pe_sim_noisy)
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
