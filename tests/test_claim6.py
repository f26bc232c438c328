"""Claim 6 against the DP (docs/noise_optimum.md, "Claim 6"): the noise_optimum.claim6 key,
its comparisons, its checks before any job and results/tables/claim6_dp.csv on common bins,
on the small rotating case of tests/test_noise_optimum.py: seconds."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.metrics import auto_t_min, metrics_by_group, summary_table
from sabp.noise_optimum import (
    CLAIM6_COLUMNS,
    LEARNER,
    DPPolicy,
    NoiseOptimumSettings,
    claim6_ladder,
    claim6_table,
    solve,
)
from sabp.rollout import simulate
from tests.conftest import _rollouts
from tests.test_noise_optimum import OMEGA, small_rotating
from tests.test_workflow_grid import _schema_validate, _tiny_with

RADII = (0.5, 1.0, 1.5)
T_MAX, BINS = 1.0, 20  # the small case's episode


@pytest.fixture(scope="module")
def solutions():
    p = small_rotating()
    settings = NoiseOptimumSettings(spacing=0.5)
    return p, {pe: solve(p, OMEGA, pe, 1.0, settings) for pe in (math.inf, 100.0)}


def _dp_rollouts(p, sol, controller, pe_sim=100.0, n=40):
    parts = []
    for i, a_p in enumerate(RADII):
        table, _ = simulate(DPPolicy(sol, controller), p, OMEGA, a_p, pe_sim, n,
                            np.random.default_rng(i))
        parts.append(table.assign(controller=controller, pe_design=sol.pe, seed=math.nan,
                                  a_p=a_p))
    return parts


def _learner_rollouts(rng, t_mean, pe_trains=(math.inf, 100.0), seeds=(0, 1, 2), n=40):
    return [_rollouts(rng, n, t_mean + 0.05 * a_p + 0.01 * seed, 0.1, 0.8)
            .assign(controller=LEARNER, pe_design=pt, seed=float(seed), a_p=a_p)
            for pt in pe_trains for seed in seeds for a_p in RADII]


def test_qmdp_at_pe_inf_does_not_read_psi(solutions):
    """At Pe_design = inf QMDP is the noise-free DP's policy of (x, y, t): simulated with
    noise it ignores the particle's psi, which observe_psi would compensate."""
    p, sols = solutions
    sol = sols[math.inf]
    states = np.array([[-4.0, 0.5, 0.1, 0.0], [-4.0, 0.5, 0.1, 0.4], [-4.0, 0.5, 0.1, -0.4]])
    qmdp = DPPolicy(sol, "qmdp").act(states)
    assert (qmdp == qmdp[0]).all()
    assert len(set(DPPolicy(sol, "observe_psi").act(states))) > 1


