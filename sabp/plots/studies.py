"""Layouts of the studies' figures: the ESM against omega, the noise scalings, the phase
diagram over a parameter axis, the claims under each reading, the noise-aware optimum
beside the learners and claim 6 against the DP's controllers (docs/noise_optimum.md)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from sabp.noise_optimum.tables import LEARNER, claim6_ladder
from sabp.params import NOISE_READINGS, PhysicsParams
from sabp.plots.barrier import draw_barrier, snapshot_time
from sabp.plots.output import save
from sabp.plots.query import is_empty, over_seeds, select, values_present
from sabp.plots.style import (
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


def draw_esm_vs_omega(
    esm: pd.DataFrame, settings: dict[str, Any] | None = None
) -> plt.Figure:
    """Mean ESM over the radii vs omega (units of pi), one line per Pe_sim (Pe_train from
    settings); mean over seeds with its 95 % interval."""
    s = with_defaults(settings)
    width = s["fig_width"] * 0.5
    with plt.rc_context(rc(s)):
        fig, ax = plt.subplots(figsize=(width, width * 0.8), layout="constrained")
        ax.set_xlabel(r"$\omega/\pi$")
        ax.set_ylabel(r"ESM averaged over $a_p$")
        sub = select(esm, noise_scaling=s["noise_scaling"], pe_train=s["pe_train"])
        if is_empty(sub) or "omega" not in sub:
            no_data(ax)
        else:
            keys = [k for k in ("noise_scaling", "omega", "pe_train", "seed", "pe_sim") if k in sub]
            per = sub.groupby(keys, dropna=False)["esm"].mean().reset_index()
            pes = values_present(per, "pe_sim", None)[::-1] if "pe_sim" in per else [None]
            colors = palette(s, len(pes))
            for k, pe in enumerate(pes):
                part = per if pe is None else select(per, pe_sim=pe)
                agg = over_seeds(part, ["esm"], ["omega"])
                err = "esm_seed_ci" if (agg["n_seeds"] > 1).any() else None
                line(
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
        return fig


def draw_noise_scaling(
    table: pd.DataFrame, settings: dict[str, Any] | None = None
) -> plt.Figure:
    """Compare noise_scaling = fixed vs stokes: ESM vs a_p (an ESM table) or <T_w> and
    sigma_Y vs a_p (a summary table); colour = Pe_sim, line style = noise_scaling."""
    s = with_defaults(settings)
    value_cols = [c for c in ("esm", "T_w_mean", "Y_w_std") if not is_empty(table) and c in table]
    labels = {
        "esm": "ESM",
        "T_w_mean": r"$\langle\mathcal{T}_w\rangle$",
        "Y_w_std": r"$\sigma_{\mathcal{Y}_w}$",
    }
    n = max(1, len(value_cols))
    width = s["fig_width"] * (0.45 if n == 1 else 0.8)
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(
            1, n, figsize=(width, s["fig_width"] * 0.36), squeeze=False, layout="constrained"
        )
        axes = axes[0]
        sub = select(table, omega=s["omega"], pe_train=s["pe_train"])
        if is_empty(sub) or "noise_scaling" not in sub or not value_cols:
            no_data(axes[0], "needs a noise_scaling column")
            return fig
        scalings = sorted(sub["noise_scaling"].astype(str).unique())
        pes = values_present(sub, "pe_sim", None) if "pe_sim" in sub else [None]
        colors = palette(s, len(pes))
        styles = ["-", "--", ":", "-."]
        markers = "osD^"
        for ax, col in zip(axes, value_cols, strict=True):
            ax.set_xlabel("$a_p$")
            ax.set_ylabel(labels[col])
            for j, sc in enumerate(scalings):
                for k, pe in enumerate(pes):
                    part = select(sub, noise_scaling=sc, pe_sim=pe)
                    if is_empty(part) or not part[col].notna().any():
                        continue
                    agg = over_seeds(part, [col], ["a_p"])
                    line(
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
                no_data(ax, col)
        fig.suptitle(
            f"noise scaling; $\\omega$ = {fmt_omega(s['omega'])}, "
            f"Pe$^{{\\rm train}}$ = {fmt_value(s['pe_train'])}",
            fontsize="small",
        )
        return fig



def draw_phase_diagram(table: pd.DataFrame, axis: str,
                       settings: dict[str, Any] | None = None,
                       reference: float | None = None) -> plt.Figure:
    """The phase diagram over a parameter ``axis`` (a row per axis value, omega, seed of
    ``study_tables.phase_diagram_table``), a line per omega against the axis: (a) T_A*, filled
    markers where A*'s path goes through the barrier, open where it goes round; (b) the
    trained policy's a*_p (the paper's 0.6 dotted): the median over seeds and each seed's
    value as a dot, since a mean +- std of an argmin over radii leaves the radii (seeds at 5,
    5 and 0.4 gave 3.5 +- 2.6); (c) <T_w>(a*_p); (d) the depth of the minimum; (e) the ESM
    averaged over the radii. (c)-(e): mean over seeds with its 95 % interval.
    ``reference``: the config's own value of the axis (a vertical line)."""
    s = with_defaults(settings)
    width = s["fig_width"]
    panels = [("T_astar", r"$\mathcal{T}_{A^*}$"), ("a_star_p", r"$a_p^*$"),
              ("T_w_at_a_star", r"$\langle T_w\rangle(a_p^*)$"),
              ("depth", "depth of the minimum"), ("esm_mean", r"ESM averaged over $a_p$")]
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(1, len(panels), figsize=(width * 1.25, width * 0.3),
                                 layout="constrained")
        if is_empty(table):
            for ax in axes:
                no_data(ax, "no phase-diagram study")
            return fig
        noise_free = table[np.isinf(table["pe_sim"].astype(float))]
        sub = noise_free if not noise_free.empty else table
        omegas = sorted(sub["omega"].unique())
        colors = palette(s, len(omegas))
        values = ["T_astar", "a_star_p", "T_w_at_a_star", "depth", "esm_mean"]
        for i, w in enumerate(omegas):
            part = sub[sub["omega"] == w]
            agg = over_seeds(part, values, [axis])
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
                    line(ax, agg, axis, col, color=colors[i],
                          yerr=f"{col}_seed_ci" if (agg["n_seeds"] > 1).any() else None,
                          band=False)
        axes[1].axhline(0.6, color="0.6", ls=":", lw=0.8)
        for k, (ax, (_, label)) in enumerate(zip(axes, panels, strict=True)):
            ax.set_xlabel(r"$\lambda$" if axis == "barrier_strength" else axis)
            ax.set_ylabel(label)
            panel_label(ax, 'abcde'[k])
            if reference is not None:
                ax.axvline(reference, color="0.8", lw=0.8, zorder=0)
        axes[0].legend(fontsize="x-small", title="filled: through", title_fontsize="x-small")
        seed_note(axes[-1], over_seeds(sub, ["esm_mean"], [axis, "omega"]))
        return fig


