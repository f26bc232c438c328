"""The paper's claims, checked one by one against the workflow's own tables.

Every statistic is computed per training seed; ``value`` is its mean over seeds, ``spread``
its standard deviation, and a claim ``holds`` only when it holds for every seed (the paper
checks that the optimum is reached from different starts). Inputs are the study tables the
workflow writes (``results/studies/<study>/{summary,esm,rsm}.parquet``), the optimality
table and the greedy paths. A claim whose data are missing is reported with holds = NA.

Each claim is one small function registered with ``@claim`` (its id, the paper's words, the
statistic, the criterion and the studies it reads; ``CLAIMS`` in the paper's order): it
returns the per-seed (values, holds) of its statistic, or None when its data are missing.
``claim_rows`` evaluates them all. Adding a claim is one function.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

CLAIM_COLUMNS = ("id", "claim", "statistic", "value", "spread", "n_seeds", "holds",
                 "seeds_holding", "per_seed", "criterion")
INF = math.inf
PE_LADDER = (INF, 1e4, 1e3, 1e2)  # Pe_train of the noisy-training study, Fig. 5b-c


@dataclass
class StudyTables:
    summary: pd.DataFrame | None = None
    esm: pd.DataFrame | None = None
    rsm: pd.DataFrame | None = None


@dataclass
class ClaimInputs:
    """What the claims read: the study tables by study name, the optimality table, the
    greedy paths of the static study, and the Pe_sim of the paper's noisy simulation."""

    studies: dict[str, StudyTables]
    optimality: pd.DataFrame | None = None
    paths: pd.DataFrame | None = None
    pe_sim_noisy: float = 100.0

    def study(self, name: str) -> StudyTables:
        return self.studies.get(name, StudyTables())


PerSeed = tuple[list[float], list[bool]]


@dataclass(frozen=True)
class Claim:
    id: str
    claim: str  # the paper's claim, with its figure
    statistic: str
    criterion: str
    studies: tuple[str, ...]  # the studies whose tables it reads ("optimality": that table)
    check: Callable[[ClaimInputs], PerSeed | None]


CLAIMS: list[Claim] = []


def claim(id: str, text: str, statistic: str, criterion: str, studies: tuple[str, ...]):
    """Register a claim function (ClaimInputs -> per-seed (values, holds), or None)."""
    def register(check: Callable[[ClaimInputs], PerSeed | None]):
        CLAIMS.append(Claim(id, text, statistic, criterion, studies, check))
        return check
    return register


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


def _row(c: Claim, values: list[float], holds: list[bool]) -> dict:
    vals = np.asarray(values, dtype=float)
    return {"id": c.id, "claim": c.claim, "statistic": c.statistic,
            "value": float(np.nanmean(vals)) if vals.size and np.isfinite(vals).any()
            else math.nan,
            "spread": float(np.nanstd(vals, ddof=1)) if np.isfinite(vals).sum() > 1
            else math.nan,
            "n_seeds": int(vals.size),
            "holds": (bool(all(holds)) if holds else pd.NA),
            # a verdict that differs between seeds shows here, with each seed's value
            "seeds_holding": int(sum(holds)),
            "per_seed": "; ".join(f"{v:.4g}" for v in vals),
            "criterion": c.criterion}


def _minimum(summary: pd.DataFrame) -> tuple[float, pd.DataFrame]:
    s = summary[summary["frac_wall"] > 0].sort_values("a_p")
    return float(s.loc[s["T_w_mean"].idxmin(), "a_p"]), s


def _has(df: pd.DataFrame | None) -> bool:
    return df is not None and not df.empty


def _each_seed(df: pd.DataFrame | None, stat) -> PerSeed | None:
    """``stat`` per seed of ``df``, or None (no row) when there are no data."""
    return _per_seed(df, stat) if _has(df) else None


