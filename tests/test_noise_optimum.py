"""The noise-aware optimum (sabp/noise_optimum/) on a small rotating case: seconds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sabp.astar import AStarResolution, astar_search
from sabp.noise_optimum import (
    LEARNER,
    DPPolicy,
    HeadingSequencePolicy,
    NoiseOptimum,
    NoiseOptimumSettings,
    fit_error,
    psi_chain,
    rouwenhorst,
    simulate_training_mdp,
    solve,
    step_moments,
)
from sabp.params import PhysicsParams
from sabp.physics import TARGET, Integrator
from sabp.rollout import simulate
from tests.conftest import noise_optimum_table

OMEGA = 2 * math.pi  # a period of 1 = 20 decisions: the phase grid is exact


def small_rotating() -> PhysicsParams:
    """A 12 x 12 box, a barrier of lambda = 0.6 (r_orbit 2, sigma 2) rotating between S and G;
    a transit of about 16 decisions."""
    return PhysicsParams(start=(-5.0, 0.0), goal=(5.0, 0.0), wall_x=5.0, box_half_width=6.0,
                         r_orbit=2.0, sigma=2.0, cutoff_radius=4.0, U0=0.2, t_max=1.0)


def target_time(sol: NoiseOptimum, controller: str, pe: float, n: int, seed: int = 0):
    out, t_end = simulate_training_mdp(DPPolicy(sol, controller), sol.physics, sol.omega,
                                       sol.a_p, pe, n, np.random.default_rng(seed))
    return (out == TARGET).mean(), float(np.mean(t_end[out == TARGET]))


def test_noise_free_limit_equals_astar_within_its_tolerance():
    p = small_rotating()
    a_half = astar_search(p, OMEGA, 1.0, AStarResolution(spacing=0.5)).time
    a_ref = astar_search(p, OMEGA, 1.0, AStarResolution(spacing=0.25)).time
    # A*'s own tolerance: what halving its spacing moves it, at least its documented 0.5 %
    # (docs/physics.md, "A* baseline": <= 0.33 % per halving), plus one substep (the time
    # quantum of the integrator's events)
    tol = max(abs(a_half - a_ref), 0.005 * a_ref) + p.substep_dt
    sol = solve(p, OMEGA, math.inf, 1.0, NoiseOptimumSettings(spacing=0.5))
    success, t_sim = target_time(sol, "observe_psi", math.inf, 1)
    assert success == 1.0
    assert abs(t_sim - a_ref) <= tol, (t_sim, a_ref, tol)
    # the DP's own prediction (the interpolated grid) is close too
    assert sol.predictions["observe_psi_success"] == pytest.approx(1.0, abs=1e-9)
    assert abs(sol.predictions["observe_psi_time"] - a_ref) <= tol + 0.01 * a_ref
    # without noise the two controllers are one
    assert sol.predictions["qmdp_time"] == sol.predictions["observe_psi_time"]


def test_halving_the_spacing_moves_the_expected_time_little():
    p = small_rotating()
    times = {}
    for h in (0.5, 0.25):
        sol = solve(p, OMEGA, 100.0, 1.0, NoiseOptimumSettings(spacing=h))
        times[h] = sol.predictions["observe_psi_time"]
        assert sol.predictions["observe_psi_success"] > 0.99
    assert abs(times[0.25] - times[0.5]) / times[0.25] < 0.01, times


def test_noisy_controllers_in_the_simulation_stage():
    p = small_rotating()
    sol = solve(p, OMEGA, 100.0, 1.0, NoiseOptimumSettings(spacing=0.5))
    for controller in ("observe_psi", "qmdp"):
        table, paths = simulate(DPPolicy(sol, controller), p, OMEGA, 1.0, 100.0, 30,
                                np.random.default_rng(0), n_paths=2)
        assert table["reached_target"].mean() > 0.9
        assert paths is not None and set(paths["traj"]) == {0, 1}
    astar = astar_search(p, OMEGA, 1.0, AStarResolution(spacing=0.5))
    table, _ = simulate(HeadingSequencePolicy(astar.headings, p), p, OMEGA, 1.0, math.inf, 1,
                        np.random.default_rng(0))
    assert bool(table["reached_target"].iloc[0])
    # seeing psi cannot do worse than not seeing it (the DP's own values)
    assert sol.predictions["observe_psi_value"] >= sol.predictions["qmdp_value"] - 1e-9


def test_save_and_load(tmp_path):
    p = small_rotating()
    sol = solve(p, OMEGA, 100.0, 1.0, NoiseOptimumSettings(spacing=1.0, stored_decisions=8))
    path = sol.save(tmp_path / "solution.npz", {"stage": "noise_optimum"})
    back = NoiseOptimum.load(path)
    assert np.array_equal(back.values, sol.values)
    assert back.predictions == sol.predictions
    assert back.physics == p and back.settings == sol.settings
    # a decision beyond the stored ones: the stored one of the same phase
    k = 27
    expect = k - 20 * math.ceil((k - 8 + 1) / 20)
    assert np.array_equal(back.value_slice(k), back.values[expect])
    for f in dataclasses.fields(sol.chain):  # psi's moments within a step too
        if not isinstance(getattr(sol.chain, f.name), np.ndarray):
            assert getattr(back.chain, f.name) == getattr(sol.chain, f.name), f.name
    assert back.settings.within_step and back.chain.integral_std > 0


def test_a_file_of_code_version_1_loads_as_its_model(tmp_path):
    """A solution written before the step model existed has neither the setting nor psi's
    moments within a step: it is read back as within_step: false (its model)."""
    import json

    p = small_rotating()
    sol = solve(p, OMEGA, 100.0, 1.0, NoiseOptimumSettings(spacing=1.0, stored_decisions=2,
                                                           within_step=False))
    path = sol.save(tmp_path / "solution.npz")
    with np.load(path) as d:
        arrays = {k: d[k] for k in d.files}
    meta = json.loads(bytes(arrays["metadata_json"]).decode())
    for key in ("within_step", "lateral_points"):
        del meta["settings"][key]
    for key in [k for k in meta if k.startswith("psi_") and k not in (
            "psi_mean_factor", "psi_stationary_std", "psi_node_values")]:
        del meta[key]
    arrays["metadata_json"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    np.savez(tmp_path / "old.npz", **arrays)
    back = NoiseOptimum.load(tmp_path / "old.npz")
    assert not back.settings.within_step and back.chain.integral_std == 0.0
    assert back.chain.rho == pytest.approx(sol.chain.rho)
    assert DPPolicy(back, "qmdp").act(np.array([[-5.0, 0.0, 0.0, 0.0]])).shape == (1,)


def test_psi_chain_has_the_ou_moments():
    p = PhysicsParams(noise_reading="rescaled")  # alpha and 1 / Pe per our unit
    chain = psi_chain(p, 100.0, 1.0, NoiseOptimumSettings())
    law = chain.laws[-1]  # 20 time units from psi = 0: stationary
    var = law @ chain.nodes**2
    assert var == pytest.approx(1.0 / 100.0, rel=1e-6)
    rho = math.exp(-p.alpha * p.decision_dt)
    # conditional mean is exactly rho psi (so every lag's autocorrelation is rho^k)
    assert np.allclose(chain.transition @ chain.nodes, rho * chain.nodes)
    # from psi(0) = 0 the variance grows as the OU's
    k = 20
    assert chain.laws[k] @ chain.nodes**2 == pytest.approx(
        (1 - rho ** (2 * k)) / 100.0, rel=1e-9)
    assert np.allclose(rouwenhorst(5, 0.3).sum(axis=1), 1.0)
    # the noise reading changes the rates (decision 9): paper_rates, alpha v0, Pe / v0
    fast = psi_chain(dataclasses.replace(p, noise_reading="paper_rates"), 100.0, 1.0,
                     NoiseOptimumSettings())
    assert fast.alpha == pytest.approx(p.alpha * p.v0)
    assert fast.pe == pytest.approx(100.0 / p.v0)


def test_the_step_model_has_the_integrators_moments():
    """psi within a decision under paper_rates at Pe = 100 (alpha Delta t = 1.25: psi
    decorrelates inside the step): the end point's lateral scatter about the model's mean
    end point, its covariance with the next psi and the forward shortening, against a
    Monte-Carlo of the project's noisy integrator (no barrier) from psi_0 = one std."""
    p = PhysicsParams(U0=0.0, noise_reading="paper_rates", box_half_width=1e6)
    chain = psi_chain(p, 100.0, 1.0, NoiseOptimumSettings())
    assert chain.alpha * p.decision_dt == pytest.approx(1.25)
    n, psi0, theta = 200_000, chain.stationary_std, 0.3
    integ = Integrator(p, 0.0, 1.0, 100.0, stop_at_wall=False, stop_at_target=False)
    x, y, psi = np.zeros(n), np.zeros(n), np.full(n, psi0)
    integ.advance(x, y, psi, np.full(n, theta), np.ones(n, bool), 0.0,
                  integ.draw_normals(np.random.default_rng(0), n), np.zeros(n, np.int8),
                  np.zeros(n), np.zeros(n), np.zeros(n, bool))
    phi = theta + chain.mean_factor * psi0  # the model's heading: psi at its mean c psi_0
    forward = x * math.cos(phi) + y * math.sin(phi)
    lateral = -x * math.sin(phi) + y * math.cos(phi)
    lat_std = p.v0 * chain.integral_std
    # sampling errors (200,000 draws): 0.2 % of the std, 0.3 % of the covariance
    assert abs(lateral.mean()) < 0.01 * lat_std
    assert lateral.std() == pytest.approx(lat_std, rel=0.01)
    d_end = psi - chain.rho * psi0
    cov = p.v0 * chain.bridge_slope * chain.stationary_std**2 * (1 - chain.rho**2)
    assert np.mean(lateral * d_end) == pytest.approx(cov, rel=0.02)
    shortening = p.v0 * p.decision_dt - forward.mean()
    assert shortening == pytest.approx(float(chain.forward_shortening(p.v0, psi0)), rel=0.02)
    # the scatter is not small: 0.074 per decision, and half of it is correlated with psi_1
    assert 0.07 < lat_std < 0.08 and cov / (lat_std * chain.stationary_std) > 0.6
    # the chain's covariance weights carry that covariance exactly (the rows' variance is
    # sigma^2 (1 - rho^2) at every node)
    assert np.allclose(chain.covariance_weights(p.v0) @ chain.nodes, cov)
    # without the setting there is none of it (the model of code version 1)
    old = psi_chain(p, 100.0, 1.0, NoiseOptimumSettings(within_step=False))
    assert old.integral_std == 0.0 and old.bridge_slope == 0.0 and old.forward_var == 0.0


