"""The paper's figures (Figs. 3-6) and diagnostic plots, from tidy DataFrames.

Every ``plot_*`` function writes ``<out_stem>.png`` and ``<out_stem>.pdf`` (atomically) and
returns the two paths. Inputs are tidy tables with the key columns ``omega`` (units of pi),
``pe_train``, ``seed``, ``pe_sim``, ``a_p`` (floats, inf allowed) and possibly
``noise_scaling``; where several seeds are present the plots show the mean over seeds with
the spread across seeds (a band of +-1 std, or error bars). Missing subsets are drawn as a
panel with a note, so a small test configuration still draws every figure. No network, no
LaTeX: matplotlib's Agg backend and mathtext only. Settings: :data:`DEFAULT_SETTINGS`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from sabp import metrics  # noqa: E402
from sabp.io import atomic_write  # noqa: E402
from sabp.params import PhysicsParams  # noqa: E402
from sabp.physics import potential  # noqa: E402

INF = math.inf

DEFAULT_SETTINGS: dict[str, Any] = {
    "dpi": 150,
    "fig_width": 10.0,  # inches, for the widest figures; others scale from it
    "font_scale": 1.0,
    "palette": "colorblind",
    "context": "paper",  # seaborn plotting context
    "style": "ticks",  # seaborn axes style
    # selection of the reference subset
    "omega": 1.0,  # units of pi (the paper's omega = pi)
    "pe_train": INF,
    "noise_scaling": "fixed",  # used only where the table has a noise_scaling column
    "pe_sim_noisy": 100.0,  # Fig. 4 (d)-(f), Fig. 5 (b)-(d)
    "hist_radii": (2.0, 3.0),  # Fig. 4 (b), (e)
    "t_min": None,  # histogram T_min; None: smallest seed-mean <T_w> at Pe_sim = inf
    "t_max": metrics.DEFAULT_T_MAX,
    "bins": metrics.DEFAULT_BINS,
    "overflow": True,
    "fig5_pe_sim": (INF, 100.0, 10.0),  # Fig. 5 (a)
    "fig5_pe_train": (INF, 1e4, 1e3, 1e2),  # Fig. 5 (b), (c)
    "fig5_a_p": 1.0,  # Fig. 5 (d)
    "fig6_omegas": (0.0, 1.0),
    "path_a_p": 1.0,  # radius of the greedy paths (Figs. 3, 6a), where paths have a_p
    "trajectory_omegas": None,  # Fig. 3 panels; None: every omega present
    "grid_points": 241,  # barrier contour grid per axis
    "rolling_window": 100,  # training curves
    "rsm_cmap": "coolwarm",  # blue = 0 (separable), red = 1 (overlapping), as in the paper
}


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------
def _settings(settings: dict[str, Any] | None) -> dict[str, Any]:
    s = dict(DEFAULT_SETTINGS)
    if settings:
        s.update(settings)
    return s


def _rc(s: dict[str, Any]) -> dict[str, Any]:
    rc = {**sns.axes_style(s["style"]), **sns.plotting_context(s["context"], s["font_scale"])}
    rc.update(
        {
            "svg.fonttype": "none",
            "axes.prop_cycle": matplotlib.cycler(color=sns.color_palette(s["palette"])),
        }
    )
    return rc


def fmt_value(value: Any) -> str:
    """Label of a grid value: inf -> '∞', 10000 -> '10⁴'-style mathtext, else %g."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isinf(v):
        return "∞" if v > 0 else "-∞"
    if v >= 1000 and float(np.log10(v)).is_integer():
        return f"$10^{{{int(np.log10(v))}}}$"
    return f"{v:g}"


def fmt_omega(omega_pi: float) -> str:
    """omega in units of pi as text: 0.5 -> 'π/2', 1 -> 'π', 2 -> '2π'."""
    v = float(omega_pi)
    if v == 0:
        return "0"
    if math.isinf(v):
        return "∞"
    f = Fraction(v).limit_denominator(64)
    if abs(float(f) - v) > 1e-9:
        return f"{v:g}π"
    num = "" if f.numerator == 1 else ("-" if f.numerator == -1 else str(f.numerator))
    return f"{num}π" if f.denominator == 1 else f"{num}π/{f.denominator}"


def _stem(out_stem: str | os.PathLike) -> Path:
    p = Path(out_stem)
    if p.suffix.lower() in (".png", ".pdf"):
        p = p.with_suffix("")
    return p


def _save(fig: plt.Figure, out_stem: str | os.PathLike, s: dict[str, Any]) -> list[Path]:
    """Write <stem>.png and <stem>.pdf (names keep any dots in the stem)."""
    stem = _stem(out_stem)
    paths = []
    for ext, meta in (("png", {"Software": None}), ("pdf", {"CreationDate": None})):
        path = stem.parent / f"{stem.name}.{ext}"

        def _write(tmp: str, ext: str = ext, meta: dict = meta) -> None:
            fig.savefig(tmp, format=ext, dpi=s["dpi"], metadata=meta)

        paths.append(atomic_write(path, _write))
    plt.close(fig)
    return paths


def _empty(df: pd.DataFrame | None) -> bool:
    return df is None or len(df) == 0


def _match(col: pd.Series, value: Any) -> np.ndarray:
    if isinstance(value, str) or col.dtype == object:
        return (col.astype(str) == str(value)).to_numpy()
    arr = col.to_numpy(dtype=float)
    v = float(value)
    if math.isinf(v) or math.isnan(v):
        return (arr == v) | (np.isnan(arr) & math.isnan(v))
    return np.isclose(arr, v, rtol=1e-9, atol=1e-12)


_SOFT = ("noise_scaling",)


def _select(df: pd.DataFrame | None, *, _soft: Sequence[str] = _SOFT, **conds: Any) -> pd.DataFrame:
    """Rows matching every condition on a column present in ``df`` (absent columns: no filter).

    A condition value may be a scalar or a list/tuple of accepted values; None means no filter.
    A condition on a column of ``_soft`` (default: noise_scaling) that matches no row is
    ignored: the table holds another value only, and the plot draws what is there.
    """
    if df is None:
        return pd.DataFrame()
    mask = np.ones(len(df), dtype=bool)
    for col, value in conds.items():
        if value is None or col not in df.columns:
            continue
        if isinstance(value, (list, tuple, set, np.ndarray)):
            m = np.zeros(len(df), dtype=bool)
            for v in value:
                m |= _match(df[col], v)
            mask &= m
        else:
            m = _match(df[col], value)
            if col in _soft and not m.any():
                continue  # a table of another noise scaling only: draw what is there
            mask &= m
    return df[mask]


def _base(df: pd.DataFrame | None, s: dict[str, Any], **extra: Any) -> pd.DataFrame:
    """The reference subset: noise_scaling, omega, pe_train from settings, plus ``extra``."""
    conds = {"noise_scaling": s["noise_scaling"], "omega": s["omega"], "pe_train": s["pe_train"]}
    conds.update(extra)
    return _select(df, **conds)


def _no_data(ax: plt.Axes, what: str = "") -> None:
    ax.text(
        0.5,
        0.5,
        "no data" + (f"\n{what}" if what else ""),
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize="small",
        color="0.4",
    )


def _over_seeds(df: pd.DataFrame, value_cols: Sequence[str], keys: Sequence[str]) -> pd.DataFrame:
    """Mean over seeds (same column names), <col>_seed_std and n_seeds, per ``keys``."""
    value_cols = [c for c in value_cols if c in df.columns]
    keys = [k for k in keys if k in df.columns]
    out = metrics.aggregate_over_seeds(df, value_cols, keys=keys)
    return out.sort_values(keys).reset_index(drop=True) if keys else out


