"""What each figure draws (its panels, curves and their x and y values, labels, "no data"
markers), from full and from partial tables, and how plot_* writes it."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sabp import metrics, plots
from sabp.params import PhysicsParams

INF = math.inf
FAST = {"dpi": 40, "fig_width": 6.0, "grid_points": 41}


def synthetic_rollouts(
    omegas=(1.0,),
    pe_trains=(INF,),
    pe_sims=(INF, 100.0),
    seeds=(0, 1),
    radii=(0.5, 1.0, 2.0, 3.0),
    n=40,
    noise_scalings=None,
) -> pd.DataFrame:
    rng = np.random.default_rng(0)
    parts = []
    for ns in noise_scalings or [None]:
        for om in omegas:
            for pt in pe_trains:
                for seed in seeds:
                    for ps in pe_sims:
                        for a in radii:
                            spread = 0.01 if math.isinf(ps) else 0.3
                            t = 2.0 + 0.4 * abs(a - 0.8) + rng.normal(0, spread, n)
                            if om == 0:
                                t = 2.2 + rng.normal(0, spread, n)
                            ok = rng.random(n) > (0.3 if a >= 3 else 0.0)
                            y = rng.normal(0.1 * a, spread * 3, n)
                            df = pd.DataFrame(
                                {
                                    "omega": om,
                                    "pe_train": pt,
                                    "seed": seed,
                                    "pe_sim": ps,
                                    "a_p": a,
                                    "traj": np.arange(n),
                                    "T_w": np.where(ok, t, np.nan),
                                    "Y_w": np.where(ok, y, np.nan),
                                    "reached_wall": ok,
                                    "reached_target": ok & (np.abs(y) < 0.5 * a),
                                    "outcome": np.where(ok, "wall", "time_limit"),
                                    "T_end": np.where(ok, t, 20.0),
                                }
                            )
                            if ns is not None:
                                df["noise_scaling"] = ns
                            parts.append(df)
    return pd.concat(parts, ignore_index=True)


def synthetic_paths(omegas=(0.5, 1.0, 2.0, 4.0), seeds=(0, 1)) -> pd.DataFrame:
    parts = []
    for om in omegas:
        for seed in seeds:
            t = np.linspace(0, 2.0 + 0.01 * seed, 41)
            x = -25 + 25 * t
            y = 8 * np.sin(np.pi * t / t[-1]) * (1 if om > 0 else -1) + seed
            parts.append(
                pd.DataFrame(
                    {"omega": om, "seed": seed, "traj": 0, "t": t, "x": x, "y": y, "theta": 0.0}
                )
            )
    return pd.concat(parts, ignore_index=True)


def synthetic_astar(omegas=(0.5, 1.0)) -> tuple[pd.DataFrame, pd.DataFrame]:
    parts, times = [], []
    for om in omegas:
        t = np.linspace(0, 1.95, 30)
        parts.append(
            pd.DataFrame(
                {
                    "omega": om,
                    "t": t,
                    "x": -25 + 25.6 * t,
                    "y": 6 * np.sin(np.pi * t / 1.95),
                    "heading": 0.0,
                }
            )
        )
        times.append({"omega": om, "T_astar": 1.95})
    return pd.concat(parts, ignore_index=True), pd.DataFrame(times)


def synthetic_train_logs() -> pd.DataFrame:
    rng = np.random.default_rng(2)
    parts = []
    for om in (1.0, 2.0):
        for seed in (0, 1):
            ep = np.arange(60)
            parts.append(
                pd.DataFrame(
                    {
                        "omega": om,
                        "pe_train": INF,
                        "seed": seed,
                        "episode": ep,
                        "mean_return": -100 + ep + rng.normal(0, 3, 60),
                        "mean_arrival_time": np.where(ep > 10, 3 - ep / 60, np.nan),
                        "success_rate": np.clip(ep / 60, 0, 1),
                        "entropy": 4 - ep / 30,
                        "policy_loss": rng.normal(0, 1, 60),
                        "value_loss": np.exp(-ep / 20),
                    }
                )
            )
    return pd.concat(parts, ignore_index=True)


@pytest.fixture(scope="module")
def tables():
    ro = synthetic_rollouts(
        omegas=(0.0, 1.0), pe_trains=(INF, 1e4, 1e2), pe_sims=(INF, 100.0, 10.0)
    )
    g = metrics.metrics_by_group(ro)
    return ro, g


@pytest.fixture(autouse=True)
def _close_figures():
    """draw_* leave their figures open (plot_* close them): close them after each test."""
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


def check(paths: list[Path], stem: Path) -> None:
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    for p in paths:
        assert p.exists() and p.stat().st_size > 1000, p
        assert p.parent == stem.parent
    assert paths[0].read_bytes()[:4] == b"\x89PNG"
    assert paths[1].read_bytes()[:4] == b"%PDF"


def test_fmt_helpers():
    assert plots.fmt_value(INF) == "∞"
    assert plots.fmt_value(100.0) == "100"
    assert plots.fmt_value(1e4) == "$10^{4}$"
    assert plots.fmt_omega(0.5) == "π/2"
    assert plots.fmt_omega(1.0) == "π"
    assert plots.fmt_omega(4.0) == "4π"
    assert plots.fmt_omega(0.0) == "0"
    assert plots.snapshot_time(0.5) == 0.5 and plots.snapshot_time(4.0) == 1 / 16


def test_stem_keeps_dots(tmp_path):
    stem = tmp_path / "sub" / "fig_omega0.5"
    out = plots.plot_esm_vs_omega(pd.DataFrame(), stem, FAST)
    assert [p.name for p in out] == ["fig_omega0.5.png", "fig_omega0.5.pdf"]


def test_plot_writes_the_drawn_figure_as_png_and_pdf(tmp_path, tables, monkeypatch):
    import matplotlib.pyplot as plt

    from sabp.plots import arrival

    _, g = tables
    drawn = []
    draw = arrival.draw_fig5
    monkeypatch.setattr(arrival, "draw_fig5", lambda *a: drawn.append(draw(*a)) or drawn[-1])
    stem = tmp_path / "fig5"
    check(plots.plot_fig5(g.esm, g.summary, stem, FAST), stem)
    assert len(drawn) == 1 and not plt.fignum_exists(drawn[0].number)  # saved, then closed


# --- what each figure draws ---------------------------------------------------------------
def panels(fig) -> list:
    """The figure's visible grid panels (not colour bars or insets), in reading order."""
    return [ax for ax in fig.axes if ax.get_subplotspec() is not None and ax.get_visible()]