def _sorting_noise_free(inputs: ClaimInputs) -> pd.DataFrame:
    return _select(inputs.study("sorting").summary, omega=1, pe_train=INF, pe_sim=INF)


def _mean_by(part: pd.DataFrame, column: str, key: str, values) -> list[float]:
    """The mean of ``column`` at each of ``values`` of ``key`` (the finite ones)."""
    means = [float(_select(part, **{key: v})[column].mean()) for v in values]
    return [m for m in means if np.isfinite(m)]


# 1. Fig. 3: learned noise-free paths match A* within 2 %.
@claim("1", "1 Fig.3 T_DRL/T_A* in [0.98, 1.02]", "|T_DRL/T_A* - 1| per run",
       "every noise-free run, omega in {pi/2, pi, 2pi, 4pi}; n_seeds counts runs",
       ("optimality",))
def fig3_optimal_paths(inputs: ClaimInputs) -> PerSeed:
    opt = inputs.optimality
    if not _has(opt):
        return [], []  # reported with holds = NA: no optimality table
    o = opt[np.isinf(opt["pe_train"].astype(float))]
    o = o[o["omega"].astype(float) > 0]
    return list((o["ratio"] - 1).abs()), list(o["ratio"].between(0.98, 1.02))


# 2. Fig. 4a: interior minimum of <T_w>, neighbours slower by > 3 SEM.
@claim("2a", "2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p",
       "argmin not at an end; both neighbours slower by > 3 SEM", ("sorting",))
def fig4a_interior_minimum(inputs: ClaimInputs) -> PerSeed | None:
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

    s_inf = _sorting_noise_free(inputs)
    return _each_seed(s_inf, interior_minimum)


@claim("2b", "2 Fig.4a interior minimum of <T_w>(a_p)", "<T_w>(a*_p)",
       "paper: 1.98 at a*_p = 0.6 (reported, not tested)", ("sorting",))
def fig4a_fastest_time(inputs: ClaimInputs) -> PerSeed | None:
    s_inf = _sorting_noise_free(inputs)
    if not _has(s_inf):
        return None
    return _per_seed(s_inf, lambda p: (float(_minimum(p)[1]["T_w_mean"].min()), True))


# 3. Fig. 4a inset: |<Y_w>| below the target radius a_p/2 for a_p >= 1.
@claim("3", "3 Fig.4a inset <Y_w> ~ 0 for a_p >= 1", "max(|<Y_w>| - a_p/2)",
       "< 0 for every a_p >= 1", ("sorting",))
def fig4a_lateral_position(inputs: ClaimInputs) -> PerSeed | None:
    def lateral(part):
        big = part[part["a_p"] >= 1.0]
        if big.empty:
            return math.nan, False
        worst = float((big["Y_w_mean"].abs() - big["a_p"] / 2).max())
        return worst, worst < 0

    s_inf = _sorting_noise_free(inputs)
    return _each_seed(s_inf, lateral)


# 4. The spread of T_w grows with a_p above a*_p; the histograms at 2 and 3 overlap.
@claim("4a", "4 Fig.4a spread of T_w grows above a*_p", "Spearman(std T_w, a_p)", "> 0.5",
       ("sorting",))
def fig4a_spread_grows(inputs: ClaimInputs) -> PerSeed | None:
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

    s_inf = _sorting_noise_free(inputs)
    return _each_seed(s_inf, spread_growth)


@claim("4b", "4 Fig.4b histograms at a_p = 2 and 3 overlap", "RSM(2, 3)", "> 0",
       ("sorting",))
def fig4b_histograms_overlap(inputs: ClaimInputs) -> PerSeed | None:
    def overlap(part):
        m = part[np.isclose(part["a_p"], 2.0) & np.isclose(part["a_p_other"], 3.0)]
        v = float(m["rsm"].iloc[0]) if len(m) else math.nan
        return v, bool(v > 0)

    r_inf = _select(inputs.study("sorting").rsm, omega=1, pe_train=INF, pe_sim=INF)
    return _each_seed(r_inf, overlap)


