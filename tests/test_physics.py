import math

import numpy as np
import pytest

from sabp.params import PhysicsParams
from sabp.physics import Integrator, barrier_center, force, potential
from sabp.rollout import simulate
from tests.conftest import constant_policy


def test_force_matches_finite_differences_of_potential(physics):
    rng = np.random.default_rng(1)
    x = rng.uniform(-20, 20, 200)
    y = rng.uniform(-20, 20, 200)
    t = 0.3
    h = 1e-5
    fx, fy = force(physics, math.pi, x, y, t)
    dudx = (potential(physics, math.pi, x + h, y, t) - potential(physics, math.pi, x - h, y, t))
    dudy = (potential(physics, math.pi, x, y + h, t) - potential(physics, math.pi, x, y - h, t))
    cx, cy = barrier_center(physics, math.pi, t)
    inside = np.hypot(x - cx, y - cy) < physics.cutoff_radius - 1e-3
    np.testing.assert_allclose(fx[inside], -dudx[inside] / (2 * h), rtol=1e-6, atol=1e-10)
    np.testing.assert_allclose(fy[inside], -dudy[inside] / (2 * h), rtol=1e-6, atol=1e-10)
    assert inside.sum() > 50


def test_cutoff_zeroes_potential_and_force(physics):
    cx, cy = barrier_center(physics, 0.0, 0.0)
    r = np.array([physics.cutoff_radius - 1e-6, physics.cutoff_radius + 1e-6])
    x, y = cx + r, np.full(2, cy)
    u = potential(physics, 0.0, x, y, 0.0)
    fx, fy = force(physics, 0.0, x, y, 0.0)
    assert u[0] > 0 and u[1] == 0
    assert fx[0] > 0 and fx[1] == 0 and fy[1] == 0


def test_barrier_peak_rotates_to_minus_x_at_half_period(physics):
    for omega in (math.pi / 2, math.pi, 4 * math.pi):
        cx, cy = barrier_center(physics, omega, math.pi / omega)
        assert cx == pytest.approx(-physics.r_orbit)
        assert cy == pytest.approx(0.0, abs=1e-12)
    # counter-clockwise: a quarter period later the peak is on +y
    cx, cy = barrier_center(physics, math.pi, 0.5)
    assert cy == pytest.approx(physics.r_orbit)


def test_barrier_strength_of_default_calibration():
    p = PhysicsParams()
    assert p.barrier_strength == pytest.approx(0.0607 / 0.1, rel=1e-3)


def _psi_after(physics, pe, steps, n, seed=0):
    integ = Integrator(physics, 0.0, 1.0, pe, stop_at_wall=False, stop_at_target=False)
    rng = np.random.default_rng(seed)
    x = np.zeros(n)
    y = np.zeros(n)
    psi = np.zeros(n)
    theta = np.zeros(n)
    act = np.ones(n, bool)
    for k in range(steps):
        x[:] = 0.0  # keep the particles inside the box: only psi matters here
        y[:] = 0.0
        integ.advance(x, y, psi, theta, act, k * physics.decision_dt, integ.draw_normals(rng, n),
                      np.zeros(n, np.int8), np.zeros(n), np.zeros(n), np.zeros(n, bool))
    return psi


def test_reset_noise_variance_after_one_decision():
    p = PhysicsParams(U0=0.0, heading_noise="reset", noise_reading="rescaled")
    pe = 10.0
    n = 40000
    psi = _psi_after(p, pe, steps=3, n=n)
    expected = (1 - math.exp(-2 * p.alpha * p.decision_dt)) / (p.alpha * pe)
    # var estimate has relative standard error sqrt(2/n) = 0.7 %
    assert psi.var() == pytest.approx(expected, rel=5 * math.sqrt(2 / n))
    assert abs(psi.mean()) < 5 * math.sqrt(expected / n)