def curves(ax) -> list:
    """The lines drawn in data coordinates (not error-bar caps, axvline/axhline or markers)."""
    return [ln for ln in ax.lines if ln.get_transform() is ax.transData
            and ln.get_marker() not in ("_", "|") and len(ln.get_xdata()) > 1]


def labels(ax) -> list[str]:
    """The curves' labels (an error bar's is its container's)."""
    from matplotlib.container import ErrorbarContainer

    of_bars = {id(c.lines[0]): c.get_label() for c in ax.containers
               if isinstance(c, ErrorbarContainer)}
    return [of_bars.get(id(ln), ln.get_label()) for ln in curves(ax)]


def legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def no_data(fig) -> list[int]:
    """The grid panels marked "no data" (their indices in :func:`panels`)."""
    return [i for i, ax in enumerate(panels(fig)) if plots.has_no_data(ax)]


def texts(ax) -> str:
    return " ".join(t.get_text() for t in ax.texts)


def panel_letter(ax) -> str:
    (letter,) = [t.get_text() for t in ax.texts if re.fullmatch(r"\([a-z]\)", t.get_text())]
    return letter


def seed_mean(df: pd.DataFrame, x: str, y: str) -> pd.Series:
    """The mean over seeds of ``y`` per ``x`` (from the table, not the plots' queries)."""
    return df.groupby(x)[y].mean().sort_index()


def test_no_data_marks_a_panel_by_its_gid():
    import matplotlib.pyplot as plt

    from sabp.plots.style import no_data as mark

    fig, (a, b) = plt.subplots(1, 2)
    mark(a, "nothing here")
    b.text(0.5, 0.5, "no data, but a caption")  # a text is not the marker
    assert plots.has_no_data(a) and not plots.has_no_data(b)
    assert [t.get_gid() for t in a.texts] == [plots.NO_DATA]


def test_trajectories_draw_a_panel_per_omega_with_every_path():
    ap, at = synthetic_astar()  # A* at omega = pi/2, pi only
    greedy = synthetic_paths().assign(kind="greedy")
    sample = synthetic_paths().assign(kind="sample", traj=1)
    sample["y"] += 2.0
    fig = plots.draw_trajectories(pd.concat([greedy, sample], ignore_index=True), ap, at,
                                  PhysicsParams(), FAST)
    axes = panels(fig)
    assert [ax.get_title() for ax in axes] == [
        "$\\omega$ = π/2, $t$ = 0.5", "$\\omega$ = π, $t$ = 0.25", "$\\omega$ = 2π, $t$ = 0.125",
        "$\\omega$ = 4π, $t$ = 0.0625"]
    assert no_data(fig) == []
    for om, ax in zip((0.5, 1.0, 2.0, 4.0), axes, strict=True):
        with_astar = om in (0.5, 1.0)
        assert legend(ax) == ["sampled", "DRL (A2C)"] + (["$A^*$"] * with_astar)
        drawn = [ln for ln in curves(ax) if len(ln.get_xdata()) == 41]  # the paths' points
        assert len(drawn) == 4  # two sampled paths, two greedy ones (a seed each)
        for ln, (kind, seed) in zip(drawn, [("sample", 0), ("sample", 1), ("greedy", 0),
                                            ("greedy", 1)], strict=True):
            src = sample if kind == "sample" else greedy
            src = src[(src.omega == om) & (src.seed == seed)]
            assert np.allclose(ln.get_xdata(), src["x"]) and np.allclose(ln.get_ydata(), src["y"])
        astar = [ln for ln in curves(ax) if ln.get_label() == "$A^*$"]
        assert len(astar) == with_astar
        if with_astar:
            assert np.allclose(astar[0].get_xdata(), ap[ap.omega == om]["x"])
        assert "2.005" in texts(ax) and ("1.950" in texts(ax)) == with_astar  # T_DRL, T_A*
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x$", "$y$")


