"""The default learner's acceptance figures per training budget
(docs/experiments/learner-budget.md).

Reads finished runs of ``config/learner-budget.yaml`` (the learner's acceptance run, 5 seeds,
at several ``episodes``; one working directory per rounding) and prints, per rounding and
budget, the figures of the learner's acceptance (docs/physics.md, "The learner"):

- noise-free, w in {pi/2, pi, 2 pi, 4 pi}: greedy T_DRL / T_A* <= 1.02 in every run;
- the static barrier, w = 0: T_DRL / T_A* <= 1.05 in every run;
- noisy training, Pe_train in {1e4, 1e3, 1e2}: success over the last 1,000 episodes >= 0.95,

with the worst run of each and whether the budget passes all three, then the smallest
passing budget and the smallest from which every larger budget measured passes.

    python benchmarks/learner_budget.py normal=<workdir> generic=<workdir> [--out table.csv]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd

from sabp.study_tables import final_success
from sabp.workflow_grid import read_with_keys

ROTATING_BAR = 1.02
STATIC_BAR = 1.05
SUCCESS_BAR = 0.95
SUCCESS_WINDOW = 1000  # episodes, as the learner's acceptance


def budget_rows(label: str, workdir: Path) -> list[dict]:
    """One row per budget (``episodes``) of the finished run in ``workdir``."""
    optimality = pd.read_csv(workdir / "results" / "tables" / "optimality.csv")
    logs = sorted(str(p) for p in (workdir / "results" / "train").rglob("train_log.parquet"))
    success = final_success(read_with_keys(logs), last=SUCCESS_WINDOW)
    noisy = success[success["pe_train"].astype(float) < math.inf]
    rows = []
    for episodes in sorted(set(optimality["episodes"]) | set(noisy["episodes"])):
        opt = optimality[optimality["episodes"] == episodes]
        rotating = opt[opt["omega"] > 0]
        static = opt[opt["omega"] == 0]
        trained = noisy[noisy["episodes"] == episodes]
        row = {
            "rounding": label, "episodes": int(episodes),
            "rotating_within": f"{int((rotating['ratio'] <= ROTATING_BAR).sum())}/"
                               f"{len(rotating)}",
            "rotating_worst": float(rotating["ratio"].max()),
            "static_within": f"{int((static['ratio'] <= STATIC_BAR).sum())}/{len(static)}",
            "static_worst": float(static["ratio"].max()),
            "noisy_success_min": float(trained["success_last"].min()),
            "noisy_runs": len(trained),
        }
        row["passes"] = bool(
            len(rotating) and (rotating["ratio"] <= ROTATING_BAR).all()
            and len(static) and (static["ratio"] <= STATIC_BAR).all()
            and len(trained) and (trained["success_last"] >= SUCCESS_BAR).all())
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="label=workdir (a finished learner-budget run)")
    ap.add_argument("--out", default=None, help="also write the table here (CSV)")
    args = ap.parse_args()
    rows = []
    for spec in args.runs:
        label, _, workdir = spec.partition("=")
        if not workdir:
            ap.error(f"expected label=workdir, got {spec!r}")
        rows += budget_rows(label, Path(workdir))
    table = pd.DataFrame(rows)
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    passing = table.groupby("episodes")["passes"].all()
    smallest = passing[passing].index.min() if passing.any() else None
    # a budget is only worth a default if every larger one measured passes too: a pass
    # between two failures is the bar's luck (runs a decision late sit at it)
    failing = passing[~passing].index
    robust = passing[passing.index > failing.max()] if len(failing) else passing
    print(f"smallest budget passing under every rounding given: {smallest}; smallest from "
          f"which every larger budget given passes: "
          f"{robust.index.min() if len(robust) else 'none (the largest fails)'}")
    if args.out:
        table.to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