def ou_step_moments(alpha: float, variance: float, decision_dt: float) -> dict[str, float]:
    """Reference: the continuous OU's limits of ``step_moments`` (docs/noise_optimum.md): with
    x = alpha Delta t, u = e^{-x}: c = (1 - u) / x; Var(I | psi_0) = variance / alpha^2
    (2 x - 3 + 4 u - u^2); Cov(I, psi_1 | psi_0) = variance / alpha (1 - u)^2;
    Var(psi_1 | psi_0) = variance (1 - u^2); beta = tanh(x / 2) / alpha; the bridge's
    Var(I | psi_0, psi_1) = variance / alpha^2 (2 x - 4 tanh(x / 2))."""
    x = alpha * decision_dt
    u = math.exp(-x)
    return {"mean_factor": (1.0 - u) / x,
            "integral_var": variance / alpha**2 * (2 * x - 3 + 4 * u - u * u),
            "end_cov": variance / alpha * (1 - u) ** 2, "end_var": variance * (1 - u * u),
            "bridge_slope": math.tanh(x / 2) / alpha,
            "bridge_var": variance / alpha**2 * (2 * x - 4 * math.tanh(x / 2)),
            "forward_var": variance * (decision_dt + math.expm1(-2 * x) / (2 * alpha))}


def test_step_moments_tend_to_the_continuous_ous():
    """The integrator's exact moments (its 50 substeps) differ from the continuous OU's by
    a few %; with many substeps they tend to the closed forms of docs/noise_optimum.md."""
    for alpha, var in ((1.0, 0.01), (25.0, 0.01), (1.0, 0.25)):
        fine = step_moments(alpha, var, 0.05, 20_000)
        closed = ou_step_moments(alpha, var, 0.05)
        for name in ("mean_factor", "integral_var", "end_cov", "end_var", "forward_var",
                     "bridge_slope", "bridge_var"):
            assert getattr(fine, name) == pytest.approx(closed[name], rel=2e-3), name
        coarse = step_moments(alpha, var, 0.05, 50)
        assert coarse.integral_var == pytest.approx(closed["integral_var"], rel=0.04)