def _line(
    ax: plt.Axes,
    agg: pd.DataFrame,
    x: str,
    y: str,
    *,
    label: str | None = None,
    color=None,
    marker: str = "o",
    yerr: str | None = None,
    ls: str = "-",
    band: bool = True,
) -> None:
    """y vs x; error bars from column ``yerr`` and a band of +-1 std across seeds."""
    agg = agg.sort_values(x)
    xv = agg[x].to_numpy(dtype=float)
    yv = agg[y].to_numpy(dtype=float)
    err = agg[yerr].to_numpy(dtype=float) if yerr and yerr in agg else None
    if err is not None and np.isfinite(err).any():
        ax.errorbar(
            xv,
            yv,
            yerr=np.nan_to_num(err),
            color=color,
            marker=marker,
            ls=ls,
            ms=3.5,
            lw=1.2,
            capsize=2,
            elinewidth=0.8,
            label=label,
        )
    else:
        ax.plot(xv, yv, color=color, marker=marker, ls=ls, ms=3.5, lw=1.2, label=label)
    std_col = f"{y}_seed_std"
    if band and std_col in agg and (agg.get("n_seeds", pd.Series([1])) > 1).any():
        sd = agg[std_col].to_numpy(dtype=float)
        ok = np.isfinite(sd) & np.isfinite(yv)
        if ok.any():
            ax.fill_between(xv[ok], (yv - sd)[ok], (yv + sd)[ok], color=color, alpha=0.2, lw=0)


def _seed_note(ax: plt.Axes, agg: pd.DataFrame) -> None:
    if "n_seeds" in agg and len(agg):
        n = int(agg["n_seeds"].max())
        if n > 1:
            ax.text(
                0.99,
                0.01,
                f"{n} seeds: mean ± std",
                transform=ax.transAxes,
                ha="right",
                va="bottom",
                fontsize="x-small",
                color="0.4",
            )


def _colors(s: dict[str, Any], n: int) -> list:
    return sns.color_palette(s["palette"], max(n, 1))


def _panel_label(ax: plt.Axes, text: str) -> None:
    ax.text(
        -0.02, 1.02, f"({text})", transform=ax.transAxes, ha="right", va="bottom", fontweight="bold"
    )


def _values_present(df: pd.DataFrame, col: str, wanted: Iterable[Any] | None) -> list[float]:
    """The wanted values of ``col`` that occur in ``df`` (all present values if None)."""
    if _empty(df) or col not in df:
        return []
    present = np.unique(df[col].to_numpy(dtype=float))
    if wanted is None:
        return [float(v) for v in present]
    out = []
    for w in wanted:
        hit = present[_match(pd.Series(present), w)]
        if hit.size:
            out.append(float(hit[0]))
    return out


# --------------------------------------------------------------------------------------------
# Trajectory panels (Fig. 3, Fig. 6a)
# --------------------------------------------------------------------------------------------
def snapshot_time(omega_pi: float) -> float:
    """Fig. 3: the barrier is drawn at t = 1/2, 1/4, 1/8, 1/16 for omega = pi/2, pi, 2pi, 4pi,
    i.e. t = 1 / (4 omega/pi) (omega t = pi/4); t = 0 for a static barrier."""
    return 0.0 if float(omega_pi) == 0 else 1.0 / (4.0 * float(omega_pi))


def _first_paths(paths: pd.DataFrame) -> list[tuple[Any, pd.DataFrame]]:
    """One path per seed: the greedy one (``kind == "greedy"`` where the table has a kind
    column), else the trajectory with the smallest traj id."""
    if _empty(paths):
        return []
    if "kind" in paths and (paths["kind"] == "greedy").any():
        paths = paths[paths["kind"] == "greedy"]
    keys = ["seed"] if "seed" in paths else []
    out = []
    groups = paths.groupby(keys, sort=True) if keys else [((None,), paths)]
    for key, g in groups:
        first = g["traj"].min() if "traj" in g else None
        sel = g[g["traj"] == first] if first is not None else g
        out.append((key[0] if isinstance(key, tuple) else key, sel.sort_values("t")))
    return out


def _draw_barrier(
    ax: plt.Axes, physics: PhysicsParams, omega_pi: float, t: float, s: dict[str, Any]
):
    half = physics.box_half_width
    g = np.linspace(-half, half, int(s["grid_points"]))
    xx, yy = np.meshgrid(g, g)
    u = np.asarray(potential(physics, float(omega_pi) * math.pi, xx, yy, t), dtype=float)
    cs = None
    if physics.U0 > 0 and np.nanmax(u) > 0:
        rel = u / physics.U0
        levels = np.concatenate([[0.02], np.linspace(0.1, 1.0, 10)])
        cs = ax.contourf(
            xx,
            yy,
            np.ma.masked_less(rel, levels[0]),
            levels=levels,
            cmap="Blues",
            alpha=0.9,
            zorder=0,
        )
    theta = np.linspace(0, 2 * np.pi, 361)
    ax.plot(
        physics.r_orbit * np.cos(theta),
        physics.r_orbit * np.sin(theta),
        color="gold",
        lw=1.5,
        zorder=1,
    )
    ax.axvline(physics.wall_x, color="0.3", ls="--", lw=1.0, zorder=1)
    for name, (px, py) in (("S", physics.start), ("G", physics.goal)):
        ax.plot([px], [py], "o", color="red", ms=6, zorder=4)
        ax.annotate(
            name,
            (px, py),
            xytext=(4, 6),
            textcoords="offset points",
            color="red",
            fontweight="bold",
        )
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.set_xlabel("$x$")
    ax.set_ylabel("$y$")
    return cs


def _draw_trajectory_panel(
    ax: plt.Axes,
    physics: PhysicsParams,
    omega_pi: float,
    paths: pd.DataFrame,
    astar_path: pd.DataFrame | None,
    t_astar: float | None,
    s: dict[str, Any],
    color_drl="tab:blue",
    color_astar="tab:orange",
):
    cs = _draw_barrier(ax, physics, omega_pi, snapshot_time(omega_pi), s)
    lines = []
    drl = _first_paths(paths)
    t_drl = []
    if not _empty(paths) and "kind" in paths:
        # sampled (stochastic-policy) paths, faint, under the greedy ones
        samples = paths[paths["kind"] == "sample"]
        keys = [k for k in ("seed", "traj") if k in samples]
        for j, (_, p) in enumerate(samples.groupby(keys, sort=True) if keys else []):
            p = p.sort_values("t")
            ax.plot(
                p["x"],
                p["y"],
                color=color_drl,
                lw=0.5,
                alpha=0.25,
                zorder=2,
                label="sampled" if j == 0 else None,
            )
    for i, (_seed, p) in enumerate(drl):
        ax.plot(
            p["x"],
            p["y"],
            color=color_drl,
            lw=1.8 if i == 0 else 0.9,
            alpha=1.0 if i == 0 else 0.6,
            zorder=3,
            label="DRL (A2C)" if i == 0 else None,
        )
        # the time A* is compared with (T_target, the training objective, when the workflow
        # supplies it; else the path's end, the wall crossing)
        t_drl.append(float(p["T_target"].iloc[0]) if "T_target" in p else float(p["t"].iloc[-1]))
    if t_drl:
        txt = f"$\\mathcal{{T}}_{{\\rm DRL}} = {np.mean(t_drl):.3f}$"
        if len(t_drl) > 1:
            txt += f" ± {np.std(t_drl, ddof=1):.3f} ({len(t_drl)} seeds)"
        lines.append(txt)
    if not _empty(astar_path):
        ap = astar_path.sort_values("t")
        ax.plot(ap["x"], ap["y"], color=color_astar, lw=1.5, ls="-", zorder=2, label="$A^*$")
        if t_astar is None or not np.isfinite(t_astar):
            t_astar = float(ap["t"].iloc[-1])
    if t_astar is not None and np.isfinite(t_astar):
        lines.append(f"$\\mathcal{{T}}_{{A^*}} = {t_astar:.3f}$")
    if lines:
        ax.text(
            0.03,
            0.97,
            "\n".join(lines),
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize="small",
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9},
            zorder=5,
        )
    if not drl and _empty(astar_path):
        _no_data(ax, "no path")
    elif drl or not _empty(astar_path):
        ax.legend(loc="lower left", fontsize="x-small", frameon=True)
    ax.set_title(f"$\\omega$ = {fmt_omega(omega_pi)}, $t$ = {snapshot_time(omega_pi):g}")
    return cs