def draw_readings(table: pd.DataFrame,
                  settings: dict[str, Any] | None = None) -> plt.Figure:
    """The claims under each reading of the paper (``sabp.readings.reading_rows``): a claim
    per row, a reading per column, coloured by the verdict of the claim's interval
    (reproduced, undecided, contradicted), each cell annotated with the effect, its interval
    and the seeds in the paper's direction ("k/n"); a claim the reading does not decide is
    left blank."""
    s = with_defaults(settings)
    with plt.rc_context(rc(s)):
        if is_empty(table):
            fig, ax = plt.subplots(figsize=(s["fig_width"] * 0.5, s["fig_width"] * 0.3))
            no_data(ax, "no readings")
            return fig
        readings = list(dict.fromkeys(table["reading"]))
        claims = list(dict.fromkeys(table["id"]))
        code = np.full((len(claims), len(readings)), np.nan)
        notes = np.full(code.shape, "", dtype=object)
        for row in table.itertuples(index=False):
            i, j = claims.index(row.id), readings.index(row.reading)
            code[i, j] = VERDICT_CODES.get(row.verdict, np.nan)
            notes[i, j] = interval_note(row.effect, row.ci_low, row.ci_high) + (
                f"\n{row.seeds_holding}/{row.n_seeds}")
        fig, ax = plt.subplots(figsize=(1.2 + 1.3 * len(readings), 0.9 + 0.45 * len(claims)),
                               layout="constrained")
        cmap = mpl.colors.ListedColormap(["#d7301f", "#fee08b", "#1a9850"])
        image = ax.imshow(code, cmap=cmap, vmin=-1.5, vmax=1.5, aspect="auto")
        for (i, j), text in np.ndenumerate(notes):
            if text:  # else the reading does not decide this claim: a blank cell
                ax.text(j, i, text, ha="center", va="center", fontsize="xx-small")
        ax.set_xticks(range(len(readings)),
                      [r.replace(", ", "\n") for r in readings], fontsize="x-small")
        ax.set_yticks(range(len(claims)), [f"claim {c}" for c in claims])
        ax.set_xlabel("reading: noise, state input, barrier strength")
        bar = fig.colorbar(image, ax=ax, ticks=[-1, 0, 1])
        bar.ax.set_yticklabels(["contradicted", "undecided", "reproduced"])
        ax.set_title("The paper's claims under each reading: effect [interval], seeds")
        return fig


