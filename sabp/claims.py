"""The paper's claims, checked one by one against the workflow's own tables.

Every statistic is computed per training seed; ``value`` is its mean over seeds, ``spread``
its standard deviation, and a claim ``holds`` only when it holds for every seed (the paper
checks that the optimum is reached from different starts). Inputs are the study tables the
workflow writes (``results/studies/<study>/{summary,esm,rsm}.parquet``), the optimality
table and the greedy paths. A claim whose data are missing is reported with holds = NA.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

CLAIM_COLUMNS = ("claim", "statistic", "value", "spread", "n_seeds", "holds", "criterion")


@dataclass
class StudyTables:
    summary: pd.DataFrame | None = None
    esm: pd.DataFrame | None = None
    rsm: pd.DataFrame | None = None


def _select(df: pd.DataFrame | None, **keys: float) -> pd.DataFrame:
    if df is None or df.empty:
        return pd.DataFrame()
    mask = pd.Series(True, index=df.index)
    for k, v in keys.items():
        if k not in df.columns:
            return pd.DataFrame()
        mask &= np.isclose(df[k].astype(float), float(v)) | (
            np.isinf(float(v)) & np.isinf(df[k].astype(float)))
    if "noise_scaling" in df.columns:
        mask &= df["noise_scaling"].astype(str) == "fixed"
    return df[mask]


def _per_seed(df: pd.DataFrame, stat: Callable[[pd.DataFrame], tuple[float, bool]]):
    """Apply stat to each seed's rows: returns (values, holds) over seeds."""
    values, holds = [], []
    for _, part in df.groupby("seed"):
        try:
            v, h = stat(part)
        except (ValueError, IndexError, KeyError, ZeroDivisionError):
            v, h = math.nan, False  # e.g. no radius reached the wall: the claim cannot hold
        values.append(v)
        holds.append(bool(h))
    return values, holds


def _row(claim: str, statistic: str, values: list[float], holds: list[bool],
         criterion: str) -> dict:
    vals = np.asarray(values, dtype=float)
    return {"claim": claim, "statistic": statistic,
            "value": float(np.nanmean(vals)) if vals.size and np.isfinite(vals).any()
            else math.nan,
            "spread": float(np.nanstd(vals, ddof=1)) if np.isfinite(vals).sum() > 1
            else math.nan,
            "n_seeds": int(vals.size),
            "holds": (bool(all(holds)) if holds else pd.NA), "criterion": criterion}


def _minimum(summary: pd.DataFrame) -> tuple[float, pd.DataFrame]:
    s = summary[summary["frac_wall"] > 0].sort_values("a_p")
    return float(s.loc[s["T_w_mean"].idxmin(), "a_p"]), s


