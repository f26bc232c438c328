"""Sorting metrics from rollout tables: summaries, wall-arrival histograms, RSM and ESM.

Pure functions on pandas DataFrames. The definitions, the paper's words and our choices
(bins, T_min, the overflow bin for trajectories that never reach the wall, the aggregation
over seeds) are written in ``docs/metrics.md``.

Input: rollout tables as in ``docs/CONTRACT.md`` (one row per trajectory: ``traj``, ``T_w``,
``Y_w``, ``reached_wall``, ``reached_target``, ``outcome``, ``T_end``), possibly with the key
columns ``omega``, ``pe_train``, ``seed``, ``pe_sim``, ``a_p`` (and ``noise_scaling``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pandas as pd

from sabp.checks import check_choice

# Key columns of the tidy tables, in the order in which outputs are sorted.
KEY_COLUMNS: tuple[str, ...] = (
    "noise_scaling",
    "omega",
    "pe_train",
    "seed",
    "pe_sim",
    "a_p",
    "a_p_other",
)
# Keys that identify one set of trajectories whose radii are compared by RSM/ESM.
GROUP_KEYS: tuple[str, ...] = ("noise_scaling", "omega", "pe_train", "seed", "pe_sim")

DEFAULT_BINS = 201  # the paper's n
DEFAULT_T_MAX = 20.0  # the paper's T_max
PAPER_T_MIN = 1.98  # the paper's T_min = <T_w(a_p = 0.6)>


QUANTILES = (0.1, 0.5, 0.9)
QUANTILE_COLUMNS = ("T_w_q10", "T_w_q50", "T_w_q90")


def _as_list(by: str | Sequence[str]) -> list[str]:
    return [by] if isinstance(by, str) else list(by)


def _wall_mask(rollouts: pd.DataFrame) -> np.ndarray:
    """Trajectories that reached the wall (reached_wall, and a finite T_w)."""
    t_w = rollouts["T_w"].to_numpy(dtype=float)
    if "reached_wall" in rollouts:
        reached = rollouts["reached_wall"].to_numpy(dtype=bool)
    else:
        reached = np.ones(len(rollouts), dtype=bool)
    return reached & np.isfinite(t_w)


# --------------------------------------------------------------------------------------------
# Summary
# --------------------------------------------------------------------------------------------
def summary_table(rollouts: pd.DataFrame, by: str | Sequence[str] = ("a_p",)) -> pd.DataFrame:
    """Per-group statistics of the wall arrival.

    Columns: the ``by`` keys, ``n`` (trajectories), ``n_wall`` (those that reached the wall),
    ``T_w_mean``, ``T_w_std`` (sample std, ddof=1; NaN with fewer than 2 arrivals),
    ``T_w_sem`` (std / sqrt(n_wall)), ``T_w_min``, ``T_w_max``, ``Y_w_mean``, ``Y_w_std``,
    ``Y_w_sem``, ``frac_wall`` (n_wall / n), ``frac_target`` (fraction with reached_target),
    ``T_w_q10``, ``T_w_q50``, ``T_w_q90`` (quantiles of T_w, linear interpolation: the tails'
    widths q90 - q50 and q50 - q10 tell a broadening from the right from a symmetric one).
    T_w and Y_w statistics run over the trajectories that reached the wall only.
    """
    keys = _as_list(by)
    missing = [k for k in keys if k not in rollouts.columns]
    if missing:
        raise KeyError(f"summary_table: key column(s) {missing} not in the rollout table")
    wall = _wall_mask(rollouts)
    frame = pd.DataFrame({k: rollouts[k].to_numpy() for k in keys})
    frame["_one"] = 1
    frame["_wall"] = wall.astype(np.int64)
    frame["_target"] = (
        rollouts["reached_target"].to_numpy(dtype=bool).astype(np.int64)
        if "reached_target" in rollouts
        else 0
    )
    frame["T_w"] = np.where(wall, rollouts["T_w"].to_numpy(dtype=float), np.nan)
    frame["Y_w"] = np.where(wall, rollouts["Y_w"].to_numpy(dtype=float), np.nan)
    columns = [
        *keys,
        "n",
        "n_wall",
        "T_w_mean",
        "T_w_std",
        "T_w_sem",
        "T_w_min",
        "T_w_max",
        "Y_w_mean",
        "Y_w_std",
        "Y_w_sem",
        "frac_wall",
        "frac_target",
        *QUANTILE_COLUMNS,
    ]
    if len(frame) == 0:
        return pd.DataFrame(columns=columns)
    g = frame.groupby(keys, dropna=False, sort=True)
    out = g.agg(
        n=("_one", "sum"),
        n_wall=("_wall", "sum"),
        n_target=("_target", "sum"),
        T_w_mean=("T_w", "mean"),
        T_w_std=("T_w", "std"),
        T_w_min=("T_w", "min"),
        T_w_max=("T_w", "max"),
        Y_w_mean=("Y_w", "mean"),
        Y_w_std=("Y_w", "std"),
    ).reset_index()
    quantiles = g["T_w"].quantile(list(QUANTILES)).unstack()  # NaN without arrivals
    for q, column in zip(QUANTILES, QUANTILE_COLUMNS, strict=True):
        out[column] = quantiles[q].to_numpy(dtype=float)
    root = np.sqrt(out["n_wall"].to_numpy(dtype=float))
    with np.errstate(invalid="ignore", divide="ignore"):
        out["T_w_sem"] = out["T_w_std"] / root
        out["Y_w_sem"] = out["Y_w_std"] / root
    out["frac_wall"] = out["n_wall"] / out["n"]
    out["frac_target"] = out["n_target"] / out["n"]
    out["n"] = out["n"].astype(np.int64)
    out["n_wall"] = out["n_wall"].astype(np.int64)
    return out[columns]


def t_min_from_summary(summary: pd.DataFrame, default: float = 0.0) -> float:
    """The paper's T_min: the smallest mean wall-arrival time over the radii of ``summary``.

    ``default`` is returned when no radius has a finite mean (no trajectory reached the wall).
    """
    values = summary["T_w_mean"].to_numpy(dtype=float) if len(summary) else np.array([])
    values = values[np.isfinite(values)]
    return float(values.min()) if values.size else float(default)


def below_t_max(t_min: float, t_max: float) -> float:
    """``t_min``, or just below ``t_max`` where it is not below it (bins need t_min < t_max)."""
    return min(float(t_min), float(t_max) - 1e-9 * max(1.0, abs(float(t_max))))


def auto_t_min(summary: pd.DataFrame, t_max: float, default: float = 0.0) -> float:
    """The ``"auto"`` rule of T_min: :func:`t_min_from_summary`, kept below ``t_max``."""
    return below_t_max(t_min_from_summary(summary, default), t_max)


# --------------------------------------------------------------------------------------------
# Histograms, RSM, ESM
# --------------------------------------------------------------------------------------------
def bin_edges(t_min: float, t_max: float, bins: int = DEFAULT_BINS) -> np.ndarray:
    """The ``bins + 1`` edges of the equal-width wall-arrival bins on [t_min, t_max]."""
    _check_range(t_min, t_max, bins)
    return np.linspace(float(t_min), float(t_max), int(bins) + 1)


def _check_range(t_min: float, t_max: float, bins: int) -> None:
    if not (np.isfinite(t_min) and np.isfinite(t_max)):
        raise ValueError(f"t_min and t_max must be finite, got {t_min!r}, {t_max!r}")
    if not t_max > t_min:
        raise ValueError(f"t_max must be > t_min, got t_min={t_min!r}, t_max={t_max!r}")
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins must be a positive integer, got {bins!r}")


def wall_time_bin_index(
    t_w: np.ndarray, reached: np.ndarray, t_min: float, t_max: float, bins: int = DEFAULT_BINS
) -> np.ndarray:
    """Bin index of each trajectory: 0..bins-1 for arrivals, ``bins`` (overflow) otherwise.

    Arrivals below t_min go into bin 0 and arrivals at or above t_max into bin bins-1 (clip).
    """
    _check_range(t_min, t_max, bins)
    t_w = np.asarray(t_w, dtype=float)
    reached = np.asarray(reached, dtype=bool) & np.isfinite(t_w)
    width = (float(t_max) - float(t_min)) / int(bins)
    with np.errstate(invalid="ignore"):
        idx = np.floor((np.where(reached, t_w, t_min) - t_min) / width)
    idx = np.clip(idx, 0, bins - 1).astype(np.int64)
    return np.where(reached, idx, int(bins))


EARLY_ARRIVALS = ("clip", "drop")  # arrivals before t_min: in the first bin, or left out
T_MIN_RULES = ("auto", "earliest")  # the smallest mean T_w over the radii; the first arrival


def wall_time_histograms(
    rollouts: pd.DataFrame,
    t_min: float,
    t_max: float = DEFAULT_T_MAX,
    bins: int = DEFAULT_BINS,
    by: str = "a_p",
    overflow: bool = True,
    early_arrivals: str = "clip",
) -> tuple[np.ndarray, np.ndarray]:
    """Normalised histograms of T_w, one row per value of ``by`` (sorted).

    Returns ``(keys, H)``. With ``overflow=True`` (default) ``H`` has ``bins + 1`` columns: the
    ``bins`` equal bins on [t_min, t_max] and one last bin for the trajectories that never
    reached the wall; every row is normalised by the total number of trajectories of that key,
    so it sums to 1. With ``overflow=False`` the non-arriving trajectories are dropped and each
    row is normalised by its number of arrivals (a key without arrivals gives a row of zeros).
    Arrivals below t_min are counted in the first bin (``early_arrivals="clip"``, the
    paper's reading) or left out of the histograms, normalisation included (``"drop"``),
    see docs/metrics.md.
    """
    bins = int(bins)
    _check_range(t_min, t_max, bins)
    check_choice("early_arrivals", early_arrivals, EARLY_ARRIVALS)
    if early_arrivals == "drop" and len(rollouts):
        early = _wall_mask(rollouts) & (rollouts["T_w"].to_numpy(dtype=float) < t_min)
        rollouts = rollouts[~early]
    if len(rollouts) == 0:
        return np.array([], dtype=float), np.zeros((0, bins + int(overflow)))
    keys, key_idx = np.unique(rollouts[by].to_numpy(dtype=float), return_inverse=True)
    bin_idx = wall_time_bin_index(
        rollouts["T_w"].to_numpy(dtype=float), _wall_mask(rollouts), t_min, t_max, bins
    )
    n_cols = bins + 1
    counts = np.bincount(key_idx * n_cols + bin_idx, minlength=len(keys) * n_cols)
    counts = counts.reshape(len(keys), n_cols).astype(float)
    if not overflow:
        counts = counts[:, :bins]
    totals = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        hist = np.where(totals > 0, counts / totals, 0.0)
    return keys, hist


def rsm_matrix(hist: np.ndarray) -> np.ndarray:
    """RSM(a_i, a_j) = sum_k min(H_k(a_i), H_k(a_j)) for all pairs of rows of ``hist``."""
    hist = np.asarray(hist, dtype=float)
    return np.minimum(hist[:, None, :], hist[None, :, :]).sum(axis=-1)


def rsm_table(
    rollouts: pd.DataFrame,
    t_min: float,
    t_max: float = DEFAULT_T_MAX,
    bins: int = DEFAULT_BINS,
    overflow: bool = True,
) -> pd.DataFrame:
    """RSM of every ordered pair of radii (diagonal included), columns a_p, a_p_other, rsm.

    ``rollouts`` must hold one set of trajectories (one omega, pe_train, seed, pe_sim); use
    :func:`metrics_by_group` for tables with several.
    """
    keys, hist = wall_time_histograms(rollouts, t_min, t_max, bins, by="a_p", overflow=overflow)
    rsm = rsm_matrix(hist)
    n = len(keys)
    return pd.DataFrame(
        {
            "a_p": np.repeat(keys, n),
            "a_p_other": np.tile(keys, n),
            "rsm": rsm.reshape(-1),
        }
    )


def esm_table(rsm: pd.DataFrame, keys: Sequence[str] | None = None) -> pd.DataFrame:
    """ESM(a_p) = 1/(N-1) sum_{a_p' != a_p} [1 - RSM(a_p, a_p')] from a long RSM table.

    ``keys``: the columns that identify one RSM map (default: every column other than
    ``a_p``, ``a_p_other`` and ``rsm``). Output columns: the keys, ``a_p``, ``esm`` and
    ``n_other`` (N - 1, the number of other radii). With a single radius ESM is NaN.
    """
    if keys is None:
        keys = [c for c in rsm.columns if c not in ("a_p", "a_p_other", "rsm")]
    keys = list(keys)
    cols = [*keys, "a_p"]
    frame = rsm[cols].copy()
    off = rsm["a_p"].to_numpy(dtype=float) != rsm["a_p_other"].to_numpy(dtype=float)
    frame["_sep"] = np.where(off, 1.0 - rsm["rsm"].to_numpy(dtype=float), np.nan)
    frame["_off"] = off.astype(np.int64)
    if len(frame) == 0:
        return pd.DataFrame(columns=[*cols, "esm", "n_other"])
    out = (
        frame.groupby(cols, dropna=False, sort=True)
        .agg(esm=("_sep", "mean"), n_other=("_off", "sum"))
        .reset_index()
    )
    out["n_other"] = out["n_other"].astype(np.int64)
    return out


# --------------------------------------------------------------------------------------------
# Per group of key columns, and aggregation over seeds
# --------------------------------------------------------------------------------------------
class GroupMetrics(NamedTuple):
    """Tables from :func:`metrics_by_group`; each carries the group key columns."""

    summary: pd.DataFrame  # keys, a_p, summary columns
    rsm: pd.DataFrame  # keys, a_p, a_p_other, rsm, t_min
    esm: pd.DataFrame  # keys, a_p, esm, n_other, t_min
    # keys, a_p, bin, t_lo, t_hi, h; bin == bins is the overflow bin (t_lo = t_max, t_hi = inf)
    histograms: pd.DataFrame


def metrics_by_group(
    rollouts: pd.DataFrame,
    group_keys: Sequence[str] | None = None,
    t_min: float | str | None = None,
    t_max: float = DEFAULT_T_MAX,
    bins: int = DEFAULT_BINS,
    overflow: bool = True,
    early_arrivals: str = "clip",
) -> GroupMetrics:
    """Summary, histograms, RSM and ESM for every group of ``group_keys`` (radii compared within).

    ``group_keys`` defaults to the columns of :data:`GROUP_KEYS` present in ``rollouts``
    (e.g. omega, pe_train, seed, pe_sim). ``t_min=None`` or ``"auto"`` uses, per group, the
    smallest mean wall-arrival time over its radii (:func:`t_min_from_summary`, 0 if nothing
    arrived); ``"earliest"`` the group's earliest arrival (no arrival is then early); a number
    fixes one T_min for all groups. The ``t_min`` used is a column of rsm and esm.
    ``early_arrivals``: see :func:`wall_time_histograms`.
    """
    if isinstance(t_min, str) and t_min not in T_MIN_RULES:
        raise ValueError(f"t_min must be a number or one of {T_MIN_RULES}, got {t_min!r}")
    if group_keys is None:
        group_keys = [k for k in GROUP_KEYS if k in rollouts.columns]
    group_keys = list(group_keys)
    summary = summary_table(rollouts, by=[*group_keys, "a_p"])
    rsm_parts, hist_parts = [], []
    if len(rollouts):
        if group_keys:
            grouped = rollouts.groupby(group_keys, dropna=False, sort=True)
        else:
            grouped = [((), rollouts)]
        for key, part in grouped:
            key = key if isinstance(key, tuple) else (key,)
            key_map = dict(zip(group_keys, key, strict=True))
            if t_min is None or isinstance(t_min, str):
                if t_min == "earliest":
                    arrived = part["T_w"].to_numpy(dtype=float)[_wall_mask(part)]
                    t_lo = below_t_max(float(arrived.min()) if arrived.size else 0.0, t_max)
                else:
                    t_lo = auto_t_min(summary_table(part, by="a_p"), t_max)
            else:
                t_lo = float(t_min)
            radii, hist = wall_time_histograms(part, t_lo, t_max, bins, "a_p", overflow,
                                               early_arrivals)
            rsm = rsm_matrix(hist)
            n = len(radii)
            r = pd.DataFrame(
                {
                    "a_p": np.repeat(radii, n),
                    "a_p_other": np.tile(radii, n),
                    "rsm": rsm.reshape(-1),
                    "t_min": t_lo,
                }
            )
            edges = bin_edges(t_lo, t_max, bins)
            n_cols = hist.shape[1]
            lo = np.append(edges[:-1], edges[-1])[:n_cols]
            hi = np.append(edges[1:], np.inf)[:n_cols]
            h = pd.DataFrame(
                {
                    "a_p": np.repeat(radii, n_cols),
                    "bin": np.tile(np.arange(n_cols), n),
                    "t_lo": np.tile(lo, n),
                    "t_hi": np.tile(hi, n),
                    "h": hist.reshape(-1),
                }
            )
            for k, v in reversed(key_map.items()):
                r.insert(0, k, v)
                h.insert(0, k, v)
            rsm_parts.append(r)
            hist_parts.append(h)
    rsm_cols = [*group_keys, "a_p", "a_p_other", "rsm", "t_min"]
    rsm_all = (
        pd.concat(rsm_parts, ignore_index=True) if rsm_parts else pd.DataFrame(columns=rsm_cols)
    )
    hist_all = (
        pd.concat(hist_parts, ignore_index=True)
        if hist_parts
        else pd.DataFrame(columns=[*group_keys, "a_p", "bin", "t_lo", "t_hi", "h"])
    )
    esm = esm_table(rsm_all, keys=[*group_keys, "t_min"])
    esm = esm[[*group_keys, "a_p", "esm", "n_other", "t_min"]]
    return GroupMetrics(summary=summary, rsm=rsm_all, esm=esm, histograms=hist_all)


def common_t_min(rollouts: pd.DataFrame, rule: float | str, t_max: float,
                 group_keys: Sequence[str]) -> float:
    """The lower edge shared by every group of one comparison (docs/metrics.md, "Common
    bins"): a number as given; ``"auto"`` the smallest mean wall-arrival time over every
    (group, radius) of ``rollouts``; ``"earliest"`` its earliest arrival. Kept below t_max."""
    if not isinstance(rule, str):
        return float(rule)
    if rule not in T_MIN_RULES:
        raise ValueError(f"t_min must be a number or one of {T_MIN_RULES}, got {rule!r}")
    if rule == "earliest":
        arrived = rollouts["T_w"].to_numpy(dtype=float)[_wall_mask(rollouts)]
        return below_t_max(float(arrived.min()) if arrived.size else 0.0, t_max)
    return auto_t_min(summary_table(rollouts, by=[*group_keys, "a_p"]), t_max)


def comparison_metrics(
    rollouts: pd.DataFrame,
    comparison_keys: Sequence[str],
    group_keys: Sequence[str],
    t_min: float | str = "auto",
    t_max: float = DEFAULT_T_MAX,
    bins: int = DEFAULT_BINS,
    overflow: bool = True,
    early_arrivals: str = "clip",
) -> GroupMetrics:
    """:func:`metrics_by_group` with one set of bin edges per comparison: the groups
    (``group_keys``: one set of trajectories whose radii are compared) that share the values
    of ``comparison_keys`` (e.g. a training seed and a cell of parameter axes, across the
    rungs of Pe_train, Pe_sim or omega) are binned on the edges of :func:`common_t_min` over
    all of them, so that their RSM and ESM can be compared. ``t_min`` is a column of every
    table but the summary."""
    comparison_keys = [k for k in comparison_keys if k in rollouts.columns]
    group_keys = list(group_keys)
    if not comparison_keys or rollouts.empty:
        parts = [((), rollouts)]
    else:
        parts = rollouts.groupby(comparison_keys, dropna=False, sort=True)
    tables: list[GroupMetrics] = []
    for _, part in parts:
        t_lo = common_t_min(part, t_min, t_max, group_keys)
        tables.append(metrics_by_group(part, group_keys=group_keys, t_min=t_lo, t_max=t_max,
                                       bins=bins, overflow=overflow,
                                       early_arrivals=early_arrivals))
    return GroupMetrics(*(pd.concat([getattr(t, f) for t in tables], ignore_index=True)
                          for f in GroupMetrics._fields))


def aggregate_over_seeds(
    table: pd.DataFrame,
    value_cols: Sequence[str],
    keys: Sequence[str] | None = None,
    seed_col: str = "seed",
) -> pd.DataFrame:
    """Mean, std (ddof=1) and count of ``value_cols`` across seeds, per remaining keys.

    ``keys`` defaults to the columns of :data:`KEY_COLUMNS` present in ``table`` other than
    ``seed_col``. Output: the keys, then for every value column ``<col>`` the mean over seeds
    (same name), ``<col>_seed_std`` (NaN with one seed) and ``<col>_seed_sem``, and
    ``n_seeds`` (number of rows, i.e. seeds, in the group). NaN values are skipped.
    """
    value_cols = list(value_cols)
    if keys is None:
        keys = [k for k in KEY_COLUMNS if k in table.columns and k != seed_col]
    keys = [k for k in keys if k not in value_cols]
    out_cols = [*keys]
    for c in value_cols:
        out_cols += [c, f"{c}_seed_std", f"{c}_seed_sem"]
    out_cols.append("n_seeds")
    if len(table) == 0:
        return pd.DataFrame(columns=out_cols)
    frame = table[[*keys, *value_cols]].copy()
    frame["_one"] = 1
    if not keys:
        frame["_all"] = 0
        group = ["_all"]
    else:
        group = keys
    g = frame.groupby(group, dropna=False, sort=True)
    spec: dict[str, tuple[str, str]] = {"n_seeds": ("_one", "sum")}
    for c in value_cols:
        spec[c] = (c, "mean")
        spec[f"{c}_seed_std"] = (c, "std")
        spec[f"_{c}_count"] = (c, "count")
    out = g.agg(**spec).reset_index()
    for c in value_cols:
        with np.errstate(invalid="ignore", divide="ignore"):
            out[f"{c}_seed_sem"] = out[f"{c}_seed_std"] / np.sqrt(
                out[f"_{c}_count"].to_numpy(dtype=float)
            )
    out["n_seeds"] = out["n_seeds"].astype(np.int64)
    return out[out_cols]



MIN_WALL_FRACTION = 0.5  # a radius counts where at least this share of it reaches the wall
BRANCH_RADII = 3  # a branch of <T_w>(a_p) needs this many radii (a*_p among them) for a trend


def arriving_radii(summary: pd.DataFrame,
                   min_wall_fraction: float = MIN_WALL_FRACTION) -> pd.DataFrame:
    """The rows of a summary (one set of radii) at least ``min_wall_fraction`` of whose
    trajectories reach the wall, by radius: the mean of a few arrivals is no point of a
    curve (docs/metrics.md, "Claims")."""
    if summary is None or summary.empty:
        return pd.DataFrame()
    return summary[summary["frac_wall"] >= min_wall_fraction].sort_values("a_p")


def radius_minimum(summary: pd.DataFrame, min_wall_fraction: float = MIN_WALL_FRACTION
                   ) -> tuple[float, float, float]:
    """(a*_p, <T_w>(a*_p), depth) of one set of radii (a summary table of one group): a*_p
    minimises the mean wall-arrival time over the arriving radii (``arriving_radii``);
    depth = (the faster end's <T_w> - <T_w>(a*_p)) / <T_w>(a*_p), 0 when the minimum is an
    end of the radii, so that only an interior minimum has a depth."""
    s = arriving_radii(summary, min_wall_fraction)
    if s.empty:
        return math.nan, math.nan, math.nan
    t = s["T_w_mean"].to_numpy(dtype=float)
    i = int(np.nanargmin(t))
    ends = min(t[0], t[-1])
    return float(s["a_p"].iloc[i]), float(t[i]), float((ends - t[i]) / t[i])


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rho (Pearson's correlation of the ranks; 0 when either is constant)."""
    rx, ry = pd.Series(x).rank().to_numpy(), pd.Series(y).rank().to_numpy()
    if rx.size < 2 or np.ptp(rx) == 0 or np.ptp(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


def branch_trend(summary: pd.DataFrame, min_wall_fraction: float = MIN_WALL_FRACTION) -> float:
    """How well <T_w>(a_p) descends below a*_p and ascends above it (the paper's Fig. 4a,
    claim 2a): min(-rho_left, rho_right), Spearman's rho of <T_w> against a_p over the
    arriving radii <= a*_p and >= a*_p; a branch of fewer than BRANCH_RADII radii shows no
    trend (rho = 0). 1 for a V, 0 or less for a monotonic curve; NaN without arrivals."""
    a_star = radius_minimum(summary, min_wall_fraction)[0]
    if math.isnan(a_star):
        return math.nan
    s = arriving_radii(summary, min_wall_fraction)
    a, t = s["a_p"].to_numpy(float), s["T_w_mean"].to_numpy(float)
    left, right = a <= a_star, a >= a_star
    rho_left = spearman(a[left], t[left]) if left.sum() >= BRANCH_RADII else 0.0
    rho_right = spearman(a[right], t[right]) if right.sum() >= BRANCH_RADII else 0.0
    return min(-rho_left, rho_right)
