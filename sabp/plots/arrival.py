"""Layouts of the arrival-time figures: Fig. 4 (<T_w> vs a_p, the T_w histograms, the RSM
map), Fig. 5 (ESM and std Y_w vs a_p) and Fig. 6 (the static barrier, Appendix B)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sabp import metrics
from sabp.params import PhysicsParams
from sabp.plots.barrier import trajectory_panel
from sabp.plots.output import save
from sabp.plots.query import is_empty, over_seeds, reference_rows, select, values_present
from sabp.plots.style import (
    INF,
    fmt_omega,
    fmt_value,
    line,
    no_data,
    palette,
    panel_label,
    rc,
    seed_note,
    with_defaults,
)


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
    the 95 % interval of the seeds' mean <T_w>, the argmin a*_p (red dashed) and an inset
    <Y_w> vs a_p."""
    ax.set_xlabel("$a_p$")
    ax.set_ylabel(r"$\langle\mathcal{T}_w\rangle$")
    ax.set_title(title, fontsize="small")
    has_main = not is_empty(summary) and summary["T_w_mean"].notna().any()
    drawn = []
    if has_main:
        agg = over_seeds(summary, ["T_w_mean", "T_w_std", "Y_w_mean", "Y_w_std", "frac_wall"],
                         ["a_p"])
        label = title if extra_curves else None
        line(ax, agg, "a_p", "T_w_mean", yerr="T_w_std", color="tab:blue", label=label)
        drawn.append(agg)
    for df, label, color in extra_curves:
        if not is_empty(df) and df["T_w_mean"].notna().any():
            a2 = over_seeds(df, ["T_w_mean", "T_w_std"], ["a_p"])
            line(ax, a2, "a_p", "T_w_mean", yerr="T_w_std", color=color, label=label, marker="s")
            drawn.append(a2)
    if not drawn:
        no_data(ax)
        return
    seed_note(ax, drawn[0])
    a_star = None
    if has_main and mark_min:
        # the metrics' a*_p of the seed means (a radius arrived in some seed: a finite mean)
        arrived = agg if "frac_wall" in agg else agg.assign(frac_wall=agg["T_w_mean"].notna())
        a_star = metrics.radius_minimum(arrived)[0]
        ax.axvline(a_star, color="red", ls="--", lw=1.0, label=f"$a_p^*$ = {a_star:g}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize="x-small")
    if has_main and inset and agg["Y_w_mean"].notna().any():
        # leave the upper part of the panel free for the inset
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.9 * (hi - lo))
        ins = ax.inset_axes([0.55, 0.58, 0.42, 0.38])
        line(ins, agg, "a_p", "Y_w_mean", color="tab:green", band=True)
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
    present = values_present(rollouts, "a_p", radii)
    if not present:
        no_data(ax, "radii " + ", ".join(fmt_value(r) for r in radii))
        return
    t_max, bins = float(s["t_max"]), int(s["bins"])
    edges = metrics.bin_edges(t_min, t_max, bins)
    colors = palette(s, len(present))
    used = np.zeros(bins, dtype=bool)
    notes = []
    for r, color in zip(present, colors, strict=True):
        sub = select(rollouts, a_p=r)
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
    if is_empty(rsm):
        no_data(ax)
        return
    agg = over_seeds(rsm, ["rsm"], ["a_p", "a_p_other"])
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
    seed_note(ax, agg)


def _reference_t_min(summary: pd.DataFrame, s: dict[str, Any]) -> float:
    """The histograms' T_min where the RSM records none: settings['t_min'], else the metrics'
    "auto" rule on the seed-mean <T_w> of the reference subset at Pe_sim = inf (else at any
    Pe_sim)."""
    if s["t_min"] is not None:
        return float(s["t_min"])
    ref = reference_rows(summary, s, pe_sim=INF)
    if is_empty(ref):
        ref = reference_rows(summary, s)
    agg = over_seeds(ref, ["T_w_mean"], ["a_p"]) if not is_empty(ref) else pd.DataFrame()
    return metrics.auto_t_min(agg, s["t_max"])