# 5. Simulation noise broadens T_w to the right; the mean ESM falls inf -> 100 -> 10.
@claim("5a", "5 Fig.4d-e noise broadens T_w to the right",
       "fraction of radii with larger std and mean at Pe_sim=100", ">= 0.9", ("sorting",))
def fig4de_noise_broadens(inputs: ClaimInputs) -> PerSeed | None:
    s_inf = _sorting_noise_free(inputs)
    s_noisy = _select(inputs.study("sorting").summary, omega=1, pe_train=INF,
                      pe_sim=inputs.pe_sim_noisy)
    if not (_has(s_inf) and _has(s_noisy)):
        return None
    both = s_inf.merge(s_noisy, on=["seed", "a_p"], suffixes=("_inf", "_noisy"))

    def broadening(part):
        frac = float(((part["T_w_std_noisy"] > part["T_w_std_inf"])
                      & (part["T_w_mean_noisy"] >= part["T_w_mean_inf"])).mean())
        return frac, frac >= 0.9

    return _per_seed(both, broadening)


@claim("5b", "5 Fig.5a mean ESM falls as Pe_sim: inf -> 100 -> 10",
       "mean ESM(inf) - mean ESM(lowest Pe_sim)", "strictly decreasing", ("sorting",))
def fig5a_esm_falls_with_noise(inputs: ClaimInputs) -> PerSeed | None:
    sub = _select(inputs.study("sorting").esm, omega=1, pe_train=INF)
    if not _has(sub):
        return None
    pes = [p for p in (INF, 100.0, 10.0) if (np.isclose(sub["pe_sim"], p)
                                              | (np.isinf(p) & np.isinf(sub["pe_sim"]))).any()]
    if len(pes) < 2:
        return None

    def esm_falls(part):
        means = [float(_select(part, pe_sim=p)["esm"].mean()) for p in pes]
        return means[0] - means[-1], bool(np.all(np.diff(means) < 0))

    return _per_seed(sub, esm_falls)


# 6./7. Noisy training (Pe_sim = 100).
@claim("6", "6 Fig.5b mean ESM rises as Pe_train: inf -> 1e4 -> 1e3 -> 1e2",
       "mean ESM(1e2) - mean ESM(inf)", "strictly increasing", ("noisy_training",))
def fig5b_esm_rises_with_training_noise(inputs: ClaimInputs) -> PerSeed | None:
    sub = _select(inputs.study("noisy_training").esm, omega=1, pe_sim=inputs.pe_sim_noisy)
    if not _has(sub):
        return None

    def esm_rises(part):
        means = _mean_by(part, "esm", "pe_train", PE_LADDER)
        return (means[-1] - means[0] if means else math.nan,
                len(means) >= 2 and bool(np.all(np.diff(means) > 0)))

    return _per_seed(sub, esm_rises)


def _noisy_summary(inputs: ClaimInputs) -> pd.DataFrame:
    return _select(inputs.study("noisy_training").summary, omega=1, pe_sim=inputs.pe_sim_noisy)


@claim("7a", "7 Fig.5c std Y_w falls as Pe_train falls", "mean std Y_w (inf) - (1e2)",
       "strictly decreasing over inf, 1e4, 1e3, 1e2", ("noisy_training",))
def fig5c_lateral_spread_falls(inputs: ClaimInputs) -> PerSeed | None:
    sub = _noisy_summary(inputs)
    if not _has(sub):
        return None

    def sigma_falls(part):
        means = _mean_by(part, "Y_w_std", "pe_train", PE_LADDER)
        return (means[0] - means[-1] if means else math.nan,
                len(means) >= 2 and bool(np.all(np.diff(means) < 0)))

    return _per_seed(sub, sigma_falls)


@claim("7b", "7 Fig.5d std Y_w(a_p=1) levels off below Pe_train ~ 500",
       "change below 500 / change above 500", "< 0.5", ("noisy_training",))