def test_the_table_has_every_rung_on_common_bins(solutions):
    """The DP rungs (qmdp at inf and 100, observe_psi at 100) and the learners' ladder of
    one reading share one T_min: the auto rule over all their rows together, which is not
    each row's own; each row's mean ESM is the ESM over the radii on those bins."""
    p, sols = solutions
    rng = np.random.default_rng(3)
    parts = (_dp_rollouts(p, sols[math.inf], "qmdp") + _dp_rollouts(p, sols[100.0], "qmdp")
             + _dp_rollouts(p, sols[100.0], "observe_psi") + _learner_rollouts(rng, 0.6))
    rollouts = pd.concat(parts, ignore_index=True)
    # a second reading whose learners arrive later: its own T_min
    later = pd.concat(_dp_rollouts(p, sols[100.0], "qmdp") + _learner_rollouts(rng, 0.75),
                      ignore_index=True)
    keys = [{"omega": 2.0, "noise_reading": r, "pe_sim": 100.0} for r in ("paper_rates", "paper")]
    table = claim6_table(list(zip(keys, (rollouts, later), strict=True)), T_MAX, BINS,
                         a_p_train=1.0)
    assert list(table.columns) == ["omega", "noise_reading", "pe_sim", *CLAIM6_COLUMNS]
    first = table[table["noise_reading"] == "paper_rates"]
    assert list(first["controller"]) == ["qmdp", "qmdp", "observe_psi"] + [LEARNER] * 6
    assert list(first["pe_design"].iloc[:3]) == [math.inf, 100.0, 100.0]
    assert list(first["pe_design"].iloc[3:]) == [math.inf] * 3 + [100.0] * 3
    assert first["seed"].iloc[:3].isna().all()
    assert list(first["seed"].iloc[3:]) == [0.0, 1.0, 2.0] * 2
    assert (first["n_radii"] == len(RADII)).all() and (first["trajectories"] == 40).all()
    # common bins: one t_min per comparison, the auto rule over all its groups together
    by = ["controller", "pe_design", "seed"]
    frame = rollouts.assign(seed=rollouts["seed"].fillna(-1))
    summary = summary_table(frame, by=[*by, "a_p"])
    t_min = auto_t_min(summary, T_MAX)
    assert first["t_min"].nunique() == 1 and first["t_min"].iloc[0] == pytest.approx(t_min)
    own = [auto_t_min(g, T_MAX) for _, g in summary.groupby(by)]
    assert max(own) > t_min + 0.05  # the per-group rule would have moved the edges
    second = table[table["noise_reading"] == "paper"]
    assert second["t_min"].nunique() == 1 and second["t_min"].iloc[0] != t_min
    # a row's mean ESM: sabp.metrics on those edges
    qmdp = frame[(frame["controller"] == "qmdp") & (frame["pe_design"] == 100.0)]
    esm = metrics_by_group(qmdp, by, t_min=t_min, t_max=T_MAX, bins=BINS).esm
    assert first["esm_mean"].iloc[1] == pytest.approx(esm["esm"].mean())
    # the training radius' figures: the rollout at a_p = 1
    at_one = qmdp[qmdp["a_p"] == 1.0]
    row = first.iloc[1]
    assert row["a_p_train"] == 1.0
    assert row["success_rate"] == pytest.approx(at_one["reached_target"].mean())
    assert row["T_w_mean"] == pytest.approx(at_one["T_w"].mean(), nan_ok=True)
    assert row["T_w_std"] == pytest.approx(at_one["T_w"].std(), nan_ok=True)
    # the ladder: the learners' mean over seeds with a t-interval, one row per DP rung
    ladder = claim6_ladder(table)
    lr = ladder[(ladder["noise_reading"] == "paper_rates") & (ladder["controller"] == LEARNER)]
    assert list(lr["n_seeds"]) == [3, 3]
    seeds = first[(first["controller"] == LEARNER) & (first["pe_design"] == 100.0)]["esm_mean"]
    half = 4.302653 * seeds.std() / math.sqrt(3)  # t(0.975, 2)
    got = lr[lr["pe_design"] == 100.0].iloc[0]
    assert got["esm"] == pytest.approx(seeds.mean())
    assert (got["esm_lo"], got["esm_hi"]) == pytest.approx((seeds.mean() - half,
                                                            seeds.mean() + half), rel=1e-5)
    dp = ladder[ladder["controller"] != LEARNER]
    assert (dp["n_seeds"] == 1).all() and dp["esm_lo"].isna().all()


def test_the_figure_draws_each_reading(tmp_path, solutions):
    from sabp.plots import draw_claim6_dp, has_no_data

    rng = np.random.default_rng(5)
    rows = []
    for reading in ("paper_rates", "paper"):
        for c, pe in (("qmdp", math.inf), ("qmdp", 100.0), ("observe_psi", 100.0)):
            rows.append({"omega": 1.0, "noise_reading": reading, "pe_sim": 100.0,
                         "controller": c, "pe_design": pe, "seed": math.nan,
                         "esm_mean": rng.random(), "t_min": 1.7})
        for pe in (math.inf, 1e4, 100.0):
            for seed in (0, 1, 2):
                rows.append({"omega": 1.0, "noise_reading": reading, "pe_sim": 100.0,
                             "controller": LEARNER, "pe_design": pe, "seed": float(seed),
                             "esm_mean": rng.random(), "t_min": 1.7})
    table = pd.DataFrame(rows).reindex(columns=["omega", "noise_reading", "pe_sim",
                                                *CLAIM6_COLUMNS])
    fig = draw_claim6_dp(table)
    assert len(fig.axes) == 2 and not any(has_no_data(ax) for ax in fig.axes)
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["∞", "$10^{4}$", "100"]
    assert has_no_data(draw_claim6_dp(pd.DataFrame()).axes[0])