def draw_fig4(
    summary: pd.DataFrame,
    rsm: pd.DataFrame,
    rollouts: pd.DataFrame,
    settings: dict[str, Any] | None = None,
) -> plt.Figure:
    """Fig. 4: (a) <T_w> vs a_p (inset <Y_w>), (b) T_w histograms, (c) RSM map at Pe_sim = inf;
    (d)-(f) the same at Pe_sim = settings['pe_sim_noisy']; omega and pe_train from settings.

    Histogram range: settings['t_min'] if set, else the (smallest over seeds) ``t_min`` column
    of that row's RSM table, else the smallest seed-mean <T_w> at Pe_sim = inf; up to
    settings['t_max'] with settings['bins'] bins, as in :mod:`sabp.metrics`.
    """
    s = with_defaults(settings)
    t_ref = _reference_t_min(summary, s)
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(
            2, 3, figsize=(width, width * 0.62), squeeze=False, layout="constrained"
        )
        for row, (pe_sim, letters) in enumerate(((INF, "abc"), (s["pe_sim_noisy"], "def"))):
            tag = (
                f"$\\omega$={fmt_omega(s['omega'])}, Pe$^{{\\rm train}}$="
                f"{fmt_value(s['pe_train'])}, Pe$^{{\\rm sim}}$={fmt_value(pe_sim)}"
            )
            rsm_row = reference_rows(rsm, s, pe_sim=pe_sim)
            # the histogram bins of the RSM shown beside them (its t_min column), if recorded
            t_min = t_ref
            if s["t_min"] is None and not is_empty(rsm_row) and "t_min" in rsm_row:
                t_rsm = rsm_row["t_min"].to_numpy(dtype=float)
                if np.isfinite(t_rsm).any():
                    t_min = float(np.nanmin(t_rsm))
            _arrival_panel(axes[row, 0], reference_rows(summary, s, pe_sim=pe_sim), s, tag)
            _histogram_panel(
                axes[row, 1],
                reference_rows(rollouts, s, pe_sim=pe_sim),
                s["hist_radii"],
                t_min,
                s,
                tag,
            )
            _rsm_panel(axes[row, 2], rsm_row, s, tag, fig)
            for ax, letter in zip(axes[row], letters, strict=True):
                panel_label(ax, letter)
        return fig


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
    present = values_present(table, hue, values)
    if not present or y not in table:
        no_data(ax, what)
        return
    colors = palette(s, len(values))
    markers = "osD^v<>p"
    agg_all = None
    for k, v in enumerate(values):
        sub = select(table, **{hue: v})
        if is_empty(sub) or not sub[y].notna().any():
            continue
        agg = over_seeds(sub, [y], ["a_p"])
        agg_all = agg if agg_all is None else agg_all
        line(
            ax,
            agg,
            "a_p",
            y,
            color=colors[k],
            marker=markers[k % len(markers)],
            label=label_fmt.format(fmt(v)),
        )
    if agg_all is None:
        no_data(ax, what)
        return
    ax.legend(fontsize="x-small")
    seed_note(ax, agg_all)


