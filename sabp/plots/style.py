"""The figures' look: settings, matplotlib rc, colours, value labels, panel labels, the
"no data" marker and how a mean over seeds is drawn (a curve, its spread, a note)."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from sabp import metrics
from sabp.stats import SEED_LEVEL, interval_half_width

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

NO_DATA = "no-data"  # the gid of the text that marks a panel without data


def with_defaults(settings: dict[str, Any] | None) -> dict[str, Any]:
    """:data:`DEFAULT_SETTINGS` updated with ``settings``."""
    s = dict(DEFAULT_SETTINGS)
    if settings:
        s.update(settings)
    return s


def rc(s: dict[str, Any]) -> dict[str, Any]:
    """The matplotlib rc of settings ``s`` (seaborn style, context and palette)."""
    out = {**sns.axes_style(s["style"]), **sns.plotting_context(s["context"], s["font_scale"])}
    out.update(
        {
            "svg.fonttype": "none",
            "axes.prop_cycle": matplotlib.cycler(color=sns.color_palette(s["palette"])),
        }
    )
    return out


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


def palette(s: dict[str, Any], n: int) -> list:
    """``n`` colours of the settings' palette."""
    return sns.color_palette(s["palette"], max(n, 1))


def panel_label(ax: plt.Axes, text: str) -> None:
    """"(a)" at the top left of a panel."""
    ax.text(
        -0.02, 1.02, f"({text})", transform=ax.transAxes, ha="right", va="bottom", fontweight="bold"
    )


def no_data(ax: plt.Axes, what: str = "") -> None:
    """Mark a panel without data: the text "no data" (and ``what``), gid :data:`NO_DATA`."""
    ax.text(
        0.5,
        0.5,
        "no data" + (f"\n{what}" if what else ""),
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize="small",
        color="0.4",
        gid=NO_DATA,
    )


def has_no_data(ax: plt.Axes) -> bool:
    """Whether :func:`no_data` marked the panel."""
    return any(t.get_gid() == NO_DATA for t in ax.texts)


def line(
    ax: plt.Axes,
    agg: pd.DataFrame,
    x: str,
    y: str,
    *,
    label: str | None = None,
    color: Any = None,
    marker: str = "o",
    yerr: str | None = None,
    ls: str = "-",
    band: bool = True,
) -> None:
    """y vs x; error bars from column ``yerr`` and a band of the 95 % Student-t interval of
    the mean over seeds (from ``<y>_seed_std`` and ``n_seeds``, as the claims' intervals)."""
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
        half = interval_half_width(agg[std_col].to_numpy(dtype=float),
                                   agg["n_seeds"].to_numpy(dtype=float))
        ok = np.isfinite(half) & np.isfinite(yv)
        if ok.any():
            ax.fill_between(xv[ok], (yv - half)[ok], (yv + half)[ok], color=color, alpha=0.2,
                            lw=0)


def seed_note(ax: plt.Axes, agg: pd.DataFrame) -> None:
    """"n seeds: mean, 95 % interval" in the corner where ``agg`` averages over several
    seeds."""
    if "n_seeds" in agg and len(agg):
        n = int(agg["n_seeds"].max())
        if n > 1:
            ax.text(
                0.99,
                0.01,
                f"{n} seeds: mean, {SEED_LEVEL:.0%} interval",
                transform=ax.transAxes,
                ha="right",
                va="bottom",
                fontsize="x-small",
                color="0.4",
            )
