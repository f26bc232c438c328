"""Snakemake script of rule aggregate: one study's tidy tables from its rollout files (the
per-radius summary, histograms, RSM and ESM; every comparison on common bins:
sabp.metrics.comparison_metrics) and their aggregation over seeds."""

from sabp.io import script_log, write_parquet
from sabp.metrics import aggregate_over_seeds, comparison_metrics
from sabp.workflow_grid import read_study_rollouts, study_group_keys

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

rollouts = read_study_rollouts(snakemake.input.rollouts)
group, comparison = study_group_keys(rollouts)
settings = snakemake.params.metrics
m = comparison_metrics(rollouts, comparison_keys=comparison, group_keys=group,
                       t_min=settings["t_min"], t_max=float(settings["t_max"]),
                       bins=int(settings["bins"]),
                       early_arrivals=settings.get("early_arrivals", "clip"))
meta = {"stage": "aggregate", "study": snakemake.wildcards.study, "metrics": settings,
        "comparison_keys": comparison, "code_version": snakemake.params.code_version}
write_parquet(m.summary, snakemake.output.summary, meta)
write_parquet(m.rsm, snakemake.output.rsm, meta)
write_parquet(m.esm, snakemake.output.esm, meta)
write_parquet(m.histograms, snakemake.output.hist, meta)
seed_keys = [*(k for k in group if k != "seed"), "a_p"]  # the keys of the rows over seeds
values = ["T_w_mean", "T_w_std", "Y_w_mean", "Y_w_std", "frac_wall", "frac_target"]
write_parquet(aggregate_over_seeds(m.summary, values, keys=seed_keys),
              snakemake.output.summary_seeds, meta)
write_parquet(aggregate_over_seeds(m.esm, ["esm"], keys=seed_keys),
              snakemake.output.esm_seeds, meta)
print(f"{len(snakemake.input.rollouts)} rollouts, {len(m.summary)} summary rows, "
      f"{len(m.esm)} ESM rows, {m.esm['t_min'].nunique()} sets of bin edges")