def claim_rows(studies: dict[str, StudyTables], optimality: pd.DataFrame | None,
               paths: pd.DataFrame | None, pe_sim_noisy: float = 100.0) -> pd.DataFrame:
    rows: list[dict] = []
    inf = math.inf

    # 1. Fig. 3: learned noise-free paths match A* within 2 %.
    opt = optimality if optimality is not None else pd.DataFrame()
    if not opt.empty:
        o = opt[np.isinf(opt["pe_train"].astype(float))]
        o = o[o["omega"].astype(float) > 0]
        rows.append(_row("1 Fig.3 T_DRL/T_A* in [0.98, 1.02]", "|T_DRL/T_A* - 1| per run",
                         list((o["ratio"] - 1).abs()), list(o["ratio"].between(0.98, 1.02)),
                         "every noise-free run, omega in {pi/2, pi, 2pi, 4pi}; "
                         "n_seeds counts runs"))
    else:
        rows.append(_row("1 Fig.3 T_DRL/T_A* in [0.98, 1.02]", "|T_DRL/T_A* - 1| per run", [], [],
                         "no optimality table"))

    sorting = studies.get("sorting", StudyTables())
    s_inf = _select(sorting.summary, omega=1, pe_train=inf, pe_sim=inf)

    # 2. Fig. 4a: interior minimum of <T_w>, neighbours slower by > 3 SEM.
    def interior_minimum(part):
        a_star, s = _minimum(part)
        radii = list(s["a_p"])
        i = radii.index(a_star)
        if i == 0 or i == len(radii) - 1:
            return a_star, False
        t = s["T_w_mean"].to_numpy()
        sem = s["T_w_sem"].fillna(0).to_numpy()
        left = t[i - 1] - t[i] > 3 * math.hypot(sem[i - 1], sem[i])
        right = t[i + 1] - t[i] > 3 * math.hypot(sem[i + 1], sem[i])
        return a_star, bool(left and right)

    if not s_inf.empty:
        rows.append(_row("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p",
                         *_per_seed(s_inf, interior_minimum),
                         "argmin not at an end; both neighbours slower by > 3 SEM"))
        rows.append(_row("2 Fig.4a interior minimum of <T_w>(a_p)", "<T_w>(a*_p)",
                         *_per_seed(s_inf, lambda p: (float(_minimum(p)[1]["T_w_mean"].min()),
                                                      True)),
                         "paper: 1.98 at a*_p = 0.6 (reported, not tested)"))

    # 3. Fig. 4a inset: |<Y_w>| below the target radius a_p/2 for a_p >= 1.
    def lateral(part):
        big = part[part["a_p"] >= 1.0]
        if big.empty:
            return math.nan, False
        worst = float((big["Y_w_mean"].abs() - big["a_p"] / 2).max())
        return worst, worst < 0

    if not s_inf.empty:
        rows.append(_row("3 Fig.4a inset <Y_w> ~ 0 for a_p >= 1", "max(|<Y_w>| - a_p/2)",
                         *_per_seed(s_inf, lateral), "< 0 for every a_p >= 1"))

    # 4. spread of T_w grows with a_p above a*_p; histograms at 2 and 3 overlap.
    def spread_growth(part):
        a_star, s = _minimum(part)
        above = s[s["a_p"] > a_star]
        if len(above) < 3:
            return math.nan, False
        # Spearman's rho = Pearson correlation of the ranks (0 when the spread is constant)
        ranks = above["T_w_std"].rank().to_numpy()
        if np.ptp(ranks) == 0:
            return 0.0, False
        rho = float(np.corrcoef(ranks, above["a_p"].rank().to_numpy())[0, 1])
        return rho, rho > 0.5

    if not s_inf.empty:
        rows.append(_row("4 Fig.4a spread of T_w grows above a*_p", "Spearman(std T_w, a_p)",
                         *_per_seed(s_inf, spread_growth), "> 0.5"))
    r_inf = _select(sorting.rsm, omega=1, pe_train=inf, pe_sim=inf)
    if not r_inf.empty:
        def overlap(part):
            m = part[np.isclose(part["a_p"], 2.0) & np.isclose(part["a_p_other"], 3.0)]
            v = float(m["rsm"].iloc[0]) if len(m) else math.nan
            return v, bool(v > 0)

        rows.append(_row("4 Fig.4b histograms at a_p = 2 and 3 overlap", "RSM(2, 3)",
                         *_per_seed(r_inf, overlap), "> 0"))

    # 5. simulation noise broadens to the right; mean ESM falls inf -> 100 -> 10.
    s_noisy = _select(sorting.summary, omega=1, pe_train=inf, pe_sim=pe_sim_noisy)
    if not s_inf.empty and not s_noisy.empty:
        both = s_inf.merge(s_noisy, on=["seed", "a_p"], suffixes=("_inf", "_noisy"))

        def broadening(part):
            frac = float(((part["T_w_std_noisy"] > part["T_w_std_inf"])
                          & (part["T_w_mean_noisy"] >= part["T_w_mean_inf"])).mean())
            return frac, frac >= 0.9

        rows.append(_row("5 Fig.4d-e noise broadens T_w to the right",
                         "fraction of radii with larger std and mean at Pe_sim=100",
                         *_per_seed(both, broadening), ">= 0.9"))
    e = sorting.esm
    if e is not None and not e.empty:
        sub = _select(e, omega=1, pe_train=inf)
        pes = [p for p in (inf, 100.0, 10.0) if (np.isclose(sub["pe_sim"], p)
                                                  | (np.isinf(p) & np.isinf(sub["pe_sim"]))).any()]
        if len(pes) >= 2:
            def esm_falls(part):
                means = [float(_select(part, pe_sim=p)["esm"].mean()) for p in pes]
                return means[0] - means[-1], bool(np.all(np.diff(means) < 0))

            rows.append(_row("5 Fig.5a mean ESM falls as Pe_sim: inf -> 100 -> 10",
                             "mean ESM(inf) - mean ESM(lowest Pe_sim)",
                             *_per_seed(sub, esm_falls), "strictly decreasing"))

    # 6./7. noisy training (Pe_sim = 100).
    noisy = studies.get("noisy_training", StudyTables())
    ladder = (inf, 1e4, 1e3, 1e2)
    if noisy.esm is not None and not noisy.esm.empty:
        sub = _select(noisy.esm, omega=1, pe_sim=pe_sim_noisy)

        def esm_rises(part):
            means = [float(_select(part, pe_train=p)["esm"].mean()) for p in ladder]
            means = [m for m in means if np.isfinite(m)]
            return (means[-1] - means[0] if means else math.nan,
                    len(means) >= 2 and bool(np.all(np.diff(means) > 0)))

        rows.append(_row("6 Fig.5b mean ESM rises as Pe_train: inf -> 1e4 -> 1e3 -> 1e2",
                         "mean ESM(1e2) - mean ESM(inf)", *_per_seed(sub, esm_rises),
                         "strictly increasing"))
    if noisy.summary is not None and not noisy.summary.empty:
        sub = _select(noisy.summary, omega=1, pe_sim=pe_sim_noisy)

        def sigma_falls(part):
            means = [float(_select(part, pe_train=p)["Y_w_std"].mean()) for p in ladder]
            means = [m for m in means if np.isfinite(m)]
            return (means[0] - means[-1] if means else math.nan,
                    len(means) >= 2 and bool(np.all(np.diff(means) < 0)))

        rows.append(_row("7 Fig.5c std Y_w falls as Pe_train falls",
                         "mean std Y_w (inf) - (1e2)", *_per_seed(sub, sigma_falls),
                         "strictly decreasing over inf, 1e4, 1e3, 1e2"))
        unit = sub[np.isclose(sub["a_p"], 1.0)]

        def plateau(part):
            p = part.assign(inv=1 / part["pe_train"].astype(float)).sort_values("inv")
            low = p[p["pe_train"] <= 500]
            high = p[p["pe_train"] >= 500]
            if len(low) < 2 or len(high) < 2:
                return math.nan, False
            drop_high = float(high["Y_w_std"].iloc[0] - high["Y_w_std"].iloc[-1])
            drop_low = float(abs(low["Y_w_std"].iloc[-1] - low["Y_w_std"].iloc[0]))
            ratio = drop_low / drop_high if drop_high > 0 else math.inf
            return ratio, ratio < 0.5

        rows.append(_row("7 Fig.5d std Y_w(a_p=1) levels off below Pe_train ~ 500",
                         "change below 500 / change above 500", *_per_seed(unit, plateau),
                         "< 0.5"))

        def slower(part):
            p = part.sort_values("pe_train")
            closest = p.iloc[0]
            free = p[np.isinf(p["pe_train"].astype(float))]
            if free.empty:
                return math.nan, False
            d = float(closest["T_w_mean"] - free["T_w_mean"].iloc[0])
            return d, d > 0

        rows.append(_row("7 Fig.5d inset <T_w>(a_p=1) rises as Pe_train -> Pe_sim",
                         "<T_w>(lowest Pe_train) - <T_w>(inf)", *_per_seed(unit, slower),
                         "> 0"))

    # 8. static barrier.
    static = studies.get("static", StudyTables())
    if static.summary is not None and not static.summary.empty:
        def rel_range(df):
            s = df[df["frac_wall"] > 0]
            t = s["T_w_mean"]
            return float((t.max() - t.min()) / t.mean()) if len(t) else math.nan

        both = pd.concat([_select(static.summary, omega=0, pe_sim=inf).assign(w=0),
                          _select(static.summary, omega=1, pe_sim=inf).assign(w=1)])
        if both["w"].nunique() == 2:
            def plateau_static(part):
                r0 = rel_range(part[part["w"] == 0])
                r1 = rel_range(part[part["w"] == 1])
                return r0 / r1, r0 < 0.5 * r1

            rows.append(_row("8 Fig.6b <T_w> plateau over a_p at w = 0",
                             "relative range of <T_w>: w=0 / w=pi",
                             *_per_seed(both, plateau_static), "< 0.5"))
    if static.esm is not None and not static.esm.empty:
        both = pd.concat([_select(static.esm, omega=0, pe_sim=inf).assign(w=0),
                          _select(static.esm, omega=1, pe_sim=inf).assign(w=1)])
        if both["w"].nunique() == 2:
            def esm_static(part):
                r = float(part[part["w"] == 0]["esm"].mean() / part[part["w"] == 1]["esm"].mean())
                return r, r < 0.5

            rows.append(_row("8 Fig.6c ESM at w = 0 far below w = pi",
                             "mean ESM(w=0) / mean ESM(w=pi)", *_per_seed(both, esm_static),
                             "< 0.5"))
    if paths is not None and not paths.empty:
        p0 = _select(paths, omega=0, pe_train=inf)
        if "kind" in p0.columns:
            p0 = p0[p0["kind"] == "greedy"]
        if not p0.empty:
            def brim(part):
                ymax = float(part["y"].abs().max())
                return ymax, ymax >= 10.0

            rows.append(_row("8 Fig.6a w = 0 path follows the brim", "max |y| of greedy path",
                             *_per_seed(p0, brim), ">= sigma = 10 (detour, not through)"))
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))
