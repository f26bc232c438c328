"""The noise optimum's tables: the controllers' and learners' rollout statistics per case
(results/tables/noise_optimum.csv) and claim 6's ladder (results/tables/claim6_dp.csv)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from sabp.metrics import comparison_metrics, summary_table
from sabp.noise_optimum.settings import CONTROLLERS
from sabp.stats import interval_half_width

__all__ = [
    "CLAIM6_COLUMNS",
    "LEARNER",
    "TABLE_COLUMNS",
    "claim6_ladder",
    "claim6_table",
    "rollout_summary",
]

# the columns of results/tables/noise_optimum.csv after a case's keys (docs/noise_optimum.md)
TABLE_COLUMNS = ("controller", "algorithm", "pe_train", "seed", "trajectories", "n_wall",
                 "T_w_mean", "T_w_std", "T_w_sem", "Y_w_mean", "Y_w_std", "success_rate",
                 "wall_rate", "dp_value", "dp_success", "dp_time")
LEARNER = "learner"  # the controller of the learners' rows
_SUMMARY_NAMES = {"n": "trajectories", "frac_target": "success_rate", "frac_wall": "wall_rate"}


def rollout_summary(optima: list[tuple[dict[str, Any], dict[str, float], Any]],
                    learners: list[tuple[dict[str, Any], dict[str, Any], Any]] = ()):
    """The table of results/tables/noise_optimum.csv: per case (its keys: omega, the physics
    axes, noise_reading, pe) and controller the simulation stage's statistics
    (``sabp.metrics.summary_table``: <T_w>, std T_w, std Y_w over the wall arrivals,
    ``success_rate`` = the target disc touched, ``wall_rate``), and the DP's own prediction
    (value, success, E[target time | success]) for the DP controllers.

    ``optima``: (case keys, predictions, rollout table with a ``controller`` column) of each
    case. ``learners``: (case keys, learner keys, rollout table) of each learned policy
    simulated at the case's Pe: its rows have controller ``learner`` and the learner's keys
    (``pe_train``, ``seed``, ``algorithm``, and its parameter axes other than the case's)."""
    rows = []
    for keys, predictions, table in optima:
        summary = summary_table(table, "controller")
        for row in summary.to_dict("records"):
            c = str(row["controller"])
            rows.append({**keys, **row, **{f"dp_{what}": predictions.get(f"{c}_{what}", math.nan)
                                           for what in ("value", "success", "time")}})
    for keys, learner, table in learners:
        (row,) = summary_table(table.assign(controller=LEARNER), "controller").to_dict("records")
        rows.append({**keys, **row, **learner})
    out = pd.DataFrame(rows).rename(columns=_SUMMARY_NAMES)
    # the case's keys in NoiseOptimumKey.keys' order (omega, the A* search's axes, the
    # reading, Pe) whatever order they come in (a file's provenance has them sorted)
    given = {k for keys, _, _ in [*optima, *learners] for k in keys}
    ends = ("omega", "noise_reading", "pe")
    case = ([k for k in ends[:1] if k in given] + sorted(given - set(ends))
            + [k for k in ends[1:] if k in given])
    extra = sorted({k for _, learner, _ in learners for k in learner} - set(TABLE_COLUMNS))
    for c in (*TABLE_COLUMNS, *extra):
        if c not in out:
            out[c] = math.nan
    # the DP controllers first (in CONTROLLERS' order, then the A* path), then the learners by
    # pe_train (inf first, as the paper's ladder) and seed
    order = {c: i for i, c in enumerate((*CONTROLLERS, "astar_replay"))}
    out["_c"] = out["controller"].map(lambda c: order.get(c, len(order)))
    out["_p"] = -out["pe_train"].astype(float)
    out = out.sort_values([*case, "_c", *extra, "_p", "seed"], kind="stable",
                          na_position="first")
    columns = [*TABLE_COLUMNS[:4], *extra, *TABLE_COLUMNS[4:]]
    return out[[*case, *columns]].reset_index(drop=True)


# ------------------------------------------------------------------------------------------
# Claim 6: the DP's controllers of (x, y, t) over the radii beside the learners' ladder
# the columns of results/tables/claim6_dp.csv after a comparison's keys (docs/noise_optimum.md)
CLAIM6_COLUMNS = ("controller", "pe_design", "seed", "esm_mean", "n_radii", "t_min",
                  "trajectories", "a_p_train", "success_rate", "T_w_mean", "T_w_std")
_NO_SEED = -1  # the DP rows' seed inside claim6_table (NaN in the table)


def claim6_table(comparisons: list[tuple[dict[str, Any], Any]], t_max: float, bins: int,
                 early_arrivals: str = "clip", a_p_train: float = 1.0):
    """The table of results/tables/claim6_dp.csv: per comparison (one noise reading, the DP
    rungs and the learners' ladder) and row (``controller``, ``pe_design``, ``seed``) the
    mean ESM over the radii on **common bins**: one T_min for every row of the comparison,
    the ``auto`` rule (``sabp.metrics.auto_t_min``: the smallest mean wall-arrival time over
    the radii) taken over all its rows together, ``t_max`` and ``bins`` as given
    (``sabp.metrics.metrics_by_group`` with that fixed T_min), and the simulation stage's
    statistics at the training radius ``a_p_train``: ``success_rate`` (the target disc
    touched before the wall), ``T_w_mean``, ``T_w_std`` (over the wall arrivals).

    ``comparisons``: (keys of the comparison, e.g. omega, noise_reading, pe_sim; a rollout
    table of all its rows: the simulation stage's columns plus ``controller``,
    ``pe_design`` (Pe_train for the learners), ``seed`` (NaN for the DP) and ``a_p``)."""
    rows = []
    by = ["controller", "pe_design", "seed"]
    for keys, rollouts in comparisons:
        frame = rollouts.copy()
        frame["seed"] = frame["seed"].fillna(_NO_SEED).astype(np.int64)
        frame["pe_design"] = frame["pe_design"].astype(float)
        # one comparison: every row of it on the edges of the auto rule over all of them
        m = comparison_metrics(frame, comparison_keys=[], group_keys=by, t_min="auto",
                               t_max=t_max, bins=bins, early_arrivals=early_arrivals)
        summary, esm = m.summary, m.esm
        per_row = (esm.groupby(by, sort=False)
                   .agg(esm_mean=("esm", "mean"), n_radii=("esm", "count"),
                        t_min=("t_min", "first"))
                   .reset_index())
        at_ref = summary[np.isclose(summary["a_p"].astype(float), a_p_train)]
        at_ref = at_ref[[*by, "n", "frac_target", "T_w_mean", "T_w_std"]].rename(
            columns={"n": "trajectories", "frac_target": "success_rate"})
        part = per_row.merge(at_ref, on=by, how="left")
        part["a_p_train"] = float(a_p_train)
        for k, v in reversed(list(keys.items())):
            part.insert(0, k, v)
        rows.append(part)
    if not rows:
        return pd.DataFrame(columns=list(CLAIM6_COLUMNS))
    out = pd.concat(rows, ignore_index=True)
    key_cols = [c for c in out.columns if c not in CLAIM6_COLUMNS]
    # qmdp by pe_design (inf first, the paper's ladder), then observe_psi, then the learners
    order = {"qmdp": 0, "observe_psi": 1, LEARNER: 2}
    out["_c"] = out["controller"].map(lambda c: order.get(c, len(order)))
    out["_p"] = -out["pe_design"].astype(float)
    out = out.sort_values([*key_cols, "_c", "_p", "seed"], kind="stable")
    out["seed"] = out["seed"].astype(float).where(out["seed"] != _NO_SEED, math.nan)
    out["trajectories"] = out["trajectories"].astype("Int64")
    return out[[*key_cols, *CLAIM6_COLUMNS]].reset_index(drop=True)


def claim6_ladder(table: Any, level: float = 0.95):
    """Per (comparison, controller, pe_design) of a claim-6 table: ``esm_mean`` averaged
    over its rows (seeds for the learners, one row for a DP rung), ``n_seeds``, the std and
    a ``level`` t-interval over seeds (``esm_lo``, ``esm_hi``; NaN with one row)."""
    key_cols = [c for c in table.columns if c not in CLAIM6_COLUMNS]
    by = [*key_cols, "controller", "pe_design"]
    g = table.groupby(by, sort=False, dropna=False)["esm_mean"]
    out = g.agg(esm="mean", esm_std="std", n_seeds="count").reset_index()
    half = interval_half_width(out["esm_std"], out["n_seeds"], level)
    out["esm_lo"], out["esm_hi"] = out["esm"] - half, out["esm"] + half
    return out
