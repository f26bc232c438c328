"""The barrier module (sabp/barrier.py): each shape's formulas, its peak-force radius, lambda and
A*'s drift bound, the physics field that selects it, and its schema entry."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sabp.astar import max_drift
from sabp.barrier import BARRIER_SHAPES, DEFAULT_BARRIER_SHAPE, Barrier
from sabp.config import config_schema
from sabp.params import PhysicsParams, TrainingParams
from sabp.physics import Integrator
from sabp.run import run_fingerprint

SIGMA = 10.0
REPO = Path(__file__).resolve().parents[1]


def closed_form(shape: str, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, h = -du/dz) of docs/physics.md, "Barrier shapes", written independently of the
    module (numpy's exp, not the kernel's polynomial)."""
    if shape == "gaussian":
        return np.exp(-z), np.exp(-z)
    assert shape == "lorentzian"
    return 1.0 / (1.0 + z), 1.0 / (1.0 + z) ** 2


def test_the_shapes_are_the_schemas_choices():
    schema = config_schema(REPO / "config" / "schema.yaml")
    entry = schema["properties"]["physics"]["properties"]["barrier_shape"]
    assert tuple(entry["enum"]) == BARRIER_SHAPES
    assert DEFAULT_BARRIER_SHAPE == "gaussian" == PhysicsParams().barrier_shape


@pytest.mark.parametrize("shape", BARRIER_SHAPES)
@pytest.mark.parametrize("cutoff", [20.0, 45.0])  # 45: the Gaussian's libm branch
def test_potential_and_force_factor_are_the_closed_forms(shape, cutoff):
    b = Barrier(shape, U0=1.7, sigma=SIGMA, cutoff_radius=cutoff)
    r = np.concatenate([np.linspace(0.0, 50.0, 2001), [cutoff, np.nextafter(cutoff, 99.0)]])
    r2 = r * r
    u, h = closed_form(shape, r2 / (2 * SIGMA**2))
    inside = r2 <= cutoff**2
    np.testing.assert_allclose(b.potential(r2), np.where(inside, 1.7 * u, 0.0), rtol=1e-14,
                               atol=0)
    np.testing.assert_allclose(b.force_factor(r2), np.where(inside, 1.7 / SIGMA**2 * h, 0.0),
                               rtol=1e-14, atol=0)
    assert b.potential(r2).shape == r2.shape
    assert b.force_factor(r2.reshape(-1, 1)).shape == (r2.size, 1)


@pytest.mark.parametrize("shape", BARRIER_SHAPES)
def test_force_is_minus_the_gradient_of_the_potential(shape):
    b = Barrier(shape, U0=1.0, sigma=SIGMA, cutoff_radius=20.0)
    r = np.linspace(0.5, 19.5, 200)
    step = 1e-5
    dudr = (b.potential((r + step) ** 2) - b.potential((r - step) ** 2)) / (2 * step)
    np.testing.assert_allclose(r * b.force_factor(r * r), -dudr, rtol=1e-7, atol=1e-12)


@pytest.mark.parametrize("shape, expected", [("gaussian", SIGMA),
                                             ("lorentzian", SIGMA * math.sqrt(2.0 / 3.0))])
def test_the_peak_force_radius_is_the_argmax_of_the_force(shape, expected):
    b = Barrier(shape, U0=1.0, sigma=SIGMA, cutoff_radius=10 * SIGMA)
    assert b.peak_force_radius == pytest.approx(expected, rel=1e-15)
    r = np.linspace(0.0, 5 * SIGMA, 500_001)
    force = r * b.force_factor(r * r)
    assert abs(r[np.argmax(force)] - b.peak_force_radius) <= r[1] - r[0]
    # the force rises up to it and falls beyond (the largest force within any cutoff is at
    # min(peak, cutoff)): ``largest_force_radius`` relies on it
    coarse = np.linspace(0.0, 5 * SIGMA, 5001)
    coarse = coarse[np.abs(coarse - b.peak_force_radius) > 0.01]  # rounding decides at the top
    f = coarse * b.force_factor(coarse**2)
    below = coarse < b.peak_force_radius
    assert (np.diff(f[below]) > 0).all() and (np.diff(f[~below]) < 0).all()


def drift_through_the_kernel(p: PhysicsParams, a_p: float, r: np.ndarray) -> np.ndarray:
    """|drift| the integrator applies at distance r from the peak, from several directions:
    one substep's displacement minus the self-propulsion's (heading +x), over the substep."""
    one = PhysicsParams(**{**p.to_dict(), "substeps": 1, "decision_dt": 1e-3})
    integ = Integrator(one, 0.0, a_p, math.inf, stop_at_wall=False, stop_at_target=False)
    angle = np.linspace(0.0, 2 * np.pi, 7)[:, None]
    x0 = (p.r_orbit + r * np.cos(angle)).ravel()
    y0 = (r * np.sin(angle)).ravel()
    x, y = x0.copy(), y0.copy()
    n = x.size
    integ.advance(x, y, np.zeros(n), np.zeros(n), np.ones(n, bool), 0.0,
                  integ.draw_normals(None, n), np.zeros(n, np.int8), np.zeros(n), np.zeros(n),
                  np.zeros(n, bool))
    return np.hypot((x - x0) / integ.dt - p.v0, (y - y0) / integ.dt)