def test_the_noise_cost_matches_the_integrator_under_paper_rates():
    """A straight run without barrier (S to G, 10 apart) under paper_rates, where psi
    decorrelates within a decision: the time the noise costs the DP's controllers, as the
    DP predicts it and as the noisy integrator gives it in the training MDP (2,000
    trajectories), within 20 %. The model without psi's fluctuation within the step misses
    most of it. At Pe = 10 (psi's std 0.32 rad): at Pe = 100 the cost (0.0025) is of the
    order of the DP's own discretisation error at h = 0.5 (docs/noise_optimum.md)."""
    p = dataclasses.replace(small_rotating(), U0=0.0, noise_reading="paper_rates")
    free = solve(p, 0.0, math.inf, 1.0, NoiseOptimumSettings(spacing=0.5))
    t_free = free.predictions["observe_psi_time"]
    _, t_sim_free = target_time(free, "observe_psi", math.inf, 1)
    cost = {}
    for within in (True, False):
        sol = solve(p, 0.0, 10.0, 1.0, NoiseOptimumSettings(spacing=0.5, within_step=within))
        for controller in ("observe_psi", "qmdp"):
            success, t_sim = target_time(sol, controller, 10.0, 2000)
            assert success == 1.0 and sol.predictions[f"{controller}_success"] > 0.999
            cost[within, controller] = (sol.predictions[f"{controller}_time"] - t_free,
                                        t_sim - t_sim_free)
    for controller in ("observe_psi", "qmdp"):
        predicted, simulated = cost[True, controller]
        assert simulated > 0.015  # 4 % of the run
        assert predicted == pytest.approx(simulated, rel=0.2), (controller, cost)
        old, _ = cost[False, controller]
        assert old < 0.7 * simulated, (controller, cost)


