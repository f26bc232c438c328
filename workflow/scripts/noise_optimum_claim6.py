"""Snakemake script of rule noise_optimum_claim6_table: results/tables/claim6_dp.csv, the DP
rungs' and the learners' mean ESM over the radii on common bins per noise reading
(sabp.noise_optimum.claim6_table)."""

from sabp.io import atomic_write_text, script_log
from sabp.noise_optimum import claim6_table
from sabp.workflow_grid import claim6_comparisons, claim6_rollouts

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

comparisons = claim6_comparisons(snakemake.config)
inputs = {*snakemake.input.dp, *snakemake.input.learners}
metrics = snakemake.params.metrics
table = claim6_table(claim6_rollouts(comparisons, inputs), float(metrics["t_max"]),
                     int(metrics["bins"]), str(metrics["early_arrivals"]),
                     float(snakemake.params.a_p))
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
