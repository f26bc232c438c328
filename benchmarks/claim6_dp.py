"""Claim 6 against the DP from the workflow's files, complete or not (docs/noise_optimum.md,
"Claim 6"): the rows of results/tables/claim6_dp.csv (sabp.noise_optimum.claim6_table) for
every DP rung and learner run of the config's noise_optimum.claim6 whose rollout files at
every radius exist, on common bins over those rows (so T_min is the full table's only when
every row is there). For a run that is still under way, or to read the DP rows before the
learners are trained:

    python benchmarks/claim6_dp.py --config config/noise-optimum.yaml [--out table.csv]

The solutions and rollouts are the workflow's (rules noise_optimum and
noise_optimum_claim6_rollouts, e.g. `snakemake --cores 1 --configfile
config/noise-optimum.yaml <a rung's rollout file>`).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.learners import split_training
from sabp.noise_optimum import LEARNER, claim6_ladder, claim6_table
from sabp.params import TrainingParams

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load_config(path: str) -> dict:
    """A config as the Snakefile reads it: numbers coerced, seeds applied, the schema's
    defaults set, check_config's rules."""
    with open(path) as fh:
        cfg = sabp_config.apply_seeds(sabp_config.coerce_numbers(yaml.safe_load(fh)))
    schema = sabp_config.config_schema(os.path.join(REPO, "config", "schema.yaml"))
    sabp_config.check_config(cfg, lambda c: sabp_config.validate_config(c, schema))
    return cfg


def complete(comp: wg.Claim6Comparison) -> wg.Claim6Comparison:
    """The comparison restricted to the rungs and learner runs whose files all exist."""
    rungs = tuple(k for k in comp.rungs
                  if all(os.path.exists(wg.claim6_file(k, a)) for a in comp.radii))
    by_run: dict = {}
    for k in comp.learners:
        by_run.setdefault(k.group, []).append(k)
    learners = tuple(k for keys in by_run.values()
                     if all(os.path.exists(wg.rollout_file(k)) for k in keys) for k in keys)
    return dataclasses.replace(comp, rungs=rungs, learners=learners)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="config/noise-optimum.yaml")
    ap.add_argument("--out", default=None, help="write the table here (CSV)")
    ap.add_argument("--bootstrap", type=int, default=0,
                    help="resamples of each DP rung's trajectories (per radius) for the "
                         "standard error of its mean ESM on the table's bins")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    comps = []
    for full in wg.claim6_comparisons(cfg):
        comp = complete(full)
        print(f"{comp.noise_reading}: {len(comp.rungs)} of {len(full.rungs)} DP rungs, "
              f"{len({k.group for k in comp.learners})} of "
              f"{len({k.group for k in full.learners})} learner runs", file=sys.stderr)
        if comp.rungs or comp.learners:
            comps.append(comp)
    if not comps:
        print("no complete rung or learner run yet", file=sys.stderr)
        return 1
    metrics = cfg["metrics"]
    a_p = TrainingParams.from_dict(split_training(cfg.get("training"))[1]).a_p
    inputs = wg.claim6_rollouts(comps)
    table = claim6_table(inputs, float(metrics["t_max"]),
                         int(metrics["bins"]), str(metrics["early_arrivals"]), a_p)
    with_pd_options(lambda: print(table.to_string(index=False)))
    ladder = claim6_ladder(table)
    learners = ladder[ladder["controller"] == LEARNER]
    if len(learners):
        print("\nthe learners' ladder (mean over seeds, 95 % t-interval):")
        with_pd_options(lambda: print(learners.to_string(index=False)))
    if args.bootstrap:
        print(f"\nthe DP rows' mean ESM: standard error over {args.bootstrap} bootstrap "
              "resamples of the trajectories of each radius (the bins fixed):")
        for comp, (_, rollouts) in zip(comps, inputs, strict=True):
            t_min = float(table.loc[table["noise_reading"] == comp.noise_reading,
                                    "t_min"].iloc[0])
            for rung in comp.rungs:
                mine = rollouts[(rollouts["controller"] == rung.controller)
                                & (rollouts["pe_design"] == rung.case.pe)]
                se = bootstrap_se(mine, t_min, metrics, args.bootstrap)
                print(f"  {comp.noise_reading} {rung.controller} pe_design "
                      f"{rung.case.pe:g}: SE {se:.4f}")
    if args.out:
        table.to_csv(args.out, index=False)
    return 0


def bootstrap_se(rollouts, t_min: float, metrics: dict, n: int, seed: int = 0) -> float:
    """The standard error of one row's mean ESM over ``n`` resamples (with replacement) of
    its trajectories within each radius, on fixed bins."""
    import numpy as np
    import pandas as pd

    from sabp.metrics import metrics_by_group

    rng = np.random.default_rng(seed)
    parts = list(rollouts.groupby("a_p", sort=True))
    values = []
    for _ in range(n):
        sample = [part.iloc[rng.integers(0, len(part), len(part))] for _, part in parts]
        frame = pd.concat(sample, ignore_index=True)
        esm = metrics_by_group(frame, [], t_min=t_min, t_max=float(metrics["t_max"]),
                               bins=int(metrics["bins"]),
                               early_arrivals=str(metrics["early_arrivals"])).esm
        values.append(float(esm["esm"].mean()))
    return float(np.std(values, ddof=1))


def with_pd_options(fn) -> None:
    import pandas as pd

    with pd.option_context("display.width", 200, "display.max_columns", 30,
                           "display.float_format", "{:.4f}".format):
        fn()


if __name__ == "__main__":
    raise SystemExit(main())
