"""The paper's claims, each tested as an effect with a confidence interval over seeds.

Every claim is a statistic computed per training seed (for claim 1: per run) whose sign says
whether the seed shows the paper's effect: the **effect**, > 0 in the paper's direction
(``test = "direction"``), or its distance from the paper's value (``test = "equivalence"``).
Its mean over seeds gets a two-sided Student-t interval (level ``ClaimSettings.level``,
0.95 by default), and the verdict is read from the interval (``interval_verdict``):

- direction: ``reproduced`` when the interval lies above 0; ``contradicted`` when it lies
  below 0, or inside (-practical, +practical), i.e. bounds the effect below the smallest size
  the paper's figure could show (``practical``: docs/metrics.md, "Claims"); else
  ``undecided``;
- equivalence: ``reproduced`` when the interval lies inside +-tolerance of the paper's
  value, ``contradicted`` when it lies wholly outside, else ``undecided``.

With fewer than two seeds there is no interval and the verdict is ``undecided``. The
per-seed count of seeds in the paper's direction (``seeds_holding``) is kept beside it.

Inputs are the study tables the workflow writes (``results/studies/<study>/{summary,esm,
rsm}.parquet``, every comparison on common bins), the optimality table and the greedy paths.
Each claim is one small function registered with ``@claim`` (its id, the paper's words and
line, the statistic, the test, its practical size or tolerance and the studies it reads;
``CLAIMS`` in the paper's order): it returns the per-seed effects, or None when its data
are missing. ``claim_rows`` evaluates them all. Adding a claim is one function.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd

from sabp.checks import check_field_types, check_settings, setting
from sabp.metrics import (
    BRANCH_RADII,
    MIN_WALL_FRACTION,
    arriving_radii,
    branch_trend,
    radius_minimum,
    spearman,
)
from sabp.stats import mean_interval
from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.expand import STOKES_CLAIM_STUDIES
from sabp.workflow_grid.tables import read_with_keys

CLAIM_COLUMNS = ("id", "claim", "statistic", "test", "effect", "ci_low", "ci_high", "level",
                 "practical", "verdict", "reason", "n_seeds", "seeds_holding", "per_seed",
                 "spread", "quote", "line")
INF = math.inf
PE_LADDER = (INF, 1e4, 1e3, 1e2)  # Pe_train of the noisy-training study, Fig. 5b-c
VERDICTS = ("reproduced", "contradicted", "undecided")
TESTS = ("direction", "equivalence")


@dataclass(frozen=True)
class ClaimSettings:
    """The claims' settings (config section ``claims``; docs/metrics.md, "Claims").

    ``level``: the confidence level of the intervals. ``min_wall_fraction``: a radius counts
    where at least this share of its trajectories reach the wall (claims 2, 4a, 5a, 8b).
    Practical sizes, below which an effect is too small for the paper's figures to show:
    ``esm`` (mean ESM, claims 5b, 6), ``time`` (T_w, claims 5a, 7c: half the paper's bin
    width (20 - 1.98) / 201), ``lateral`` (std Y_w in units of d, claims 7a-b: a fifth of the
    unit target's radius), ``correlation`` (a Spearman rho, claims 2a, 4a). ``overlap``: the
    RSM above which two histograms overlap (claim 4b). Tolerances of the equivalence tests:
    ``location`` (a*_p against the paper's 0.6, claim 2c: one and a half radius steps) and
    ``fastest_time`` (<T_w>(a*_p) against 1.98, claim 2b: 1 %)."""

    level: float = setting(0.95, "confidence level of the intervals over seeds", gt=0.5, lt=1)
    min_wall_fraction: float = setting(
        MIN_WALL_FRACTION,
        "a radius counts where at least this share of its trajectories reach the wall",
        gt=0, le=1)
    esm: float = setting(0.05, "practical size of a change of the mean ESM (claims 5b, 6)", gt=0)
    time: float = setting(
        0.045, "practical size of a change of T_w (claims 5a, 7c): half the paper's bin", gt=0)
    lateral: float = setting(0.1, "practical size of a change of std Y_w (claims 7a-b)", gt=0)
    correlation: float = setting(0.3, "practical size of a Spearman rho (claims 2a, 4a)", gt=0,
                                 lt=1)
    overlap: float = setting(0.2, "RSM above which two histograms overlap (claim 4b)", gt=0,
                             lt=1)
    location: float = setting(0.15, "tolerance of a*_p against the paper's 0.6 (claim 2c)",
                              gt=0)
    fastest_time: float = setting(
        0.02, "tolerance of <T_w>(a*_p) against the paper's 1.98 (claim 2b)", gt=0)

    def __post_init__(self) -> None:
        check_field_types(self, "claims")
        check_settings(self, "claims")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None) -> ClaimSettings:
        d = dict(d or {})
        unknown = sorted(set(d) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"claims: unknown setting(s) {unknown}; known: "
                             f"{[f.name for f in fields(cls)]}")
        return cls(**d)


@dataclass
class StudyTables:
    summary: pd.DataFrame | None = None
    esm: pd.DataFrame | None = None
    rsm: pd.DataFrame | None = None


@dataclass
class ClaimInputs:
    """What the claims read: the study tables by study name, the optimality table, the
    greedy paths of the static study, the Pe_sim of the paper's noisy simulation and the
    claims' settings."""

    studies: dict[str, StudyTables]
    optimality: pd.DataFrame | None = None
    paths: pd.DataFrame | None = None
    pe_sim_noisy: float = 100.0
    settings: ClaimSettings = ClaimSettings()

    def study(self, name: str) -> StudyTables:
        return self.studies.get(name, StudyTables())


@dataclass(frozen=True)
class Claim:
    id: str
    claim: str  # the paper's claim, with its figure
    quote: str  # the paper's words
    line: int  # their line in rotating-barrier-paper.tex
    statistic: str  # the effect, per seed
    test: str  # "direction" or "equivalence"
    practical: str | None  # the ClaimSettings field of its practical size or tolerance
    studies: tuple[str, ...]  # the studies whose tables it reads ("optimality": that table)
    check: Callable[[ClaimInputs], list[float] | None]


CLAIMS: list[Claim] = []


def claim(id: str, text: str, quote: str, line: int, statistic: str, test: str = "direction",
          practical: str | None = None, studies: tuple[str, ...] = ()):
    """Register a claim function (ClaimInputs -> per-seed effects, or None)."""
    if test not in TESTS:
        raise ValueError(f"claim {id}: test must be one of {TESTS}")

    def register(check: Callable[[ClaimInputs], list[float] | None]):
        CLAIMS.append(Claim(id, text, quote, line, statistic, test, practical, studies, check))
        return check
    return register


# --- the interval and the verdict ------------------------------------------------------------
def interval_verdict(test: str, low: float, high: float, practical: float | None
                     ) -> tuple[str, str]:
    """(verdict, reason) of an effect's interval [low, high] (module docstring)."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return "undecided", "no interval (fewer than two seeds with a value)"
    if test == "equivalence":
        tol = float(practical)
        if -tol <= low and high <= tol:
            return "reproduced", f"interval within +-{tol:g} of the paper's value"
        if high < -tol or low > tol:
            return "contradicted", f"interval outside +-{tol:g} of the paper's value"
        return "undecided", f"interval overlaps the edge of +-{tol:g}"
    if practical is not None and -practical < low and high < practical:
        return "contradicted", f"effect bounded below the practical size {practical:g}"
    if low > 0:
        return "reproduced", "interval above 0"
    if high < 0:
        return "contradicted", "interval below 0 (the other direction)"
    return "undecided", "interval contains 0"


def _holds(test: str, effect: float, practical: float | None) -> bool:
    if not np.isfinite(effect):
        return False
    return abs(effect) <= practical if test == "equivalence" else effect > 0


def _row(c: Claim, values: list[float], settings: ClaimSettings) -> dict:
    practical = getattr(settings, c.practical) if c.practical else None
    mean, low, high, n = mean_interval(values, settings.level)
    verdict, reason = interval_verdict(c.test, low, high, practical)
    vals = np.asarray(values, dtype=float)
    return {"id": c.id, "claim": c.claim, "statistic": c.statistic, "test": c.test,
            "effect": mean, "ci_low": low, "ci_high": high, "level": settings.level,
            "practical": practical if practical is not None else math.nan,
            "verdict": verdict, "reason": reason, "n_seeds": int(vals.size),
            # the seeds in the paper's direction (within the tolerance), beside the verdict
            "seeds_holding": int(sum(_holds(c.test, v, practical) for v in vals)),
            "per_seed": "; ".join(f"{v:.4g}" for v in vals),
            "spread": float(np.nanstd(vals, ddof=1)) if n > 1 else math.nan,
            "quote": c.quote, "line": c.line}


# --- table helpers ---------------------------------------------------------------------------
def _select(df: pd.DataFrame | None, **keys: float) -> pd.DataFrame:
    if df is None or df.empty:
        return pd.DataFrame()
    mask = pd.Series(True, index=df.index)
    for k, v in keys.items():
        if k not in df.columns:
            return pd.DataFrame()
        mask &= np.isclose(df[k].astype(float), float(v)) | (
            np.isinf(float(v)) & np.isinf(df[k].astype(float)))
    return df[mask]  # a claim study's own rows, or the Stokes law's of a friction_law cell


def _per_seed(df: pd.DataFrame, stat: Callable[[pd.DataFrame], float]) -> list[float]:
    """``stat`` of each seed's rows (NaN where it cannot be computed, e.g. no radius reached
    the wall: that seed has no value and no interval counts it)."""
    values = []
    for _, part in df.groupby("seed"):
        try:
            values.append(float(stat(part)))
        except (ValueError, IndexError, KeyError, ZeroDivisionError):
            values.append(math.nan)
    return values


def has_rows(df: pd.DataFrame | None) -> bool:
    return df is not None and not df.empty


def _each_seed(df: pd.DataFrame | None, stat) -> list[float] | None:
    """``stat`` per seed of ``df``, or None (no row) when there are no data."""
    return _per_seed(df, stat) if has_rows(df) else None


def _arriving(summary: pd.DataFrame, settings: ClaimSettings) -> pd.DataFrame:
    return arriving_radii(summary, settings.min_wall_fraction)


def _minimum(summary: pd.DataFrame, settings: ClaimSettings) -> tuple[float, pd.DataFrame]:
    a_star = radius_minimum(summary, settings.min_wall_fraction)[0]
    if math.isnan(a_star):
        raise ValueError("no radius reaches the wall")
    return a_star, _arriving(summary, settings)


def _sorting_noise_free(inputs: ClaimInputs) -> pd.DataFrame:
    return _select(inputs.study("sorting").summary, omega=1, pe_train=INF, pe_sim=INF)


def _mean_by(part: pd.DataFrame, column: str, key: str, values) -> list[float]:
    """The mean of ``column`` at each of ``values`` of ``key`` (the finite ones)."""
    means = [float(_select(part, **{key: v})[column].mean()) for v in values]
    return [m for m in means if np.isfinite(m)]


# --- the claims, in the paper's order ------------------------------------------------------
@claim("1", "1 Fig.3 T_DRL/T_A* within 2 %",
       "The close agreement found between A2C and A* results (Fig. 3) serves as an important "
       "benchmark, ensuring that the A2C method indeed converges to the globally optimal "
       "shortest-time trajectories", 218,
       "0.02 - |T_DRL/T_A* - 1| per noise-free run at omega > 0 (n_seeds counts runs)",
       studies=("optimality",))
def fig3_optimal_paths(inputs: ClaimInputs) -> list[float]:
    opt = inputs.optimality
    if not has_rows(opt):
        return []  # reported as undecided: no optimality table
    o = opt[np.isinf(opt["pe_train"].astype(float))]
    o = o[o["omega"].astype(float) > 0]
    return list(0.02 - (o["ratio"] - 1).abs())


@claim("2a", "2 Fig.4a <T_w> descends below a*_p and ascends above it",
       "the mean wall-arrival time exhibits a descending dependence on a_p for a_p < a*_p and "
       "an ascending one for a_p > a*_p", 225,
       "min(-rho left, rho right): Spearman rho of <T_w> against a_p on each branch (radii "
       "<= and >= a*_p, each with >= 3 radii, else rho = 0), arriving radii",
       practical="correlation", studies=("sorting",))
def fig4a_branches(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings

    def branches(part):
        return branch_trend(part, settings.min_wall_fraction)

    return _each_seed(_sorting_noise_free(inputs), branches)


@claim("2b", "2 Fig.4a <T_w>(a*_p) = 1.98",
       "we take T_min = <T_w(a_p = 0.6)> = 1.98", 236,
       "<T_w>(a*_p) - 1.98", test="equivalence", practical="fastest_time",
       studies=("sorting",))
def fig4a_fastest_time(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings
    return _each_seed(_sorting_noise_free(inputs),
                      lambda p: float(_minimum(p, settings)[1]["T_w_mean"].min()) - 1.98)


@claim("2c", "2 Fig.4a the minimum lies at a*_p = 0.6",
       "we take T_min = <T_w(a_p = 0.6)> = 1.98", 236,
       "a*_p - 0.6 (argmin of <T_w> over the arriving radii)", test="equivalence",
       practical="location", studies=("sorting",))
def fig4a_minimum_location(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings
    return _each_seed(_sorting_noise_free(inputs),
                      lambda p: _minimum(p, settings)[0] - 0.6)


@claim("3", "3 Fig.4a inset <Y_w> ~ 0 for a_p >= 1",
       "for a_p >= 1, the sABPs on average reach the target domain since <Y_w> ~ 0", 227,
       "min over a_p >= 1 of (a_p/2 - |<Y_w>|): > 0 when the mean arrival is on the target",
       studies=("sorting",))
def fig4a_lateral_position(inputs: ClaimInputs) -> list[float] | None:
    def lateral(part):
        big = part[part["a_p"] >= 1.0]
        return float((big["a_p"] / 2 - big["Y_w_mean"].abs()).min()) if len(big) else math.nan

    return _each_seed(_sorting_noise_free(inputs), lateral)


@claim("4a", "4 Fig.4a spread of T_w grows with a_p above a*_p",
       "the error bars associated with the wall-arrival time grow as a_p increases", 229,
       "Spearman rho(std T_w, a_p) over the arriving radii above a*_p",
       practical="correlation", studies=("sorting",))
def fig4a_spread_grows(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings

    def spread_growth(part):
        a_star, s = _minimum(part, settings)
        above = s[s["a_p"] > a_star]
        if len(above) < BRANCH_RADII:
            return math.nan
        return spearman(above["a_p"].to_numpy(float), above["T_w_std"].to_numpy(float))

    return _each_seed(_sorting_noise_free(inputs), spread_growth)


@claim("4b", "4 Fig.4b histograms at a_p = 2 and 3 overlap",
       "As the histograms overlap increases for different particle radii, so does the "
       "likelihood of misclassification", 229,
       "RSM(2, 3) - overlap (the shared mass above the stated fraction)",
       studies=("sorting",))
def fig4b_histograms_overlap(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings

    def overlap(part):
        m = part[np.isclose(part["a_p"], 2.0) & np.isclose(part["a_p_other"], 3.0)]
        return float(m["rsm"].iloc[0]) - settings.overlap if len(m) else math.nan

    r_inf = _select(inputs.study("sorting").rsm, omega=1, pe_train=INF, pe_sim=INF)
    return _each_seed(r_inf, overlap)


@claim("5a", "5 Fig.4d-e noise broadens T_w from the right",
       "The histograms for the wall-arrival times in panel (e) exhibit broadening from the "
       "right (larger T_w values) relative to the noise-free case", 254,
       "median over radii arriving in both of [d(q90 - q50) - d(q50 - q10)], d = Pe_sim=100 "
       "minus noise-free", practical="time", studies=("sorting",))
def fig4de_noise_broadens(inputs: ClaimInputs) -> list[float] | None:
    settings = inputs.settings
    s_inf = _arriving(_sorting_noise_free(inputs), settings)
    s_noisy = _select(inputs.study("sorting").summary, omega=1, pe_train=INF,
                      pe_sim=inputs.pe_sim_noisy)
    if not (has_rows(s_inf) and has_rows(s_noisy) and "T_w_q90" in s_noisy):
        return None
    both = s_inf.merge(_arriving(s_noisy, settings), on=["seed", "a_p"],
                       suffixes=("_inf", "_noisy"))
    if both.empty:
        return None

    def right_broadening(part):
        def tails(sfx):
            return (part[f"T_w_q90{sfx}"] - part[f"T_w_q50{sfx}"],
                    part[f"T_w_q50{sfx}"] - part[f"T_w_q10{sfx}"])
        (right_n, left_n), (right_0, left_0) = tails("_noisy"), tails("_inf")
        return float(np.median((right_n - right_0) - (left_n - left_0)))

    return _per_seed(both, right_broadening)


@claim("5b", "5 Fig.5a mean ESM falls as Pe_sim: inf -> 100 -> 10",
       "by decreasing Pe_sim, the ESM value shifts significantly towards lower values for all "
       "agent sizes analyzed", 262,
       "mean ESM(Pe_sim = inf) - mean ESM(lowest Pe_sim), common bins",
       practical="esm", studies=("sorting",))
def fig5a_esm_falls_with_noise(inputs: ClaimInputs) -> list[float] | None:
    sub = _select(inputs.study("sorting").esm, omega=1, pe_train=INF)
    if not has_rows(sub):
        return None
    pes = [p for p in (INF, 100.0, 10.0) if (np.isclose(sub["pe_sim"], p)
                                              | (np.isinf(p) & np.isinf(sub["pe_sim"]))).any()]
    if len(pes) < 2:
        return None
    return _per_seed(sub, lambda part: float(_select(part, pe_sim=pes[0])["esm"].mean()
                                             - _select(part, pe_sim=pes[-1])["esm"].mean()))


# 6./7. Noisy training (Pe_sim = 100).
@claim("6", "6 Fig.5b mean ESM rises as Pe_train: inf -> 1e4 -> 1e3 -> 1e2",
       "as the Pe_train decreases toward Pe_sim, the ESM increases across all the investigated "
       "values of a_p", 271,
       "mean ESM(Pe_train = 1e2) - mean ESM(inf) at Pe_sim = 100, common bins",
       practical="esm", studies=("noisy_training",))
def fig5b_esm_rises_with_training_noise(inputs: ClaimInputs) -> list[float] | None:
    sub = _select(inputs.study("noisy_training").esm, omega=1, pe_sim=inputs.pe_sim_noisy)
    if not has_rows(sub):
        return None

    def esm_rises(part):
        means = _mean_by(part, "esm", "pe_train", PE_LADDER)
        return means[-1] - means[0] if len(means) >= 2 else math.nan

    return _per_seed(sub, esm_rises)


def _noisy_summary(inputs: ClaimInputs) -> pd.DataFrame:
    return _select(inputs.study("noisy_training").summary, omega=1, pe_sim=inputs.pe_sim_noisy)


@claim("7a", "7 Fig.5c std Y_w falls as Pe_train falls",
       "decreasing the training Peclet number also leads to a significant reduction in the "
       "standard deviation sigma_Yw of the lateral diversion", 273,
       "mean over radii of std Y_w: Pe_train = inf minus 1e2", practical="lateral",
       studies=("noisy_training",))
def fig5c_lateral_spread_falls(inputs: ClaimInputs) -> list[float] | None:
    sub = _noisy_summary(inputs)
    if not has_rows(sub):
        return None

    def sigma_falls(part):
        means = _mean_by(part, "Y_w_std", "pe_train", PE_LADDER)
        return means[0] - means[-1] if len(means) >= 2 else math.nan

    return _per_seed(sub, sigma_falls)


@claim("7b", "7 Fig.5d std Y_w(a_p=1) levels off below Pe_train ~ 500",
       "sigma_Yw nearly converges to a plateau and becomes independent of the training Peclet "
       "number for 1/Pe_train > 0.002, or Pe_train < 500", 273,
       "fall of std Y_w(a_p=1) from the noise-free Pe_train to 500 minus twice the change "
       "from 500 to the lowest", practical="lateral", studies=("noisy_training",))
def fig5d_lateral_spread_plateau(inputs: ClaimInputs) -> list[float] | None:
    sub = _noisy_summary(inputs)
    if not has_rows(sub):
        return None

    def plateau(part):
        p = part.assign(inv=1 / part["pe_train"].astype(float)).sort_values("inv")
        low, high = p[p["pe_train"] <= 500], p[p["pe_train"] >= 500]
        if len(low) < 2 or len(high) < 2:
            return math.nan
        drop_high = float(high["Y_w_std"].iloc[0] - high["Y_w_std"].iloc[-1])
        change_low = float(abs(low["Y_w_std"].iloc[-1] - low["Y_w_std"].iloc[0]))
        return drop_high - 2 * change_low  # > 0: the ratio of the two changes is < 1/2

    return _per_seed(sub[np.isclose(sub["a_p"], 1.0)], plateau)


@claim("7c", "7 Fig.5d inset <T_w>(a_p=1) rises as Pe_train -> Pe_sim",
       "it also takes longer for the sABPs to reach the wall when the noise intensity used in "
       "the training stage approaches the noise intensity of the simulation stage", 273,
       "<T_w>(a_p=1): lowest Pe_train minus noise-free", practical="time",
       studies=("noisy_training",))
def fig5d_slower_with_training_noise(inputs: ClaimInputs) -> list[float] | None:
    sub = _noisy_summary(inputs)
    if not has_rows(sub):
        return None

    def slower(part):
        p = part.sort_values("pe_train")
        free = p[np.isinf(p["pe_train"].astype(float))]
        return (float(p.iloc[0]["T_w_mean"] - free["T_w_mean"].iloc[0]) if len(free)
                else math.nan)

    return _per_seed(sub[np.isclose(sub["a_p"], 1.0)], slower)


# 8. The static barrier.
def _static_against_rotating(df: pd.DataFrame | None) -> pd.DataFrame:
    """The static study's w = 0 and w = pi rows (column ``w``), or empty if one is missing."""
    both = pd.concat([_select(df, omega=0, pe_sim=INF).assign(w=0),
                      _select(df, omega=1, pe_sim=INF).assign(w=1)])
    return both if "w" in both and both["w"].nunique() == 2 else pd.DataFrame()


def _relative_range(df: pd.DataFrame, settings: ClaimSettings) -> float:
    t = _arriving(df, settings)["T_w_mean"]
    return float((t.max() - t.min()) / t.mean()) if len(t) else math.nan


@claim("8a", "8 Fig.6a w = 0 path follows the brim",
       "As seen, the shortest-time trajectory follows the brim of the potential", 331,
       "max |y| of the greedy path - sigma (10): > 0 for a detour round the barrier",
       studies=("static",))
def fig6a_static_path_round_the_rim(inputs: ClaimInputs) -> list[float] | None:
    p0 = _select(inputs.paths, omega=0, pe_train=INF)
    if "kind" in p0.columns:
        p0 = p0[p0["kind"] == "greedy"]
    if p0.empty:
        return None
    return _per_seed(p0, lambda part: float(part["y"].abs().max()) - 10.0)


@claim("8b", "8 Fig.6b <T_w> plateau over a_p at w = 0",
       "The mean wall-arrival time in panel (b) exhibits a plateau through nearly the whole "
       "range of sizes considered here", 331,
       "0.5 - (relative range of <T_w> at w = 0) / (at w = pi), arriving radii",
       studies=("static",))
def fig6b_static_plateau(inputs: ClaimInputs) -> list[float] | None:
    both = _static_against_rotating(inputs.study("static").summary)
    if both.empty:
        return None
    settings = inputs.settings
    return _per_seed(both, lambda part: 0.5 - _relative_range(part[part["w"] == 0], settings)
                     / _relative_range(part[part["w"] == 1], settings))


@claim("8c", "8 Fig.6c ESM at w = 0 far below w = pi",
       "This is corroborated further with the highly suppressed ESM values shown in panel (c)",
       331,
       "0.5 - mean ESM(w = 0) / mean ESM(w = pi), common bins", studies=("static",))
def fig6c_static_esm(inputs: ClaimInputs) -> list[float] | None:
    both = _static_against_rotating(inputs.study("static").esm)
    if both.empty:
        return None
    return _per_seed(both, lambda part: 0.5 - float(part[part["w"] == 0]["esm"].mean()
                                                    / part[part["w"] == 1]["esm"].mean()))


# --- cells: the combinations of parameter-axis values in the tables (the readings) -------
# The friction law of a study's rollouts, a reading beside the axes: absent (the config's
# own, the fixed Pe of every radius) or "stokes" (read_claim_inputs tags those tables)
FRICTION_LAW, STOKES = "friction_law", "stokes"


def axis_columns(frames: list[pd.DataFrame | None]) -> list[str]:
    return sorted({c for df in frames if has_rows(df) for c in df.columns
                   if c in AXES or c == FRICTION_LAW})


def table_cells(frames: list[pd.DataFrame | None], axes: list[str]) -> list[tuple]:
    """The distinct combinations of axis values in ``frames`` (None: the axis is absent,
    i.e. the config's own setting), each ((name, value), ...) without the absent ones."""
    cells = set()
    for df in frames:
        if not has_rows(df):
            continue
        present = [a for a in axes if a in df.columns]
        if not present:
            cells.add(())
            continue
        for row in df[present].drop_duplicates().itertuples(index=False):
            cells.add(tuple((a, v) for a, v in zip(present, row, strict=True)
                            if not pd.isna(v)))
    return sorted(cells, key=lambda c: [(n, str(v)) for n, v in c])


def in_cell(df: pd.DataFrame | None, cell: tuple, axes: list[str]) -> pd.DataFrame | None:
    """The rows of ``df`` that belong to ``cell``: each axis equal to the cell's value, or
    absent (NaN, or no column) where the cell has none."""
    if not has_rows(df):
        return df
    values = dict(cell)
    mask = pd.Series(True, index=df.index)
    for a in axes:
        column = df[a] if a in df.columns else pd.Series(math.nan, index=df.index)
        if a not in values:
            mask &= column.isna()
        elif isinstance(values[a], str):
            mask &= column.astype(object) == values[a]
        else:
            mask &= np.isclose(pd.to_numeric(column, errors="coerce").astype(float),
                               float(values[a]))
    return df[mask].drop(columns=[a for a in axes if a in df.columns])


def read_claim_inputs(tables: list[str], optimality: list[str], paths: list[str]
                      ) -> tuple[dict[str, StudyTables], pd.DataFrame | None,
                                 pd.DataFrame | None]:
    """The claims' inputs from the workflow's files: the study tables
    (``results/studies/<study>/<kind>.parquet``) by study, the optimality table (a list of
    none or one file) and the static study's paths files."""
    from pathlib import Path

    from sabp.io import read_parquet
    studies: dict[str, StudyTables] = {}
    for path in map(Path, tables):
        name, table = path.parent.name, read_parquet(path)
        if name in STOKES_CLAIM_STUDIES:  # a claim study's tables under the Stokes law
            name, table = STOKES_CLAIM_STUDIES[name], table.assign(**{FRICTION_LAW: STOKES})
        study = studies.setdefault(name, StudyTables())
        before = getattr(study, path.stem)
        setattr(study, path.stem, table if before is None else
                pd.concat([before, table], ignore_index=True))
    return (studies, pd.read_csv(optimality[0]) if optimality else None,
            read_with_keys(paths) if paths else None)


def claim_rows(studies: dict[str, StudyTables], optimality: pd.DataFrame | None,
               paths: pd.DataFrame | None, pe_sim_noisy: float = 100.0,
               settings: ClaimSettings | None = None) -> pd.DataFrame:
    """Every registered claim whose data are there (claim 1 always: undecided without its
    table), one row each, in the order of ``CLAIMS``, with its effect, interval and verdict
    (``CLAIM_COLUMNS``; ``settings``: the config's ``claims`` section, defaults if None).
    Only the runs of the config's own settings count (no parameter axes: the claims of a
    cell are ``reading_rows``'), so that the seeds of two settings are never mixed."""
    frames = [t for s in studies.values() for t in (s.summary, s.esm, s.rsm)]
    axes = axis_columns([*frames, optimality, paths])
    if axes:
        studies = {name: StudyTables(*(in_cell(t, (), axes) for t in
                                       (tables.summary, tables.esm, tables.rsm)))
                   for name, tables in studies.items()}
        optimality, paths = in_cell(optimality, (), axes), in_cell(paths, (), axes)
    settings = settings or ClaimSettings()
    inputs = ClaimInputs(studies, optimality, paths, pe_sim_noisy, settings)
    rows = []
    for c in CLAIMS:
        result = c.check(inputs)
        if result is not None:
            rows.append(_row(c, result, settings))
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))
