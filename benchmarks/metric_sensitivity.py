"""How much each claim's statistic moves with the histograms' T_min and early arrivals.

The histograms clip arrivals before T_min into their first bin, and T_min = auto is taken per
comparison (docs/metrics.md, "Common bins") while the paper fixes 1.98 for every curve. This
script recomputes the claims' study tables of a finished workflow run under each alternative
of ``metrics.t_min`` and ``metrics.early_arrivals``, from its rollout files with the rule
aggregate's own functions (sabp.workflow_grid.read_study_rollouts,
sabp.metrics.comparison_metrics), and prints per claim the effect, its interval and verdict
under each, and the largest share of a comparison's arrivals before its T_min.

    python benchmarks/metric_sensitivity.py [--config config/config.yaml] [--results results]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd
import yaml

import sabp.workflow_grid as wg
from sabp.claims import CLAIMS, ClaimSettings, StudyTables, claim_rows
from sabp.metrics import comparison_metrics

VARIANTS = {  # name: (t_min, early_arrivals)
    "auto, clip (default)": ("auto", "clip"),
    "auto, drop": ("auto", "drop"),
    "1.98, clip (paper)": (1.98, "clip"),
    "1.98, drop": (1.98, "drop"),
    "earliest": ("earliest", "clip"),
}


def study_tables(config, rollouts: pd.DataFrame, t_min, early: str
                 ) -> tuple[StudyTables, float]:
    """The study's tables under one variant, and the largest share of a comparison's
    arrivals that come before its T_min."""
    metrics = config.get("metrics") or {}
    group, comparison = wg.study_group_keys(rollouts)
    m = comparison_metrics(rollouts, comparison, group, t_min=t_min,
                           t_max=float(metrics.get("t_max", 20.0)),
                           bins=int(metrics.get("bins", 201)), early_arrivals=early)
    shares = []
    edges = m.esm.groupby([k for k in comparison if k in m.esm], dropna=False)["t_min"].first()
    for key, part in rollouts.groupby([k for k in comparison if k in rollouts], dropna=False):
        if key not in edges.index:
            continue
        arrived = part["reached_wall"].astype(bool)
        shares.append(float((part["T_w"][arrived] < edges.loc[key]).mean()))
    return (StudyTables(summary=m.summary, esm=m.esm, rsm=m.rsm),
            max(shares) if shares else math.nan)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--results", default=".", help="the folder that holds results/")
    args = ap.parse_args()
    config = wg.coerce_numbers(yaml.safe_load(Path(args.config).read_text()))
    root = Path(args.results)
    optimality_file = root / "results" / "tables" / "optimality.csv"
    optimality = pd.read_csv(optimality_file) if optimality_file.exists() else None
    static_runs = wg.run_keys(config, "static") if "static" in config["studies"] else []
    paths = wg.read_with_keys([str(root / wg.paths_file(r)) for r in static_runs])
    studies_needed = [s for s in wg.CLAIM_STUDIES if s in config["studies"]]
    rollouts = {s: wg.read_study_rollouts(
        [str(root / wg.rollout_file(k)) for k in wg.rollout_keys(config, s)])
        for s in studies_needed}
    settings = ClaimSettings.from_dict(config.get("claims"))
    results = {}
    for name, (t_min, early) in VARIANTS.items():
        made = {s: study_tables(config, rollouts[s], t_min, early) for s in studies_needed}
        table = claim_rows({s: m[0] for s, m in made.items()}, optimality, paths,
                           settings=settings)
        results[name] = table.set_index("id")
        shares = ", ".join(f"{s} {m[1]:.3f}" for s, m in made.items())
        print(f"{name}: largest share of arrivals before T_min in a group: {shares}")
    print()
    names = list(VARIANTS)
    print("| claim | statistic | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for c in CLAIMS:
        cells = []
        for n in names:
            t = results[n]
            if c.id not in t.index:
                cells.append("-")
                continue
            row = t.loc[c.id]
            cells.append(f"{row['effect']:.3g} [{row['ci_low']:.2g}, {row['ci_high']:.2g}] "
                         f"({row['verdict']})")
        print(f"| {c.id} | {c.statistic} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
