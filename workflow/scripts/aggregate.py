"""Snakemake script of rule aggregate: one study's tidy tables (its own rows only) and their
aggregation over seeds. The study's rows are named by its rollout files' paths (not read)."""

import pandas as pd

from sabp.io import read_parquet, write_parquet
from sabp.metrics import aggregate_over_seeds, esm_table
from sabp.params import DEFAULT_ALGORITHM
from sabp.workflow_grid import AXES, key_columns, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

# the learner is a key only of a study with learners other than ours (learners), the
# parameter axes only of a study that varies them
LEARNERS = any("algorithm" in key_columns(p) for p in snakemake.input.rollouts)
STUDY_AXES = sorted({k for p in snakemake.input.rollouts for k in key_columns(p) if k in AXES})
GROUP = ["noise_scaling", "omega", "pe_train", "seed", *STUDY_AXES, *(["algorithm"] * LEARNERS),
         "pe_sim"]
SEED_KEYS = [*(k for k in GROUP if k != "seed"), "a_p"]  # the keys of the rows over seeds


def keys_of(path):
    # an axis a run does not set (the study's cells: {} beside others) is None in its rows,
    # "the config's own setting" (sabp.claims reads it so)
    return {"algorithm": DEFAULT_ALGORITHM, **dict.fromkeys(STUDY_AXES), **key_columns(path)}


selected = {tuple(keys_of(p)[k] for k in [*GROUP, "a_p"]) for p in snakemake.input.rollouts}


def tidy(paths, radius_cols=("a_p",)):
    parts = []
    for p in paths:
        keys = keys_of(p)
        df = read_parquet(p)
        group = tuple(keys[k] for k in GROUP)
        keep = pd.Series(True, index=df.index)
        for col in radius_cols:
            keep &= df[col].map(lambda a, g=group: (*g, float(a)) in selected)
        df = df[keep]
        for i, k in enumerate(GROUP):
            df.insert(i, k, keys[k])
        parts.append(df)
    return pd.concat(parts, ignore_index=True)


summary = tidy(snakemake.input.summary)
rsm = tidy(snakemake.input.rsm, ("a_p", "a_p_other"))
hist = tidy(snakemake.input.hist)
esm = esm_table(rsm, keys=[*GROUP, "t_min"])
meta = {"stage": "aggregate", "study": snakemake.wildcards.study,
        "code_version": snakemake.params.code_version}
write_parquet(summary, snakemake.output.summary, meta)
write_parquet(rsm, snakemake.output.rsm, meta)
write_parquet(esm, snakemake.output.esm, meta)
write_parquet(hist, snakemake.output.hist, meta)
values = ["T_w_mean", "T_w_std", "Y_w_mean", "Y_w_std", "frac_wall", "frac_target"]
write_parquet(aggregate_over_seeds(summary, values, keys=SEED_KEYS),
              snakemake.output.summary_seeds, meta)
write_parquet(aggregate_over_seeds(esm, ["esm"], keys=SEED_KEYS),
              snakemake.output.esm_seeds, meta)
print(f"{len(selected)} rollouts, {len(summary)} summary rows, {len(esm)} ESM rows")
