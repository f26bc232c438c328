"""Every plot function writes a non-empty PNG and PDF, from full and from partial tables."""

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


def test_plot_trajectories(tmp_path):
    physics = PhysicsParams()
    ap, at = synthetic_astar()
    stem = tmp_path / "fig3"
    greedy = synthetic_paths().assign(kind="greedy")
    sample = synthetic_paths().assign(kind="sample", traj=1)
    sample["y"] += 2.0
    paths = pd.concat([greedy, sample], ignore_index=True)
    check(plots.plot_trajectories(paths, ap, at, physics, stem, FAST), stem)
    # nothing at all
    stem = tmp_path / "fig3_empty"
    check(plots.plot_trajectories(None, pd.DataFrame(), None, physics, stem, FAST), stem)


def test_plot_fig4(tmp_path, tables):
    ro, g = tables
    stem = tmp_path / "fig4"
    check(plots.plot_fig4(g.summary, g.rsm, ro, stem, FAST), stem)
    # only the noise-free row, one seed, the requested radii missing, no RSM at all
    sub = ro[(ro.pe_sim == INF) & (ro.seed == 0) & (ro.a_p < 2)]
    g2 = metrics.metrics_by_group(sub)
    stem = tmp_path / "fig4_partial"
    check(plots.plot_fig4(g2.summary, g2.rsm.iloc[:0], sub, stem, {**FAST, "t_min": 1.98}), stem)


def test_plot_fig5(tmp_path, tables):
    _, g = tables
    stem = tmp_path / "fig5"
    check(plots.plot_fig5(g.esm, g.summary, stem, FAST), stem)
    stem = tmp_path / "fig5_partial"
    esm = g.esm[g.esm.pe_train == INF]
    summ = g.summary[g.summary.pe_sim == INF]
    check(plots.plot_fig5(esm, summ, stem, FAST), stem)


def test_plot_fig6(tmp_path, tables):
    _, g = tables
    physics = PhysicsParams()
    stem = tmp_path / "fig6"
    paths = synthetic_paths(omegas=(0.0, 1.0))
    check(plots.plot_fig6(paths, g.summary, g.esm, physics, stem, FAST), stem)
    stem = tmp_path / "fig6_partial"
    summ = g.summary[g.summary.omega == 1.0]
    check(plots.plot_fig6(None, summ, g.esm.iloc[:0], physics, stem, FAST), stem)


def test_plot_training_curves(tmp_path):
    stem = tmp_path / "train"
    logs = synthetic_train_logs().drop(columns=["value_loss"])
    check(plots.plot_training_curves(logs, stem, FAST), stem)
    stem = tmp_path / "train_empty"
    check(plots.plot_training_curves(pd.DataFrame(), stem, FAST), stem)


def test_plot_esm_vs_omega(tmp_path):
    ro = synthetic_rollouts(
        omegas=(0.5, 1.0, 2.0), pe_sims=(INF, 100.0), radii=(1.0, 2.0, 3.0), n=20
    )
    g = metrics.metrics_by_group(ro)
    stem = tmp_path / "esm_omega"
    check(plots.plot_esm_vs_omega(g.esm, stem, FAST), stem)


def test_plot_noise_scaling(tmp_path):
    ro = synthetic_rollouts(
        pe_sims=(100.0,), radii=(1.0, 2.0), n=20, noise_scalings=("fixed", "stokes")
    )
    g = metrics.metrics_by_group(ro)
    stem = tmp_path / "ns_esm"
    check(plots.plot_noise_scaling(g.esm, stem, FAST), stem)
    stem = tmp_path / "ns_summary"
    check(plots.plot_noise_scaling(g.summary, stem, FAST), stem)
    stem = tmp_path / "ns_missing"
    check(plots.plot_noise_scaling(g.esm.drop(columns=["noise_scaling"]), stem, FAST), stem)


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