def draw_fig5(
    esm: pd.DataFrame,
    summary: pd.DataFrame,
    settings: dict[str, Any] | None = None,
) -> plt.Figure:
    """Fig. 5: (a) ESM vs a_p for several Pe_sim (Pe_train = inf); (b) ESM vs a_p for several
    Pe_train at Pe_sim = 100; (c) std of Y_w vs a_p for those; (d) std of Y_w at a_p = 1 vs
    1/Pe_train, inset <T_w> vs 1/Pe_train."""
    s = with_defaults(settings)
    pe_noisy = s["pe_sim_noisy"]
    sel = {"noise_scaling": s["noise_scaling"], "omega": s["omega"]}
    width = s["fig_width"] * 0.85
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(2, 2, figsize=(width, width * 0.78), layout="constrained")
        ax = axes[0, 0]
        _curves(
            ax,
            select(esm, **sel, pe_train=s["pe_train"]),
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
            select(esm, **sel, pe_sim=pe_noisy),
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
            select(summary, **sel, pe_sim=pe_noisy),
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
        sub = select(summary, **sel, pe_sim=pe_noisy, a_p=s["fig5_a_p"])
        if is_empty(sub) or "pe_train" not in sub or not sub["Y_w_std"].notna().any():
            no_data(ax, f"a_p = {fmt_value(s['fig5_a_p'])}, Pe_sim = {pe_noisy:g}")
        else:
            agg = over_seeds(sub, ["Y_w_std", "T_w_mean", "T_w_std"], ["pe_train"])
            agg["inv_pe_train"] = 1.0 / agg["pe_train"].to_numpy(dtype=float)
            line(
                ax,
                agg,
                "inv_pe_train",
                "Y_w_std",
                color="red",
                ls="none",
                band=False,
                yerr="Y_w_std_seed_ci",
            )
            seed_note(ax, agg)
            if agg["T_w_mean"].notna().any():
                ins = ax.inset_axes([0.5, 0.52, 0.46, 0.42])
                line(ins, agg, "inv_pe_train", "T_w_mean", color="tab:blue")
                ins.set_xlabel(r"$1/\mathrm{Pe}^{\rm train}$", fontsize="x-small", labelpad=1)
                ins.set_ylabel(r"$\langle\mathcal{T}_w\rangle$", fontsize="x-small", labelpad=1)
                ins.tick_params(labelsize="xx-small")
        for ax, letter in zip(axes.flat, "abcd", strict=True):
            panel_label(ax, letter)
        return fig


# --------------------------------------------------------------------------------------------
# Fig. 6 (Appendix B, static barrier)
# --------------------------------------------------------------------------------------------
def draw_fig6(
    paths: pd.DataFrame | None,
    summary: pd.DataFrame,
    esm: pd.DataFrame,
    physics: PhysicsParams,
    settings: dict[str, Any] | None = None,
) -> plt.Figure:
    """Fig. 6: (a) the omega = 0 greedy path over the static barrier, (b) <T_w> vs a_p for
    omega = 0 (and omega = 1 for comparison), (c) ESM for omega = 0 vs omega = 1; noise-free
    training and simulation."""
    s = with_defaults(settings)
    om_static, om_rot = (float(v) for v in s["fig6_omegas"])
    width = s["fig_width"]
    base = {"noise_scaling": s["noise_scaling"], "pe_train": s["pe_train"], "pe_sim": INF}
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(1, 3, figsize=(width, width * 0.36), layout="constrained")
        p = (
            select(
                paths, **base, omega=om_static, a_p=s["path_a_p"], _soft=("noise_scaling", "a_p")
            )
            if not is_empty(paths)
            else pd.DataFrame()
        )
        cs = trajectory_panel(axes[0], physics, om_static, p, None, None, s, color_drl="red")
        if cs is not None:
            fig.colorbar(cs, ax=axes[0], shrink=0.7, label="$U/U_0$", ticks=np.linspace(0, 1, 6))
        static = select(summary, **base, omega=om_static)
        rot = select(summary, **base, omega=om_rot)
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
            select(esm, **base),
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
            panel_label(ax, letter)
        return fig



def plot_fig4(
    summary: pd.DataFrame,
    rsm: pd.DataFrame,
    rollouts: pd.DataFrame,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 4 (:func:`draw_fig4`) as <out_stem>.png and .pdf: the two paths."""
    return save(draw_fig4(summary, rsm, rollouts, settings), out_stem, settings)


def plot_fig5(
    esm: pd.DataFrame,
    summary: pd.DataFrame,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 5 (:func:`draw_fig5`) as <out_stem>.png and .pdf: the two paths."""
    return save(draw_fig5(esm, summary, settings), out_stem, settings)


def plot_fig6(
    paths: pd.DataFrame | None,
    summary: pd.DataFrame,
    esm: pd.DataFrame,
    physics: PhysicsParams,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 6 (:func:`draw_fig6`) as <out_stem>.png and .pdf: the two paths."""
    return save(draw_fig6(paths, summary, esm, physics, settings), out_stem, settings)
