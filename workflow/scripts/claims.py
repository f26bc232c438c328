"""Snakemake script of rule claims: the paper's claims against the study tables."""
from pathlib import Path

import pandas as pd

from sabp.claims import StudyTables, claim_rows
from sabp.io import atomic_write_text, read_parquet
from sabp.workflow_grid import read_with_keys, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

studies: dict[str, StudyTables] = {}
for path in map(Path, snakemake.input.tables):  # results/studies/<study>/<kind>.parquet
    setattr(studies.setdefault(path.parent.name, StudyTables()), path.stem,
            read_parquet(path))
optimality = (pd.read_csv(snakemake.input.optimality[0]) if snakemake.input.optimality
              else None)
paths = read_with_keys(snakemake.input.paths) if snakemake.input.paths else None
table = claim_rows(studies, optimality, paths, pe_sim_noisy=snakemake.params.pe_sim_noisy)
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
