"""How much each claim's statistic moves with the histograms' T_min and early arrivals.

The histograms clip arrivals before T_min into their first bin, and T_min = auto differs per
(run, Pe_sim) group while the paper fixes 1.98 for every curve (docs/metrics.md). This script
recomputes the claims' tables of a finished workflow run under each alternative of
``metrics.t_min`` and ``metrics.early_arrivals`` (from its rollout files, as the rules
group_metrics and aggregate do: RSM per group over all its radii, ESM over the study's
radii) and prints,
per claim, the statistic and whether it holds under each, and each group's share of
arrivals before T_min.

    python benchmarks/metric_sensitivity.py [--config config/config.yaml] [--results results]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd
import yaml

import sabp.workflow_grid as wg
from sabp.claims import CLAIMS, StudyTables, claim_rows
from sabp.io import read_parquet
from sabp.metrics import esm_table, metrics_by_group

VARIANTS = {  # name: (t_min, early_arrivals)
    "auto, clip (default)": ("auto", "clip"),
    "auto, drop": ("auto", "drop"),
    "1.98, clip (paper)": (1.98, "clip"),
    "1.98, drop": (1.98, "drop"),
    "earliest": ("earliest", "clip"),
}


def group_rollouts(root: Path, group: wg.GroupKey, radii) -> pd.DataFrame:
    parts = []
    for a in radii:
        path = root / wg.rollout_file(wg.RolloutKey(group, a))
        parts.append(read_parquet(path).assign(a_p=a))
    return pd.concat(parts, ignore_index=True)


def study_tables(config, root: Path, study: str, t_min, early: str,
                 cache) -> tuple[StudyTables, float]:
    """The study's tables under one variant, and the largest share of a group's arrivals
    that come before its T_min."""
    keys = wg.rollout_keys(config, study)
    summaries, rsms, early_shares = [], [], []
    metrics = config.get("metrics") or {}
    for group, radii in wg.radii_by_group(keys).items():
        all_radii = wg.radii_of_group(config, group)
        if group not in cache:
            cache[group] = group_rollouts(root, group, all_radii)
        rollouts = cache[group]
        m = metrics_by_group(rollouts, group_keys=[], t_min=t_min,
                             t_max=float(metrics.get("t_max", 20.0)),
                             bins=int(metrics.get("bins", 201)), early_arrivals=early)
        cols = {"noise_scaling": group.noise_scaling, **group.run.keys, "pe_sim": group.pe_sim}
        # the T_min used (dropping every arrival leaves no RSM rows to read it from)
        t_lo = (float(m.rsm["t_min"].iloc[0]) if not m.rsm.empty
                else float(t_min) if not isinstance(t_min, str) else math.nan)
        arrived = rollouts["reached_wall"].astype(bool)
        early_shares.append(float((rollouts["T_w"][arrived] < t_lo).mean()))
        keep = set(radii)
        summary = m.summary[m.summary["a_p"].isin(keep)]
        rsm = m.rsm[m.rsm["a_p"].isin(keep) & m.rsm["a_p_other"].isin(keep)]
        summary = summary.assign(**cols)
        rsm = rsm.assign(**cols)
        summaries.append(summary)
        rsms.append(rsm)
    summary = pd.concat(summaries, ignore_index=True)
    rsm = pd.concat(rsms, ignore_index=True)
    group_cols = ["noise_scaling", "omega", "pe_train", "seed", "pe_sim"]
    esm = esm_table(rsm, keys=[*group_cols, "t_min"])
    return (StudyTables(summary=summary, esm=esm, rsm=rsm),
            max(early_shares) if early_shares else math.nan)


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
    cache: dict = {}
    results = {}
    for name, (t_min, early) in VARIANTS.items():
        made = {s: study_tables(config, root, s, t_min, early, cache) for s in studies_needed}
        table = claim_rows({s: m[0] for s, m in made.items()}, optimality, paths)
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
            holds = {True: "holds", False: "fails"}.get(row["holds"], "NA")
            cells.append(f"{row['value']:.3g} ({holds})")
        print(f"| {c.id} | {c.statistic} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
