"""The study tables beyond the paper's metrics: the optimality of the noise-free trainings
(against A*), the learners at a wall-clock budget, the phase diagram over a parameter axis
(where a*_p lies, whether the path goes through the barrier) and the runs' final success.

Pure functions on pandas DataFrames, built on the paper's metrics (``sabp.metrics``); the
tables' columns are documented in docs/workflow.md and docs/metrics.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from sabp.metrics import branch_trend, radius_minimum
from sabp.params import DEFAULT_ALGORITHM, PhysicsParams
from sabp.physics import barrier_center
from sabp.run import LOG_COLUMNS
from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.tables import SHADOWED_PREFIX

# --- optimality of the noise-free trainings ------------------------------------------------
OPTIMALITY_COLUMNS = ("omega", "pe_train", "seed", "goal", "T_DRL", "reached_target", "T_w",
                      "Y_w", "T_astar", "ratio", "bar", "converged", "extra_decisions")


def optimality_table(greedy: Sequence[dict], goal: str, tolerance_rotating: float = 0.02,
                     tolerance_static: float = 0.05) -> pd.DataFrame:
    """One row per noise-free training: greedy T_DRL against A*'s T_A* at the same omega
    and physics.

    ``greedy``: dicts with the run's keys (``omega`` in units of pi, ``pe_train``, ``seed``,
    the parameter axes of its study where it has some, ``algorithm`` where not ours: each
    adds its column), the greedy path's record (``T_target``, ``T_w``, ``Y_w``,
    ``reached_wall``, ``reached_target``: the ``greedy`` provenance of a paths file) and
    ``T_astar``, the time of the run's A* search. Like with like: A*'s goal is the target
    disc or the wall. ``converged``: ratio <= bar = 1 + tolerance, the static barrier
    (omega = 0) with its own tolerance.

    ``extra_decisions``: the decisions the greedy path takes beyond ceil(T_A* / Delta t),
    the fewest with which A*'s time can be reached (``Delta_t`` of each dict: the run's
    physics.decision_dt; not named so, since decision_dt may be an axis of the run's keys).
    The paper's reward (-Delta t per decision) sees this count, not the time within the
    last decision: where the bar is narrower than one decision (w = pi: 0.02 T_A* = 0.035
    < 0.05), a path one decision late passes or misses the bar by where in that decision it
    reaches the goal (docs/physics.md, "Without the goal direction at w = pi").
    """
    axes = sorted({k for g in greedy for k in g if k in AXES})
    rows = []
    for g in greedy:
        t_drl = g["T_target"] if goal == "target" else (
            g["T_w"] if g["reached_wall"] else math.inf)
        ta = float(g["T_astar"])
        ratio = t_drl / ta if ta > 0 else math.nan
        bar = 1.0 + (tolerance_static if g["omega"] == 0 else tolerance_rotating)
        dt = float(g["Delta_t"])
        # 1e-9: a time a whole number of decisions long, up to rounding, takes that many
        extra = (math.ceil(t_drl / dt - 1e-9) - math.ceil(ta / dt - 1e-9)
                 if math.isfinite(t_drl) else None)
        rows.append({"omega": g["omega"], "pe_train": g["pe_train"], "seed": g["seed"],
                     **{a: g.get(a) for a in axes},
                     "goal": goal, "T_DRL": t_drl, "reached_target": g["reached_target"],
                     "T_w": g["T_w"], "Y_w": g["Y_w"], "T_astar": ta, "ratio": ratio,
                     "bar": bar, "converged": bool(ratio <= bar),
                     "extra_decisions": extra})
    columns = [*OPTIMALITY_COLUMNS[:3], *axes, *OPTIMALITY_COLUMNS[3:]]
    table = pd.DataFrame(rows, columns=columns)
    keys = ["omega", "pe_train", "seed", *axes]
    if any("algorithm" in g for g in greedy):  # learners beside ours: which row is which
        table.insert(3 + len(axes), "algorithm",
                     [g.get("algorithm", DEFAULT_ALGORITHM) for g in greedy])
        keys.append("algorithm")
    return table.sort_values(keys).reset_index(drop=True)


# --- the learners at a wall-clock budget (docs/workflow.md, "Learners") --------------------
LEARNER_KEYS = ["omega", "pe_train", "seed", "algorithm"]
PROGRESS_COLUMNS = (*LEARNER_KEYS, "episode", "env_steps", "wall_time_s", "greedy_target_time",
                    "T_astar", "ratio", "bar", "success", "stop")
LEARNERS_TABLE_COLUMNS = (*LEARNER_KEYS, "reached_bar", "env_steps_to_bar", "wall_time_to_bar_s",
                          "best_ratio", "env_steps", "wall_time_s", "stop")


def learner_progress(logs: pd.DataFrame, optimality: pd.DataFrame) -> pd.DataFrame:
    """The progress rows of each run (``training.eval_every_steps``): ``logs``, train_log
    rows with their path keys (``read_with_keys``; ``algorithm`` absent or NaN for ours),
    ``optimality``, optimality.csv (each run's ``T_astar`` and ``bar``). Per progress row:
    ``env_steps`` (the run's decision steps so far), ``wall_time_s``, ``ratio`` =
    greedy_target_time / T_astar (inf: the greedy path misses the target), ``success`` (the
    training trajectories' success rate since the previous progress row) and ``stop``."""
    if logs.empty or "wall_time_s" not in logs:
        return pd.DataFrame(columns=list(PROGRESS_COLUMNS))
    logs = logs.copy()
    if "algorithm" not in logs:
        logs["algorithm"] = DEFAULT_ALGORITHM
    logs["algorithm"] = logs["algorithm"].fillna(DEFAULT_ALGORITHM)
    ref = optimality.copy()
    if "algorithm" not in ref:
        ref["algorithm"] = DEFAULT_ALGORITHM
    ref["algorithm"] = ref["algorithm"].fillna(DEFAULT_ALGORITHM)
    ref = ref[[*LEARNER_KEYS, "T_astar", "bar"]].drop_duplicates(LEARNER_KEYS)
    parts = []
    for _, run in logs.groupby(LEARNER_KEYS, sort=True):
        run = run.sort_values("episode")
        at = run["wall_time_s"].notna().to_numpy()
        if not at.any():
            continue
        # the success since the previous progress row: rows up to and including each one
        interval = np.cumsum(at) - at
        success = run.groupby(interval)["success_rate"].mean().to_numpy()
        rows = run[at].assign(env_steps=run["decision_steps"].cumsum()[at],
                              success=success[:at.sum()])
        parts.append(rows)
    if not parts:
        return pd.DataFrame(columns=list(PROGRESS_COLUMNS))
    out = pd.concat(parts, ignore_index=True).merge(ref, on=LEARNER_KEYS, how="left")
    out["ratio"] = out["greedy_target_time"] / out["T_astar"]
    out["stop"] = out["stop"].fillna("")
    return out[list(PROGRESS_COLUMNS)].reset_index(drop=True)


def learners_table(progress: pd.DataFrame) -> pd.DataFrame:
    """Per run of ``learner_progress``: whether and when it reached the bar (the first
    progress row with ratio <= bar: its env_steps and wall time), its best ratio, and where
    it ended (env_steps, wall time, stop: "" = its budget of steps or episodes ran out)."""
    rows = []
    for key, run in progress.groupby(LEARNER_KEYS, sort=True):
        run = run.sort_values("env_steps")
        hit = run[run["ratio"] <= run["bar"]]
        first = hit.iloc[0] if len(hit) else None
        last = run.iloc[-1]
        rows.append({**dict(zip(LEARNER_KEYS, key, strict=True)),
                     "reached_bar": first is not None,
                     "env_steps_to_bar": int(first["env_steps"]) if first is not None else None,
                     "wall_time_to_bar_s": float(first["wall_time_s"]) if first is not None
                     else math.nan,
                     "best_ratio": float(run["ratio"].min()),
                     "env_steps": int(last["env_steps"]), "wall_time_s": float(last["wall_time_s"]),
                     "stop": last["stop"]})
    return pd.DataFrame(rows, columns=list(LEARNERS_TABLE_COLUMNS))


# --- the phase diagram over a parameter axis ----------------------------------------------
THROUGH_BARRIER = 0.5  # closest approach to the peak below this many sigma: "through"


def closest_approach(path: pd.DataFrame, physics: PhysicsParams, omega_rad: float) -> float:
    """The smallest distance between a path (columns ``t``, ``x``, ``y``) and the barrier's
    peak at the same time (``sabp.physics.barrier_center``), in units of the barrier's width
    sigma (``physics.barrier.sigma``, whatever its shape)."""
    t = path["t"].to_numpy(dtype=float)
    cx, cy = barrier_center(physics, omega_rad, t)
    d = np.hypot(path["x"].to_numpy(dtype=float) - cx, path["y"].to_numpy(dtype=float) - cy)
    return float(d.min() / physics.barrier.sigma) if d.size else math.nan




def phase_diagram_table(summary: pd.DataFrame, esm: pd.DataFrame, astar: pd.DataFrame,
                        axis: str) -> pd.DataFrame:
    """One row per (axis value, omega, seed, pe_sim) of a study over the parameter ``axis``
    (docs/results.md, "Phase diagram"): the A* search's ``T_astar``, its closest approach
    to the barrier's peak (sigma) and ``route`` ("through" below THROUGH_BARRIER sigma,
    else "round"), and the trained policy's a*_p, <T_w>(a*_p), the minimum's depth
    (``radius_minimum``), ``branch_trend`` (claim 2a's effect: ``branch_trend``) and the
    ESM averaged over the radii.

    ``summary``, ``esm``: the study's tables; ``astar``: one row per search with ``omega``,
    ``axis``, ``T_astar`` and ``closest_approach``.
    """
    keys = [axis, "omega", "seed", "pe_sim"]
    columns = [*keys, "T_astar", "closest_approach", "route", "a_star_p", "T_w_at_a_star",
               "depth", "branch_trend", "esm_mean"]
    if summary.empty:
        return pd.DataFrame(columns=columns)
    rows = []
    mean_esm = esm.groupby(keys)["esm"].mean() if not esm.empty else pd.Series(dtype=float)
    searches = astar.set_index([axis, "omega"])
    for key, part in summary.groupby(keys, sort=True):
        a_star, t_at, depth = radius_minimum(part)
        search = searches.loc[(key[0], key[1])] if (key[0], key[1]) in searches.index else None
        approach = math.nan if search is None else float(search["closest_approach"])
        rows.append({**dict(zip(keys, key, strict=True)),
                     "T_astar": math.nan if search is None else float(search["T_astar"]),
                     "closest_approach": approach,
                     "route": "" if math.isnan(approach) else
                     ("through" if approach < THROUGH_BARRIER else "round"),
                     "a_star_p": a_star, "T_w_at_a_star": t_at, "depth": depth,
                     "branch_trend": branch_trend(part),
                     "esm_mean": float(mean_esm.get(key, math.nan))})
    return pd.DataFrame(rows, columns=columns)


def final_success(logs: pd.DataFrame, last: int = 1000) -> pd.DataFrame:
    """Per training run of ``logs`` (train_log.parquet rows with their path keys, e.g.
    ``read_with_keys``): the mean success rate of its last ``last`` episodes
    (``success_last``) and its number of episodes (``n_episodes``). The run keys are the
    columns that are not the log's own (``sabp.run.LOG_COLUMNS``, also under
    ``read_with_keys``' SHADOWED_PREFIX): a key only some runs have (a parameter axis) comes
    after the log's columns in a concatenation."""
    if logs.empty:
        return pd.DataFrame(columns=["success_last", "n_episodes"])
    # a log column renamed by read_with_keys left its name to a key
    shadowed = {SHADOWED_PREFIX + c for c in LOG_COLUMNS} & set(logs.columns)
    own = {c for c in LOG_COLUMNS if SHADOWED_PREFIX + c not in shadowed} | shadowed
    keys = [c for c in logs.columns if c not in own]
    rows = []
    for key, part in logs.groupby(keys, dropna=False, sort=True):
        tail = part.sort_values("episode").tail(last)
        rows.append({**dict(zip(keys, key if isinstance(key, tuple) else (key,), strict=True)),
                     "success_last": float(tail["success_rate"].mean()),
                     "n_episodes": int(len(part))})
    return pd.DataFrame(rows)