def fig5d_lateral_spread_plateau(inputs: ClaimInputs) -> PerSeed | None:
    sub = _noisy_summary(inputs)
    if not _has(sub):
        return None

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

    return _per_seed(sub[np.isclose(sub["a_p"], 1.0)], plateau)


@claim("7c", "7 Fig.5d inset <T_w>(a_p=1) rises as Pe_train -> Pe_sim",
       "<T_w>(lowest Pe_train) - <T_w>(inf)", "> 0", ("noisy_training",))
def fig5d_slower_with_training_noise(inputs: ClaimInputs) -> PerSeed | None:
    sub = _noisy_summary(inputs)
    if not _has(sub):
        return None

    def slower(part):
        p = part.sort_values("pe_train")
        closest = p.iloc[0]
        free = p[np.isinf(p["pe_train"].astype(float))]
        if free.empty:
            return math.nan, False
        d = float(closest["T_w_mean"] - free["T_w_mean"].iloc[0])
        return d, d > 0

    return _per_seed(sub[np.isclose(sub["a_p"], 1.0)], slower)


# 8. The static barrier.
def _static_against_rotating(df: pd.DataFrame | None) -> pd.DataFrame:
    """The static study's w = 0 and w = pi rows (column ``w``), or empty if one is missing."""
    both = pd.concat([_select(df, omega=0, pe_sim=INF).assign(w=0),
                      _select(df, omega=1, pe_sim=INF).assign(w=1)])
    return both if "w" in both and both["w"].nunique() == 2 else pd.DataFrame()


def _relative_range(df: pd.DataFrame) -> float:
    t = df[df["frac_wall"] > 0]["T_w_mean"]
    return float((t.max() - t.min()) / t.mean()) if len(t) else math.nan


@claim("8b", "8 Fig.6b <T_w> plateau over a_p at w = 0",
       "relative range of <T_w>: w=0 / w=pi", "< 0.5", ("static",))
def fig6b_static_plateau(inputs: ClaimInputs) -> PerSeed | None:
    both = _static_against_rotating(inputs.study("static").summary)
    if both.empty:
        return None

    def plateau_static(part):
        r0 = _relative_range(part[part["w"] == 0])
        r1 = _relative_range(part[part["w"] == 1])
        return r0 / r1, r0 < 0.5 * r1

    return _per_seed(both, plateau_static)


@claim("8c", "8 Fig.6c ESM at w = 0 far below w = pi", "mean ESM(w=0) / mean ESM(w=pi)",
       "< 0.5", ("static",))
def fig6c_static_esm(inputs: ClaimInputs) -> PerSeed | None:
    both = _static_against_rotating(inputs.study("static").esm)
    if both.empty:
        return None

    def esm_static(part):
        r = float(part[part["w"] == 0]["esm"].mean() / part[part["w"] == 1]["esm"].mean())
        return r, r < 0.5

    return _per_seed(both, esm_static)


@claim("8a", "8 Fig.6a w = 0 path follows the brim", "max |y| of greedy path",
       ">= sigma = 10 (detour, not through)", ("static",))
def fig6a_static_path_round_the_rim(inputs: ClaimInputs) -> PerSeed | None:
    p0 = _select(inputs.paths, omega=0, pe_train=INF)
    if "kind" in p0.columns:
        p0 = p0[p0["kind"] == "greedy"]
    if p0.empty:
        return None

    def brim(part):
        ymax = float(part["y"].abs().max())
        return ymax, ymax >= 10.0

    return _per_seed(p0, brim)


