"""The barrier's phase at each decision, the (x, y) grid, and the transitions: the integrator's
end point of a decision fitted in Fourier harmonics of the heading."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sabp.noise_optimum.settings import NoiseOptimumSettings
from sabp.params import PhysicsParams
from sabp.physics import Integrator

__all__ = [
    "Grid",
    "fit_transitions",
    "harmonic_table",
    "make_grid",
    "phase_schedule",
]


# ------------------------------------------------------------------------------------------
# The barrier's phase
def phase_schedule(physics: PhysicsParams, omega: float,
                   settings: NoiseOptimumSettings) -> tuple[np.ndarray, np.ndarray, bool]:
    """(times of the phase nodes, node of every decision k, exact): one node per decision of
    a period when the period is a whole number of decisions (exact), else
    ``phase_nodes`` (default 40) evenly spaced nodes, decision k on the nearest."""
    dt, n_dec = physics.decision_dt, physics.max_decisions
    if omega == 0:
        return np.zeros(1), np.zeros(n_dec, np.int64), True
    period = 2.0 * math.pi / abs(omega)
    per = period / dt
    if settings.phase_nodes is None and abs(per - round(per)) < 1e-6 and round(per) >= 1:
        n = int(round(per))
        return np.arange(n) * dt, np.arange(n_dec, dtype=np.int64) % n, True
    n = settings.phase_nodes or 40
    frac = np.mod(np.arange(n_dec) * dt, period) / period
    return np.arange(n) * period / n, np.round(frac * n).astype(np.int64) % n, False


# ------------------------------------------------------------------------------------------
# Transitions: the integrator's end point in Fourier harmonics of the heading
@dataclass(frozen=True)
class Grid:
    """(x, y) nodes -L + i h, i = 0..n-1, on both axes."""

    lo: float
    h: float
    n: int

    @property
    def coords(self) -> np.ndarray:
        return self.lo + self.h * np.arange(self.n)


def make_grid(physics: PhysicsParams, spacing: float) -> Grid:
    n = int(round(2.0 * physics.box_half_width / spacing)) + 1
    h = 2.0 * physics.box_half_width / (n - 1)
    return Grid(-physics.box_half_width, h, n)


def fit_transitions(physics: PhysicsParams, omega: float, a_p: float, grid: Grid,
                    phase_times: np.ndarray, settings: NoiseOptimumSettings) -> np.ndarray:
    """Fourier coefficients (phase, ix, iy, axis, 2K + 1) of the end-point displacement of one
    noise-free decision step against the heading phi: d(phi) = a0 + sum_n a_n cos n phi +
    b_n sin n phi, from ``fit_headings`` headings integrated by the project's ``Integrator``
    (its substeps and drift). The box is opened for the fit (no exit event), so that every
    end point is the free step's; exits are tested on the DP's segment."""
    wide = dataclasses.replace(physics, box_half_width=1e9)
    integ = Integrator(wide, omega, a_p, math.inf, stop_at_wall=False, stop_at_target=False)
    m, k_h = settings.fit_headings, settings.harmonics
    phis = 2.0 * np.pi * np.arange(m) / m
    xs = grid.coords
    x0 = np.repeat(np.repeat(xs, grid.n), m)
    y0 = np.repeat(np.tile(xs, grid.n), m)
    th = np.tile(phis, grid.n * grid.n)
    n = x0.shape[0]
    basis = np.empty((2 * k_h + 1, m))
    basis[0] = 1.0 / m
    for h in range(1, k_h + 1):
        basis[2 * h - 1] = 2.0 / m * np.cos(h * phis)
        basis[2 * h] = 2.0 / m * np.sin(h * phis)
    coef = np.empty((phase_times.shape[0], grid.n, grid.n, 2, 2 * k_h + 1))
    for p, t0 in enumerate(phase_times):
        x, y = x0.copy(), y0.copy()
        event = np.zeros(n, np.int8)
        integ.advance(x, y, np.zeros(n), th, np.ones(n, bool), float(t0),
                      integ.draw_normals(None, n), event, np.zeros(n), np.zeros(n),
                      np.zeros(n, bool))
        for axis, d in enumerate(((x - x0).reshape(grid.n, grid.n, m),
                                  (y - y0).reshape(grid.n, grid.n, m))):
            coef[p, :, :, axis, :] = d @ basis.T
    return coef


def harmonic_table(angles: np.ndarray, offsets: np.ndarray, harmonics: int) -> np.ndarray:
    """(offset, action, 2K + 1): [1, cos phi, sin phi, cos 2 phi, ...] at phi = angle +
    offset."""
    phi = offsets[:, None] + angles[None, :]
    out = np.empty(phi.shape + (2 * harmonics + 1,))
    out[..., 0] = 1.0
    for h in range(1, harmonics + 1):
        out[..., 2 * h - 1] = np.cos(h * phi)
        out[..., 2 * h] = np.sin(h * phi)
    return out