def _drawn(monkeypatch):
    """Capture the figure a plot function saves (to check what it draws)."""
    from sabp.plots import arrival, barrier, output, studies, training

    figures = []

    def capture(fig, out_stem, s=None):
        figures.append(fig)
        return output.save(fig, out_stem, s)

    for module in (arrival, barrier, studies, training):
        monkeypatch.setattr(module, "save", capture)
    return figures


def test_plot_readings_draws_a_cell_per_claim_and_reading(tmp_path, monkeypatch):
    from sabp.claims import READINGS_COLUMNS

    rows = [("rescaled, xy_phase_goal, lambda=0.607", "2a", 3, 3, "reproduced", 0.6),
            ("rescaled, xy_phase_goal, lambda=0.607", "2b", 3, 3, "reported", 1.75),
            ("rescaled, xy_phase_goal, lambda=0.607", "6", 3, 0, "not reproduced", 0.0),
            ("paper, xy_phase_goal, lambda=0.607", "6", 3, 2, "2 of 3", 0.01)]
    table = pd.DataFrame([{c: None for c in READINGS_COLUMNS} | {
        "reading": r, "id": i, "n_seeds": n, "seeds_holding": k, "verdict": v, "value": x}
        for r, i, n, k, v, x in rows])
    figures = _drawn(monkeypatch)
    plots.plot_readings(table, tmp_path / "readings")
    ax = figures[0].axes[0]
    share = ax.images[0].get_array()
    assert share.shape == (3, 2)  # claims 2a, 2b, 6 x two readings
    assert share[0, 0] == 1.0 and share[2, 0] == 0.0 and share[2, 1] == pytest.approx(2 / 3)
    assert np.ma.is_masked(share[0, 1]) or np.isnan(share[0, 1])  # 2a: not decided there
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == sorted(["3/3", "1.75", "0/3", "2/3"])
    assert [t.get_text() for t in ax.get_yticklabels()] == ["claim 2a", "claim 2b", "claim 6"]
    assert [t.get_text().split("\n")[0] for t in ax.get_xticklabels()] == ["rescaled", "paper"]
    assert (tmp_path / "readings.png").stat().st_size > 1000


def test_plot_readings_says_no_data_for_an_empty_table(tmp_path, monkeypatch):
    figures = _drawn(monkeypatch)
    plots.plot_readings(pd.DataFrame(), tmp_path / "readings")
    assert "no readings" in " ".join(t.get_text() for t in figures[0].axes[0].texts)


def test_fig3_gives_each_learned_path_its_own_runs_time(tmp_path, monkeypatch):
    """Runs of two cells (one with a training axis) in the trajectories study: each learned
    path gets the T_target of its own file (the keys differ from file to file)."""
    from types import SimpleNamespace

    from sabp import figures
    from sabp.io import write_parquet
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
    figures.fig3_trajectories(SimpleNamespace(astar=[str(astar)], paths=paths),
                              SimpleNamespace(physics={}), {}, tmp_path / "fig3", [])
    learned = drawn["learned"]
    by_cell = learned.groupby(learned["entropy_weight"].fillna(0))["T_target"].unique()
    assert by_cell[0].tolist() == [1.75] and by_cell[0.01].tolist() == [1.742]


def test_plot_noise_optimum_draws_the_dp_beside_the_learners(tmp_path, monkeypatch):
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
    figures = _drawn(monkeypatch)
    plots.plot_noise_optimum(table, paths, PhysicsParams(), tmp_path / "noise_optimum", FAST)
    axes = np.array(figures[0].axes[:6]).reshape(3, 2)  # (the colour bar is the 7th)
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
    assert (tmp_path / "noise_optimum.png").stat().st_size > 1000


def test_plot_noise_optimum_says_no_data_without_a_table(tmp_path, monkeypatch):
    figures = _drawn(monkeypatch)
    plots.plot_noise_optimum(pd.DataFrame(), None, PhysicsParams(), tmp_path / "n", FAST)
    assert "no noise optimum" in " ".join(t.get_text() for t in figures[0].axes[0].texts)