def read_claim_inputs(tables: list[str], optimality: list[str], paths: list[str]
                      ) -> tuple[dict[str, StudyTables], pd.DataFrame | None,
                                 pd.DataFrame | None]:
    """The claims' inputs from the workflow's files: the study tables
    (``results/studies/<study>/<kind>.parquet``) by study, the optimality table (a list of
    none or one file) and the static study's paths files."""
    from pathlib import Path

    from sabp.io import read_parquet
    from sabp.workflow_grid import read_with_keys

    studies: dict[str, StudyTables] = {}
    for path in map(Path, tables):
        setattr(studies.setdefault(path.parent.name, StudyTables()), path.stem,
                read_parquet(path))
    return (studies, pd.read_csv(optimality[0]) if optimality else None,
            read_with_keys(paths) if paths else None)


def claim_rows(studies: dict[str, StudyTables], optimality: pd.DataFrame | None,
               paths: pd.DataFrame | None, pe_sim_noisy: float = 100.0) -> pd.DataFrame:
    """Every registered claim whose data are there (claim 1 always: NA without its table),
    one row each, in the order of ``CLAIMS``. Only the runs of the config's own settings
    count (no parameter axes: the claims of a cell are ``reading_rows``'), so that the
    seeds of two settings are never mixed."""
    frames = [t for s in studies.values() for t in (s.summary, s.esm, s.rsm)]
    axes = _axis_columns([*frames, optimality, paths])
    if axes:
        studies = {name: StudyTables(*(_in_cell(t, (), axes) for t in
                                       (tables.summary, tables.esm, tables.rsm)))
                   for name, tables in studies.items()}
        optimality, paths = _in_cell(optimality, (), axes), _in_cell(paths, (), axes)
    inputs = ClaimInputs(studies, optimality, paths, pe_sim_noisy)
    rows = []
    for c in CLAIMS:
        result = c.check(inputs)
        if result is not None:
            rows.append(_row(c, *result))
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))


# --- the claims under each reading of the paper (docs/results.md, "Readings") --------------
READINGS_COLUMNS = ("reading", "noise_reading", "state_input", "barrier_strength", "id",
                    "claim", "statistic", "per_seed", "n_seeds", "seeds_holding", "verdict",
                    "value", "spread", "criterion")
REPORTED_ONLY = ("2b",)  # a value the paper reports, no test: its verdict is "reported"


def _axis_columns(frames: list[pd.DataFrame | None]) -> list[str]:
    from sabp.workflow_grid import AXES

    return sorted({c for df in frames if _has(df) for c in df.columns if c in AXES})


def _cells(frames: list[pd.DataFrame | None], axes: list[str]) -> list[tuple]:
    """The distinct combinations of axis values in ``frames`` (None: the axis is absent,
    i.e. the config's own setting), each ((name, value), ...) without the absent ones."""
    cells = set()
    for df in frames:
        if not _has(df):
            continue
        present = [a for a in axes if a in df.columns]
        if not present:
            cells.add(())
            continue
        for row in df[present].drop_duplicates().itertuples(index=False):
            cells.add(tuple((a, v) for a, v in zip(present, row, strict=True)
                            if not pd.isna(v)))
    return sorted(cells, key=lambda c: [(n, str(v)) for n, v in c])


def _in_cell(df: pd.DataFrame | None, cell: tuple, axes: list[str]) -> pd.DataFrame | None:
    """The rows of ``df`` that belong to ``cell``: each axis equal to the cell's value, or
    absent (NaN, or no column) where the cell has none."""
    if not _has(df):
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


def default_cell(df: pd.DataFrame | None) -> pd.DataFrame | None:
    """The rows of a table whose runs set no parameter axis (the config's own settings),
    without the axis columns: the paper's figures of a config with cells draw these."""
    axes = _axis_columns([df])
    return _in_cell(df, (), axes) if axes else df