# --------------------------------------------------------------------------------------------
# the config key: comparisons, and bad values rejected before any job, naming the key
# --------------------------------------------------------------------------------------------
def _claim6_config(**claim6):
    spec = {"omega": [1], "pe_train": ["inf", 100], "pe_sim": [100], "a_p": [1, 2],
            "seeds": [0, 1], "dense": {"pe_train": [500], "a_p": [1]},
            "cells": [{}, {"noise_reading": "paper"}, {"noise_reading": "rescaled"}]}
    section = {"pe_design": ["inf", 1000, 100], "noise_readings": ["paper", "rescaled"],
               **claim6}
    return {"studies": {"noisy_training": spec},
            "noise_optimum": {"pe": [100], "claim6": section}}


def test_the_comparisons_of_a_config():
    comps = wg.claim6_comparisons(_claim6_config())
    assert [c.noise_reading for c in comps] == ["paper", "rescaled"]
    for comp in comps:
        assert comp.radii == (1.0, 2.0) and comp.pe_sim == 100.0
        assert [(k.controller, k.case.pe) for k in comp.rungs] == [
            ("qmdp", math.inf), ("qmdp", 1000.0), ("qmdp", 100.0), ("observe_psi", 100.0)]
        # every run of the main grid at both radii; not the dense grid's one-radius runs
        runs = {k.group.run for k in comp.learners}
        assert sorted((r.pe_train, r.seed) for r in runs) == [
            (100.0, 0), (100.0, 1), (math.inf, 0), (math.inf, 1)]
        assert len(comp.learners) == 8
        # the runs that name the reading, not the default-reading runs of the same physics
        assert all(dict(r.axes).get("noise_reading") == comp.noise_reading for r in runs)
    rung = comps[0].rungs[1]
    assert wg.claim6_file(rung, 1.0) == (
        "results/noise_optimum/omega=1/noise_reading=paper/pe=1000/claim6/pe_sim=100/"
        "controller=qmdp/a_p=1/rollout.parquet")
    wc = {"noise_optimum": "omega=1/noise_reading=paper/pe=1000", "pe_sim": "100",
          "controller": "qmdp"}
    assert wg.claim6_from_wildcards(wc) == rung
    assert rung.keys == {"omega": 1.0, "noise_reading": "paper", "pe": 1000.0,
                         "controller": "qmdp", "pe_sim": 100.0}
    # nothing without the section
    cfg = _claim6_config()
    del cfg["noise_optimum"]["claim6"]
    assert wg.claim6_comparisons(cfg) == []


def _tiny_claim6(**claim6):
    section = {"pe_design": ["inf", 1000, 100], "noise_readings": ["paper_rates"], **claim6}
    return _tiny_with(noise_optimum={"pe": [100], "spacing": 2.0, "psi_nodes": 3,
                                     "claim6": section})


def test_a_good_section_passes_and_gets_its_defaults():
    cfg = _tiny_claim6()
    sabp_config.check_config(cfg, _schema_validate)
    assert cfg["noise_optimum"]["claim6"] == {
        "pe_design": ["inf", 1000, 100], "noise_readings": ["paper_rates"], "observe_psi": [100],
        "pe_sim": 100, "trajectories": 1000}


@pytest.mark.parametrize("changes,message", [
    ({"pe_sim": 1000}, r"noise_optimum.claim6.pe_sim \(1000\) is not a pe_sim of "
                       r"studies.noisy_training"),
    ({"noise_readings": ["paper"]}, r"noise_optimum.claim6.noise_readings \['paper'\] are not "
                                    r"noise readings of the runs"),
    ({"observe_psi": ["inf"]}, r"noise_optimum.claim6.observe_psi: inf is no psi-aware"),
    ({"pe_design": [100, 0.5]}, r"noise_optimum.claim6.pe_design = 0.5 under noise_reading "
                              r"paper_rates: .*cannot resolve"),
])
def test_check_config_rejects_a_bad_section_naming_the_key(changes, message):
    with pytest.raises(wg.ConfigError, match=message):
        sabp_config.check_config(_tiny_claim6(**changes), _schema_validate)