def test_trajectories_without_paths_say_no_data():
    fig = plots.draw_trajectories(None, pd.DataFrame(), None, PhysicsParams(), FAST)
    assert len(panels(fig)) == 1 and no_data(fig) == [0]
    assert panels(fig)[0].get_title() == "$\\omega$ = π, $t$ = 0.25"  # settings' omega


def test_fig4_draws_arrival_times_histograms_and_rsm(tables):
    ro, g = tables
    fig = plots.draw_fig4(g.summary, g.rsm, ro, FAST)
    axes = panels(fig)
    assert len(axes) == 6 and no_data(fig) == []
    ref = (g.summary.omega == 1) & (g.summary.pe_train == INF)
    for row, pe_sim in enumerate((INF, 100.0)):
        a, b, c = axes[3 * row: 3 * row + 3]
        assert all(f"Pe$^{{\\rm sim}}$={plots.fmt_value(pe_sim)}" in ax.get_title()
                   for ax in (a, b, c))
        # (a) <T_w> vs a_p, the mean over seeds; a*_p; the inset <Y_w>
        summary = g.summary[ref & (g.summary.pe_sim == pe_sim)]
        (curve,) = curves(a)
        mean = seed_mean(summary, "a_p", "T_w_mean")
        assert list(curve.get_xdata()) == [0.5, 1.0, 2.0, 3.0]
        assert np.allclose(curve.get_ydata(), mean)
        assert legend(a) == [f"$a_p^*$ = {mean.idxmin():g}"]
        (inset,) = a.child_axes
        assert np.allclose(curves(inset)[0].get_ydata(), seed_mean(summary, "a_p", "Y_w_mean"))
        assert (a.get_xlabel(), a.get_ylabel()) == ("$a_p$", r"$\langle\mathcal{T}_w\rangle$")
        # (b) histograms of the two radii on the RSM's bins, each the share of arrivals
        assert legend(b) == ["$a_p$ = 2", "$a_p$ = 3"]
        filled = [p for p in b.patches if p.get_fill()]
        assert len(filled) == 2
        rsm = g.rsm[(g.rsm.omega == 1) & (g.rsm.pe_train == INF) & (g.rsm.pe_sim == pe_sim)]
        for patch, radius in zip(filled, (2.0, 3.0), strict=True):
            values, edges = patch.get_data()[:2]
            assert edges[0] == pytest.approx(rsm["t_min"].min()) and edges[-1] == 20.0
            runs = ro[(ro.omega == 1) & (ro.pe_train == INF) & (ro.pe_sim == pe_sim)
                      & (ro.a_p == radius)]
            assert values.sum() == pytest.approx(runs.groupby("seed")["reached_wall"].mean()
                                                 .mean())
        # (c) the RSM map: the mean over seeds of every pair of radii
        (mesh,) = c.collections
        expected = rsm.groupby(["a_p_other", "a_p"])["rsm"].mean().unstack()
        assert np.allclose(np.asarray(mesh.get_array()).reshape(4, 4), expected.to_numpy())
        assert (c.get_xlabel(), c.get_ylabel()) == ("$a_p$", "$a'_p$")
    assert [panel_letter(ax) for ax in axes] == ["(a)", "(b)", "(c)", "(d)", "(e)", "(f)"]


def test_fig4_says_no_data_where_a_subset_is_missing(tables):
    ro, _ = tables
    # only the noise-free row, one seed, the requested radii missing, no RSM at all
    sub = ro[(ro.pe_sim == INF) & (ro.seed == 0) & (ro.a_p < 2)]
    g = metrics.metrics_by_group(sub)
    fig = plots.draw_fig4(g.summary, g.rsm.iloc[:0], sub, {**FAST, "t_min": 1.98})
    assert no_data(fig) == [1, 2, 3, 4, 5]
    assert list(curves(panels(fig)[0])[0].get_xdata()) == [0.5, 1.0]