def test_rescaled_at_large_pe_is_unchanged_by_the_step_model():
    """Under rescaled at Pe = 1e4 psi's fluctuation within a decision is tiny (lateral
    scatter 0.002 per decision): the predictions with and without it agree, the times
    within a quarter of a substep (the hit test's time quantum; measured: 0.1 substep)."""
    p = dataclasses.replace(small_rotating(), noise_reading="rescaled")
    new, old = (solve(p, OMEGA, 1e4, 1.0, NoiseOptimumSettings(spacing=0.5, within_step=w))
                for w in (True, False))
    assert p.v0 * new.chain.integral_std < 0.003
    for c in ("observe_psi", "qmdp"):
        assert new.predictions[f"{c}_success"] == pytest.approx(
            old.predictions[f"{c}_success"], abs=1e-6)
        assert new.predictions[f"{c}_time"] == pytest.approx(old.predictions[f"{c}_time"],
                                                            abs=0.25 * p.substep_dt)


def test_fit_of_the_integrator_is_close():
    p = small_rotating()
    err = fit_error(p, OMEGA, 1.0, NoiseOptimumSettings(spacing=1.0), samples=400)
    # a small fraction of a grid cell; the largest are steps across the cutoff circle
    assert err["median"] < 0.005 and err["p99"] < 0.1 and err["max"] < 0.25, err