def test_persistent_noise_reaches_stationary_variance():
    p = PhysicsParams(U0=0.0, heading_noise="persistent", alpha=4.0)
    pe = 20.0
    n = 20000
    steps = 40  # 2 time units = 8 relaxation times of psi
    psi = _psi_after(p, pe, steps=steps, n=n)
    t = steps * p.decision_dt
    expected = (1 - math.exp(-2 * p.alpha * t)) / (p.alpha * pe)
    assert expected == pytest.approx(1 / (p.alpha * pe), rel=1e-6)
    assert psi.var() == pytest.approx(expected, rel=5 * math.sqrt(2 / n))


def test_noise_free_draws_no_random_numbers(physics):
    integ = Integrator(physics, math.pi, 1.0, math.inf, stop_at_wall=True, stop_at_target=False)
    rng = np.random.default_rng(0)
    before = rng.bit_generator.state
    assert integ.draw_normals(rng, 10).size == 0
    assert rng.bit_generator.state == before


def test_stokes_noise_scaling_grows_as_cube_of_radius():
    p = PhysicsParams(noise_scaling="stokes")
    assert p.effective_pe(100.0, 2.0) == pytest.approx(800.0)
    assert PhysicsParams().effective_pe(100.0, 2.0) == 100.0


@pytest.mark.parametrize("a_p", [0.5, 1.0, 3.0])
def test_free_flight_times_to_target_and_wall(a_p):
    p = PhysicsParams(U0=0.0)
    policy = constant_policy(p, action=0)
    table, _ = simulate(policy, p, math.pi, a_p, math.inf, 3, np.random.default_rng(0),
                        greedy=True)
    # wall crossing interpolated inside the substep: exact
    np.testing.assert_allclose(table["T_w"], 50.0 / p.v0, rtol=1e-12)
    np.testing.assert_allclose(table["Y_w"], 0.0, atol=1e-12)
    assert table["reached_target"].all() and (table["outcome"] == "wall").all()
    # the target disc (radius a_p/2) is entered on the first substep at or past its edge
    from sabp.mdp import training_integrator
    from sabp.training import run_episode

    ep = run_episode(policy, training_integrator(p, math.pi, math.inf, a_p), 2,
                     np.random.default_rng(0), greedy=True)
    t_target = (50.0 - a_p / 2) / p.v0
    assert np.all(ep.end_time >= t_target - 1e-12)
    assert np.all(ep.end_time < t_target + p.substep_dt + 1e-12)


@pytest.mark.parametrize("shape, cutoff", [("gaussian", 20.0),  # polynomial exp
                                           ("gaussian", 45.0),  # libm's exp
                                           ("lorentzian", 20.0)])
def test_one_kernel_substep_is_dt_times_v0_e_plus_force_over_gamma(shape, cutoff):
    """The kernel's barrier is physics.force: x' = x + dt (v0 e + F / gamma_T) (one substep),
    inside the disc, at its edge and outside it, for each shape."""
    p = PhysicsParams(cutoff_radius=cutoff, substeps=1, decision_dt=1e-3, barrier_shape=shape)
    assert p.barrier.kernel_constants()[2] == (cutoff == 20.0)
    omega, a_p, theta = math.pi, 0.7, 0.3
    integ = Integrator(p, omega, a_p, math.inf, stop_at_wall=False, stop_at_target=False)
    cx, cy = p.r_orbit, 0.0  # the peak at t = 0
    r = np.array([0.0, 3.0, 10.0, 19.9, cutoff - 1e-9, cutoff, cutoff + 1e-9, 22.0])
    x0 = cx + r * math.cos(2.0)  # all inside the box (|x|, |y| <= 26)
    y0 = cy + r * math.sin(2.0)
    x, y = x0.copy(), y0.copy()
    n = r.shape[0]
    integ.advance(x, y, np.zeros(n), np.full(n, theta), np.ones(n, bool), 0.0,
                  integ.draw_normals(None, n), np.zeros(n, np.int8), np.zeros(n), np.zeros(n),
                  np.zeros(n, bool))
    fx, fy = force(p, omega, x0, y0, 0.0)
    gamma = p.friction_ratio * a_p / p.v0  # F / gamma in units of v0: kappa / a_p (x - x_c) ...
    dt = p.substep_dt
    np.testing.assert_allclose(x, x0 + dt * (p.v0 * math.cos(theta) + fx / gamma), rtol=0,
                               atol=1e-13)
    np.testing.assert_allclose(y, y0 + dt * (p.v0 * math.sin(theta) + fy / gamma), rtol=0,
                               atol=1e-13)
    mag = np.hypot(fx, fy)
    assert (mag[r > cutoff] == 0).all() and (mag[(r > 0) & (r < cutoff)] > 0).all()