def test_fig5_draws_a_curve_per_pe(tables):
    _, g = tables
    fig = plots.draw_fig5(g.esm, g.summary, FAST)
    a, b, c, d = axes = panels(fig)
    assert no_data(fig) == []
    esm = g.esm[g.esm.omega == 1]
    summary = g.summary[g.summary.omega == 1]
    # (a) ESM at Pe_train = inf, a curve per Pe_sim
    assert labels(a) == ["Pe$^{\\rm sim}$ = ∞", "Pe$^{\\rm sim}$ = 100", "Pe$^{\\rm sim}$ = 10"]
    for ln, pe in zip(curves(a), (INF, 100.0, 10.0), strict=True):
        part = esm[(esm.pe_train == INF) & (esm.pe_sim == pe)]
        assert list(ln.get_xdata()) == [0.5, 1.0, 2.0, 3.0]
        assert np.allclose(ln.get_ydata(), seed_mean(part, "a_p", "esm"))
    # (b), (c) ESM and std Y_w at Pe_sim = 100, a curve per Pe_train present (10^3 is not)
    for ax, table, y in ((b, esm, "esm"), (c, summary, "Y_w_std")):
        assert labels(ax) == ["Pe$^{\\rm train}$ = ∞", "Pe$^{\\rm train}$ = $10^{4}$",
                              "Pe$^{\\rm train}$ = 100"]
        for ln, pt in zip(curves(ax), (INF, 1e4, 100.0), strict=True):
            part = table[(table.pe_train == pt) & (table.pe_sim == 100.0)]
            assert np.allclose(ln.get_ydata(), seed_mean(part, "a_p", y))
    # (d) std Y_w at a_p = 1 against 1/Pe_train
    (ln,) = curves(d)
    part = summary[(summary.pe_sim == 100.0) & (summary.a_p == 1.0)]
    assert list(ln.get_xdata()) == [0.0, 1e-4, 1e-2]
    assert np.allclose(ln.get_ydata(), seed_mean(part, "pe_train", "Y_w_std")[::-1])
    assert d.get_xlabel() == r"$1/\mathrm{Pe}^{\rm train}$" and len(d.child_axes) == 1
    assert [ax.get_ylabel() for ax in axes] == ["ESM", "ESM", r"$\sigma_{\mathcal{Y}_w}$",
                                                r"$\sigma_{\mathcal{Y}_w}$ ($a_p$ = 1)"]


def test_fig5_says_no_data_without_noisy_rows(tables):
    _, g = tables
    fig = plots.draw_fig5(g.esm[g.esm.pe_train == INF], g.summary[g.summary.pe_sim == INF], FAST)
    assert no_data(fig) == [2, 3]  # (b): Pe_train = inf at Pe_sim = 100 is still there
    assert labels(panels(fig)[1]) == ["Pe$^{\\rm train}$ = ∞"]


def test_fig6_draws_the_static_path_and_both_omegas(tables):
    _, g = tables
    paths = synthetic_paths(omegas=(0.0, 1.0))
    fig = plots.draw_fig6(paths, g.summary, g.esm, PhysicsParams(), FAST)
    a, b, c = panels(fig)
    assert no_data(fig) == []
    assert a.get_title() == "$\\omega$ = 0, $t$ = 0" and legend(a) == ["DRL (A2C)"]
    drawn = [ln for ln in curves(a) if len(ln.get_xdata()) == 41]
    assert len(drawn) == 2
    for ln, seed in zip(drawn, (0, 1), strict=True):
        assert np.allclose(ln.get_ydata(), paths[(paths.omega == 0) & (paths.seed == seed)]["y"])
    ref = (g.summary.pe_train == INF) & (g.summary.pe_sim == INF)
    assert labels(b) == ["$\\omega$ = 0", "$\\omega$ = π"]
    for ln, om in zip(curves(b), (0.0, 1.0), strict=True):
        assert list(ln.get_xdata()) == [0.5, 1.0, 2.0, 3.0]
        assert np.allclose(ln.get_ydata(),
                           seed_mean(g.summary[ref & (g.summary.omega == om)], "a_p", "T_w_mean"))
    assert labels(c) == ["$\\omega$ = 0", "$\\omega$ = π"]
    esm = g.esm[(g.esm.pe_train == INF) & (g.esm.pe_sim == INF)]
    for ln, om in zip(curves(c), (0.0, 1.0), strict=True):
        assert np.allclose(ln.get_ydata(), seed_mean(esm[esm.omega == om], "a_p", "esm"))


def test_fig6_says_no_data_without_paths_or_esm(tables):
    _, g = tables
    fig = plots.draw_fig6(None, g.summary[g.summary.omega == 1.0], g.esm.iloc[:0],
                          PhysicsParams(), FAST)
    assert no_data(fig) == [0, 2]
    assert labels(panels(fig)[1]) == ["$\\omega$ = π"]  # the rotating barrier's curve only


def test_training_curves_draw_a_line_per_run():
    logs = synthetic_train_logs().drop(columns=["value_loss"])
    fig = plots.draw_training_curves(logs, FAST)
    axes = panels(fig)
    assert [ax.get_ylabel() for ax in axes] == [c.replace("_", " ")
                                                for c in plots.TRAINING_METRICS]
    assert no_data(fig) == [5]  # value_loss: not in the logs
    for ax, col in zip(axes[:5], plots.TRAINING_METRICS, strict=False):
        assert ax.get_xlabel() == "episode"
        assert len(curves(ax)) == 4  # two omegas x two seeds
        for ln, (om, seed) in zip(curves(ax), [(1, 0), (1, 1), (2, 0), (2, 1)], strict=True):
            run = logs[(logs.omega == om) & (logs.seed == seed)]
            assert list(ln.get_xdata()) == list(range(60))
            y = run[col].rolling(12, min_periods=1).mean()  # window: 60 episodes / 5
            assert np.allclose(ln.get_ydata(), y, equal_nan=True)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["ω=π, Pe=∞", "ω=2π, Pe=∞"]