VERDICT_CODES = {"contradicted": -1, "undecided": 0, "reproduced": 1}


def interval_note(effect: float, low: float, high: float) -> str:
    """An effect with its interval, e.g. "0.057 [0.007, 0.11]" (no interval: the effect)."""
    def finite(x) -> bool:
        return x is not None and bool(np.isfinite(float(x)))

    if not finite(effect):
        return "no value"
    if not (finite(low) and finite(high)):
        return f"{effect:.3g}"
    return f"{effect:.3g} [{low:.2g}, {high:.2g}]"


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


def _readings_in_order(column: pd.Series) -> list[str]:
    """The noise readings of a column, the package's in its order, then any other."""
    present = list(dict.fromkeys(column))
    return [r for r in NOISE_READINGS if r in present] + sorted(
        r for r in present if r not in NOISE_READINGS)


def _noise_optimum_cases(table: pd.DataFrame, s: dict[str, Any]) -> pd.DataFrame:
    """The rows of the figure's cases: omega = settings['omega'], the config's own physics
    (no A* axis: the case columns before ``controller`` other than omega, reading and Pe
    are empty)."""
    if is_empty(table) or "controller" not in table:
        return pd.DataFrame()
    case = list(table.columns[: list(table.columns).index("controller")])
    rows = select(table, omega=s["omega"])
    for c in case:
        if c not in _CASE_CORE:
            rows = rows[rows[c].isna()]
    return rows