def test_barrier_strength_and_astar_bound_use_the_kernel_gaussian():
    from sabp.astar import max_drift

    p = PhysicsParams()
    assert p.barrier_strength == pytest.approx(
        p.drift_coefficient * math.exp(-0.5) / p.sigma / p.v0, rel=1e-14)
    assert max_drift(p, 1.0) == pytest.approx(p.barrier_strength * p.v0, rel=1e-14)
    short = PhysicsParams(cutoff_radius=5.0)  # the drift peaks at the cutoff, r = 5 < sigma
    assert max_drift(short, 2.0) == pytest.approx(
        short.drift_coefficient / 2.0 * 5.0 / 100.0 * math.exp(-25.0 / 200.0), rel=1e-14)
    # lambda is the same bound (it was 0 here, the peak r = sigma lying outside the cutoff)
    assert short.barrier_strength == pytest.approx(max_drift(short, 1.0) / short.v0, rel=1e-15)


@pytest.mark.parametrize("reading, var_at_pe_100, alpha", [
    ("rescaled", 1 / 100, 1.0),          # D_R = 1 / Pe per our time unit
    ("paper", 25 / 100, 1.0),            # D_R = v0 / Pe: Pe per the paper's unit d / v0
    ("paper_rates", 25 / 100 / 25, 25.0),  # alpha converted too: var = D_R / alpha
])
def test_each_noise_reading_gives_its_stationary_variance(reading, var_at_pe_100, alpha):
    """docs/physics.md, decision 9: the integrator's psi reaches D_R / alpha of the reading
    (v0 = 25), the Pe label staying the paper's number."""
    p = PhysicsParams(U0=0.0, noise_reading=reading)
    assert p.heading_noise_rates(100.0, 1.0) == pytest.approx(
        (alpha, 1 / (var_at_pe_100 * alpha)))
    n = 20000
    psi = _psi_after(p, 100.0, steps=100, n=n)  # 5 time units: 5 relaxation times at alpha 1
    assert psi.var() == pytest.approx(var_at_pe_100, rel=5 * math.sqrt(2 / n) + 0.01)


def test_the_rescaled_reading_keeps_the_integrators_constants_bit_for_bit():
    """Runs of the rescaled reading (the default before paper_rates) keep their bytes: the
    same alpha and noise amplitude, to the last bit, as the formula before the readings
    existed; and no noise at Pe = inf under any reading."""
    p = PhysicsParams(noise_reading="rescaled")
    integ = Integrator(p, math.pi, 1.0, 100.0, stop_at_wall=True, stop_at_target=False)
    dt = p.substep_dt
    assert integ.alpha == p.alpha
    assert integ.noise_std_exact == math.sqrt((1.0 - math.exp(-2.0 * p.alpha * dt))
                                              / (p.alpha * 100.0))
    for reading in ("paper", "paper_rates"):
        free = Integrator(PhysicsParams(noise_reading=reading), math.pi, 1.0, math.inf,
                          stop_at_wall=True, stop_at_target=False)
        assert not free.noisy and free.noise_std_exact == 0.0
