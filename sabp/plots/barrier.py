"""Layout of the trajectory figure (Fig. 3) and the barrier panels the others share: the
barrier's snapshot, the orbit, the wall, S and G, and the DRL and A* paths over them."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.contour import QuadContourSet

from sabp.params import PhysicsParams, omega_rad
from sabp.physics import potential
from sabp.plots.output import save
from sabp.plots.query import is_empty, select, values_present
from sabp.plots.style import INF, fmt_omega, no_data, rc, with_defaults


def snapshot_time(omega_pi: float) -> float:
    """Fig. 3: the barrier is drawn at t = 1/2, 1/4, 1/8, 1/16 for omega = pi/2, pi, 2pi, 4pi,
    i.e. t = 1 / (4 omega/pi) (omega t = pi/4); t = 0 for a static barrier."""
    return 0.0 if float(omega_pi) == 0 else 1.0 / (4.0 * float(omega_pi))


def first_paths(paths: pd.DataFrame) -> list[tuple[Any, pd.DataFrame]]:
    """One path per seed: the greedy one (``kind == "greedy"`` where the table has a kind
    column), else the trajectory with the smallest traj id."""
    if is_empty(paths):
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


def draw_barrier(
    ax: plt.Axes, physics: PhysicsParams, omega_pi: float, t: float, s: dict[str, Any]
) -> QuadContourSet | None:
    """The barrier U/U0 at time ``t`` (filled contours, returned for a colour bar), the
    orbit, the wall, S and G."""
    half = physics.box_half_width
    g = np.linspace(-half, half, int(s["grid_points"]))
    xx, yy = np.meshgrid(g, g)
    u = np.asarray(potential(physics, omega_rad(omega_pi), xx, yy, t), dtype=float)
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


def trajectory_panel(
    ax: plt.Axes,
    physics: PhysicsParams,
    omega_pi: float,
    paths: pd.DataFrame,
    astar_path: pd.DataFrame | None,
    t_astar: float | None,
    s: dict[str, Any],
    color_drl: Any = "tab:blue",
    color_astar: Any = "tab:orange",
) -> QuadContourSet | None:
    """A barrier panel with the learned paths (greedy, and sampled faint), the A* path and
    their times; "no data" without any path."""
    cs = draw_barrier(ax, physics, omega_pi, snapshot_time(omega_pi), s)
    lines = []
    drl = first_paths(paths)
    t_drl = []
    if not is_empty(paths) and "kind" in paths:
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
    if not is_empty(astar_path):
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
    if not drl and is_empty(astar_path):
        no_data(ax, "no path")
    elif drl or not is_empty(astar_path):
        ax.legend(loc="lower left", fontsize="x-small", frameon=True)
    ax.set_title(f"$\\omega$ = {fmt_omega(omega_pi)}, $t$ = {snapshot_time(omega_pi):g}")
    return cs


def _astar_for(
    astar_paths: pd.DataFrame | None, astar_times: pd.DataFrame | None, omega_pi: float
) -> tuple[pd.DataFrame | None, float | None]:
    ap = select(astar_paths, omega=omega_pi) if not is_empty(astar_paths) else None
    t = None
    if not is_empty(astar_times):
        row = select(astar_times, omega=omega_pi)
        if len(row) and "T_astar" in row:
            t = float(row["T_astar"].iloc[0])
    return (ap if not is_empty(ap) else None), t


def draw_trajectories(
    paths: pd.DataFrame | None,
    astar_paths: pd.DataFrame | None,
    astar_times: pd.DataFrame | None,
    physics: PhysicsParams,
    settings: dict[str, Any] | None = None,
) -> plt.Figure:
    """Fig. 3: greedy DRL paths and A* paths over a barrier snapshot, one panel per omega.

    ``paths``: omega, seed, traj, t, x, y, theta (optionally pe_train, pe_sim, a_p: then the
    noise-free a_p = settings['path_a_p'] paths are used). ``astar_paths``: omega, t, x, y,
    heading; ``astar_times``: omega, T_astar (both may be None or empty).
    """
    s = with_defaults(settings)
    paths = (
        select(
            paths,
            pe_train=s["pe_train"],
            pe_sim=INF,
            a_p=s["path_a_p"],
            _soft=("noise_scaling", "a_p"),
            noise_scaling=s["noise_scaling"],
        )
        if not is_empty(paths)
        else pd.DataFrame()
    )
    omegas = set(values_present(paths, "omega", None))
    if not is_empty(astar_paths):
        omegas |= set(values_present(astar_paths, "omega", None))
    if s["trajectory_omegas"] is not None:
        omegas = {float(o) for o in s["trajectory_omegas"]}
    omegas = sorted(omegas) or [float(s["omega"])]
    n = len(omegas)
    ncols = n if n <= 3 else (2 if n == 4 else 3)
    nrows = int(math.ceil(n / ncols))
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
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
            p = select(paths, omega=om) if not is_empty(paths) else pd.DataFrame()
            ap, t_a = _astar_for(astar_paths, astar_times, om)
            cs = trajectory_panel(ax, physics, om, p, ap, t_a, s) or cs
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        if cs is not None:
            fig.colorbar(
                cs, ax=list(axes.flat[:n]), shrink=0.6, label="$U/U_0$", ticks=np.linspace(0, 1, 6)
            )
        return fig



def plot_trajectories(
    paths: pd.DataFrame | None,
    astar_paths: pd.DataFrame | None,
    astar_times: pd.DataFrame | None,
    physics: PhysicsParams,
    out_stem: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> list[Path]:
    """Fig. 3 (:func:`draw_trajectories`) as <out_stem>.png and .pdf: the two paths."""
    return save(draw_trajectories(paths, astar_paths, astar_times, physics, settings), out_stem,
                settings)
