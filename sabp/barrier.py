"""The barrier, written once: its shape, force, peak-force radius, largest drift and potential.

A radially symmetric barrier of height U0 and width sigma around its peak x_c, zero beyond
the cutoff R_c (docs/physics.md, "Barrier shapes"). With r = |x - x_c| and
z = r^2 / (2 sigma^2), a shape is a profile u(z) (u(0) = 1, decreasing):

    U(r) = U0 u(z)  for r <= R_c, 0 beyond;   F = -grad U = (x - x_c) (U0 / sigma^2) h(z),
    h = -du/dz,  so |F| / r = (U0 / sigma^2) h(z) (the "force factor")

    gaussian    u = exp(-z)       h = exp(-z)         peak force at r = sigma (the paper's)
    lorentzian  u = 1 / (1 + z)   h = 1 / (1 + z)^2   peak force at r = sigma sqrt(2/3) (ours)

Both have the same curvature at the peak (u = 1 - z + ...). The compiled integrator
(``sabp.physics.advance_particles``) inlines ``drift_factor`` with the shape's integer code, params
(``PhysicsParams.barrier``, ``barrier_strength``), A* (``max_drift``) and the metrics
(``sigma``) take everything else from ``Barrier``. This module is a leaf: it imports only
numba, numpy and ``sabp.fastmath``.

A new shape touches this module (its code, its branch of ``drift_factor``, ``drift_factors``
and ``_profile``, its entry of ``SHAPES``: the choices of ``physics.barrier_shape`` and the
config schema's enum follow), the field's description in sabp/params.py and
tests/test_barrier.py (docs/workflow.md, "A new barrier shape").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from sabp.checks import check_choice
from sabp.fastmath import EXP_NEG_ZMAX, exp_neg

# The integer codes the kernel branches on (a constant of the loop, so the compiler keeps one
# vectorised loop per shape).
GAUSSIAN = 0
LORENTZIAN = 1


@dataclass(frozen=True)
class Shape:
    """A barrier shape: the kernel's code and the peak-force radius in units of sigma (the
    r that maximises r h(r^2 / 2 sigma^2); r h increases below it and decreases beyond)."""

    code: int
    peak_force_radius: float


SHAPES = {
    "gaussian": Shape(GAUSSIAN, 1.0),  # d/dz [sqrt(z) e^-z] = 0 at z = 1/2: r = sigma
    # d/dz [sqrt(z) / (1 + z)^2] = 0 at 1 + z = 4 z, z = 1/3: r = sigma sqrt(2/3)
    "lorentzian": Shape(LORENTZIAN, math.sqrt(2.0 / 3.0)),
}
BARRIER_SHAPES = tuple(SHAPES)
DEFAULT_BARRIER_SHAPE = "gaussian"


@nb.njit(inline="always")
def drift_factor(r2, scale, inv_two_sigma2, cutoff2, fast_exp, shape):
    """scale h(r2 / 2 sigma^2) inside the cutoff (r2 <= R_c^2), else 0: the barrier's force
    factor |F| / r up to the scale, written once.

    With scale = kappa / (a_p sigma^2) the drift is factor * (x - x_c) (the kernel); with
    scale = U0 / sigma^2 the force (``Barrier.force_factor``, and through it A*'s bound and
    ``barrier_strength``). ``shape`` is the shape's code. ``fast_exp`` (the whole cutoff disc
    within exp_neg's range) picks the polynomial exp for the Gaussian, which lets the
    kernel's loop vectorise; otherwise libm's exp. The Lorentzian needs no exp.
    """
    if shape == LORENTZIAN:
        q = 1.0 / (1.0 + r2 * inv_two_sigma2)
        g = q * q
    elif fast_exp:
        g = exp_neg(min(r2 * inv_two_sigma2, EXP_NEG_ZMAX))
    else:
        g = math.exp(-r2 * inv_two_sigma2)
    return scale * g if r2 <= cutoff2 else 0.0


@nb.njit(inline="always")
def _drift_factors_of(xs, ys, cx, cy, m, scale, inv_two_sigma2, cutoff2, fast_exp, shape, out):
    for j in range(m):
        ddx = xs[j] - cx
        ddy = ys[j] - cy
        out[j] = drift_factor(ddx * ddx + ddy * ddy, scale, inv_two_sigma2, cutoff2, fast_exp,
                              shape)


@nb.njit(inline="always")
def drift_factors(xs, ys, cx, cy, m, scale, inv_two_sigma2, cutoff2, fast_exp, shape, out):
    """out[j] = drift_factor at (xs[j] - cx, ys[j] - cy) for j < m (the kernel's chunk).

    One loop per shape, each with its code a constant: a shape tested inside the loop stops
    the compiler from vectorising it (twice the time for the Gaussian). A code without its
    own branch here is still computed right, by the last loop, only slower.
    """
    if shape == GAUSSIAN:
        _drift_factors_of(xs, ys, cx, cy, m, scale, inv_two_sigma2, cutoff2, fast_exp,
                          GAUSSIAN, out)
    elif shape == LORENTZIAN:
        _drift_factors_of(xs, ys, cx, cy, m, scale, inv_two_sigma2, cutoff2, fast_exp,
                          LORENTZIAN, out)
    else:
        _drift_factors_of(xs, ys, cx, cy, m, scale, inv_two_sigma2, cutoff2, fast_exp,
                          shape, out)


@nb.njit(inline="always")
def _profile(z, fast_exp, shape):
    """u(z) = U / U0 at z = r^2 / 2 sigma^2 (no cutoff)."""
    if shape == LORENTZIAN:
        return 1.0 / (1.0 + z)
    if fast_exp:
        return exp_neg(min(z, EXP_NEG_ZMAX))
    return math.exp(-z)


@nb.njit(cache=True)
def _drift_factor_array(r2, scale, inv_two_sigma2, cutoff2, fast_exp, shape):
    out = np.empty(r2.shape)
    for i in range(r2.shape[0]):
        out[i] = drift_factor(r2[i], scale, inv_two_sigma2, cutoff2, fast_exp, shape)
    return out


@nb.njit(cache=True)
def _potential_array(r2, sigma2, scale, inv_two_sigma2, cutoff2, fast_exp, shape):
    # U0 u as sigma^2 (U0 / sigma^2) u: the rounding of the Gaussian's sigma^2 |F| / r of old,
    # so that its figures keep their bits
    out = np.empty(r2.shape)
    for i in range(r2.shape[0]):
        u = sigma2 * (scale * _profile(r2[i] * inv_two_sigma2, fast_exp, shape))
        out[i] = u if r2[i] <= cutoff2 else 0.0
    return out


def _flat(r2) -> tuple[np.ndarray, tuple[int, ...]]:
    r2 = np.asarray(r2, dtype=float)
    return np.ascontiguousarray(r2.reshape(-1)), r2.shape


@dataclass(frozen=True)
class Barrier:
    """One barrier: shape (a key of ``SHAPES``), height U0, width sigma, cutoff R_c."""

    shape: str = DEFAULT_BARRIER_SHAPE
    U0: float = 1.0
    sigma: float = 10.0
    cutoff_radius: float = 20.0

    def __post_init__(self) -> None:
        check_choice("barrier shape", self.shape, SHAPES)

    @property
    def code(self) -> int:
        """The shape's integer code for the kernel (``drift_factor``)."""
        return SHAPES[self.shape].code

    def kernel_constants(self) -> tuple[float, float, bool, int]:
        """(1 / 2 sigma^2, R_c^2, fast_exp, shape code) of ``drift_factor``."""
        inv_two_sigma2 = 1.0 / (2.0 * self.sigma**2)
        cutoff2 = self.cutoff_radius**2
        return inv_two_sigma2, cutoff2, cutoff2 * inv_two_sigma2 <= EXP_NEG_ZMAX, self.code

    def force_factor(self, r2) -> np.ndarray:
        """|F| / r at squared distance r2 from the peak: U0 / sigma^2 h(r2 / 2 sigma^2) inside
        the cutoff, 0 beyond (the kernel's ``drift_factor``)."""
        flat, shape = _flat(r2)
        inv_two_sigma2, cutoff2, fast, code = self.kernel_constants()
        return _drift_factor_array(flat, self.U0 / self.sigma**2, inv_two_sigma2, cutoff2,
                                   fast, code).reshape(shape)

    def potential(self, r2) -> np.ndarray:
        """U at squared distance r2 from the peak: U0 u(r2 / 2 sigma^2) inside the cutoff, 0
        beyond."""
        flat, shape = _flat(r2)
        inv_two_sigma2, cutoff2, fast, code = self.kernel_constants()
        return _potential_array(flat, self.sigma**2, self.U0 / self.sigma**2, inv_two_sigma2,
                                cutoff2, fast, code).reshape(shape)

    @property
    def peak_force_radius(self) -> float:
        """The r of the largest |F| without a cutoff (sigma for the Gaussian)."""
        return self.sigma * SHAPES[self.shape].peak_force_radius

    @property
    def largest_force_radius(self) -> float:
        """The r of the largest |F| within the cutoff disc: the peak-force radius, or R_c
        when the cutoff is nearer (|F| increases up to the peak-force radius)."""
        r = self.peak_force_radius
        return r if self.cutoff_radius >= r else self.cutoff_radius

    def max_drift(self, drift_coefficient: float, a_p: float = 1.0) -> float:
        """Largest barrier drift speed on a particle of radius a_p, (kappa / a_p) |F|max / U0
        (``drift_coefficient`` = kappa = v0 U0 / friction_ratio), within the cutoff: the
        bound of A*'s heuristic and, at a_p = 1 over v0, lambda (``barrier_strength``)."""
        if self.U0 == 0:
            return 0.0
        r = self.largest_force_radius
        return drift_coefficient / a_p / self.U0 * r * float(self.force_factor(r * r))