def test_training_curves_say_no_data_without_logs():
    assert no_data(plots.draw_training_curves(pd.DataFrame(), FAST)) == [0, 1, 2, 3, 4, 5]


def test_esm_vs_omega_draws_a_curve_per_pe_sim():
    ro = synthetic_rollouts(
        omegas=(0.5, 1.0, 2.0), pe_sims=(INF, 100.0), radii=(1.0, 2.0, 3.0), n=20
    )
    esm = metrics.metrics_by_group(ro).esm
    (ax,) = panels(fig := plots.draw_esm_vs_omega(esm, FAST))
    assert no_data(fig) == []
    assert labels(ax) == ["Pe$^{\\rm sim}$ = ∞", "Pe$^{\\rm sim}$ = 100"]
    for ln, pe in zip(curves(ax), (INF, 100.0), strict=True):
        per_seed = esm[esm.pe_sim == pe].groupby(["omega", "seed"])["esm"].mean().reset_index()
        assert list(ln.get_xdata()) == [0.5, 1.0, 2.0]
        assert np.allclose(ln.get_ydata(), seed_mean(per_seed, "omega", "esm"))
    assert (ax.get_xlabel(), ax.get_title()) == (r"$\omega/\pi$", "Pe$^{\\rm train}$ = ∞")
    assert no_data(plots.draw_esm_vs_omega(pd.DataFrame(), FAST)) == [0]


def test_noise_scaling_draws_a_curve_per_scaling():
    ro = synthetic_rollouts(
        pe_sims=(100.0,), radii=(1.0, 2.0), n=20, noise_scalings=("fixed", "stokes")
    )
    g = metrics.metrics_by_group(ro)
    (ax,) = panels(fig := plots.draw_noise_scaling(g.esm, FAST))
    assert no_data(fig) == [] and ax.get_ylabel() == "ESM"
    assert labels(ax) == ["fixed, Pe$^{\\rm sim}$ = 100", "stokes, Pe$^{\\rm sim}$ = 100"]
    assert [ln.get_linestyle() for ln in curves(ax)] == ["-", "--"]
    for ln, scaling in zip(curves(ax), ("fixed", "stokes"), strict=True):
        assert list(ln.get_xdata()) == [1.0, 2.0]
        assert np.allclose(ln.get_ydata(),
                           seed_mean(g.esm[g.esm.noise_scaling == scaling], "a_p", "esm"))
    fig = plots.draw_noise_scaling(g.summary, FAST)  # <T_w> and sigma_Y
    assert [ax.get_ylabel() for ax in panels(fig)] == [r"$\langle\mathcal{T}_w\rangle$",
                                                       r"$\sigma_{\mathcal{Y}_w}$"]
    assert [len(curves(ax)) for ax in panels(fig)] == [2, 2] and no_data(fig) == []
    fig = plots.draw_noise_scaling(g.esm.drop(columns=["noise_scaling"]), FAST)
    assert no_data(fig) == [0] and "noise_scaling column" in texts(panels(fig)[0])


def optimality_table() -> pd.DataFrame:
    table = pd.DataFrame({"omega": [0.0, 0.0, 1.0, 1.0], "pe_train": INF, "seed": [0, 1, 0, 1],
                          "ratio": [1.01, 1.2, 1.005, INF], "bar": [1.05, 1.05, 1.02, 1.02]})
    return table.assign(converged=table["ratio"] <= table["bar"])


def test_optimality_draws_a_point_per_run():
    table = optimality_table()
    (ax,) = panels(fig := plots.draw_optimality(table, FAST))
    assert no_data(fig) == []
    converged, missed = ax.collections[:2]
    assert np.allclose(converged.get_offsets()[:, 1], [1.01, 1.005])
    assert np.allclose(missed.get_offsets()[:, 1], [1.2, 1.2])  # inf: at the top
    assert np.round(converged.get_offsets()[:, 0]).tolist() == [0, 1]  # jittered about omega
    assert legend(ax) == ["converged", "missed the bar (2)"]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0", "π"]
    bars = [seg[0][1] for c in ax.collections[2:] for seg in c.get_segments()]
    assert bars == [1.05, 1.02]
    assert texts(ax) == "seed 1 seed 1"
    assert ax.get_title().startswith("optimality of every noise-free training: 2 of 4")
    assert no_data(plots.draw_optimality(pd.DataFrame(), FAST)) == [0]


