"""Snakemake script of rule noise_optimum_table: results/tables/noise_optimum.csv."""

from sabp.io import atomic_write_text, read_parquet, read_provenance
from sabp.noise_optimum import rollout_summary
from sabp.workflow_grid import script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

parts = []
for path in snakemake.input:
    meta = read_provenance(path)
    parts.append((meta["keys"], meta["predictions"], read_parquet(path)))
table = rollout_summary(parts)
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