def test_bad_input_is_rejected_naming_the_key():
    p = small_rotating()
    coarse = NoiseOptimumSettings(spacing=1.0, segment_hit_test=False)  # radius 0.5
    with pytest.raises(ValueError, match=r"noise_optimum\.spacing"):
        solve(p, OMEGA, math.inf, 1.0, coarse)
    with pytest.raises(ValueError, match=r"noise_optimum\.pe"):
        psi_chain(PhysicsParams(), 0.5, 1.0, NoiseOptimumSettings())
    with pytest.raises(ValueError, match=r"noise_optimum\.pe"):  # the paper reading: Pe / 25
        psi_chain(PhysicsParams(noise_reading="paper"), 10.0, 1.0, NoiseOptimumSettings())
    with pytest.raises(ValueError, match=r"noise_optimum\.psi_nodes"):
        NoiseOptimumSettings(psi_nodes=10)
    with pytest.raises(ValueError, match=r"noise_optimum\.lateral_points"):
        NoiseOptimumSettings(lateral_points=2)
    with pytest.raises(ValueError, match=r"noise_optimum\.spacing"):
        NoiseOptimumSettings(spacing=0)
    with pytest.raises(ValueError, match=r"unknown key\(s\) in noise_optimum"):
        NoiseOptimumSettings.from_dict({"spacing": 0.5, "pe": [100]})


def test_the_table_has_the_dp_and_the_learners_rows():
    table, optima, learners = noise_optimum_table(readings=("paper",), pes=(100.0,))
    assert list(table.columns[:3]) == ["omega", "noise_reading", "pe"]
    assert list(table["controller"]) == ["observe_psi", "qmdp", "astar_replay"] + [LEARNER] * 4
    assert list(table["pe_train"].iloc[3:]) == [math.inf, math.inf, 100.0, 100.0]
    assert list(table["seed"].iloc[3:]) == [0, 1, 0, 1]
    assert table["pe_train"].iloc[:3].isna().all() and table["dp_value"].iloc[3:].isna().all()
    # the statistics are sabp.metrics.summary_table's over the wall arrivals
    replay = optima[0][2][optima[0][2]["controller"] == "astar_replay"]
    row = table[table["controller"] == "astar_replay"].iloc[0]
    wall = replay[replay["reached_wall"]]
    assert row["T_w_mean"] == pytest.approx(wall["T_w"].mean())
    assert row["Y_w_std"] == pytest.approx(wall["Y_w"].std())
    assert row["success_rate"] == pytest.approx(replay["reached_target"].mean())
    assert row["wall_rate"] == pytest.approx(replay["reached_wall"].mean()) and row[
        "wall_rate"] < 1
    assert row["trajectories"] == len(replay) and np.isnan(row["dp_time"])
    learner = learners[3][2]  # pe_train 100, seed 1: the last row
    assert table.iloc[-1]["T_w_mean"] == pytest.approx(learner["T_w"].mean())
    assert table.iloc[0]["dp_time"] == 1.74 and table.iloc[1]["dp_success"] == 0.99


def test_a_learned_policy_runs_in_the_training_mdp():
    """simulate_training_mdp takes a network policy too (its actions sampled, as in the
    simulation stage: sabp.rollout.decide): a policy heading for G without a barrier
    reaches the disc at (distance - radius) / v0, within a decision."""
    from tests.conftest import constant_policy

    p = dataclasses.replace(small_rotating(), U0=0.0, t_max=2.0)
    policy = constant_policy(p, action=0)  # heading 0: from S straight to G
    assert policy.angles[0] == 0.0
    outcome, end = simulate_training_mdp(policy, p, OMEGA, 1.0, math.inf, 8,
                                         np.random.default_rng(0))
    assert (outcome == TARGET).all()
    arrival = (p.goal[0] - p.start[0] - p.target_radius(1.0)) / p.v0
    assert np.all(np.abs(end - arrival) <= p.decision_dt)