def draw_noise_optimum(table: pd.DataFrame, paths: pd.DataFrame | None, physics: PhysicsParams,
                       settings: dict[str, Any] | None = None) -> plt.Figure:
    """The noise-aware optimum beside the learners, one column per noise reading: (top) the
    first sampled trajectories of the DP controllers and of the replayed A* path at Pe =
    settings['pe_sim_noisy'] over the barrier; (middle) <T_w> and (bottom) std Y_w against
    the Pe of the simulation (both axes of std Y_w logarithmic) for the DP controllers and,
    for each Pe_train, the learners (mean over seeds, a band of its 95 % interval).

    ``table``: results/tables/noise_optimum.csv (``sabp.noise_optimum.rollout_summary``).
    ``paths``: the DP's trajectories (``controller``, ``traj``, ``t``, ``x``, ``y``) with
    their case's ``omega``, ``noise_reading`` and ``pe``."""
    s = with_defaults(settings)
    rows = _noise_optimum_cases(table, s)
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
        if is_empty(rows):
            fig, ax = plt.subplots(figsize=(width * 0.5, width * 0.3))
            no_data(ax, "no noise optimum")
            return fig
        readings = _readings_in_order(rows["noise_reading"])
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
            cs = draw_barrier(ax, physics, s["omega"], snapshot_time(s["omega"]), s) or cs
            ax.set_title(f"{reading}: Pe = {fmt_value(pe_paths)}")
            p = (select(paths, omega=s["omega"], noise_reading=reading, pe=pe_paths)
                 if not is_empty(paths) else pd.DataFrame())
            for name, (label, color, ls) in NOISE_OPTIMUM_CONTROLLERS.items():
                mine = p[p["controller"] == name] if not is_empty(p) else pd.DataFrame()
                for k, (_, traj) in enumerate(mine.groupby("traj", sort=True)
                                              if not is_empty(mine) else []):
                    traj = traj.sort_values("t")
                    ax.plot(traj["x"], traj["y"], color=color, ls=ls, lw=0.9, alpha=0.8,
                            zorder=3, label=label if k == 0 else None)
            if is_empty(p):
                no_data(ax, "no paths")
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
                    agg = over_seeds(mine[mine["pe_train"] == pt], [column], ["pe"])
                    if len(agg):
                        line(ax, agg, "pe", column, color=learner_colors[pt],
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
        return fig


# --------------------------------------------------------------------------------------------
# Claim 6 against the DP (docs/noise_optimum.md, "Claim 6")
# --------------------------------------------------------------------------------------------
def _pe_label(pe: float) -> str:
    return "∞" if np.isinf(float(pe)) else fmt_value(pe)


def draw_claim6_dp(table: pd.DataFrame, settings: dict[str, Any] | None = None) -> plt.Figure:
    """Claim 6 against the DP, one panel per noise reading: the mean ESM over the radii at
    Pe_sim (one set of bin edges per panel: the table's ``t_min``) against Pe_design (the
    DP's QMDP controller, a policy of (x, y, t), solved at a_p = 1) and Pe_train (the
    learners: the mean over seeds with its 95 % t-interval), Pe falling from the left (inf,
    the noise-free DP and learners, first); observe_psi (sees psi) as a horizontal
    reference line per Pe_design.

    ``table``: results/tables/claim6_dp.csv (``sabp.noise_optimum.claim6_table``)."""
    s = with_defaults(settings)
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
        if is_empty(table) or "noise_reading" not in table:
            fig, ax = plt.subplots(figsize=(width * 0.5, width * 0.3))
            no_data(ax, "no claim-6 table")
            return fig
        readings = _readings_in_order(table["noise_reading"])
        n = len(readings)
        fig, axes = plt.subplots(1, n, figsize=(width * min(1.0, 0.42 * n + 0.1), width * 0.42),
                                 squeeze=False, layout="constrained", sharey=True)
        ladder = claim6_ladder(table)
        for j, reading in enumerate(readings):
            ax = axes[0, j]
            here = ladder[ladder["noise_reading"] == reading]
            rows = table[table["noise_reading"] == reading]
            ladder_pes = here.loc[here["controller"] != "observe_psi", "pe_design"]
            pes = sorted({float(p) for p in ladder_pes}, key=lambda v: -v)
            x_of = {p: i for i, p in enumerate(pes)}
            dp = here[here["controller"] == "qmdp"].copy()
            if len(dp):
                dp["_x"] = dp["pe_design"].astype(float).map(x_of)
                dp = dp.sort_values("_x")
                ax.plot(dp["_x"], dp["esm"], color="tab:red", marker="o", ms=4, lw=1.4,
                        label="DP, QMDP (policy of x, y, t)")
            lr = here[here["controller"] == LEARNER].copy()
            if len(lr):
                lr["_x"] = lr["pe_design"].astype(float).map(x_of)
                lr = lr.sort_values("_x")
                err = np.vstack([lr["esm"] - lr["esm_lo"], lr["esm_hi"] - lr["esm"]])
                ax.errorbar(lr["_x"] + 0.06, lr["esm"], yerr=np.nan_to_num(err), color="tab:blue",
                            marker="s", ms=4, lw=1.2, capsize=3,
                            label="learners (mean, 95 % t-interval over seeds)")
                seeds = rows[rows["controller"] == LEARNER]
                ax.scatter(seeds["pe_design"].astype(float).map(x_of) + 0.12, seeds["esm_mean"],
                           color="tab:blue", s=6, alpha=0.5, zorder=1)
            for k, (_, ref) in enumerate(here[here["controller"] == "observe_psi"].iterrows()):
                ax.axhline(ref["esm"], color="black", ls=("--", ":", "-.")[k % 3], lw=1.0,
                           label=f"DP, ψ observed, Pe$_{{design}}$ = {_pe_label(ref['pe_design'])}")
            ax.set_xticks(range(len(pes)), [_pe_label(p) for p in pes])
            ax.set_xlim(-0.4, max(len(pes) - 1, 0) + 0.5)
            ax.set_xlabel("Pe$_{design}$ (DP) / Pe$_{train}$ (learners)")
            t_min = rows["t_min"].dropna().unique()
            pe_sim = rows["pe_sim"].iloc[0] if "pe_sim" in rows and len(rows) else np.nan
            ax.set_title(f"{reading}: Pe$_{{sim}}$ = {_pe_label(pe_sim)}, T$_{{min}}$ = "
                         + (", ".join(f"{t:.3f}" for t in t_min) or "-"), fontsize="small")
            if j == 0:
                ax.set_ylabel("mean ESM over the radii")
        handles, labels = axes[0, 0].get_legend_handles_labels()
        if handles:
            # one column under a single panel: three would be wider than the figure
            fig.legend(handles, labels, loc="outside lower center",
                       ncol=1 if n == 1 else min(len(labels), 3), fontsize="x-small")
        fig.suptitle("Claim 6 (Fig. 5b): can a controller of (x, y, t) raise the ESM?",
                     fontsize="small")
        return fig


def plot_claim6_dp(table: pd.DataFrame, out_stem: str | os.PathLike,
                   settings: dict[str, Any] | None = None) -> list[Path]:
    """Claim 6 against the DP (:func:`draw_claim6_dp`) as <out_stem>.png and .pdf."""
    return save(draw_claim6_dp(table, settings), out_stem, settings)


def plot_esm_vs_omega(
    esm: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """The ESM against omega (:func:`draw_esm_vs_omega`) as <out_stem>.png and .pdf."""
    return save(draw_esm_vs_omega(esm, settings), out_stem, settings)


def plot_noise_scaling(
    table: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """The noise scalings (:func:`draw_noise_scaling`) as <out_stem>.png and .pdf."""
    return save(draw_noise_scaling(table, settings), out_stem, settings)


def plot_phase_diagram(table: pd.DataFrame, axis: str, out_stem: str | os.PathLike,
                       settings: dict[str, Any] | None = None,
                       reference: float | None = None) -> list[Path]:
    """The phase diagram (:func:`draw_phase_diagram`) as <out_stem>.png and .pdf."""
    return save(draw_phase_diagram(table, axis, settings, reference=reference), out_stem,
                settings)


def plot_readings(table: pd.DataFrame, out_stem: str | os.PathLike,
                  settings: dict[str, Any] | None = None) -> list[Path]:
    """The claims under each reading (:func:`draw_readings`) as <out_stem>.png and .pdf."""
    return save(draw_readings(table, settings), out_stem, settings)


def plot_noise_optimum(table: pd.DataFrame, paths: pd.DataFrame | None, physics: PhysicsParams,
                       out_stem: str | os.PathLike,
                       settings: dict[str, Any] | None = None) -> list[Path]:
    """The noise-aware optimum (:func:`draw_noise_optimum`) as <out_stem>.png and .pdf."""
    return save(draw_noise_optimum(table, paths, physics, settings), out_stem, settings)
