"""How much each claim's effect and verdict move with the histograms' T_min and early
arrivals (docs/metrics.md, "Common bins"): the claim studies' tables recomputed from their
rollouts under each variant of ``metrics.t_min`` and ``metrics.early_arrivals``, with the
rule aggregate's own function (``sabp.metrics.comparison_metrics``), and the claims decided
on them (``sabp.claims.claim_rows``: the config's own settings, the default cell).

The histograms clip arrivals before T_min into their first bin, and ``t_min: auto`` is taken
per comparison while the paper fixes 1.98 for every curve; ``early_share`` is the largest
share of a comparison's arrivals that come before its T_min.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import pandas as pd

from sabp.claims import ClaimSettings, StudyTables, claim_rows
from sabp.metrics import comparison_metrics
from sabp.workflow_grid.tables import study_group_keys

VARIANTS = {  # name: (t_min, early_arrivals)
    "auto, clip (default)": ("auto", "clip"),
    "auto, drop": ("auto", "drop"),
    "1.98, clip (paper)": (1.98, "clip"),
    "1.98, drop": (1.98, "drop"),
    "earliest": ("earliest", "clip"),
}
COLUMNS = ("variant", "t_min", "early_arrivals", "early_share", "id", "statistic", "effect",
           "ci_low", "ci_high", "verdict", "n_seeds")


def variant_tables(rollouts: pd.DataFrame, metrics: Mapping[str, Any], t_min: Any,
                   early_arrivals: str) -> tuple[StudyTables, float]:
    """One study's tables under one variant (``rollouts``: its rollout rows with their path
    keys, ``sabp.workflow_grid.read_study_rollouts``), and the largest share of a
    comparison's arrivals before its T_min."""
    group, comparison = study_group_keys(rollouts)
    m = comparison_metrics(rollouts, comparison, group, t_min=t_min,
                           t_max=float(metrics.get("t_max", 20.0)),
                           bins=int(metrics.get("bins", 201)), early_arrivals=early_arrivals)
    keys = [k for k in comparison if k in m.esm.columns and k in rollouts.columns]
    edges = m.esm.groupby(keys, dropna=False)["t_min"].first().rename("edge").reset_index()
    arrived = rollouts.loc[rollouts["reached_wall"].astype(bool), [*keys, "T_w"]]
    arrived = arrived.merge(edges, on=keys, how="inner")
    early = (arrived["T_w"] < arrived["edge"]).groupby(
        [arrived[k] for k in keys], dropna=False).mean()
    return (StudyTables(summary=m.summary, esm=m.esm, rsm=m.rsm),
            float(early.max()) if len(early) else math.nan)


def metric_sensitivity(rollouts: Mapping[str, pd.DataFrame], optimality: pd.DataFrame | None,
                       paths: pd.DataFrame | None, metrics: Mapping[str, Any],
                       settings: ClaimSettings | None = None,
                       pe_sim_noisy: float = 100.0) -> pd.DataFrame:
    """A row per (variant, claim): the claim's effect, interval and verdict with the claim
    studies' tables (``rollouts``: study -> its rollout rows) made under that variant."""
    rows = []
    for name, (t_min, early) in VARIANTS.items():
        made = {s: variant_tables(r, metrics, t_min, early) for s, r in rollouts.items()}
        share = max((m[1] for m in made.values() if not math.isnan(m[1])), default=math.nan)
        table = claim_rows({s: m[0] for s, m in made.items()}, optimality, paths,
                           pe_sim_noisy, settings)
        for row in table.to_dict("records"):
            rows.append({"variant": name, "t_min": str(t_min), "early_arrivals": early,
                         "early_share": share, **{k: row[k] for k in COLUMNS if k in row}})
    return pd.DataFrame(rows, columns=list(COLUMNS))