def reading_of(cell: tuple, physics: dict, training: dict) -> dict:
    """The reading a cell stands for: its noise reading, state input and barrier strength
    lambda, resolved from the config's settings (``physics``, ``training``) and the cell's
    axes; ``reading`` is its label (other axes of the cell appended)."""
    from sabp.params import PhysicsParams, TrainingParams
    from sabp.workflow_grid import AXES, apply_axes

    p = PhysicsParams.from_dict(apply_axes(physics, cell, "physics"))
    t = TrainingParams.from_dict(apply_axes(training, cell, "training"))
    label = f"{p.noise_reading}, {t.state_input}, lambda={p.barrier_strength:.3g}"
    others = [f"{n}={AXES[n].text(v)}" for n, v in cell
              if n not in ("noise_reading", "state_input", "barrier_strength",
                           "friction_ratio")]
    return {"reading": ", ".join([label, *others]), "noise_reading": p.noise_reading,
            "state_input": t.state_input, "barrier_strength": float(p.barrier_strength)}


def _verdict(claim_id: str, n_seeds: int, seeds_holding: int) -> str:
    if claim_id in REPORTED_ONLY:
        return "reported"
    if seeds_holding == n_seeds:
        return "reproduced"
    return "not reproduced" if seeds_holding == 0 else f"{seeds_holding} of {n_seeds}"


def reading_rows(studies: dict[str, StudyTables], optimality: pd.DataFrame | None,
                 paths: pd.DataFrame | None, physics: dict, training: dict,
                 pe_sim_noisy: float = 100.0) -> pd.DataFrame:
    """Every claim under every reading the tables hold: the tables split by the
    combinations of parameter axes of their runs (the study's ``cells``), each decided by
    ``claim_rows`` as a run of its own; a row per (reading, claim) with data. ``verdict``:
    reproduced (every seed), not reproduced (none), "k of n", or reported (2b)."""
    frames = [t for s in studies.values() for t in (s.summary, s.esm, s.rsm)]
    frames += [optimality, paths]
    axes = _axis_columns(frames)
    rows = []
    for cell in _cells(frames, axes):
        cut = {name: StudyTables(*(_in_cell(t, cell, axes) for t in
                                   (tables.summary, tables.esm, tables.rsm)))
               for name, tables in studies.items()}
        claims = claim_rows(cut, _in_cell(optimality, cell, axes), _in_cell(paths, cell, axes),
                            pe_sim_noisy)
        reading = reading_of(cell, physics, training)
        for row in claims[claims["n_seeds"] > 0].to_dict("records"):
            rows.append({**reading, **row,
                         "verdict": _verdict(row["id"], row["n_seeds"], row["seeds_holding"])})
    return pd.DataFrame(rows, columns=list(READINGS_COLUMNS))


def reading_trainings(success: pd.DataFrame, optimality: pd.DataFrame | None, physics: dict,
                      training: dict) -> pd.DataFrame:
    """A row per training run (``success``: ``sabp.metrics.final_success``'s rows) with its
    reading (``reading_of``), its ``success_last`` and, for noise-free runs, the optimality
    table's ``ratio``, ``bar`` and ``converged``."""
    from sabp.params import DEFAULT_ALGORITHM
    from sabp.workflow_grid import AXES

    if success.empty:
        return success
    axes = [c for c in success.columns if c in AXES]
    out = success.copy()
    if _has(optimality):
        keys = ["omega", "pe_train", "seed", *(a for a in axes if a in optimality.columns)]
        opt = optimality[[*keys, "ratio", "bar", "converged"]]
        if "algorithm" in out.columns and "algorithm" not in opt.columns:
            out = out[out["algorithm"].fillna(DEFAULT_ALGORITHM) == DEFAULT_ALGORITHM]
        out = out.merge(opt, on=keys, how="left")
    labels = []
    for row in out[axes].itertuples(index=False):
        cell = tuple((a, v) for a, v in zip(axes, row, strict=True) if not pd.isna(v))
        labels.append(reading_of(cell, physics, training))
    labels = pd.DataFrame(labels, index=out.index)
    # the reading's resolved values replace the axes of the same name (set only in cells)
    out = out.drop(columns=[c for c in labels.columns if c in out.columns])
    return pd.concat([labels, out], axis=1)