def test_check_config_rejects_the_section_without_the_study():
    cfg = _tiny_claim6()
    del cfg["studies"]["noisy_training"]
    with pytest.raises(wg.ConfigError, match="noise_optimum.claim6: needs the study "
                                             "noisy_training"):
        sabp_config.check_config(cfg, _schema_validate)


@pytest.mark.parametrize("changes", [
    {"trajectories": 0}, {"trajectories": 10.5}, {"pe_design": []}, {"pe_design": [100, 100]},
    {"pe_design": [-1]}, {"pe_design": [math.nan]}, {"noise_readings": ["papr"]},
    {"noise_readings": []}, {"pe_sim": 0}, {"bins": 3},
])
def test_the_schema_rejects_bad_values(changes):
    with pytest.raises(wg.ConfigError):
        sabp_config.check_config(_tiny_claim6(**changes), _schema_validate)


def test_the_workflow_plans_the_claim6_jobs_and_rejects_a_bad_key(tmp_path):
    """A dry run of config/tiny.yaml with the section: the DP of each Pe, each rung's
    rollouts over the radii, the table and its figure; a bad value stops it before any job,
    naming the key. (Dry runs only: seconds.)"""
    from tests.conftest import copy_workflow
    from tests.test_workflow import planned, snakemake, tiny_with, write_config

    work = copy_workflow(tmp_path / "wf")
    claim6 = {"pe_design": ["inf", 100], "observe_psi": [100], "trajectories": 5,
              "noise_readings": ["paper_rates"]}
    cfg = tiny_with(lambda c: c.update(noise_optimum={
        "pe": [100], "trajectories": 5, "spacing": 2.0, "psi_nodes": 3, "claim6": claim6}))
    jobs = planned(work, write_config(work, cfg))
    cases = {pe: f"omega=1/noise_reading=paper_rates/pe={pe}" for pe in ("inf", "100")}
    assert {j for j in jobs if j.startswith("noise_optimum[")} == {
        f"noise_optimum[noise_optimum={c}]" for c in cases.values()}
    assert {j for j in jobs if j.startswith("noise_optimum_claim6_rollouts")} == {
        f"noise_optimum_claim6_rollouts[noise_optimum={cases[pe]}, pe_sim=100, controller={c}]"
        for c, pe in (("qmdp", "inf"), ("qmdp", "100"), ("observe_psi", "100"))}
    assert {"noise_optimum_claim6_table[]", "plot_claim6_dp[]"} <= jobs
    without = planned(work, write_config(work, tiny_with(lambda c: c.update(noise_optimum={
        "pe": [100], "trajectories": 5, "spacing": 2.0, "psi_nodes": 3})), "plain.yaml"))
    assert not {j for j in without if "claim6" in j}
    claim6["pe_sim"] = 1000
    proc = snakemake(work, "-n", "--configfile", write_config(work, cfg, "bad.yaml"),
                     check=False)
    assert proc.returncode != 0
    assert "noise_optimum.claim6.pe_sim (1000) is not a pe_sim" in proc.stdout + proc.stderr


def test_the_shipped_config_has_the_documented_comparisons():
    from tests.test_workflow_grid import load

    cfg = load("noise-optimum.yaml")
    sabp_config.check_config(cfg, _schema_validate)
    comps = wg.claim6_comparisons(cfg)
    assert [c.noise_reading for c in comps] == ["paper_rates", "paper"]
    for comp in comps:
        assert len(comp.radii) == 50 and comp.pe_sim == 100.0
        assert [(k.controller, k.case.pe) for k in comp.rungs] == [
            ("qmdp", math.inf), ("qmdp", 1e4), ("qmdp", 1e3), ("qmdp", 100.0),
            ("observe_psi", 100.0)]
        assert len({k.group for k in comp.learners}) == 12  # 4 Pe_train x 3 seeds
        assert len(comp.learners) == 12 * 50
    assert cfg["noise_optimum"]["claim6"]["trajectories"] == 1000
