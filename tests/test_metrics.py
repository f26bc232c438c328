"""Tests of sabp.metrics: summary, histograms (overflow bin), RSM and ESM."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from sabp import metrics
from sabp.params import PhysicsParams


def make_rollouts(a_p: float, t_w, y_w=None, **keys) -> pd.DataFrame:
    """A rollout table for one radius; NaN in t_w means 'did not reach the wall'."""
    t_w = np.asarray(t_w, dtype=float)
    reached = np.isfinite(t_w)
    if y_w is None:
        y_w = np.where(reached, np.linspace(-1.0, 1.0, len(t_w)), np.nan)
    df = pd.DataFrame(
        {
            "traj": np.arange(len(t_w), dtype=np.int64),
            "T_w": t_w,
            "Y_w": np.asarray(y_w, dtype=float),
            "reached_wall": reached,
            "reached_target": reached & (np.abs(np.nan_to_num(y_w, nan=9.0)) < 0.5),
            "outcome": np.where(reached, "wall", "time_limit"),
            "T_end": np.where(reached, t_w, 20.0),
            "a_p": float(a_p),
        }
    )
    for k, v in keys.items():
        df[k] = v
    return df


def rsm_of(table: pd.DataFrame, a: float, b: float) -> float:
    row = table[(table["a_p"] == a) & (table["a_p_other"] == b)]
    assert len(row) == 1
    return float(row["rsm"].iloc[0])


# --- summary -----------------------------------------------------------------------------------
def test_summary_matches_numpy():
    rng = np.random.default_rng(1)
    t1 = rng.uniform(2, 5, 50)
    t1[[3, 7]] = np.nan
    t2 = rng.uniform(4, 9, 40)
    y1 = np.where(np.isfinite(t1), rng.normal(0, 1, 50), np.nan)
    y2 = rng.normal(1, 2, 40)
    df = pd.concat([make_rollouts(1.0, t1, y1), make_rollouts(2.0, t2, y2)], ignore_index=True)
    s = metrics.summary_table(df)
    assert list(s["a_p"]) == [1.0, 2.0]
    r = s.iloc[0]
    ok = np.isfinite(t1)
    assert r["n"] == 50 and r["n_wall"] == 48
    assert r["T_w_mean"] == pytest.approx(t1[ok].mean())
    assert r["T_w_std"] == pytest.approx(t1[ok].std(ddof=1))
    assert r["T_w_sem"] == pytest.approx(t1[ok].std(ddof=1) / math.sqrt(48))
    assert r["Y_w_mean"] == pytest.approx(y1[ok].mean())
    assert r["Y_w_std"] == pytest.approx(y1[ok].std(ddof=1))
    assert r["frac_wall"] == pytest.approx(48 / 50)
    assert r["frac_target"] == pytest.approx(df[df.a_p == 1.0]["reached_target"].mean())
    r2 = s.iloc[1]
    assert r2["T_w_mean"] == pytest.approx(t2.mean())
    assert r2["Y_w_std"] == pytest.approx(y2.std(ddof=1))
    for col in (
        "n",
        "T_w_mean",
        "T_w_std",
        "T_w_sem",
        "Y_w_mean",
        "Y_w_std",
        "frac_wall",
        "frac_target",
    ):
        assert col in s.columns


def test_summary_by_several_keys_and_no_arrival():
    df = pd.concat(
        [
            make_rollouts(1.0, [2.0, 3.0], seed=0, pe_sim=math.inf),
            make_rollouts(1.0, [np.nan, np.nan], seed=1, pe_sim=math.inf),
            make_rollouts(1.0, [4.0], seed=0, pe_sim=100.0),
        ],
        ignore_index=True,
    )
    s = metrics.summary_table(df, by=("seed", "pe_sim", "a_p"))
    assert len(s) == 3
    none = s[s["seed"] == 1].iloc[0]
    assert none["n_wall"] == 0 and none["frac_wall"] == 0.0 and np.isnan(none["T_w_mean"])
    single = s[(s["seed"] == 0) & (s["pe_sim"] == 100.0)].iloc[0]
    assert single["T_w_mean"] == 4.0 and np.isnan(single["T_w_std"])


def test_t_min_from_summary():
    s = pd.DataFrame({"a_p": [0.5, 0.6, 1.0], "T_w_mean": [2.1, 1.98, np.nan]})
    assert metrics.t_min_from_summary(s) == pytest.approx(1.98)
    assert metrics.t_min_from_summary(s.iloc[2:], default=0.5) == 0.5


def test_auto_t_min_keeps_below_t_max():
    s = pd.DataFrame({"a_p": [0.5, 0.6, 1.0], "T_w_mean": [2.1, 1.98, np.nan]})
    assert metrics.auto_t_min(s, 20.0) == pytest.approx(1.98)
    assert metrics.auto_t_min(s.iloc[2:], 20.0) == 0.0  # nothing arrived: the default
    assert 1.9 < metrics.auto_t_min(s, 1.98) < 1.98  # bins need t_min < t_max


# --- histograms --------------------------------------------------------------------------------
def test_histogram_bins_clip_and_overflow():
    # t_min=0, t_max=10, 10 bins of width 1
    df = make_rollouts(1.0, [-3.0, 0.5, 0.99, 1.0, 9.5, 10.0, 12.0, np.nan])
    keys, h = metrics.wall_time_histograms(df, 0.0, 10.0, bins=10)
    assert keys.tolist() == [1.0]
    assert h.shape == (1, 11)
    counts = h[0] * 8
    # below t_min -> bin 0 (clip); 0.5 and 0.99 -> bin 0; 1.0 -> bin 1
    assert counts[0] == pytest.approx(3)
    assert counts[1] == pytest.approx(1)
    # 9.5, 10.0 (= t_max) and 12.0 -> last bin (clip)
    assert counts[9] == pytest.approx(3)
    # the one non-arrival -> overflow bin
    assert counts[10] == pytest.approx(1)
    assert h.sum() == pytest.approx(1.0)


def test_histogram_without_overflow_renormalises_on_arrivals():
    df = make_rollouts(1.0, [0.5, 1.5, np.nan, np.nan])
    _, h = metrics.wall_time_histograms(df, 0.0, 2.0, bins=2, overflow=False)
    assert h.shape == (1, 2)
    assert h[0].tolist() == pytest.approx([0.5, 0.5])
    none = make_rollouts(2.0, [np.nan, np.nan])
    _, h = metrics.wall_time_histograms(none, 0.0, 2.0, bins=2, overflow=False)
    assert h[0].tolist() == [0.0, 0.0]


def test_histogram_rejects_bad_range():
    df = make_rollouts(1.0, [1.0])
    with pytest.raises(ValueError):
        metrics.wall_time_histograms(df, 5.0, 2.0)
    with pytest.raises(ValueError):
        metrics.wall_time_histograms(df, float("nan"), 2.0)


def test_bin_edges_default_bins():
    e = metrics.bin_edges(1.98, 20.0)
    assert len(e) == 202 and e[0] == 1.98 and e[-1] == 20.0


# --- RSM ---------------------------------------------------------------------------------------
def test_rsm_identical_disjoint_symmetric_bounded():
    rng = np.random.default_rng(0)
    same = rng.uniform(3, 6, 200)
    df = pd.concat(
        [
            make_rollouts(1.0, same),
            make_rollouts(2.0, same[::-1]),  # identical sample (other order)
            make_rollouts(3.0, rng.uniform(12, 15, 150)),  # disjoint from the others
            make_rollouts(4.0, rng.uniform(4, 13, 100)),  # partial overlap
        ],
        ignore_index=True,
    )
    rsm = metrics.rsm_table(df, t_min=2.0, t_max=20.0, bins=201)
    assert len(rsm) == 16
    assert list(rsm.columns[:3]) == ["a_p", "a_p_other", "rsm"]
    for a in (1.0, 2.0, 3.0, 4.0):
        assert rsm_of(rsm, a, a) == pytest.approx(1.0)
    assert rsm_of(rsm, 1.0, 2.0) == pytest.approx(1.0)
    assert rsm_of(rsm, 1.0, 3.0) == pytest.approx(0.0)
    assert rsm_of(rsm, 2.0, 3.0) == pytest.approx(0.0)
    m = rsm.pivot(index="a_p", columns="a_p_other", values="rsm").to_numpy()
    assert np.allclose(m, m.T)
    assert (m >= -1e-12).all() and (m <= 1 + 1e-12).all()
    assert 0.0 < rsm_of(rsm, 1.0, 4.0) < 1.0


def test_rsm_matrix_against_loop():
    rng = np.random.default_rng(3)
    h = rng.random((5, 7))
    h /= h.sum(axis=1, keepdims=True)
    m = metrics.rsm_matrix(h)
    for i in range(5):
        for j in range(5):
            assert m[i, j] == pytest.approx(np.minimum(h[i], h[j]).sum())


def test_rsm_overflow_bin_makes_two_failing_radii_overlap():
    df = pd.concat(
        [
            make_rollouts(4.0, [np.nan] * 10),
            make_rollouts(5.0, [np.nan] * 20),
            make_rollouts(1.0, [3.0] * 10),
        ],
        ignore_index=True,
    )
    with_overflow = metrics.rsm_table(df, t_min=2.0, t_max=20.0)
    assert rsm_of(with_overflow, 4.0, 5.0) == pytest.approx(1.0)
    assert rsm_of(with_overflow, 1.0, 4.0) == pytest.approx(0.0)
    # half of the radius-2 trajectories fail: overlap with a failing radius is 1/2
    df2 = pd.concat([make_rollouts(2.0, [3.0] * 5 + [np.nan] * 5), make_rollouts(4.0, [np.nan])])
    assert rsm_of(metrics.rsm_table(df2, 2.0, 20.0), 2.0, 4.0) == pytest.approx(0.5)
    without = metrics.rsm_table(df, t_min=2.0, t_max=20.0, overflow=False)
    assert rsm_of(without, 4.0, 5.0) == pytest.approx(0.0)


# --- ESM ---------------------------------------------------------------------------------------
def test_esm_by_hand_on_three_radii():
    # RSM(1,2)=0.2, RSM(1,3)=0.6, RSM(2,3)=0.0
    r = {(1, 2): 0.2, (1, 3): 0.6, (2, 3): 0.0}
    rows = []
    for a in (1, 2, 3):
        for b in (1, 2, 3):
            v = 1.0 if a == b else r.get((a, b), r.get((b, a)))
            rows.append({"a_p": float(a), "a_p_other": float(b), "rsm": v})
    esm = metrics.esm_table(pd.DataFrame(rows))
    got = dict(zip(esm["a_p"], esm["esm"], strict=True))
    assert got[1.0] == pytest.approx(((1 - 0.2) + (1 - 0.6)) / 2)
    assert got[2.0] == pytest.approx(((1 - 0.2) + (1 - 0.0)) / 2)
    assert got[3.0] == pytest.approx(((1 - 0.6) + (1 - 0.0)) / 2)
    assert esm["n_other"].tolist() == [2, 2, 2]


def test_esm_single_radius_is_nan_and_keys_kept():
    rsm = pd.DataFrame(
        {"seed": [0, 1], "a_p": [1.0, 1.0], "a_p_other": [1.0, 1.0], "rsm": [1.0, 1.0]}
    )
    esm = metrics.esm_table(rsm)
    assert list(esm.columns) == ["seed", "a_p", "esm", "n_other"]
    assert esm["esm"].isna().all()


# --- per group and over seeds ------------------------------------------------------------------
def grid_rollouts() -> pd.DataFrame:
    rng = np.random.default_rng(7)
    parts = []
    for seed in (0, 1, 2):
        for pe_sim in (math.inf, 100.0):
            for a in (0.5, 1.0, 2.0):
                t = rng.normal(2.0 + a, 0.05 if math.isinf(pe_sim) else 0.5, 60)
                t[:3] = np.nan if a == 2.0 else t[:3]
                parts.append(
                    make_rollouts(a, t, omega=1.0, pe_train=math.inf, seed=seed, pe_sim=pe_sim)
                )
    return pd.concat(parts, ignore_index=True)


def test_metrics_by_group_matches_single_group_functions():
    df = grid_rollouts()
    g = metrics.metrics_by_group(df)
    assert len(g.summary) == 3 * 2 * 3
    assert len(g.rsm) == 3 * 2 * 9
    assert len(g.esm) == 3 * 2 * 3
    part = df[(df["seed"] == 1) & (df["pe_sim"] == 100.0)]
    t_min = metrics.t_min_from_summary(metrics.summary_table(part))
    ref = metrics.esm_table(metrics.rsm_table(part, t_min, 20.0))
    got = g.esm[(g.esm["seed"] == 1) & (g.esm["pe_sim"] == 100.0)]
    assert got["esm"].to_numpy() == pytest.approx(ref["esm"].to_numpy())
    assert got["t_min"].iloc[0] == pytest.approx(t_min)
    # fixed t_min
    g2 = metrics.metrics_by_group(df, t_min=1.98)
    assert (g2.rsm["t_min"] == 1.98).all()
    # histograms table: every (group, radius) sums to one, overflow bin last
    sums = g.histograms.groupby(["seed", "pe_sim", "a_p"])["h"].sum()
    assert np.allclose(sums, 1.0)
    assert g.histograms["bin"].max() == 201


def test_aggregate_over_seeds():
    df = grid_rollouts()
    g = metrics.metrics_by_group(df)
    agg = metrics.aggregate_over_seeds(g.esm, ["esm"])
    assert "seed" not in agg.columns and "t_min" not in agg.columns
    assert len(agg) == 2 * 3
    assert (agg["n_seeds"] == 3).all()
    sel = g.esm[(g.esm["pe_sim"] == 100.0) & (g.esm["a_p"] == 1.0)]["esm"].to_numpy()
    row = agg[(agg["pe_sim"] == 100.0) & (agg["a_p"] == 1.0)].iloc[0]
    assert row["esm"] == pytest.approx(sel.mean())
    assert row["esm_seed_std"] == pytest.approx(sel.std(ddof=1))
    assert row["esm_seed_sem"] == pytest.approx(sel.std(ddof=1) / math.sqrt(3))
    s = metrics.aggregate_over_seeds(g.summary, ["T_w_mean", "Y_w_std"])
    assert {"T_w_mean", "T_w_mean_seed_std", "Y_w_std", "n_seeds"} <= set(s.columns)
    # ESM of the seed-mean RSM equals the seed-mean ESM (ESM is linear in RSM)
    rsm_mean = metrics.aggregate_over_seeds(g.rsm, ["rsm"])[
        ["omega", "pe_train", "pe_sim", "a_p", "a_p_other", "rsm"]
    ]
    esm2 = metrics.esm_table(rsm_mean)
    merged = esm2.merge(agg, on=["omega", "pe_train", "pe_sim", "a_p"])
    assert merged["esm_x"].to_numpy() == pytest.approx(merged["esm_y"].to_numpy())


def test_empty_tables():
    empty = make_rollouts(1.0, []).iloc[:0]
    assert len(metrics.summary_table(empty)) == 0
    keys, h = metrics.wall_time_histograms(empty, 0.0, 1.0, bins=4)
    assert keys.size == 0 and h.shape == (0, 5)
    g = metrics.metrics_by_group(empty)
    assert len(g.rsm) == 0 and len(g.esm) == 0


# --- the phase diagram --------------------------------------------------------------------
def test_closest_approach_follows_the_rotating_peak():
    from sabp.study_tables import closest_approach

    t = np.linspace(0.0, 1.0, 11)
    # a path that sits on the peak of a barrier rotating at omega = pi/2, then one 5 off it
    on_peak = pd.DataFrame({"t": t, "x": 10 * np.cos(np.pi / 2 * t),
                            "y": 10 * np.sin(np.pi / 2 * t)})
    assert closest_approach(on_peak, PhysicsParams(), np.pi / 2) == pytest.approx(0.0, abs=1e-12)
    straight = pd.DataFrame({"t": t, "x": np.full_like(t, 10.0), "y": np.full_like(t, 5.0)})
    assert closest_approach(straight, PhysicsParams(), 0.0) == pytest.approx(0.5)
    # in units of the barrier's own sigma, whatever its shape
    narrow = PhysicsParams(sigma=5.0, barrier_shape="lorentzian")
    assert closest_approach(straight, narrow, 0.0) == pytest.approx(1.0)


def test_radius_minimum_and_its_depth():
    from sabp.metrics import radius_minimum

    def summary(times):
        return pd.DataFrame({"a_p": [0.5, 1.0, 2.0], "T_w_mean": times,
                             "frac_wall": [1.0, 1.0, 1.0]})

    assert radius_minimum(summary([2.4, 2.0, 2.2])) == (1.0, 2.0, pytest.approx(0.1))
    assert radius_minimum(summary([2.0, 2.1, 2.2])) == (0.5, 2.0, 0.0)  # an end: no depth


def test_phase_diagram_table_joins_the_searches_and_the_policies():
    from sabp.study_tables import phase_diagram_table

    rows = [{"barrier_strength": lam, "omega": 0.0, "seed": 0, "pe_sim": math.inf, "a_p": a,
             "T_w_mean": t, "frac_wall": 1.0}
            for lam, times in ((0.5, (2.1, 2.0, 2.3)), (0.9, (2.5, 2.6, 2.4)))
            for a, t in zip((0.5, 1.0, 2.0), times, strict=True)]
    summary = pd.DataFrame(rows)
    esm = summary.assign(esm=0.2)[["barrier_strength", "omega", "seed", "pe_sim", "a_p", "esm"]]
    astar = pd.DataFrame({"barrier_strength": [0.5, 0.9], "omega": [0.0, 0.0],
                          "T_astar": [2.0, 2.3], "closest_approach": [0.0, 1.2]})
    table = phase_diagram_table(summary, esm, astar, "barrier_strength")
    assert table["route"].tolist() == ["through", "round"]
    assert table["a_star_p"].tolist() == [1.0, 2.0]
    assert table["depth"].tolist() == [pytest.approx(0.05), 0.0]
    # claim 2a's effect: three radii make no branch of three on either side of an interior
    # minimum (no trend shown), nor of a minimum at an end
    assert table["branch_trend"].tolist() == [0.0, 0.0]
    assert table["esm_mean"].tolist() == [pytest.approx(0.2)] * 2


def test_branch_trend_is_one_for_a_v_and_not_positive_for_a_monotonic_curve():
    from sabp.metrics import branch_trend, radius_minimum

    radii = [0.2, 0.4, 0.6, 0.8, 1.0, 2.0]

    def summary(times, frac_wall=1.0):
        return pd.DataFrame({"a_p": radii, "T_w_mean": times, "frac_wall": frac_wall})

    assert branch_trend(summary([2.4, 2.2, 2.0, 2.1, 2.2, 2.5])) == pytest.approx(1.0)
    assert branch_trend(summary([2.0, 2.1, 2.2, 2.3, 2.4, 2.5])) <= 0  # ascending only
    # a radius with too few arrivals is no point of the curve: its fast mean is not a minimum
    few = summary([1.0, 2.2, 2.0, 2.1, 2.2, 2.5], frac_wall=[0.1, 1, 1, 1, 1, 1])
    assert radius_minimum(few)[0] == 0.6
    assert radius_minimum(few, min_wall_fraction=0.05)[0] == 0.2


def test_t_min_rules_and_early_arrivals():
    """T_min = the earliest arrival leaves no arrival early; with a fixed T_min above some
    arrivals, "clip" counts them in the first bin and "drop" leaves them out."""
    rollouts = pd.concat([make_rollouts(1.0, [1.0, 2.0, 3.0, 4.0]),
                          make_rollouts(2.0, [2.5, 3.5, 4.5, np.nan])])
    m = metrics.metrics_by_group(rollouts, group_keys=[], t_min="earliest", t_max=5.0, bins=4)
    assert m.rsm["t_min"].unique().tolist() == [1.0]
    auto = metrics.metrics_by_group(rollouts, group_keys=[], t_min="auto", t_max=5.0, bins=4)
    assert auto.rsm["t_min"].unique().tolist() == [2.5]  # the smaller of the two means
    _, clip = metrics.wall_time_histograms(rollouts, 2.2, 5.0, 4)
    _, drop = metrics.wall_time_histograms(rollouts, 2.2, 5.0, 4, early_arrivals="drop")
    np.testing.assert_allclose(clip[0], [0.5, 0.25, 0.25, 0.0, 0.0])  # 1.0, 2.0 clipped
    np.testing.assert_allclose(drop[0], [0.0, 0.5, 0.5, 0.0, 0.0])  # 1.0, 2.0 left out
    np.testing.assert_allclose(drop[1], clip[1])  # nothing early at a_p = 2
    with pytest.raises(ValueError, match="early_arrivals"):
        metrics.wall_time_histograms(rollouts, 2.2, 5.0, 4, early_arrivals="keep")
    with pytest.raises(ValueError, match="t_min"):
        metrics.metrics_by_group(rollouts, group_keys=[], t_min="first")


def test_final_success_is_the_mean_over_each_runs_last_episodes():
    from sabp.study_tables import final_success

    # an axis only some runs have follows the log's columns, as in a concatenation
    logs = pd.DataFrame({"omega": 1.0, "seed": [0] * 5 + [1] * 10,
                         "episode": list(range(5)) * 3,
                         "success_rate": [0, 0, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1],
                         "noise_reading": [None] * 10 + ["paper"] * 5})
    got = final_success(logs, last=3)
    assert len(got) == 3  # seed 1 with and without the axis: two runs
    got = got.set_index(["seed", got["noise_reading"].fillna("-")])
    assert got.loc[(0, "-"), "success_last"] == 1.0
    assert got.loc[(1, "-"), "success_last"] == pytest.approx(1 / 3)
    assert got.loc[(1, "paper"), "success_last"] == 1.0
    assert (got["n_episodes"] == 5).all()


def test_a_comparison_shares_its_bin_edges_and_groups_alone_would_not():
    """Two rungs of Pe_sim of one seed (the noise-free group faster than the noisy one) are
    binned on one set of edges: the smallest mean over both groups' radii; another seed is a
    comparison of its own."""
    from sabp.metrics import comparison_metrics, metrics_by_group

    rng = np.random.default_rng(0)
    rows = []
    for seed, offset in ((0, 0.0), (1, 0.3)):
        for pe_sim, shift in ((math.inf, 0.0), (100.0, 0.5)):
            for a_p in (1.0, 2.0):
                t = 2.0 + offset + shift + 0.1 * a_p + 0.01 * rng.standard_normal(50)
                rows.append(pd.DataFrame({"seed": seed, "pe_sim": pe_sim, "a_p": a_p,
                                          "T_w": t, "Y_w": 0.0, "reached_wall": True,
                                          "reached_target": True}))
    rollouts = pd.concat(rows, ignore_index=True)
    groups = ["seed", "pe_sim"]
    common = comparison_metrics(rollouts, ["seed"], groups, t_min="auto", t_max=20.0, bins=201)
    edges = common.esm.groupby("seed")["t_min"].unique()
    assert [len(e) for e in edges] == [1, 1]  # one set of edges per comparison
    free = rollouts[(rollouts["seed"] == 0) & np.isinf(rollouts["pe_sim"])]
    assert edges[0][0] == pytest.approx(free[free["a_p"] == 1.0]["T_w"].mean())
    assert edges[1][0] == pytest.approx(edges[0][0] + 0.3, abs=0.01)
    # per group, the noisy rung would start at its own (later) mean
    alone = metrics_by_group(rollouts, group_keys=groups, t_min="auto", t_max=20.0, bins=201)
    assert alone.esm.groupby("seed")["t_min"].nunique().tolist() == [2, 2]
    # the summary is the same either way, with the quantiles of T_w
    pd.testing.assert_frame_equal(common.summary, alone.summary)
    assert {"T_w_q10", "T_w_q50", "T_w_q90"} <= set(common.summary.columns)