@pytest.mark.parametrize("shape", BARRIER_SHAPES)
@pytest.mark.parametrize("cutoff", [20.0, 7.0, 3.0])  # 7, 3: inside both peak-force radii
@pytest.mark.parametrize("a_p", [1.0, 0.4])
def test_astar_bound_is_the_largest_drift_within_the_cutoff(shape, cutoff, a_p):
    """A*'s heuristic is admissible only if no drift exceeds its bound; the bound is also the
    largest drift (not a loose one), over a fine radial grid inside the cutoff disc, both
    through the closed form and through the integrator itself."""
    p = PhysicsParams(barrier_shape=shape, cutoff_radius=cutoff, box_half_width=40.0)
    bound = max_drift(p, a_p)
    r = np.linspace(0.0, cutoff, 200_001)
    _, h = closed_form(shape, r * r / (2 * SIGMA**2))
    drift = p.drift_coefficient / a_p * r / SIGMA**2 * h
    assert drift.max() <= bound * (1 + 1e-13)
    assert drift.max() >= bound * (1 - 1e-9)
    # at the cutoff when it lies inside the peak-force radius, else at that radius
    assert p.barrier.largest_force_radius == min(cutoff, p.barrier.peak_force_radius)
    kernel = drift_through_the_kernel(p, a_p, np.linspace(0.0, cutoff, 2001))
    assert kernel.max() <= bound * (1 + 1e-9)
    assert kernel.max() >= bound * (1 - 1e-6)
    # lambda is the same bound on a unit particle, over v0
    assert p.barrier_strength == max_drift(p, 1.0) / p.v0 > 0


def test_lambda_of_each_shape_at_the_default_friction_ratio():
    p = PhysicsParams()
    assert p.barrier_strength == pytest.approx(math.exp(-0.5) / (p.friction_ratio * SIGMA),
                                               rel=1e-14)
    lor = PhysicsParams(barrier_shape="lorentzian")
    # |F| max = U0 / sigma sqrt(2/3) (3/4)^2 = 0.459 U0 / sigma
    assert lor.barrier_strength == pytest.approx(
        math.sqrt(2.0 / 3.0) * 9.0 / 16.0 / (lor.friction_ratio * SIGMA), rel=1e-14)
    assert PhysicsParams(U0=0.0, barrier_shape="lorentzian").barrier_strength == 0.0


def test_a_bad_shape_is_rejected_naming_the_key():
    with pytest.raises(ValueError, match=r"physics\.barrier_shape must be one of .*'disc'"):
        PhysicsParams(barrier_shape="disc")
    with pytest.raises(ValueError, match=r"physics\.barrier_shape must be a string"):
        PhysicsParams.from_dict({"barrier_shape": 1})
    with pytest.raises(ValueError, match="barrier shape must be one of"):
        Barrier("Gaussian")


def test_the_default_shape_leaves_records_and_fingerprints_as_they_were():
    """The field is left out of to_dict() at its default: the physics of every provenance
    record and the training fingerprint of an existing config stay byte for byte (the value
    below is the fingerprint of the default run before barrier_shape existed, main 27db199,
    whose default noise reading was rescaled)."""
    p = PhysicsParams(noise_reading="rescaled")
    assert "barrier_shape" not in p.to_dict()
    assert PhysicsParams.from_dict(p.to_dict()) == p
    assert run_fingerprint(p, TrainingParams(), math.pi, math.inf, 0) == (
        "18cba28d5605995b4721dda6bc1fe9e7f3b96b3b18fe9e84ace915f2495bdd64")
    assert run_fingerprint(PhysicsParams(cutoff_radius=5.0, noise_reading="rescaled"),
                           TrainingParams(), 0.0, 100.0, 2) == (
        "444e648c5f424558aedb4195318d7cae6157aa39a12c0466e8e2f9acb0c3f29f")
    lor = PhysicsParams(barrier_shape="lorentzian")
    assert lor.to_dict()["barrier_shape"] == "lorentzian"
    assert PhysicsParams.from_dict(lor.to_dict()) == lor
    assert (run_fingerprint(lor, TrainingParams(), math.pi, math.inf, 0)
            != run_fingerprint(p, TrainingParams(), math.pi, math.inf, 0))


def test_the_barrier_is_a_leaf_and_params_need_no_kernel():
    """sabp.barrier imports no sabp module but fastmath and the choice check (both leaves);
    params (lambda included) do not import the integrator, which imports params: no import
    circle."""
    code = ("import sys, sabp.barrier; b = {m for m in sys.modules if m.startswith('sabp.')}; "
            "import sabp.params; lam = sabp.params.PhysicsParams(cutoff_radius=5.0)"
            ".barrier_strength; p = {m for m in sys.modules if m.startswith('sabp.')}; "
            "print(sorted(b), sorted(p), lam > 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONPATH": str(REPO)}).stdout
    assert out.split("\n")[0] == ("['sabp.barrier', 'sabp.checks', 'sabp.fastmath'] "
                                  "['sabp.barrier', 'sabp.checks', 'sabp.fastmath', "
                                  "'sabp.params'] True")