def learner_logs() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Two runs' train logs with progress rows every 2 episodes (100 steps each), and their
    optimality.csv rows."""
    rows = []
    for algorithm, greedy in (("a2c", [1.9, 1.75, 1.74]), ("sb3_ppo", [INF, 2.2, 1.9])):
        for e in range(6):
            at = e % 2 == 1
            rows.append({"omega": 1.0, "pe_train": INF, "seed": 0,
                         "algorithm": None if algorithm == "a2c" else algorithm,
                         "episode": e, "decision_steps": 50, "success_rate": e / 10,
                         "greedy_target_time": greedy[e // 2] if at else math.nan,
                         "wall_time_s": 10.0 * (e + 1) if at else math.nan,
                         "stop": "wall_budget" if (algorithm != "a2c" and e == 5) else ""})
    optimality = pd.DataFrame({"omega": [1.0, 1.0], "pe_train": [INF, INF], "seed": [0, 0],
                               "algorithm": ["a2c", "sb3_ppo"], "T_astar": [1.74, 1.74],
                               "bar": [1.02, 1.02]})
    return pd.DataFrame(rows), optimality


def test_learner_progress_and_table():
    from sabp.study_tables import learner_progress, learners_table

    progress = learner_progress(*learner_logs())
    ours = progress[progress["algorithm"] == "a2c"]
    assert ours["env_steps"].tolist() == [100, 200, 300]
    assert ours["wall_time_s"].tolist() == [20.0, 40.0, 60.0]
    # success since the previous progress row: episodes (0, 1), (2, 3), (4, 5)
    assert np.allclose(ours["success"], [0.05, 0.25, 0.45])
    assert np.allclose(ours["ratio"], [1.9 / 1.74, 1.75 / 1.74, 1.0])
    table = learners_table(progress).set_index("algorithm")
    assert table.loc["a2c", "reached_bar"] and table.loc["a2c", "env_steps_to_bar"] == 200
    assert table.loc["a2c", "wall_time_to_bar_s"] == 40.0 and table.loc["a2c", "stop"] == ""
    assert not table.loc["sb3_ppo", "reached_bar"]
    assert math.isnan(table.loc["sb3_ppo", "wall_time_to_bar_s"])
    assert table.loc["sb3_ppo", "best_ratio"] == pytest.approx(1.9 / 1.74)
    assert table.loc["sb3_ppo", "stop"] == "wall_budget"
    assert learner_progress(pd.DataFrame({"episode": [0]}), learner_logs()[1]).empty


def test_learners_draw_ratio_and_success_against_wall_time_and_steps():
    from sabp.study_tables import learner_progress

    progress = learner_progress(*learner_logs())
    fig = plots.draw_learners(progress, FAST)
    (ratio_wall, ratio_steps, success_wall, success_steps) = panels(fig)
    assert no_data(fig) == []
    lines = [ln for ln in ratio_wall.get_lines() if ln.get_linestyle() == "-"]
    assert [ln.get_xdata().tolist() for ln in lines] == [[20, 40, 60], [20, 40, 60]]
    steps = [ln for ln in ratio_steps.get_lines() if ln.get_linestyle() == "-"]
    assert [ln.get_xdata().tolist() for ln in steps] == [[100, 200, 300]] * 2
    # the missed target (inf) at the top of the panel, with a cross
    top = max(1.9 / 1.74, 2.2 / 1.74)
    assert np.allclose(lines[1].get_ydata(), [top, 2.2 / 1.74, 1.9 / 1.74])
    assert ratio_wall.collections[0].get_offsets()[:, 1].tolist() == [top]
    bars = [ln.get_ydata()[0] for ln in ratio_wall.get_lines() if ln.get_linestyle() == ":"]
    assert bars == [1.02]
    assert legend(ratio_wall) == ["a2c", "sb3_ppo", "optimality bar"]
    assert np.allclose(success_steps.get_lines()[0].get_ydata(), [0.05, 0.25, 0.45])
    assert all(ax.get_xscale() == "log" for ax in panels(fig))
    assert success_wall.get_xlabel() == "training wall time (s)"
    assert fig.get_suptitle() == "learners at a wall-clock budget (1 seed each)"
    assert no_data(plots.draw_learners(pd.DataFrame(), FAST)) == [0, 1, 2, 3]


def phase_table() -> pd.DataFrame:
    return pd.DataFrame([
        {"barrier_strength": lam, "omega": om, "seed": seed, "pe_sim": INF,
         "T_astar": 1.7 + lam + om, "closest_approach": 0.3 if om else 2.0,
         "route": "through" if om else "round", "a_star_p": 0.6 + seed,
         "T_w_at_a_star": 1.8 + lam + 0.01 * seed, "depth": 0.1 * lam + 0.01 * seed,
         "esm_mean": 0.2 + 0.1 * seed + om}
        for lam in (0.5, 0.8) for om in (0.0, 1.0) for seed in (0, 1)])


def test_phase_diagram_draws_a_curve_per_omega_in_each_panel():
    table = phase_table()
    fig = plots.draw_phase_diagram(table, "barrier_strength", FAST, reference=0.6)
    axes = panels(fig)
    assert len(axes) == 5 and no_data(fig) == []
    assert [ax.get_ylabel() for ax in axes] == [
        r"$\mathcal{T}_{A^*}$", r"$a_p^*$", r"$\langle T_w\rangle(a_p^*)$",
        "depth of the minimum", r"ESM averaged over $a_p$"]
    assert legend(axes[0]) == ["ω=0", "ω=π"]
    for ax, col in zip(axes, ["T_astar", "a_star_p", "T_w_at_a_star", "depth", "esm_mean"],
                       strict=True):
        assert ax.get_xlabel() == r"$\lambda$"
        assert len(curves(ax)) == 2  # one per omega
        for ln, om in zip(curves(ax), (0.0, 1.0), strict=True):
            part = table[table.omega == om]
            average = part.groupby("barrier_strength")[col]
            expected = average.median() if col == "a_star_p" else average.mean()
            assert list(ln.get_xdata()) == [0.5, 0.8]
            assert np.allclose(ln.get_ydata(), expected)
        # the config's own value of the axis
        assert [ln.get_xdata()[0] for ln in ax.lines if ln.get_transform() is not ax.transData
                and ln.get_xdata()[0] == ln.get_xdata()[1]] == [0.6]
    # (a): filled markers where A*'s path goes through the barrier (omega = pi), open round
    # (omega = 0): per omega a scatter of the through and one of the round searches
    scatters = axes[0].collections
    assert [len(c.get_offsets()) for c in scatters] == [0, 2, 2, 0]
    assert scatters[2].get_offsets()[:, 1].tolist() == [3.2, 3.5]
    assert len(scatters[1].get_facecolors()) == 0 and len(scatters[2].get_facecolors()) == 1
    assert no_data(plots.draw_phase_diagram(pd.DataFrame(), "barrier_strength", FAST)) == [
        0, 1, 2, 3, 4]


def test_no_display_needed():
    import matplotlib

    assert matplotlib.get_backend().lower() == "agg"


# --- the figure registry (workflow/figures.yaml) ------------------------------------------
def _registry(tmp_path, entry: str):
    (tmp_path / "report").mkdir(exist_ok=True)
    (tmp_path / "report" / "c.rst").write_text("a caption\n")
    path = tmp_path / "figures.yaml"
    path.write_text(entry)
    return path


def test_the_shipped_registry_loads_and_every_draw_function_exists():
    from sabp.figures import load_registry

    figures = load_registry(Path(__file__).resolve().parents[1] / "workflow" / "figures.yaml")
    assert "fig3_trajectories" in figures and "phase_diagram" in figures
    for figure in figures.values():
        assert callable(figure.draw_function()), figure.name


@pytest.mark.parametrize("entry, message", [
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {x: [nonsense]}\n  draw: m:f\n",
     "f: inputs.x"),
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {x: [paths]}\n  draw: m:f\n",
     "f: inputs.x"),
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {}\n  draw: m:f\n  colour: red\n",
     "unknown keys ['colour']"),
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {}\n  draw: m:f\n  caption: x.rst\n",
     "caption 'x.rst' is not a file"),
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {}\n  draw: m:f\n"
     "g:\n  rule: p\n  title: t\n  studies: []\n  inputs: {}\n  draw: m:f\n", "rule 'p'"),
    ("f:\n  rule: p\n  title: t\n  studies: []\n  inputs: {}\n  draw: mf\n", "module:function"),
])
def test_a_registry_entry_the_workflow_cannot_build_is_named(tmp_path, entry, message):
    from sabp.figures import RegistryError, load_registry

    with pytest.raises(RegistryError, match=re.escape(message)):
        load_registry(_registry(tmp_path, entry))


def test_readings_draw_a_cell_per_claim_and_reading():
    from sabp.readings import READINGS_COLUMNS

    rows = [("rescaled, xy_phase_goal, lambda=0.607", "2a", 3, 3, "reproduced", 0.6, 0.5, 0.7),
            ("rescaled, xy_phase_goal, lambda=0.607", "2b", 3, 3, "contradicted", -0.23,
             -0.25, -0.21),
            ("rescaled, xy_phase_goal, lambda=0.607", "6", 3, 0, "undecided", 0.0, -0.1, 0.1),
            ("paper, xy_phase_goal, lambda=0.607", "6", 1, 1, "undecided", 0.01, math.nan,
             math.nan)]
    table = pd.DataFrame([{c: None for c in READINGS_COLUMNS} | {
        "reading": r, "id": i, "n_seeds": n, "seeds_holding": k, "verdict": v, "effect": x,
        "ci_low": lo, "ci_high": hi} for r, i, n, k, v, x, lo, hi in rows])
    ax = plots.draw_readings(table).axes[0]
    code = ax.images[0].get_array()
    assert code.shape == (3, 2)  # claims 2a, 2b, 6 x two readings
    assert code[0, 0] == 1 and code[1, 0] == -1 and code[2, 0] == 0 and code[2, 1] == 0
    assert np.ma.is_masked(code[0, 1]) or np.isnan(code[0, 1])  # 2a: not decided there
    texts = sorted(t.get_text() for t in ax.texts)
    # the effect with its interval (none with one seed) and the seeds in its direction
    assert texts == sorted(["0.6 [0.5, 0.7]\n3/3", "-0.23 [-0.25, -0.21]\n3/3",
                            "0 [-0.1, 0.1]\n0/3", "0.01\n1/1"])
    assert [t.get_text() for t in ax.get_yticklabels()] == ["claim 2a", "claim 2b", "claim 6"]
    assert [t.get_text().split("\n")[0] for t in ax.get_xticklabels()] == ["rescaled", "paper"]
    assert not plots.has_no_data(ax)


def test_readings_say_no_data_for_an_empty_table():
    (ax,) = plots.draw_readings(pd.DataFrame()).axes
    assert plots.has_no_data(ax) and "no readings" in texts(ax)


def test_fig3_gives_each_learned_path_its_own_runs_time(tmp_path, monkeypatch):
    """Runs of two cells (one with a training axis) in the trajectories study: each learned
    path gets the T_target of its own file (the keys differ from file to file)."""
    from types import SimpleNamespace

    from sabp.io import write_parquet
    from sabp.plots import draw
    from sabp.workflow_grid import AStarKey, RunKey, astar_file, paths_file

    astar = tmp_path / astar_file(AStarKey(1.0))
    write_parquet(pd.DataFrame({"t": [0.0, 1.7], "x": [-25.0, 25.0], "y": [0.0, 0.0]}), astar,
                  {"T_astar": 1.741})
    paths = []
    for axes, t_target in (((), 1.75), ((("entropy_weight", 0.01),), 1.742)):
        f = tmp_path / paths_file(RunKey(1.0, math.inf, 0, axes=axes))
        write_parquet(pd.DataFrame({"traj": [0, 0], "t": [0.0, t_target], "x": [-25.0, 25.0],
                                    "y": [0.0, 0.0], "theta": [0.0, 0.0],
                                    "kind": ["greedy", "greedy"]}), f,
                      {"greedy": {"T_target": t_target}})
        paths.append(str(f))
    drawn = {}
    monkeypatch.setattr(plots, "plot_trajectories",
                        lambda learned, *args, **kw: drawn.setdefault("learned", learned))
    draw.fig3_trajectories(SimpleNamespace(astar=[str(astar)], paths=paths),
                              SimpleNamespace(physics={}), {}, tmp_path / "fig3", [])
    learned = drawn["learned"]
    by_cell = learned.groupby(learned["entropy_weight"].fillna(0))["T_target"].unique()
    assert by_cell[0].tolist() == [1.75] and by_cell[0.01].tolist() == [1.742]


def test_noise_optimum_draws_the_dp_beside_the_learners():
    from tests.conftest import noise_optimum_table

    table, _, _ = noise_optimum_table(readings=("paper", "rescaled"))
    rows = []  # two sampled trajectories per controller at Pe = 100, under each reading
    for reading in ("rescaled", "paper"):
        for c in ("observe_psi", "qmdp", "astar_replay"):
            for traj in (0, 1):
                t = np.linspace(0, 1.8, 10)
                rows.append(pd.DataFrame({"controller": c, "traj": traj, "t": t, "x": -6 + 7 * t,
                                          "y": traj + 0 * t, "omega": 1.0,
                                          "noise_reading": reading, "pe": 100.0}))
    paths = pd.concat(rows, ignore_index=True)
    fig = plots.draw_noise_optimum(table, paths, PhysicsParams(), FAST)
    assert no_data(fig) == []
    axes = np.array(panels(fig)).reshape(3, 2)  # (and a colour bar)
    # one column per reading, in NOISE_READINGS' order
    assert [ax.get_title() for ax in axes[0]] == ["rescaled: Pe = 100", "paper: Pe = 100"]
    for j, reading in enumerate(("rescaled", "paper")):
        # 3 controllers x 2 trajectories (besides the orbit and the wall of the barrier panel)
        assert len([ln for ln in axes[0, j].lines if len(ln.get_xdata()) == 10]) == 6
        assert [t.get_text() for t in axes[0, j].get_legend().get_texts()] == [
            v[0] for v in plots.NOISE_OPTIMUM_CONTROLLERS.values()]
        here = table[table["noise_reading"] == reading]
        for i, column in ((1, "T_w_mean"), (2, "Y_w_std")):
            lines = axes[i, j].lines
            labels = [ln.get_label() for ln in lines]
            # three DP curves, then one learner curve per Pe_train
            assert labels == ["DP, ψ observed (bound)", "DP, QMDP (ψ not seen)",
                              "A* path replayed", "learner, Pe$_{train}$ = ∞",
                              "learner, Pe$_{train}$ = 100"]
            for ln in lines:
                assert list(ln.get_xdata()) == [100.0, 1000.0, 10000.0]
            dp = here[here["controller"] == "qmdp"].sort_values("pe")
            assert np.allclose(lines[1].get_ydata(), dp[column])
            learned = here[(here["controller"] == "learner") & (here["pe_train"] == 100.0)]
            mean = learned.groupby("pe")[column].mean().sort_index()
            assert np.allclose(lines[4].get_ydata(), mean)  # the mean over the two seeds
            assert axes[i, j].get_xscale() == "log"
        assert axes[2, j].get_yscale() == "log" and axes[1, j].get_yscale() == "linear"


def test_noise_optimum_says_no_data_without_a_table():
    fig = plots.draw_noise_optimum(pd.DataFrame(), None, PhysicsParams(), FAST)
    assert no_data(fig) == [0] and "no noise optimum" in texts(panels(fig)[0])