def _astar_for(
    astar_paths: pd.DataFrame | None, astar_times: pd.DataFrame | None, omega_pi: float
) -> tuple[pd.DataFrame | None, float | None]:
    ap = _select(astar_paths, omega=omega_pi) if not _empty(astar_paths) else None
    t = None
    if not _empty(astar_times):
        row = _select(astar_times, omega=omega_pi)
        if len(row) and "T_astar" in row:
            t = float(row["T_astar"].iloc[0])
    return (ap if not _empty(ap) else None), t


def plot_trajectories(
    paths: pd.DataFrame | None,
    astar_paths: pd.DataFrame | None,
    astar_times: pd.DataFrame | None,
    physics: PhysicsParams,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 3: greedy DRL paths and A* paths over a barrier snapshot, one panel per omega.

    ``paths``: omega, seed, traj, t, x, y, theta (optionally pe_train, pe_sim, a_p: then the
    noise-free a_p = settings['path_a_p'] paths are used). ``astar_paths``: omega, t, x, y,
    heading; ``astar_times``: omega, T_astar (both may be None or empty).
    """
    s = _settings(settings)
    paths = (
        _select(
            paths,
            pe_train=s["pe_train"],
            pe_sim=INF,
            a_p=s["path_a_p"],
            _soft=("noise_scaling", "a_p"),
            noise_scaling=s["noise_scaling"],
        )
        if not _empty(paths)
        else pd.DataFrame()
    )
    omegas = set(_values_present(paths, "omega", None))
    omegas |= set(_values_present(astar_paths, "omega", None)) if not _empty(astar_paths) else set()
    if s["trajectory_omegas"] is not None:
        omegas = {float(o) for o in s["trajectory_omegas"]}
    omegas = sorted(omegas) or [float(s["omega"])]
    n = len(omegas)
    ncols = n if n <= 3 else (2 if n == 4 else 3)
    nrows = int(math.ceil(n / ncols))
    width = s["fig_width"]
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(
            nrows,
            ncols,
            figsize=(width, width / ncols * nrows * 0.88),
            squeeze=False,
            layout="constrained",
        )
        cs = None
        for k, om in enumerate(omegas):
            ax = axes.flat[k]
            p = _select(paths, omega=om) if not _empty(paths) else pd.DataFrame()
            ap, t_a = _astar_for(astar_paths, astar_times, om)
            cs = _draw_trajectory_panel(ax, physics, om, p, ap, t_a, s) or cs
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        if cs is not None:
            fig.colorbar(
                cs, ax=list(axes.flat[:n]), shrink=0.6, label="$U/U_0$", ticks=np.linspace(0, 1, 6)
            )
        return _save(fig, out_stem, s)


# --------------------------------------------------------------------------------------------
# Fig. 4
# --------------------------------------------------------------------------------------------
def _arrival_panel(
    ax: plt.Axes,
    summary: pd.DataFrame,
    s: dict[str, Any],
    title: str,
    extra_curves: Sequence[tuple[pd.DataFrame, str, Any]] = (),
    mark_min: bool = True,
    inset: bool = True,
) -> None:
    """<T_w> vs a_p with error bars (mean over seeds of the std over trajectories), a band of
    +-1 std of <T_w> across seeds, the argmin a*_p (red dashed) and an inset <Y_w> vs a_p."""
    ax.set_xlabel("$a_p$")
    ax.set_ylabel(r"$\langle\mathcal{T}_w\rangle$")
    ax.set_title(title, fontsize="small")
    has_main = not _empty(summary) and summary["T_w_mean"].notna().any()
    drawn = []
    if has_main:
        agg = _over_seeds(summary, ["T_w_mean", "T_w_std", "Y_w_mean", "Y_w_std"], ["a_p"])
        label = title if extra_curves else None
        _line(ax, agg, "a_p", "T_w_mean", yerr="T_w_std", color="tab:blue", label=label)
        drawn.append(agg)
    for df, label, color in extra_curves:
        if not _empty(df) and df["T_w_mean"].notna().any():
            a2 = _over_seeds(df, ["T_w_mean", "T_w_std"], ["a_p"])
            _line(ax, a2, "a_p", "T_w_mean", yerr="T_w_std", color=color, label=label, marker="s")
            drawn.append(a2)
    if not drawn:
        _no_data(ax)
        return
    _seed_note(ax, drawn[0])
    a_star = None
    if has_main and mark_min:
        valid = agg[np.isfinite(agg["T_w_mean"].to_numpy(dtype=float))]
        a_star = float(valid.loc[valid["T_w_mean"].idxmin(), "a_p"])
        ax.axvline(a_star, color="red", ls="--", lw=1.0, label=f"$a_p^*$ = {a_star:g}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize="x-small")
    if has_main and inset and agg["Y_w_mean"].notna().any():
        # leave the upper part of the panel free for the inset
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.9 * (hi - lo))
        ins = ax.inset_axes([0.55, 0.58, 0.42, 0.38])
        _line(ins, agg, "a_p", "Y_w_mean", color="tab:green", band=True)
        if a_star is not None:
            ins.axvline(a_star, color="red", ls="--", lw=0.8)
        ins.set_xlabel("$a_p$", fontsize="x-small", labelpad=1)
        ins.set_ylabel(r"$\langle\mathcal{Y}_w\rangle$", fontsize="x-small", labelpad=1)
        ins.tick_params(labelsize="xx-small")


def _histogram_panel(
    ax: plt.Axes,
    rollouts: pd.DataFrame,
    radii: Sequence[float],
    t_min: float,
    s: dict[str, Any],
    title: str,
) -> None:
    ax.set_xlabel(r"$\mathcal{T}_w$")
    ax.set_ylabel("fraction of trajectories")
    ax.set_title(title, fontsize="small")
    present = _values_present(rollouts, "a_p", radii)
    if not present:
        _no_data(ax, "radii " + ", ".join(fmt_value(r) for r in radii))
        return
    t_max, bins = float(s["t_max"]), int(s["bins"])
    edges = metrics.bin_edges(t_min, t_max, bins)
    colors = _colors(s, len(present))
    used = np.zeros(bins, dtype=bool)
    notes = []
    for r, color in zip(present, colors, strict=True):
        sub = _select(rollouts, a_p=r)
        by = "seed" if "seed" in sub else "a_p"
        _, h = metrics.wall_time_histograms(sub, t_min, t_max, bins, by=by, overflow=True)
        mean = h.mean(axis=0)
        ax.stairs(
            mean[:bins], edges, fill=True, alpha=0.45, color=color, label=f"$a_p$ = {fmt_value(r)}"
        )
        ax.stairs(mean[:bins], edges, color=color, lw=0.8)
        if h.shape[0] > 1:
            sd = h.std(axis=0, ddof=1)
            centers = 0.5 * (edges[1:] + edges[:-1])
            nz = mean[:bins] > 0
            ax.errorbar(
                centers[nz],
                mean[:bins][nz],
                yerr=sd[:bins][nz],
                fmt="none",
                ecolor=color,
                elinewidth=0.6,
            )
        used |= mean[:bins] > 0
        if mean[bins] > 0:
            notes.append(f"$a_p$={fmt_value(r)}: {100 * mean[bins]:.0f}%")
    if used.any():
        lo = edges[np.argmax(used)]
        hi = edges[bins - np.argmax(used[::-1])]
        pad = max(0.1 * (hi - lo), 2 * (edges[1] - edges[0]))
        ax.set_xlim(max(edges[0], lo - pad), min(edges[-1], hi + pad))
    if notes:
        ax.text(
            0.98,
            0.6,
            "no wall arrival:\n" + "\n".join(notes),
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize="x-small",
        )
    ax.legend(loc="upper right", fontsize="x-small")
    ax.text(
        0.98,
        0.02,
        f"{bins} bins on [{t_min:.3g}, {t_max:g}]",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize="xx-small",
        color="0.4",
    )


def _rsm_panel(ax: plt.Axes, rsm: pd.DataFrame, s: dict[str, Any], title: str, fig):
    ax.set_title(title, fontsize="small")
    ax.set_xlabel("$a_p$")
    ax.set_ylabel("$a'_p$")
    if _empty(rsm):
        _no_data(ax)
        return
    agg = _over_seeds(rsm, ["rsm"], ["a_p", "a_p_other"])
    mat = agg.pivot(index="a_p_other", columns="a_p", values="rsm")
    xs = mat.columns.to_numpy(dtype=float)
    ys = mat.index.to_numpy(dtype=float)

    def _edges(v: np.ndarray) -> np.ndarray:
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])

    mesh = ax.pcolormesh(
        _edges(xs),
        _edges(ys),
        mat.to_numpy(dtype=float),
        cmap=s["rsm_cmap"],
        vmin=0.0,
        vmax=1.0,
        shading="flat",
    )
    ax.set_aspect("equal")
    fig.colorbar(mesh, ax=ax, label="RSM", shrink=0.85)
    _seed_note(ax, agg)


def _reference_t_min(summary: pd.DataFrame, s: dict[str, Any]) -> float:
    if s["t_min"] is not None:
        return float(s["t_min"])
    ref = _base(summary, s, pe_sim=INF)
    if _empty(ref):
        ref = _base(summary, s)
    if _empty(ref):
        return 0.0
    agg = _over_seeds(ref, ["T_w_mean"], ["a_p"])
    t = metrics.t_min_from_summary(agg, default=0.0)
    return min(t, float(s["t_max"]) - 1e-6)


def plot_fig4(
    summary: pd.DataFrame,
    rsm: pd.DataFrame,
    rollouts: pd.DataFrame,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 4: (a) <T_w> vs a_p (inset <Y_w>), (b) T_w histograms, (c) RSM map at Pe_sim = inf;
    (d)-(f) the same at Pe_sim = settings['pe_sim_noisy']; omega and pe_train from settings.

    Histogram range: settings['t_min'] if set, else the (smallest over seeds) ``t_min`` column
    of that row's RSM table, else the smallest seed-mean <T_w> at Pe_sim = inf; up to
    settings['t_max'] with settings['bins'] bins, as in :mod:`sabp.metrics`.
    """
    s = _settings(settings)
    t_ref = _reference_t_min(summary, s)
    width = s["fig_width"]
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(
            2, 3, figsize=(width, width * 0.62), squeeze=False, layout="constrained"
        )
        for row, (pe_sim, letters) in enumerate(((INF, "abc"), (s["pe_sim_noisy"], "def"))):
            tag = (
                f"$\\omega$={fmt_omega(s['omega'])}, Pe$^{{\\rm train}}$="
                f"{fmt_value(s['pe_train'])}, Pe$^{{\\rm sim}}$={fmt_value(pe_sim)}"
            )
            rsm_row = _base(rsm, s, pe_sim=pe_sim)
            # the histogram bins of the RSM shown beside them (its t_min column), if recorded
            t_min = t_ref
            if s["t_min"] is None and not _empty(rsm_row) and "t_min" in rsm_row:
                t_rsm = rsm_row["t_min"].to_numpy(dtype=float)
                if np.isfinite(t_rsm).any():
                    t_min = float(np.nanmin(t_rsm))
            _arrival_panel(axes[row, 0], _base(summary, s, pe_sim=pe_sim), s, tag)
            _histogram_panel(
                axes[row, 1], _base(rollouts, s, pe_sim=pe_sim), s["hist_radii"], t_min, s, tag
            )
            _rsm_panel(axes[row, 2], rsm_row, s, tag, fig)
            for ax, letter in zip(axes[row], letters, strict=True):
                _panel_label(ax, letter)
        return _save(fig, out_stem, s)


# --------------------------------------------------------------------------------------------
# Fig. 5
# --------------------------------------------------------------------------------------------
def _curves(
    ax: plt.Axes,
    table: pd.DataFrame,
    hue: str,
    values: Sequence[float],
    y: str,
    s: dict[str, Any],
    label_fmt: str,
    ylabel: str,
    what: str,
    fmt=fmt_value,
) -> None:
    ax.set_xlabel("$a_p$")
    ax.set_ylabel(ylabel)
    present = _values_present(table, hue, values)
    if not present or y not in table:
        _no_data(ax, what)
        return
    colors = _colors(s, len(values))
    markers = "osD^v<>p"
    agg_all = None
    for k, v in enumerate(values):
        sub = _select(table, **{hue: v})
        if _empty(sub) or not sub[y].notna().any():
            continue
        agg = _over_seeds(sub, [y], ["a_p"])
        agg_all = agg if agg_all is None else agg_all
        _line(
            ax,
            agg,
            "a_p",
            y,
            color=colors[k],
            marker=markers[k % len(markers)],
            label=label_fmt.format(fmt(v)),
        )
    if agg_all is None:
        _no_data(ax, what)
        return
    ax.legend(fontsize="x-small")
    _seed_note(ax, agg_all)


def plot_fig5(
    esm: pd.DataFrame,
    summary: pd.DataFrame,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 5: (a) ESM vs a_p for several Pe_sim (Pe_train = inf); (b) ESM vs a_p for several
    Pe_train at Pe_sim = 100; (c) std of Y_w vs a_p for those; (d) std of Y_w at a_p = 1 vs
    1/Pe_train, inset <T_w> vs 1/Pe_train."""
    s = _settings(settings)
    pe_noisy = s["pe_sim_noisy"]
    sel = {"noise_scaling": s["noise_scaling"], "omega": s["omega"]}
    width = s["fig_width"] * 0.85
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(2, 2, figsize=(width, width * 0.78), layout="constrained")
        ax = axes[0, 0]
        _curves(
            ax,
            _select(esm, **sel, pe_train=s["pe_train"]),
            "pe_sim",
            s["fig5_pe_sim"],
            "esm",
            s,
            "Pe$^{{\\rm sim}}$ = {}",
            "ESM",
            "ESM at Pe_train = inf",
        )
        ax.set_title(f"Pe$^{{\\rm train}}$ = {fmt_value(s['pe_train'])}", fontsize="small")
        ax = axes[0, 1]
        _curves(
            ax,
            _select(esm, **sel, pe_sim=pe_noisy),
            "pe_train",
            s["fig5_pe_train"],
            "esm",
            s,
            "Pe$^{{\\rm train}}$ = {}",
            "ESM",
            f"ESM at Pe_sim = {pe_noisy:g}",
        )
        ax.set_title(f"Pe$^{{\\rm sim}}$ = {fmt_value(pe_noisy)}", fontsize="small")
        ax = axes[1, 0]
        _curves(
            ax,
            _select(summary, **sel, pe_sim=pe_noisy),
            "pe_train",
            s["fig5_pe_train"],
            "Y_w_std",
            s,
            "Pe$^{{\\rm train}}$ = {}",
            r"$\sigma_{\mathcal{Y}_w}$",
            f"Y_w std at Pe_sim = {pe_noisy:g}",
        )
        ax.set_title(f"Pe$^{{\\rm sim}}$ = {fmt_value(pe_noisy)}", fontsize="small")
        ax = axes[1, 1]
        ax.set_xlabel(r"$1/\mathrm{Pe}^{\rm train}$")
        ax.set_ylabel(r"$\sigma_{\mathcal{Y}_w}$" + f" ($a_p$ = {fmt_value(s['fig5_a_p'])})")
        ax.set_title(f"Pe$^{{\\rm sim}}$ = {fmt_value(pe_noisy)}", fontsize="small")
        sub = _select(summary, **sel, pe_sim=pe_noisy, a_p=s["fig5_a_p"])
        if _empty(sub) or "pe_train" not in sub or not sub["Y_w_std"].notna().any():
            _no_data(ax, f"a_p = {fmt_value(s['fig5_a_p'])}, Pe_sim = {pe_noisy:g}")
        else:
            agg = _over_seeds(sub, ["Y_w_std", "T_w_mean", "T_w_std"], ["pe_train"])
            agg["inv_pe_train"] = 1.0 / agg["pe_train"].to_numpy(dtype=float)
            _line(
                ax,
                agg,
                "inv_pe_train",
                "Y_w_std",
                color="red",
                ls="none",
                band=False,
                yerr="Y_w_std_seed_std",
            )
            _seed_note(ax, agg)
            if agg["T_w_mean"].notna().any():
                ins = ax.inset_axes([0.5, 0.52, 0.46, 0.42])
                _line(ins, agg, "inv_pe_train", "T_w_mean", color="tab:blue")
                ins.set_xlabel(r"$1/\mathrm{Pe}^{\rm train}$", fontsize="x-small", labelpad=1)
                ins.set_ylabel(r"$\langle\mathcal{T}_w\rangle$", fontsize="x-small", labelpad=1)
                ins.tick_params(labelsize="xx-small")
        for ax, letter in zip(axes.flat, "abcd", strict=True):
            _panel_label(ax, letter)
        return _save(fig, out_stem, s)


# --------------------------------------------------------------------------------------------
# Fig. 6 (Appendix B, static barrier)
# --------------------------------------------------------------------------------------------
def plot_fig6(
    paths: pd.DataFrame | None,
    summary: pd.DataFrame,
    esm: pd.DataFrame,
    physics: PhysicsParams,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 6: (a) the omega = 0 greedy path over the static barrier, (b) <T_w> vs a_p for
    omega = 0 (and omega = 1 for comparison), (c) ESM for omega = 0 vs omega = 1; noise-free
    training and simulation."""
    s = _settings(settings)
    om_static, om_rot = (float(v) for v in s["fig6_omegas"])
    width = s["fig_width"]
    base = {"noise_scaling": s["noise_scaling"], "pe_train": s["pe_train"], "pe_sim": INF}
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(1, 3, figsize=(width, width * 0.36), layout="constrained")
        p = (
            _select(
                paths, **base, omega=om_static, a_p=s["path_a_p"], _soft=("noise_scaling", "a_p")
            )
            if not _empty(paths)
            else pd.DataFrame()
        )
        cs = _draw_trajectory_panel(axes[0], physics, om_static, p, None, None, s, color_drl="red")
        if cs is not None:
            fig.colorbar(cs, ax=axes[0], shrink=0.7, label="$U/U_0$", ticks=np.linspace(0, 1, 6))
        static = _select(summary, **base, omega=om_static)
        rot = _select(summary, **base, omega=om_rot)
        _arrival_panel(
            axes[1],
            static,
            s,
            f"$\\omega$ = {fmt_omega(om_static)}",
            extra_curves=[(rot, f"$\\omega$ = {fmt_omega(om_rot)}", "tab:orange")],
            mark_min=False,
            inset=False,
        )
        ax = axes[2]
        _curves(
            ax,
            _select(esm, **base),
            "omega",
            (om_static, om_rot),
            "esm",
            s,
            "$\\omega$ = {}",
            "ESM",
            "ESM, Pe = inf",
            fmt=fmt_omega,
        )
        for ax, letter in zip(axes, "abc", strict=True):
            _panel_label(ax, letter)
        return _save(fig, out_stem, s)


# --------------------------------------------------------------------------------------------
# Diagnostics
# --------------------------------------------------------------------------------------------
TRAINING_METRICS = (
    "mean_return",
    "mean_arrival_time",
    "success_rate",
    "entropy",
    "policy_loss",
    "value_loss",
)


def plot_training_curves(
    train_logs: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """Rolling means of the training-log columns vs episode, one line per run
    (omega, pe_train, seed); colour = (omega, pe_train), one legend entry per colour."""
    s = _settings(settings)
    width = s["fig_width"]
    run_keys = [
        k
        for k in ("noise_scaling", "omega", "pe_train", "algorithm", "seed")
        if not _empty(train_logs) and k in train_logs
    ]
    cfg_keys = [k for k in run_keys if k != "seed"]
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(2, 3, figsize=(width, width * 0.55), layout="constrained")
        if _empty(train_logs):
            for ax in axes.flat:
                _no_data(ax)
            return _save(fig, out_stem, s)
        logs = train_logs.sort_values([*run_keys, "episode"])
        configs = (
            logs[cfg_keys].drop_duplicates().itertuples(index=False, name=None)
            if cfg_keys
            else [()]
        )
        configs = list(configs)
        colors = _colors(s, len(configs))
        color_of = {c: colors[i] for i, c in enumerate(configs)}
        runs = logs.groupby(run_keys, sort=True) if run_keys else [((), logs)]
        labelled: set = set()
        for key, run in runs:
            key = key if isinstance(key, tuple) else (key,)
            kmap = dict(zip(run_keys, key, strict=True))
            cfg = tuple(kmap[k] for k in cfg_keys)
            window = max(1, min(int(s["rolling_window"]), len(run) // 5 or 1))
            parts = []
            if "omega" in kmap:
                parts.append(f"ω={fmt_omega(kmap['omega'])}")
            if "pe_train" in kmap:
                parts.append(f"Pe={fmt_value(kmap['pe_train'])}")
            if "noise_scaling" in kmap:
                parts.append(str(kmap["noise_scaling"]))
            if "algorithm" in kmap:
                parts.append(str(kmap["algorithm"]))
            label = ", ".join(parts) or "run"
            for ax, col in zip(axes.flat, TRAINING_METRICS, strict=True):
                if col not in run or not run[col].notna().any():
                    continue
                y = run[col].rolling(window, min_periods=1).mean()
                ax.plot(
                    run["episode"],
                    y,
                    color=color_of[cfg],
                    lw=1.0,
                    alpha=0.85,
                    label=label if (cfg not in labelled and ax is axes.flat[0]) else None,
                )
            labelled.add(cfg)
        for ax, col in zip(axes.flat, TRAINING_METRICS, strict=True):
            ax.set_xlabel("episode")
            ax.set_ylabel(col.replace("_", " "))
            if not ax.lines:
                _no_data(ax, col)
        if axes.flat[0].get_legend_handles_labels()[0]:
            fig.legend(
                *axes.flat[0].get_legend_handles_labels(),
                loc="outside lower center",
                ncol=min(4, len(configs)),
                fontsize="x-small",
            )
        n_seeds = logs["seed"].nunique() if "seed" in logs else 1
        fig.suptitle(
            f"training curves (rolling mean; {n_seeds} seed(s) per colour)", fontsize="small"
        )
        return _save(fig, out_stem, s)


def plot_esm_vs_omega(
    esm: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """Mean ESM over the radii vs omega (units of pi), one line per Pe_sim (Pe_train from
    settings); mean over seeds with +-1 std across seeds."""
    s = _settings(settings)
    width = s["fig_width"] * 0.5
    with plt.rc_context(_rc(s)):
        fig, ax = plt.subplots(figsize=(width, width * 0.8), layout="constrained")
        ax.set_xlabel(r"$\omega/\pi$")
        ax.set_ylabel(r"ESM averaged over $a_p$")
        sub = _select(esm, noise_scaling=s["noise_scaling"], pe_train=s["pe_train"])
        if _empty(sub) or "omega" not in sub:
            _no_data(ax)
        else:
            keys = [k for k in ("noise_scaling", "omega", "pe_train", "seed", "pe_sim") if k in sub]
            per = sub.groupby(keys, dropna=False)["esm"].mean().reset_index()
            pes = _values_present(per, "pe_sim", None)[::-1] if "pe_sim" in per else [None]
            colors = _colors(s, len(pes))
            for k, pe in enumerate(pes):
                part = per if pe is None else _select(per, pe_sim=pe)
                agg = _over_seeds(part, ["esm"], ["omega"])
                err = "esm_seed_std" if (agg["n_seeds"] > 1).any() else None
                _line(
                    ax,
                    agg,
                    "omega",
                    "esm",
                    color=colors[k],
                    yerr=err,
                    band=False,
                    label=None if pe is None else f"Pe$^{{\\rm sim}}$ = {fmt_value(pe)}",
                )
            ax.legend(fontsize="x-small")
            ax.set_title(f"Pe$^{{\\rm train}}$ = {fmt_value(s['pe_train'])}", fontsize="small")
        return _save(fig, out_stem, s)


def plot_noise_scaling(
    table: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """Compare noise_scaling = fixed vs stokes: ESM vs a_p (an ESM table) or <T_w> and
    sigma_Y vs a_p (a summary table); colour = Pe_sim, line style = noise_scaling."""
    s = _settings(settings)
    value_cols = [c for c in ("esm", "T_w_mean", "Y_w_std") if not _empty(table) and c in table]
    labels = {
        "esm": "ESM",
        "T_w_mean": r"$\langle\mathcal{T}_w\rangle$",
        "Y_w_std": r"$\sigma_{\mathcal{Y}_w}$",
    }
    n = max(1, len(value_cols))
    width = s["fig_width"] * (0.45 if n == 1 else 0.8)
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(
            1, n, figsize=(width, s["fig_width"] * 0.36), squeeze=False, layout="constrained"
        )
        axes = axes[0]
        sub = _select(table, omega=s["omega"], pe_train=s["pe_train"])
        if _empty(sub) or "noise_scaling" not in sub or not value_cols:
            _no_data(axes[0], "needs a noise_scaling column")
            return _save(fig, out_stem, s)
        scalings = sorted(sub["noise_scaling"].astype(str).unique())
        pes = _values_present(sub, "pe_sim", None) if "pe_sim" in sub else [None]
        colors = _colors(s, len(pes))
        styles = ["-", "--", ":", "-."]
        markers = "osD^"
        for ax, col in zip(axes, value_cols, strict=True):
            ax.set_xlabel("$a_p$")
            ax.set_ylabel(labels[col])
            for j, sc in enumerate(scalings):
                for k, pe in enumerate(pes):
                    part = _select(sub, noise_scaling=sc, pe_sim=pe)
                    if _empty(part) or not part[col].notna().any():
                        continue
                    agg = _over_seeds(part, [col], ["a_p"])
                    _line(
                        ax,
                        agg,
                        "a_p",
                        col,
                        color=colors[k],
                        ls=styles[j % 4],
                        marker=markers[j % 4],
                        label=f"{sc}, Pe$^{{\\rm sim}}$ = {fmt_value(pe)}",
                    )
            if ax.lines:
                ax.legend(fontsize="x-small")
            else:
                _no_data(ax, col)
        fig.suptitle(
            f"noise scaling; $\\omega$ = {fmt_omega(s['omega'])}, "
            f"Pe$^{{\\rm train}}$ = {fmt_value(s['pe_train'])}",
            fontsize="small",
        )
        return _save(fig, out_stem, s)


def plot_optimality(
    table: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """T_DRL / T_A* of every noise-free training (``metrics.optimality_table``), one point
    per seed at each omega; the convergence bar as a line, runs that miss it in red."""
    s = _settings(settings)
    width = s["fig_width"]
    with plt.rc_context(_rc(s)):
        fig, ax = plt.subplots(figsize=(width * 0.6, width * 0.35), layout="constrained")
        if _empty(table):
            _no_data(ax, "no noise-free training")
            return _save(fig, out_stem, s)
        omegas = sorted(table["omega"].unique())
        pos = {w: i for i, w in enumerate(omegas)}
        rng = np.random.default_rng(0)  # horizontal jitter only, so seeds do not overlap
        x = np.array([pos[w] for w in table["omega"]]) + rng.uniform(-0.15, 0.15, len(table))
        ratio = table["ratio"].to_numpy(dtype=float)
        shown = np.where(np.isfinite(ratio), ratio, np.nan)
        ok = table["converged"].to_numpy(dtype=bool)
        ax.scatter(x[ok], shown[ok], color=_colors(s, 1)[0], s=18, label="converged")
        missed = ~ok
        if missed.any():
            top = np.nanmax(shown) if np.isfinite(shown).any() else 1.1
            y_missed = np.where(np.isfinite(shown), shown, top)
            ax.scatter(x[missed], y_missed[missed], color="red", marker="x", s=30,
                       label=f"missed the bar ({int(missed.sum())})")
            for xi, yi, seed in zip(x[missed], y_missed[missed], table["seed"][missed],
                                    strict=True):
                ax.annotate(f"seed {int(seed)}", (xi, yi), fontsize="xx-small", color="red",
                            xytext=(3, 3), textcoords="offset points")
        for w in omegas:
            bar = float(table.loc[table["omega"] == w, "bar"].iloc[0])
            ax.hlines(bar, pos[w] - 0.35, pos[w] + 0.35, colors="0.4", linestyles="--", lw=1)
        ax.axhline(1.0, color="0.7", lw=0.8)
        ax.set_xticks(range(len(omegas)), [fmt_omega(w) for w in omegas])
        ax.set_xlabel("ω")
        ax.set_ylabel(r"$\mathcal{T}_{DRL} / \mathcal{T}_{A^*}$")
        ax.legend(fontsize="x-small", loc="upper right")
        n_missed = int(missed.sum())
        ax.set_title(f"optimality of every noise-free training: {len(table) - n_missed} of "
                     f"{len(table)} within the bar (dashed)", fontsize="small")
        return _save(fig, out_stem, s)


def plot_learners(runs: pd.DataFrame, out_stem: str | os.PathLike,
                  settings: dict[str, Any] | None = None) -> list[Path]:
    """The learners study: T_DRL / T_A* (left) and the training's wall time (right) per
    learner, one point per seed, colour = omega. ``runs``: one row per training run with
    ``algorithm``, ``omega``, ``seed``, ``ratio`` (optimality.csv's) and ``wall_time_s``
    (the training job's, from its Snakemake benchmark); optionally ``bar`` (optimality.csv's,
    dotted)."""
    s = _settings(settings)
    width = s["fig_width"]
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(1, 2, figsize=(width * 0.8, width * 0.32),
                                 layout="constrained")
        if _empty(runs):
            for ax in axes:
                _no_data(ax, "no learners study")
            return _save(fig, out_stem, s)
        learners = sorted(runs["algorithm"].unique(), key=lambda a: (a != "a2c", a))
        omegas = sorted(runs["omega"].unique())
        colors = _colors(s, len(omegas))
        rng = np.random.default_rng(0)  # horizontal jitter only, so seeds do not overlap
        pos = {a: i for i, a in enumerate(learners)}
        x = np.array([pos[a] for a in runs["algorithm"]]) + rng.uniform(-0.15, 0.15, len(runs))
        ratio = runs["ratio"].to_numpy(dtype=float)
        top = np.nanmax(ratio[np.isfinite(ratio)]) if np.isfinite(ratio).any() else 1.1
        for i, w in enumerate(omegas):
            sel = (runs["omega"] == w).to_numpy()
            missed = sel & ~np.isfinite(ratio)  # the greedy path misses the target disc
            label = f"ω={fmt_omega(w)}"
            axes[0].scatter(x[sel & ~missed], ratio[sel & ~missed], color=colors[i], s=18,
                            label=label)
            if missed.any():
                axes[0].scatter(x[missed], np.full(missed.sum(), top), color=colors[i],
                                marker="x", s=30, label=f"{label}: target missed")
            axes[1].scatter(x[sel], runs["wall_time_s"].to_numpy(dtype=float)[sel],
                            color=colors[i], s=18)
        axes[0].axhline(1.0, color="0.7", lw=0.8)
        if "bar" in runs:  # optimality.csv's bar of each omega: where a run counts as converged
            for k, bar in enumerate(sorted(runs["bar"].dropna().unique())):
                axes[0].axhline(bar, color="0.5", ls=":", lw=0.8,
                                label="optimality bar" if k == 0 else None)
        axes[0].set_ylabel(r"$\mathcal{T}_{DRL} / \mathcal{T}_{A^*}$")
        axes[1].set_ylabel("training wall time (s)")
        axes[1].set_yscale("log")
        for ax in axes:
            ax.set_xticks(range(len(learners)), learners)
            ax.set_xlabel("learner")
        axes[0].legend(fontsize="x-small")
        n_seeds = runs["seed"].nunique()
        fig.suptitle(f"learners at equal environment steps ({n_seeds} "
                     f"seed{'' if n_seeds == 1 else 's'})", fontsize="small")
        return _save(fig, out_stem, s)


def plot_phase_diagram(table: pd.DataFrame, axis: str, out_stem: str | os.PathLike,
                       settings: dict[str, Any] | None = None,
                       reference: float | None = None) -> list[Path]:
    """The phase diagram over a parameter ``axis`` (a row per axis value, omega, seed of
    ``metrics.phase_diagram_table``), a line per omega against the axis: (a) T_A*, filled
    markers where A*'s path goes through the barrier, open where it goes round; (b) the
    trained policy's a*_p (the paper's 0.6 dotted): the median over seeds and each seed's
    value as a dot, since a mean +- std of an argmin over radii leaves the radii (seeds at 5,
    5 and 0.4 gave 3.5 +- 2.6); (c) <T_w>(a*_p); (d) the depth of the minimum; (e) the ESM
    averaged over the radii. (c)-(e): mean over seeds, +-1 std across seeds.
    ``reference``: the config's own value of the axis (a vertical line)."""
    s = _settings(settings)
    width = s["fig_width"]
    panels = [("T_astar", r"$\mathcal{T}_{A^*}$"), ("a_star_p", r"$a_p^*$"),
              ("T_w_at_a_star", r"$\langle T_w\rangle(a_p^*)$"),
              ("depth", "depth of the minimum"), ("esm_mean", r"ESM averaged over $a_p$")]
    with plt.rc_context(_rc(s)):
        fig, axes = plt.subplots(1, len(panels), figsize=(width * 1.25, width * 0.3),
                                 layout="constrained")
        if _empty(table):
            for ax in axes:
                _no_data(ax, "no phase-diagram study")
            return _save(fig, out_stem, s)
        noise_free = table[np.isinf(table["pe_sim"].astype(float))]
        sub = noise_free if not noise_free.empty else table
        omegas = sorted(sub["omega"].unique())
        colors = _colors(s, len(omegas))
        values = ["T_astar", "a_star_p", "T_w_at_a_star", "depth", "esm_mean"]
        for i, w in enumerate(omegas):
            part = sub[sub["omega"] == w]
            agg = _over_seeds(part, values, [axis])
            for ax, (col, _) in zip(axes, panels, strict=True):
                if col == "T_astar":  # one search per value: no spread
                    ax.plot(agg[axis], agg[col], color=colors[i], lw=1.2,
                            label=f"ω={fmt_omega(w)}")
                    routes = part.drop_duplicates(axis).sort_values(axis)
                    through = (routes["route"] == "through").to_numpy()
                    xv, yv = routes[axis].to_numpy(float), routes["T_astar"].to_numpy(float)
                    ax.scatter(xv[through], yv[through], color=colors[i], s=16)
                    ax.scatter(xv[~through], yv[~through], facecolors="none",
                               edgecolors=colors[i], s=16)
                elif col == "a_star_p":  # an argmin over the radii: median and each seed
                    median = part.groupby(axis)[col].median().sort_index()
                    ax.plot(median.index, median.to_numpy(), color=colors[i], lw=1.2,
                            marker="o", ms=3)
                    ax.scatter(part[axis], part[col], color=colors[i], s=7, alpha=0.5,
                               linewidths=0)
                else:
                    _line(ax, agg, axis, col, color=colors[i],
                          yerr=f"{col}_seed_std" if (agg["n_seeds"] > 1).any() else None,
                          band=False)
        axes[1].axhline(0.6, color="0.6", ls=":", lw=0.8)
        for k, (ax, (_, label)) in enumerate(zip(axes, panels, strict=True)):
            ax.set_xlabel(r"$\lambda$" if axis == "barrier_strength" else axis)
            ax.set_ylabel(label)
            _panel_label(ax, 'abcde'[k])
            if reference is not None:
                ax.axvline(reference, color="0.8", lw=0.8, zorder=0)
        axes[0].legend(fontsize="x-small", title="filled: through", title_fontsize="x-small")
        _seed_note(axes[-1], _over_seeds(sub, ["esm_mean"], [axis, "omega"]))
        return _save(fig, out_stem, s)


def plot_readings(table: pd.DataFrame, out_stem: str | os.PathLike,
                  settings: dict[str, Any] | None = None) -> list[Path]:
    """The claims under each reading of the paper (``sabp.claims.reading_rows``): a claim
    per row, a reading per column, coloured by the share of seeds in which the claim holds
    (1: reproduced in every seed), each cell annotated with "k/n"; a claim the reading does
    not decide is left blank, and 2b (a value the paper reports, not a test) shows its
    mean value in grey."""
    s = _settings(settings)
    with plt.rc_context(_rc(s)):
        if _empty(table):
            fig, ax = plt.subplots(figsize=(s["fig_width"] * 0.5, s["fig_width"] * 0.3))
            _no_data(ax, "no readings")
            return _save(fig, out_stem, s)
        readings = list(dict.fromkeys(table["reading"]))
        claims = list(dict.fromkeys(table["id"]))
        share = np.full((len(claims), len(readings)), np.nan)
        notes = np.full(share.shape, "", dtype=object)
        for row in table.itertuples(index=False):
            i, j = claims.index(row.id), readings.index(row.reading)
            if row.verdict == "reported":
                notes[i, j] = f"{row.value:.3g}"
                continue
            share[i, j] = row.seeds_holding / row.n_seeds
            notes[i, j] = f"{row.seeds_holding}/{row.n_seeds}"
        fig, ax = plt.subplots(figsize=(1.2 + 0.95 * len(readings), 0.9 + 0.32 * len(claims)),
                               layout="constrained")
        image = ax.imshow(share, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
        for (i, j), text in np.ndenumerate(notes):
            if not text:  # the reading does not decide this claim: a blank cell
                continue
            ax.text(j, i, text, ha="center", va="center", fontsize="small",
                    color="0.4" if np.isnan(share[i, j]) else "black")
        ax.set_xticks(range(len(readings)),
                      [r.replace(", ", "\n") for r in readings], fontsize="x-small")
        ax.set_yticks(range(len(claims)), [f"claim {c}" for c in claims])
        ax.set_xlabel("reading: noise, state input, barrier strength")
        fig.colorbar(image, ax=ax, label="share of seeds in which the claim holds")
        ax.set_title("The paper's claims under each reading")
        return _save(fig, out_stem, s)


# --------------------------------------------------------------------------------------------
# The noise-aware optimum (docs/noise_optimum.md)
# --------------------------------------------------------------------------------------------
# the DP controllers and the replayed A* path: label, colour, line style
NOISE_OPTIMUM_CONTROLLERS = {
    "observe_psi": ("DP, ψ observed (bound)", "black", "-"),
    "qmdp": ("DP, QMDP (ψ not seen)", "tab:red", "-"),
    "astar_replay": ("A* path replayed", "0.5", "--"),
}
_CASE_CORE = ("omega", "noise_reading", "pe")


def _noise_optimum_cases(table: pd.DataFrame, s: dict[str, Any]) -> pd.DataFrame:
    """The rows of the figure's cases: omega = settings['omega'], the config's own physics
    (no A* axis: the case columns before ``controller`` other than omega, reading and Pe
    are empty)."""
    if _empty(table) or "controller" not in table:
        return pd.DataFrame()
    case = list(table.columns[: list(table.columns).index("controller")])
    rows = _select(table, omega=s["omega"])
    for c in case:
        if c not in _CASE_CORE:
            rows = rows[rows[c].isna()]
    return rows


def plot_noise_optimum(table: pd.DataFrame, paths: pd.DataFrame | None, physics: PhysicsParams,
                       out_stem: str | os.PathLike,
                       settings: dict[str, Any] | None = None) -> list[Path]:
    """The noise-aware optimum beside the learners, one column per noise reading: (top) the
    first sampled trajectories of the DP controllers and of the replayed A* path at Pe =
    settings['pe_sim_noisy'] over the barrier; (middle) <T_w> and (bottom) std Y_w against
    the Pe of the simulation (both axes of std Y_w logarithmic) for the DP controllers and,
    for each Pe_train, the learners (mean over seeds, a band of +-1 std across seeds).

    ``table``: results/tables/noise_optimum.csv (``sabp.noise_optimum.rollout_summary``).
    ``paths``: the DP's trajectories (``controller``, ``traj``, ``t``, ``x``, ``y``) with
    their case's ``omega``, ``noise_reading`` and ``pe``."""
    from sabp.noise_optimum import LEARNER
    from sabp.params import NOISE_READINGS

    s = _settings(settings)
    rows = _noise_optimum_cases(table, s)
    width = s["fig_width"]
    with plt.rc_context(_rc(s)):
        if _empty(rows):
            fig, ax = plt.subplots(figsize=(width * 0.5, width * 0.3))
            _no_data(ax, "no noise optimum")
            return _save(fig, out_stem, s)
        present = list(dict.fromkeys(rows["noise_reading"]))
        readings = [r for r in NOISE_READINGS if r in present] + sorted(
            r for r in present if r not in NOISE_READINGS)
        n = len(readings)
        fig, axes = plt.subplots(3, n, figsize=(width * min(1.0, 0.36 * n + 0.1), width * 1.05),
                                 squeeze=False, layout="constrained")
        pe_paths = float(s["pe_sim_noisy"])
        learners = rows[rows["controller"] == LEARNER]
        pe_trains = sorted(learners["pe_train"].unique(), key=lambda v: -float(v))
        # ordered by Pe_train (noise-free first): a sequential palette
        learner_colors = dict(zip(pe_trains, sns.color_palette("viridis", max(len(pe_trains), 1)),
                                  strict=False))
        cs = None
        for j, reading in enumerate(readings):
            ax = axes[0, j]
            cs = _draw_barrier(ax, physics, s["omega"], snapshot_time(s["omega"]), s) or cs
            ax.set_title(f"{reading}: Pe = {fmt_value(pe_paths)}")
            p = (_select(paths, omega=s["omega"], noise_reading=reading, pe=pe_paths)
                 if not _empty(paths) else pd.DataFrame())
            for name, (label, color, ls) in NOISE_OPTIMUM_CONTROLLERS.items():
                mine = p[p["controller"] == name] if not _empty(p) else pd.DataFrame()
                for k, (_, traj) in enumerate(mine.groupby("traj", sort=True)
                                              if not _empty(mine) else []):
                    traj = traj.sort_values("t")
                    ax.plot(traj["x"], traj["y"], color=color, ls=ls, lw=0.9, alpha=0.8,
                            zorder=3, label=label if k == 0 else None)
            if _empty(p):
                _no_data(ax, "no paths")
            else:
                ax.legend(loc="lower left", fontsize="xx-small")
            here = rows[rows["noise_reading"] == reading]
            for i, (column, ylabel) in enumerate(
                    (("T_w_mean", r"$\langle\mathcal{T}_w\rangle$"),
                     ("Y_w_std", r"std $Y_w$")), start=1):
                ax = axes[i, j]
                for name, (label, color, ls) in NOISE_OPTIMUM_CONTROLLERS.items():
                    dp = here[here["controller"] == name].sort_values("pe")
                    if len(dp):
                        ax.plot(dp["pe"], dp[column], color=color, ls=ls, marker="o", ms=3.5,
                                lw=1.4, label=label)
                mine = here[here["controller"] == LEARNER]
                for pt in pe_trains:
                    agg = _over_seeds(mine[mine["pe_train"] == pt], [column], ["pe"])
                    if len(agg):
                        _line(ax, agg, "pe", column, color=learner_colors[pt],
                              marker="s", ls=":", label=f"learner, Pe$_{{train}}$ = "
                              f"{fmt_value(pt)}")
                ax.set_xscale("log")
                if column == "Y_w_std":  # from the DP's 0.05 to the open-loop path's several
                    ax.set_yscale("log")
                ax.set_xlabel("Pe of the simulation")
                ax.set_ylabel(ylabel)
                if i == 1:
                    ax.set_title(reading, fontsize="small")
        handles, labels = axes[1, 0].get_legend_handles_labels()
        if handles:
            fig.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 4),
                       fontsize="x-small")
        if cs is not None:
            fig.colorbar(cs, ax=list(axes[0]), shrink=0.6, label="$U/U_0$",
                         ticks=np.linspace(0, 1, 6))
        fig.suptitle(f"The noise-aware optimum (ω = {fmt_omega(s['omega'])}) beside the "
                     "learners", fontsize="small")
        return _save(fig, out_stem, s)
