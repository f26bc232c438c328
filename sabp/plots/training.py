"""Layouts of the training figures: the training curves, the optimality of every noise-free
training (T_DRL / T_A*) and the learners study."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sabp.plots.output import save
from sabp.plots.query import is_empty
from sabp.plots.style import fmt_omega, fmt_value, no_data, palette, rc, with_defaults

TRAINING_METRICS = (
    "mean_return",
    "mean_arrival_time",
    "success_rate",
    "entropy",
    "policy_loss",
    "value_loss",
)


def draw_training_curves(
    train_logs: pd.DataFrame, settings: dict[str, Any] | None = None
) -> plt.Figure:
    """Rolling means of the training-log columns vs episode, one line per run
    (omega, pe_train, seed); colour = (omega, pe_train), one legend entry per colour."""
    s = with_defaults(settings)
    width = s["fig_width"]
    run_keys = [
        k
        for k in ("noise_scaling", "omega", "pe_train", "algorithm", "seed")
        if not is_empty(train_logs) and k in train_logs
    ]
    cfg_keys = [k for k in run_keys if k != "seed"]
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(2, 3, figsize=(width, width * 0.55), layout="constrained")
        if is_empty(train_logs):
            for ax in axes.flat:
                no_data(ax)
            return fig
        logs = train_logs.sort_values([*run_keys, "episode"])
        configs = (
            logs[cfg_keys].drop_duplicates().itertuples(index=False, name=None)
            if cfg_keys
            else [()]
        )
        configs = list(configs)
        colors = palette(s, len(configs))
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
                no_data(ax, col)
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
        return fig



def draw_optimality(
    table: pd.DataFrame, settings: dict[str, Any] | None = None
) -> plt.Figure:
    """T_DRL / T_A* of every noise-free training (``study_tables.optimality_table``), one point
    per seed at each omega; the convergence bar as a line, runs that miss it in red."""
    s = with_defaults(settings)
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
        fig, ax = plt.subplots(figsize=(width * 0.6, width * 0.35), layout="constrained")
        if is_empty(table):
            no_data(ax, "no noise-free training")
            return fig
        omegas = sorted(table["omega"].unique())
        pos = {w: i for i, w in enumerate(omegas)}
        rng = np.random.default_rng(0)  # horizontal jitter only, so seeds do not overlap
        x = np.array([pos[w] for w in table["omega"]]) + rng.uniform(-0.15, 0.15, len(table))
        ratio = table["ratio"].to_numpy(dtype=float)
        shown = np.where(np.isfinite(ratio), ratio, np.nan)
        ok = table["converged"].to_numpy(dtype=bool)
        ax.scatter(x[ok], shown[ok], color=palette(s, 1)[0], s=18, label="converged")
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
        return fig


def draw_learners(progress: pd.DataFrame,
                  settings: dict[str, Any] | None = None) -> plt.Figure:
    """The learners at a wall-clock budget (``sabp.study_tables.learner_progress``): the greedy
    T_DRL / T_A* (top) and the training batches' success rate (bottom) against the training
    wall time (left, logarithmic) and the environment steps (right), one line per run,
    colour = learner; the optimality bar dotted. A greedy path that misses the target is
    drawn at the top of the ratio panels (x)."""
    s = with_defaults(settings)
    width = s["fig_width"]
    with plt.rc_context(rc(s)):
        fig, axes = plt.subplots(2, 2, figsize=(width * 0.8, width * 0.55),
                                 layout="constrained", sharey="row")
        if is_empty(progress):
            for ax in axes.flat:
                no_data(ax, "no progress rows (training.eval_every_steps)")
            return fig
        learners = sorted(progress["algorithm"].unique(), key=lambda a: (a != "a2c", a))
        colors = dict(zip(learners, palette(s, len(learners)), strict=True))
        ratio_all = progress["ratio"].to_numpy(dtype=float)
        finite = ratio_all[np.isfinite(ratio_all)]
        top = float(min(np.max(finite), 2.0)) if finite.size else 1.5
        labelled: set[str] = set()
        for (algorithm, _seed), run in progress.groupby(["algorithm", "seed"], sort=True):
            run = run.sort_values("env_steps")
            label = None if algorithm in labelled else algorithm
            labelled.add(algorithm)
            ratio = run["ratio"].to_numpy(dtype=float)
            shown = np.where(np.isfinite(ratio), np.minimum(ratio, top), top)
            missed = ~np.isfinite(ratio)
            for col, x in enumerate((run["wall_time_s"], run["env_steps"])):
                x = x.to_numpy(dtype=float)
                axes[0, col].plot(x, shown, color=colors[algorithm], lw=0.9,
                                  label=label if col == 0 else None)
                if missed.any():
                    axes[0, col].scatter(x[missed], shown[missed], color=colors[algorithm],
                                         marker="x", s=12)
                axes[1, col].plot(x, run["success"].to_numpy(dtype=float),
                                  color=colors[algorithm], lw=0.9)
        for k, bar in enumerate(sorted(progress["bar"].dropna().unique())):
            for ax in axes[0]:
                ax.axhline(bar, color="0.4", ls=":", lw=0.8,
                           label="optimality bar" if k == 0 and ax is axes[0, 0] else None)
        for ax in axes.flat:
            ax.set_xscale("log")
        axes[0, 0].set_ylabel(r"greedy $\mathcal{T}_{DRL} / \mathcal{T}_{A^*}$")
        axes[1, 0].set_ylabel("success rate")
        axes[1, 0].set_xlabel("training wall time (s)")
        axes[1, 1].set_xlabel("environment steps")
        axes[0, 0].legend(fontsize="x-small")
        n_seeds = progress["seed"].nunique()
        fig.suptitle(f"learners at a wall-clock budget ({n_seeds} "
                     f"seed{'' if n_seeds == 1 else 's'} each)", fontsize="small")
        return fig


def plot_training_curves(
    train_logs: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """The training curves (:func:`draw_training_curves`) as <out_stem>.png and .pdf."""
    return save(draw_training_curves(train_logs, settings), out_stem, settings)


def plot_optimality(
    table: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """The optimality figure (:func:`draw_optimality`) as <out_stem>.png and .pdf."""
    return save(draw_optimality(table, settings), out_stem, settings)


def plot_learners(
    progress: pd.DataFrame, out_stem: str | os.PathLike, settings: dict[str, Any] | None = None
) -> list[Path]:
    """The learners study (:func:`draw_learners`) as <out_stem>.png and .pdf."""
    return save(draw_learners(progress, settings), out_stem, settings)
