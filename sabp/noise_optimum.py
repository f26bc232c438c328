"""The optimum of the noisy training MDP: stochastic dynamic programming (docs/noise_optimum.md).

A* (``sabp.astar``) is the optimum of the noise-free problem. With heading noise the state of
the particle is (x, y, t, psi): psi, the Ornstein-Uhlenbeck fluctuation of the heading, is part
of the physics' state (``sabp.physics.advance_particles``) but not of the learner's input. This
module solves the training MDP (64 headings, Delta t, rewards -Delta t per decision, +100 in the
target disc, -100 R_g on leaving the box or at T_max, gamma) by backward induction over the
``max_decisions`` decisions of an episode (T_max is exact: a finite horizon) on a grid:

- (x, y): nodes of spacing h over the box, values interpolated bilinearly between them
  (semi-Lagrangian); the target is tested on the segment of each step, exactly, so h may
  exceed the target radius;
- the barrier's phase: one node per decision over a period when a period is a whole number
  of decisions (40 at w = pi: exact), else ``phase_nodes`` nodes (nearest);
- psi: ``psi_nodes`` nodes of a Rouwenhorst chain of its OU update over Delta t (the chain has
  the OU's conditional mean, stationary variance and autocorrelation at every lag exactly;
  a Gauss-Hermite grid with interpolated transitions does not: see the docs);
- transitions: the project's integrator (``Integrator``, its substeps and drift), run once
  per (node, phase) at ``fit_headings`` headings, its end point expanded in ``harmonics``
  Fourier harmonics of the heading (the end point is smooth in it); within a decision the
  heading is theta + c psi with c psi the conditional mean of psi over the step, and psi's
  fluctuation inside the step (``within_step``) scatters the end point laterally (on
  Gauss-Hermite points), correlated with the next psi (to first order, through fields of
  covariance-weighted values), and shortens the step.

Two controllers: ``observe_psi`` (the optimum when psi is seen: an upper bound on every
policy of (x, y, t)) and ``qmdp`` (psi not seen: the action that maximises the optimal Q
averaged over psi's unconditional law at that decision; an achievable policy of (x, y, t),
so its simulated performance is a lower bound on the best such policy). ``DPPolicy`` runs
either in the simulation stage (``sabp.rollout.simulate``) by one-step lookahead with the
real integrator from the particle's exact state; ``HeadingSequencePolicy`` replays A*'s
headings open loop.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from sabp.astar import max_speed
from sabp.fastmath import INTEGRATOR_FLAGS
from sabp.io import write_npz
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET, training_integrator
from sabp.params import PhysicsParams, TrainingParams, omega_key
from sabp.physics import OUTSIDE_BOX, TARGET, Integrator

CONTROLLERS = ("observe_psi", "qmdp")
# Among the hitting actions of one decision the earliest hit wins: a preference of this much
# reward per decision step of arrival time (1e-3 times the fraction of the step), so that
# without noise the DP minimises the continuous arrival time (A*'s objective), not only the
# number of decisions. It is far below the value of one more decision (100 gamma^k (1 -
# gamma) >= 0.018 up to T_max) and above float32's resolution of the stored values near the
# target (8e-6 at 100), so it survives into the policy's lookahead.
HIT_TIE_BREAK = 1e-3
_RUNNING, _TARGET, _EXIT = 0, 2, 3  # transition kinds (the integrator's event codes)
TRAIN_GAMMA = TrainingParams().gamma  # the training MDP's discount (0.99)


@dataclass(frozen=True)
class NoiseOptimumSettings:
    """Resolution of the DP (the config's ``noise_optimum`` section; docs/noise_optimum.md)."""

    spacing: float = 0.5  # (x, y) node spacing h
    psi_nodes: int = 11  # nodes of psi's chain (odd: psi = 0, the start, is one)
    phase_nodes: int | None = None  # None: one per decision over a period if whole, else 40
    harmonics: int = 3  # Fourier harmonics of the end point in the heading
    fit_headings: int = 16  # integrated headings per (node, phase) for the fit
    segment_hit_test: bool = True  # exact segment-disc test (else: the end point in the disc)
    stored_decisions: int | None = 200  # V kept for the policy (None: all max_decisions)
    # psi's fluctuation within a decision (docs/noise_optimum.md, "psi within a decision"): the
    # lateral scatter of the end point on ``lateral_points`` Gauss-Hermite points, its
    # correlation with the next psi, the forward shortening. False: the model of code version
    # 1 (the heading held at psi's conditional mean over the step, nothing else); the files
    # written before this key existed are read back as False (``NoiseOptimum.load``).
    within_step: bool = True
    lateral_points: int = 3  # Gauss-Hermite points of the lateral scatter (odd)

    def __post_init__(self) -> None:
        if not (isinstance(self.spacing, (int, float)) and self.spacing > 0
                and math.isfinite(self.spacing)):
            raise ValueError(f"noise_optimum.spacing must be a number > 0, got "
                             f"{self.spacing!r}")
        for name, low in (("psi_nodes", 1), ("harmonics", 1), ("fit_headings", 4),
                          ("lateral_points", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < low:
                raise ValueError(f"noise_optimum.{name} must be an integer >= {low}, got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.psi_nodes % 2 == 0:
            raise ValueError(f"noise_optimum.psi_nodes must be odd (psi = 0, where every "
                             f"trajectory starts, is then a node), got {self.psi_nodes}")
        if self.lateral_points % 2 == 0:
            raise ValueError(f"noise_optimum.lateral_points must be odd (the mean end point, "
                             f"its centre, is then one), got {self.lateral_points}")
        if self.fit_headings < 2 * self.harmonics + 2:
            raise ValueError(f"noise_optimum.fit_headings ({self.fit_headings}) must be at "
                             f"least 2 harmonics + 2 = {2 * self.harmonics + 2}")
        for name in ("phase_nodes", "stored_decisions"):
            v = getattr(self, name)
            if v is not None:
                if isinstance(v, bool) or int(v) != v or v < 1:
                    raise ValueError(f"noise_optimum.{name} must be a positive integer or "
                                     f"null, got {v!r}")
                object.__setattr__(self, name, int(v))
        object.__setattr__(self, "spacing", float(self.spacing))
        object.__setattr__(self, "segment_hit_test", bool(self.segment_hit_test))
        object.__setattr__(self, "within_step", bool(self.within_step))

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> NoiseOptimumSettings:
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown key(s) in noise_optimum: {unknown}; known: "
                             f"{sorted(names)}")
        return cls(**d)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


# ------------------------------------------------------------------------------------------
# psi: the Rouwenhorst chain of its OU update
def rouwenhorst(n: int, rho: float) -> np.ndarray:
    """Transition matrix of the n-state Rouwenhorst chain of an AR(1) with autocorrelation rho
    (Kopecky & Suen 2010): rows are distributions over n evenly spaced nodes."""
    p = (1.0 + rho) / 2.0
    theta = np.array([[p, 1.0 - p], [1.0 - p, p]])
    if n == 1:
        return np.ones((1, 1))
    for m in range(3, n + 1):
        big = np.zeros((m, m))
        big[:-1, :-1] += p * theta
        big[:-1, 1:] += (1.0 - p) * theta
        big[1:, :-1] += (1.0 - p) * theta
        big[1:, 1:] += p * theta
        big[1:-1] /= 2.0
        theta = big
    return theta


@dataclass(frozen=True)
class StepMoments:
    """psi over one decision of the integrator given psi_0 = psi at its start (its substep
    update psi_{s+1} = d psi_s + q eta_s, d = e^{-alpha dt}, and the heading theta + psi_s on
    substep s = 0..N-1; docs/noise_optimum.md, "psi within a decision"). I = dt sum_s psi_s
    is the integral of psi over the step, psi_1 = psi_N the value at its end (rho = d^N)."""

    mean_factor: float  # c: E[I | psi_0] = c psi_0 Delta t
    integral_var: float  # Var(I | psi_0) (rad^2 time^2)
    end_cov: float  # Cov(I, psi_1 | psi_0) (rad^2 time)
    end_var: float  # Var(psi_1 | psi_0) = sigma^2 (1 - rho^2)
    forward_var: float  # dt sum_s Var(psi_s | psi_0) (rad^2 time)
    forward_mean_sq: float  # dt sum_s (d^s - c)^2 (time): the psi_0^2 part of the same

    @property
    def bridge_slope(self) -> float:
        """beta: E[I | psi_0, psi_1] = c psi_0 Delta t + beta (psi_1 - rho psi_0)."""
        return self.end_cov / self.end_var if self.end_var > 0 else 0.0

    @property
    def bridge_var(self) -> float:
        """Var(I | psi_0, psi_1): the bridge's (Gaussian conditioning)."""
        return max(self.integral_var - self.bridge_slope * self.end_cov, 0.0)


def step_moments(alpha: float, variance: float, decision_dt: float,
                 substeps: int) -> StepMoments:
    """The exact moments of psi over one decision of ``substeps`` substeps of the integrator
    (its left sum: substep s moves with psi_s), for the OU of rate ``alpha`` and stationary
    variance ``variance``. With eta_r (r = 0..N-1) the substep noises,
    I - c psi_0 Delta t = sum_r a_r eta_r, psi_1 - rho psi_0 = sum_r b_r eta_r with
    a_r = q dt (1 - d^{N-1-r}) / (1 - d), b_r = q d^{N-1-r}, q^2 = variance (1 - d^2).
    (Their limits as dt -> 0 are the continuous OU's, docs/noise_optimum.md; a test checks
    them against the closed forms.)"""
    n = int(substeps)
    dt = decision_dt / n
    one_minus_d = -math.expm1(-alpha * dt)
    d = 1.0 - one_minus_d
    powers = d ** np.arange(n)  # d^s, s = 0..N-1
    c = float(powers.sum()) / n
    q2 = variance * (1.0 - d * d)
    tail = powers[::-1]  # d^{N-1-r}
    a = dt * (1.0 - tail) / one_minus_d
    return StepMoments(
        mean_factor=c, integral_var=float(q2 * np.sum(a * a)),
        end_cov=float(q2 * np.sum(a * tail)), end_var=float(q2 * np.sum(tail * tail)),
        forward_var=float(dt * variance * np.sum(1.0 - powers**2)),
        forward_mean_sq=float(dt * np.sum((powers - c) ** 2)))


@dataclass(frozen=True)
class PsiChain:
    """psi's nodes (rad), its transition matrix over a decision and its laws per decision;
    with ``within_step`` its moments inside a decision (zero: the model without them)."""

    nodes: np.ndarray  # (n,)
    transition: np.ndarray  # (n, n), rows sum to 1
    laws: np.ndarray  # (max_decisions + 1, n): the law at decision k from psi(0) = 0
    mean_factor: float  # c: E[mean of psi over a step | psi at its start] = c psi
    stationary_std: float
    alpha: float
    pe: float
    rho: float = 1.0  # e^{-alpha Delta t}: E[psi_1 | psi_0] = rho psi_0
    integral_std: float = 0.0  # sqrt Var(I | psi_0): the lateral scatter is v0 times it
    # beta: E[I | psi_0, psi_1] - c psi_0 Delta t = beta (psi_1 - rho psi_0)
    bridge_slope: float = 0.0
    # the forward shortening is v0 / 2 (forward_var + forward_mean_sq psi_0^2)
    forward_var: float = 0.0
    forward_mean_sq: float = 0.0

    def lateral_offsets(self, v0: float, points: int) -> tuple[np.ndarray, np.ndarray]:
        """(offsets, weights) of the lateral scatter v0 (I - c psi_0 Delta t) ~
        N(0, (v0 integral_std)^2): ``points`` Gauss-Hermite points (one, at 0, without it)."""
        if self.integral_std == 0.0 or points == 1:
            return np.zeros(1), np.ones(1)
        xi, w = np.polynomial.hermite_e.hermegauss(points)
        return v0 * self.integral_std * xi, w / w.sum()

    def forward_shortening(self, v0: float, psi: np.ndarray) -> np.ndarray:
        """The mean shortening of the step along its heading theta + c psi_0, v0 dt / 2
        sum_s E[(psi_s - c psi_0)^2 | psi_0] (second order in psi's deviation)."""
        return 0.5 * v0 * (self.forward_var + self.forward_mean_sq * np.asarray(psi) ** 2)

    def covariance_weights(self, v0: float) -> np.ndarray:
        """(n, n): P[j, m] v0 beta (psi_m - rho psi_j), the weights of the next psi's law
        times the mean lateral offset v0 E[I - c psi_0 Delta t | psi_j, psi_m]: with them
        sum_m P[j, m] V_m(p + n L) ~ sum_m P[j, m] V_m(p) + n . grad(sum_m weights[j, m]
        V_m)(p) + the scatter's second order (docs/noise_optimum.md)."""
        shift = self.nodes[None, :] - self.rho * self.nodes[:, None]
        return self.transition * (v0 * self.bridge_slope) * shift

    def to_info(self) -> dict[str, float]:
        """What ``NoiseOptimum.load`` needs besides the arrays (the solution's info)."""
        return {"psi_mean_factor": self.mean_factor, "psi_stationary_std": self.stationary_std,
                "psi_rho": self.rho, "psi_integral_std": self.integral_std,
                "psi_bridge_slope": self.bridge_slope, "psi_forward_var": self.forward_var,
                "psi_forward_mean_sq": self.forward_mean_sq}


def psi_chain(physics: PhysicsParams, pe: float, a_p: float,
              settings: NoiseOptimumSettings) -> PsiChain:
    """psi's chain for the Pe label ``pe`` (rates from ``physics.heading_noise_rates``: the
    noise reading, decision 9). Pe = inf: one node, psi = 0. Raises ValueError naming
    ``noise_optimum.pe`` when the nodes cannot resolve the fluctuation: node spacing d psi
    with v0 Delta t d psi / 2 above h / 2, i.e. a heading error of half a node moving the
    particle by more than half a grid cell in one decision. With ``settings.within_step``
    the chain carries psi's moments within a decision (``step_moments``, the integrator's
    exact ones; its mean factor c too), else c is the continuous OU's (1 - rho) / (alpha
    Delta t) and the rest zero (the model of code version 1)."""
    alpha, pe_eff = physics.heading_noise_rates(float(pe), float(a_p))
    n_dec = physics.max_decisions
    if not math.isfinite(pe_eff):
        return PsiChain(np.zeros(1), np.ones((1, 1)), np.ones((n_dec + 1, 1)), 1.0, 0.0,
                        alpha, pe_eff)
    if physics.heading_noise != "persistent":
        raise ValueError("physics.heading_noise must be 'persistent' for the noise optimum "
                         f"(psi carried across decisions), got {physics.heading_noise!r}")
    n = settings.psi_nodes
    std = 1.0 / math.sqrt(alpha * pe_eff)
    dt = physics.decision_dt
    rho = math.exp(-alpha * dt)
    half_span = std * math.sqrt(n - 1) if n > 1 else 0.0
    nodes = np.linspace(-half_span, half_span, n)
    d_psi = nodes[1] - nodes[0] if n > 1 else 0.0
    step_error = physics.v0 * dt * d_psi / 2.0
    if n == 1 or step_error > settings.spacing / 2.0:
        raise ValueError(
            f"noise_optimum.pe = {pe:g} (alpha = {alpha:g}, Pe = {pe_eff:g} in our time unit "
            f"under noise_reading {physics.noise_reading!r}): psi's stationary std "
            f"{std:.3g} rad on noise_optimum.psi_nodes = {n} nodes is a node spacing of "
            f"{d_psi:.3g} rad, whose half moves the particle by v0 Delta t d_psi / 2 = "
            f"{step_error:.3g} per decision, more than half the grid spacing "
            f"({settings.spacing / 2:g}): the nodes cannot resolve the fluctuation (more "
            "psi_nodes, a larger spacing, or a larger Pe)")
    transition = rouwenhorst(n, rho)
    laws = np.zeros((n_dec + 1, n))
    laws[0, n // 2] = 1.0
    for k in range(n_dec):
        laws[k + 1] = laws[k] @ transition
    if not settings.within_step:
        c = (1.0 - rho) / (alpha * dt)
        return PsiChain(nodes, transition, laws, c, std, alpha, pe_eff, rho)
    mom = step_moments(alpha, std**2, dt, physics.substeps)
    return PsiChain(nodes, transition, laws, mom.mean_factor, std, alpha, pe_eff, rho,
                    math.sqrt(mom.integral_var), mom.bridge_slope, mom.forward_var,
                    mom.forward_mean_sq)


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


# ------------------------------------------------------------------------------------------
# numba kernels
@nb.njit(inline="always")
def _segment(x0, y0, x1, y1, goal_x, goal_y, r2, box, substeps, segment_test):
    """(kind, fraction of the step, x, y at the event or the end) of the straight step
    (x0, y0) -> (x1, y1): the first entry into the target disc (quantised to the end of a
    substep, as the integrator tests it), else leaving the box (the exit point), else
    running."""
    dx = x1 - x0
    dy = y1 - y0
    # target
    f_hit = 2.0
    if segment_test:
        mx = x0 - goal_x
        my = y0 - goal_y
        a = dx * dx + dy * dy
        b = mx * dx + my * dy
        c = mx * mx + my * my - r2
        if c <= 0.0:
            f_hit = 0.0
        elif b < 0.0 and a > 0.0:
            disc = b * b - a * c
            if disc >= 0.0:
                f = (-b - math.sqrt(disc)) / a
                if f <= 1.0:
                    f_hit = f
    else:
        gx = x1 - goal_x
        gy = y1 - goal_y
        if gx * gx + gy * gy <= r2:
            f_hit = 1.0
    # box: the first side crossed
    f_exit = 2.0
    if x1 > box:
        f_exit = min(f_exit, (box - x0) / dx)
    if x1 < -box:
        f_exit = min(f_exit, (-box - x0) / dx)
    if y1 > box:
        f_exit = min(f_exit, (box - y0) / dy)
    if y1 < -box:
        f_exit = min(f_exit, (-box - y0) / dy)
    if f_hit <= 1.0 and f_hit <= f_exit:
        q = math.ceil(f_hit * substeps - 1e-9)
        q = max(q, 1.0)
        f = q / substeps
        return _TARGET, f, x0 + f * dx, y0 + f * dy
    if f_exit <= 1.0:
        return _EXIT, f_exit, x0 + f_exit * dx, y0 + f_exit * dy
    return _RUNNING, 1.0, x1, y1


@nb.njit(inline="always")
def _cell(x, y, lo, inv_h, n):
    """(i, k, fu, fv): the grid cell of (x, y) and the position in it, clamped to the grid."""
    u = (x - lo) * inv_h
    v = (y - lo) * inv_h
    i = min(max(int(math.floor(u)), 0), n - 2)
    k = min(max(int(math.floor(v)), 0), n - 2)
    return i, k, min(max(u - i, 0.0), 1.0), min(max(v - k, 0.0), 1.0)


@nb.njit(inline="always")
def _bilinear(field, j, x, y, lo, inv_h, n):
    """field[j] (n x n nodes, [ix, iy]) at (x, y), bilinear; clamped to the grid."""
    i, k, fu, fv = _cell(x, y, lo, inv_h, n)
    return ((1.0 - fu) * ((1.0 - fv) * field[j, i, k] + fv * field[j, i, k + 1])
            + fu * ((1.0 - fv) * field[j, i + 1, k] + fv * field[j, i + 1, k + 1]))


@nb.njit(inline="always")
def _grad_dot(field, j, x, y, nx, ny, lo, inv_h, n):
    """(nx, ny) . the gradient of field[j]'s bilinear interpolant at (x, y), clamped to the
    grid: the correlated part of the lateral scatter to first order (``field`` holds the
    next decision's fields with the covariance weights)."""
    i, k, fu, fv = _cell(x, y, lo, inv_h, n)
    s00 = field[j, i, k]
    s01 = field[j, i, k + 1]
    s10 = field[j, i + 1, k]
    s11 = field[j, i + 1, k + 1]
    gx = (1.0 - fv) * (s10 - s00) + fv * (s11 - s01)
    gy = (1.0 - fu) * (s01 - s00) + fu * (s11 - s10)
    return (nx * gx + ny * gy) * inv_h


@nb.njit(cache=True, nogil=True, **INTEGRATOR_FLAGS)
def _backward_step(coef, harm_t, cos_t, sin_t, fwd, lat, lat_w, belief, lo, h, n, goal_x,
                   goal_y, r2, box, substeps, decision_dt, t_k, last, gamma, reward_target,
                   penalty, tie, segment_test, reach, correlated, w_v, w_s, w_m, w_vq, w_sq,
                   w_mq, u_v, u_s, u_m, u_vq, u_sq, u_mq, v, s, m, vq, sq, mq):
    """One decision of backward induction on every (node, psi node).

    ``harm_t`` (2K + 1, psi node * action) holds the heading harmonics at theta_a + c psi_j,
    ``cos_t``/``sin_t`` that heading's direction, ``fwd`` (psi node) the mean forward
    shortening of the step along it, ``lat``/``lat_w`` the lateral scatter's quadrature
    points (distances along the heading's normal) and weights: each (psi node, action) ends
    at ``lat`` points about its mean end point. ``reach`` bounds the length of a step (a node
    farther than it from the target disc cannot hit it). w_* are the next decision's fields
    averaged over psi's transition (w[j] = sum_m P[j, m] field[m]), u_* the same with the
    covariance weights (``PsiChain.covariance_weights``: the lateral offset's correlation
    with the next psi, to first order: the derivative of u along the normal at the mean end
    point, times the weight of the running points; used when ``correlated``): values,
    success probabilities and E[arrival time; success] of the optimal controller (observe
    psi) and of the QMDP controller. Writes this decision's fields. Returns the backups done
    (one per (node, psi node, action))."""
    n_psi = v.shape[0]
    n_ja = harm_t.shape[1]
    n_act = n_ja // n_psi
    n_h = harm_t.shape[0]
    n_g = lat.shape[0]
    inv_h = 1.0 / h
    spread = 0.0
    for g in range(n_g):
        spread = max(spread, abs(lat[g]))
    reach2 = (reach + spread + math.sqrt(r2)) ** 2
    edge_reach = reach + spread
    q_all = np.empty(n_ja)
    xc = np.empty(n_ja)
    yc = np.empty(n_ja)
    kinds = np.empty((n_g, n_ja), np.int8)
    fr = np.empty((n_g, n_ja))
    xe = np.empty((n_g, n_ja))
    ye = np.empty((n_g, n_ja))
    shift_x = np.empty(n_ja)
    shift_y = np.empty(n_ja)
    for ja in range(n_ja):
        shift_x[ja] = -fwd[ja // n_act] * cos_t[ja]
        shift_y[ja] = -fwd[ja // n_act] * sin_t[ja]
    for ix in range(n):
        x0 = lo + ix * h
        for iy in range(n):
            y0 = lo + iy * h
            cx = coef[ix, iy, 0]
            cy = coef[ix, iy, 1]
            # mean end points of every (psi node, action): a loop the compiler vectorises
            for ja in range(n_ja):
                xc[ja] = x0 + cx[0] + shift_x[ja]
                yc[ja] = y0 + cy[0] + shift_y[ja]
            for hh in range(1, n_h):
                ch = cx[hh]
                sh = cy[hh]
                for ja in range(n_ja):
                    xc[ja] += ch * harm_t[hh, ja]
                    yc[ja] += sh * harm_t[hh, ja]
            near = (x0 - goal_x) ** 2 + (y0 - goal_y) ** 2 <= reach2
            edge = abs(x0) > box - edge_reach or abs(y0) > box - edge_reach
            events = near or edge or last
            for g in range(n_g):
                d = lat[g]
                for ja in range(n_ja):
                    xe[g, ja] = xc[ja] - d * sin_t[ja]
                    ye[g, ja] = yc[ja] + d * cos_t[ja]
                if near or edge:
                    for ja in range(n_ja):
                        kind, f, x1, y1 = _segment(x0, y0, xe[g, ja], ye[g, ja], goal_x,
                                                   goal_y, r2, box, substeps, segment_test)
                        kinds[g, ja] = kind
                        fr[g, ja] = f
                        xe[g, ja] = x1
                        ye[g, ja] = y1
                elif last:
                    for ja in range(n_ja):
                        kinds[g, ja] = _RUNNING
                        fr[g, ja] = 1.0
            for j in range(n_psi):
                best = -np.inf
                best_a = 0
                for a in range(n_act):
                    ja = j * n_act + a
                    if events:
                        q = _transition_q(kinds, fr, xe, ye, xc[ja], yc[ja], ja, j,
                                          -sin_t[ja], cos_t[ja], lat_w, last, decision_dt,
                                          gamma, reward_target, penalty, tie, goal_x, goal_y,
                                          w_v, u_v, lo, inv_h, n, correlated)
                    else:  # every point runs (the common case): no event tests
                        q = -decision_dt + gamma * _running_value(
                            w_v, u_v, j, ja, xe, ye, xc[ja], yc[ja], -sin_t[ja], cos_t[ja],
                            lat_w, lo, inv_h, n, correlated)
                    q_all[ja] = q
                    if q > best:
                        best = q
                        best_a = ja
                v[j, ix, iy] = best
                s[j, ix, iy], m[j, ix, iy] = _success_time(
                    kinds, fr, xe, ye, xc[best_a], yc[best_a], best_a, j, -sin_t[best_a],
                    cos_t[best_a], lat_w, events, last, t_k, decision_dt, w_s, w_m, u_s, u_m,
                    lo, inv_h, n, correlated)
            # QMDP: the action best against psi's law at this decision, psi unseen
            best = -np.inf
            aq = 0
            for a in range(n_act):
                acc = 0.0
                for j in range(n_psi):
                    acc += belief[j] * q_all[j * n_act + a]
                if acc > best:
                    best = acc
                    aq = a
            for j in range(n_psi):
                ja = j * n_act + aq
                if events:
                    q = _transition_q(kinds, fr, xe, ye, xc[ja], yc[ja], ja, j, -sin_t[ja],
                                      cos_t[ja], lat_w, last, decision_dt, gamma,
                                      reward_target, penalty, tie, goal_x, goal_y, w_vq, u_vq,
                                      lo, inv_h, n, correlated)
                else:
                    q = -decision_dt + gamma * _running_value(
                        w_vq, u_vq, j, ja, xe, ye, xc[ja], yc[ja], -sin_t[ja], cos_t[ja],
                        lat_w, lo, inv_h, n, correlated)
                vq[j, ix, iy] = q
                sq[j, ix, iy], mq[j, ix, iy] = _success_time(
                    kinds, fr, xe, ye, xc[ja], yc[ja], ja, j, -sin_t[ja], cos_t[ja], lat_w,
                    events, last, t_k, decision_dt, w_sq, w_mq, u_sq, u_mq, lo, inv_h, n,
                    correlated)
    return n * n * n_ja


@nb.njit(inline="always")
def _running_value(w_v, u_v, j, ja, xe, ye, xc, yc, nx, ny, lat_w, lo, inv_h, n, correlated):
    """E[next decision's value] of transition ja when every lateral point runs (no event):
    the points' bilinear values, plus the correlated shift's first order at the mean end
    point (xc, yc)."""
    acc = 0.0
    for g in range(lat_w.shape[0]):
        acc += lat_w[g] * _bilinear(w_v, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
    if correlated:
        acc += _grad_dot(u_v, j, xc, yc, nx, ny, lo, inv_h, n)
    return acc


@nb.njit(inline="always")
def _transition_q(kinds, fr, xe, ye, xc, yc, ja, j, nx, ny, lat_w, last, decision_dt, gamma,
                  reward_target, penalty, tie, goal_x, goal_y, w_v, u_v, lo, inv_h, n,
                  correlated):
    """Q of transition ja over its lateral quadrature points (their events tested): the
    rewards, gamma V of the next decision (psi's transition from node j) at the running
    points, and the correlated shift's first order at the mean end point (xc, yc) times
    their weight."""
    q = 0.0
    running = 0.0
    for g in range(lat_w.shape[0]):
        kind = kinds[g, ja]
        wg = lat_w[g]
        if kind == _TARGET:
            q += wg * (-decision_dt + reward_target - tie * fr[g, ja])
        elif kind == _EXIT or last:
            q += wg * (-decision_dt - penalty * math.hypot(xe[g, ja] - goal_x,
                                                           ye[g, ja] - goal_y))
        else:
            q += wg * (-decision_dt + gamma * _bilinear(w_v, j, xe[g, ja], ye[g, ja], lo,
                                                        inv_h, n))
            running += wg
    if correlated and running > 0.0:
        q += gamma * running * _grad_dot(u_v, j, xc, yc, nx, ny, lo, inv_h, n)
    return q


@nb.njit(inline="always")
def _success_time(kinds, fr, xe, ye, xc, yc, ja, j, nx, ny, lat_w, events, last, t_k,
                  decision_dt, w_s, w_m, u_s, u_m, lo, inv_h, n, correlated):
    """(success probability, E[arrival time; success]) of transition ja over its lateral
    quadrature points (``events``: they were tested; else all run)."""
    s_out = 0.0
    m_out = 0.0
    running = 0.0
    for g in range(lat_w.shape[0]):
        kind = kinds[g, ja] if events else _RUNNING
        wg = lat_w[g]
        if kind == _TARGET:
            s_out += wg
            m_out += wg * (t_k + fr[g, ja] * decision_dt)
        elif not (kind == _EXIT or last):
            s_out += wg * _bilinear(w_s, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
            m_out += wg * _bilinear(w_m, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
            running += wg
    if correlated and running > 0.0:
        s_out += running * _grad_dot(u_s, j, xc, yc, nx, ny, lo, inv_h, n)
        m_out += running * _grad_dot(u_m, j, xc, yc, nx, ny, lo, inv_h, n)
    return s_out, m_out


# ------------------------------------------------------------------------------------------
# The solution
@dataclass
class NoiseOptimum:
    """The DP's value of the optimal controller (observe psi) per stored decision, and what
    the policies and the report need."""

    values: np.ndarray  # (stored decisions, psi nodes, n, n) float32: V* of decision k
    grid: Grid
    chain: PsiChain
    phase_of_decision: np.ndarray
    physics: PhysicsParams
    omega: float
    a_p: float
    pe: float  # the Pe label (the paper's number)
    settings: NoiseOptimumSettings
    predictions: dict[str, float]  # from S at t = 0, psi = 0, per controller
    info: dict[str, Any]

    def value_slice(self, k: int) -> np.ndarray:
        """V* of decision k (a decision beyond the stored ones: the stored one of the same
        phase, a whole number of phase periods earlier)."""
        n_store = self.values.shape[0]
        if k < n_store:
            return self.values[k]
        n_phase = int(self.info["phase_nodes"])
        back = n_phase * math.ceil((k - n_store + 1) / n_phase)
        return self.values[max(k - back, 0)]

    def metadata(self) -> dict[str, Any]:
        return {"omega": self.omega, "omega_over_pi": omega_key(self.omega), "a_p": self.a_p,
                "pe": self.pe, "alpha": self.chain.alpha, "pe_effective": self.chain.pe,
                "settings": self.settings.to_dict(), "predictions": self.predictions,
                **self.info}

    def save(self, path: str | Path, provenance: dict[str, Any] | None = None) -> Path:
        meta = {**self.metadata(), "physics": self.physics.to_dict(), **(provenance or {})}
        arrays = {"values": self.values, "psi_nodes": self.chain.nodes,
                  "psi_transition": self.chain.transition, "psi_laws": self.chain.laws,
                  "phase_of_decision": self.phase_of_decision,
                  "grid": np.array([self.grid.lo, self.grid.h, self.grid.n], float)}
        return write_npz(path, arrays, meta)

    @classmethod
    def load(cls, path: str | Path) -> NoiseOptimum:
        with np.load(path) as d:
            meta = json.loads(bytes(d["metadata_json"]).decode())
            lo, h, n = d["grid"]
            arrays = {k: d[k].copy() for k in ("values", "psi_nodes", "psi_transition",
                                              "psi_laws", "phase_of_decision")}
        physics = PhysicsParams.from_dict(meta.pop("physics"))
        # a file of code version 1 has neither psi's moments within a step nor the setting
        # (its model is within_step: false)
        within = {k: float(meta.get(f"psi_{k}", 0.0)) for k in
                  ("integral_std", "bridge_slope", "forward_var", "forward_mean_sq")}
        rho = float(meta.get("psi_rho", math.exp(-float(meta["alpha"])
                                                 * physics.decision_dt)))
        chain = PsiChain(arrays["psi_nodes"], arrays["psi_transition"], arrays["psi_laws"],
                         float(meta["psi_mean_factor"]), float(meta["psi_stationary_std"]),
                         float(meta["alpha"]), float(meta["pe_effective"]), rho, **within)
        keys = ("omega", "omega_over_pi", "a_p", "pe", "alpha", "pe_effective", "settings",
                "predictions")
        info = {k: v for k, v in meta.items() if k not in keys}
        settings = {"within_step": False, **meta["settings"]}
        return cls(arrays["values"], Grid(float(lo), float(h), int(n)), chain,
                   arrays["phase_of_decision"], physics, float(meta["omega"]),
                   float(meta["a_p"]), float(meta["pe"]),
                   NoiseOptimumSettings.from_dict(settings), meta["predictions"], info)


def check_inputs(physics: PhysicsParams, a_p: float, settings: NoiseOptimumSettings) -> None:
    """A grid too coarse for the target: without the segment test the spacing may not exceed
    the target radius (a step could pass over the disc between two nodes' end points)."""
    r_t = physics.target_radius(a_p)
    if not settings.segment_hit_test and settings.spacing > r_t:
        raise ValueError(f"noise_optimum.spacing = {settings.spacing:g} is above the target "
                         f"radius {r_t:g} (a_p / 2) without the exact hit test "
                         "(noise_optimum.segment_hit_test: true, or a spacing <= the radius)")


def solve(physics: PhysicsParams, omega: float, pe: float, a_p: float = 1.0,
          settings: NoiseOptimumSettings | None = None,
          log: Any = None) -> NoiseOptimum:
    """Backward induction of the noisy training MDP (omega in rad per time unit; ``pe`` the Pe
    label under ``physics.noise_reading``). One core (numba, no threads)."""
    settings = settings or NoiseOptimumSettings()
    check_inputs(physics, a_p, settings)
    t_start = _time.perf_counter()
    chain = psi_chain(physics, pe, a_p, settings)
    grid = make_grid(physics, settings.spacing)
    phase_times, phase_of, exact = phase_schedule(physics, omega, settings)
    coef = fit_transitions(physics, omega, a_p, grid, phase_times, settings)
    t_fit = _time.perf_counter() - t_start
    angles = physics.action_angles()
    offsets = chain.mean_factor * chain.nodes
    harm = harmonic_table(angles, offsets, settings.harmonics)
    harm_t = np.ascontiguousarray(harm.reshape(-1, harm.shape[2]).T)
    # psi within the step: the heading's direction per (psi node, action), the forward
    # shortening per psi node, the lateral scatter's points, the covariance weights
    heading = (offsets[:, None] + angles[None, :]).ravel()
    cos_t, sin_t = np.cos(heading), np.sin(heading)
    fwd = chain.forward_shortening(physics.v0, chain.nodes)
    lat, lat_w = chain.lateral_offsets(physics.v0, settings.lateral_points)
    correlated = chain.bridge_slope != 0.0
    c_mat = np.ascontiguousarray(chain.covariance_weights(physics.v0))
    # no step is longer than v_max Delta t (A*'s bound, which every substep obeys), plus a
    # margin for the Fourier model's error
    reach = max_speed(physics, a_p) * physics.decision_dt * 1.05 + settings.spacing
    n_dec = physics.max_decisions
    n_store = min(n_dec, settings.stored_decisions or n_dec)
    n_psi, n = chain.nodes.shape[0], grid.n
    values = np.empty((n_store, n_psi, n, n), np.float32)
    fields = [np.zeros((n_psi, n, n)) for _ in range(6)]  # v, s, m, vq, sq, mq of k + 1
    new = [np.empty((n_psi, n, n)) for _ in range(6)]
    p_mat = np.ascontiguousarray(chain.transition)
    gx, gy = physics.goal
    backups = 0
    t_dp = _time.perf_counter()
    for k in range(n_dec - 1, -1, -1):
        # the next decision's fields averaged over psi's transition from each node
        w = [np.tensordot(p_mat, f, axes=(1, 0)) for f in fields]
        # ... and with the covariance weights (the lateral offset's correlation with psi_1)
        u = ([np.tensordot(c_mat, f, axes=(1, 0)) for f in fields] if correlated
             else w)
        backups += _backward_step(
            coef[phase_of[k]], harm_t, cos_t, sin_t, fwd, lat, lat_w, chain.laws[k],
            grid.lo, grid.h, n, gx, gy, physics.target_radius(a_p) ** 2,
            physics.box_half_width, physics.substeps, physics.decision_dt,
            k * physics.decision_dt, k == n_dec - 1, TRAIN_GAMMA, REWARD_TARGET,
            PENALTY_PER_DISTANCE, HIT_TIE_BREAK, settings.segment_hit_test, reach, correlated,
            *w, *u, *new)
        fields, new = new, fields
        if k < n_store:
            values[k] = fields[0]
        if log is not None and k % 100 == 0:
            log(f"decision {k}: {backups / (_time.perf_counter() - t_dp):.3g} backups/s")
    t_dp = _time.perf_counter() - t_dp
    j0 = n_psi // 2
    sx, sy = physics.start
    at_start = [float(_bilinear(f, j0, sx, sy, grid.lo, 1.0 / grid.h, n)) for f in fields]
    predictions = {}
    for name, (v, s, m) in (("observe_psi", at_start[:3]), ("qmdp", at_start[3:])):
        predictions[f"{name}_value"] = v
        predictions[f"{name}_success"] = s
        predictions[f"{name}_time"] = m / s if s > 0 else math.inf
    info = {"phase_nodes": int(phase_times.shape[0]), "phase_exact": bool(exact),
            "grid_nodes": n, "grid_spacing": grid.h, **chain.to_info(),
            "psi_node_values": list(chain.nodes), "lateral_offsets": list(lat),
            "backups": int(backups), "seconds_fit": t_fit, "seconds_dp": t_dp,
            "backups_per_second": backups / t_dp if t_dp > 0 else math.inf,
            "wall_seconds": _time.perf_counter() - t_start, "decisions": n_dec,
            "stored_decisions": n_store}
    return NoiseOptimum(values, grid, chain, phase_of, physics, float(omega), float(a_p),
                        float(pe), settings, predictions, info)


def fit_error(physics: PhysicsParams, omega: float, a_p: float,
              settings: NoiseOptimumSettings, samples: int = 2000,
              seed: int = 0) -> dict[str, float]:
    """Distances between the Fourier model's end point and the integrator's over ``samples``
    random (node, phase, heading) of the grid: median, 99th percentile and largest. (The
    largest errors are the steps that cross the barrier's cutoff circle, where the drift
    jumps: there the end point is not smooth in the heading.)"""
    grid = make_grid(physics, settings.spacing)
    phase_times, _, _ = phase_schedule(physics, omega, settings)
    coef = fit_transitions(physics, omega, a_p, grid, phase_times, settings)
    rng = np.random.default_rng(seed)
    ix = rng.integers(0, grid.n, samples)
    iy = rng.integers(0, grid.n, samples)
    ip = rng.integers(0, phase_times.shape[0], samples)
    phi = rng.uniform(0, 2 * np.pi, samples)
    wide = dataclasses.replace(physics, box_half_width=1e9)
    integ = Integrator(wide, omega, a_p, math.inf, stop_at_wall=False, stop_at_target=False)
    errors = []
    for p in np.unique(ip):
        sel = ip == p
        x0 = grid.coords[ix[sel]]
        y0 = grid.coords[iy[sel]]
        x, y = x0.copy(), y0.copy()
        m = x.shape[0]
        integ.advance(x, y, np.zeros(m), phi[sel], np.ones(m, bool), float(phase_times[p]),
                      integ.draw_normals(None, m), np.zeros(m, np.int8), np.zeros(m),
                      np.zeros(m), np.zeros(m, bool))
        harm = harmonic_table(phi[sel], np.zeros(1), settings.harmonics)[0]  # (m, 2K + 1)
        c = coef[p, ix[sel], iy[sel]]  # (m, 2, 2K + 1)
        dx = np.sum(c[:, 0] * harm, axis=1)
        dy = np.sum(c[:, 1] * harm, axis=1)
        errors.append(np.hypot(x0 + dx - x, y0 + dy - y))
    e = np.concatenate(errors)
    return {"median": float(np.median(e)), "p99": float(np.quantile(e, 0.99)),
            "max": float(e.max())}


# ------------------------------------------------------------------------------------------
# Policies for the simulation stage (sabp.rollout.simulate): ``features`` gives the exact
# state (x, y, t, psi), ``act`` the action indices
@nb.njit(cache=True, nogil=True, error_model="numpy")
def _lookahead_q(event, event_time, x0, y0, xe, ye, cos_r, sin_r, fwd_r, row_nodes, row_wts,
                 lat, lat_w, t0, last, w_v, u_v, lo, h, n, goal_x, goal_y, r2, box, substeps,
                 decision_dt, gamma, reward_target, penalty, tie, correlated, within, out):
    """Q of every simulated transition (row r, from (x0, y0) to the integrator's end point
    (xe, ye) with the heading (cos_r, sin_r)): its reward and gamma E[V*(next)]. A running
    step ends, as in the DP, at the lateral quadrature points ``lat`` about its end point
    shortened by ``fwd_r`` (each tested on its straight segment for the target and the
    box; without ``within`` the integrator's end point alone, untested: the model of code
    version 1); the next psi's law is psi's transition from the row's nodes ``row_nodes`` with
    weights ``row_wts`` (w_v[j] = sum_m P[j, m] V*_m, u_v the covariance weights')."""
    inv_h = 1.0 / h
    for r in range(event.shape[0]):
        ev = event[r]
        if ev == TARGET:
            out[r] = -decision_dt + reward_target - tie * (event_time[r] - t0) / decision_dt
            continue
        if ev == OUTSIDE_BOX:
            out[r] = -decision_dt - penalty * math.hypot(xe[r] - goal_x, ye[r] - goal_y)
            continue
        nx = -sin_r[r]
        ny = cos_r[r]
        xc = xe[r] - fwd_r[r] * cos_r[r]
        yc = ye[r] - fwd_r[r] * sin_r[r]
        q = 0.0
        running = 0.0
        for g in range(lat.shape[0]):
            kind, f, x1, y1 = _RUNNING, 1.0, xc + lat[g] * nx, yc + lat[g] * ny
            if within:
                kind, f, x1, y1 = _segment(x0[r], y0[r], x1, y1, goal_x, goal_y, r2, box,
                                           substeps, True)
            if kind == _TARGET:
                qg = -decision_dt + reward_target - tie * f
            elif kind == _EXIT or last:
                qg = -decision_dt - penalty * math.hypot(x1 - goal_x, y1 - goal_y)
            else:
                acc = 0.0
                for c in range(row_nodes.shape[1]):
                    wgt = row_wts[r, c]
                    if wgt > 0.0:
                        acc += wgt * _bilinear(w_v, row_nodes[r, c], x1, y1, lo, inv_h, n)
                qg = -decision_dt + gamma * acc
                running += lat_w[g]
            q += lat_w[g] * qg
        if correlated and running > 0.0:
            acc = 0.0
            for c in range(row_nodes.shape[1]):
                wgt = row_wts[r, c]
                if wgt > 0.0:
                    acc += wgt * _grad_dot(u_v, row_nodes[r, c], xc, yc, nx, ny, lo, inv_h, n)
            q += gamma * running * acc
        out[r] = q


class DPPolicy:
    """A DP controller in the simulation stage: at every decision, for each particle, the
    action of largest Q from its exact state: one step of the real integrator (psi held at
    its conditional mean over the step, as in the DP), the DP's model of psi within the
    step about its end point (lateral scatter, its correlation with the next psi, forward
    shortening: none under ``within_step: false``) and the DP's V* of the next decision.

    ``observe_psi`` reads each particle's psi; ``qmdp`` does not: its Q is averaged over psi's
    nodes with the law of psi at that decision (from psi(0) = 0), the DP's QMDP."""

    state_input = "exact"  # features(): (x, y, t, psi), not a network's input

    def __init__(self, solution: NoiseOptimum, controller: str):
        if controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
        self.solution = solution
        self.controller = controller
        p = solution.physics
        self.physics = p
        self.angles = p.action_angles()
        self._integ = training_integrator(p, solution.omega, math.inf, solution.a_p)
        chain = solution.chain
        self._lat, self._lat_w = chain.lateral_offsets(p.v0, solution.settings.lateral_points)
        self._correlated = chain.bridge_slope != 0.0
        self._cov = np.ascontiguousarray(chain.covariance_weights(p.v0))
        self._fields: tuple[int, np.ndarray, np.ndarray] | None = None

    def features(self, x: np.ndarray, y: np.ndarray, t: float, psi: np.ndarray) -> np.ndarray:
        return np.column_stack([x, y, np.full(x.shape[0], float(t)), psi])

    def _next_fields(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """V* of decision k averaged over psi's transition from each node, and with the
        covariance weights (cached for the decision)."""
        if self._fields is None or self._fields[0] != k:
            values = self.solution.value_slice(k).astype(float)
            w = np.tensordot(self.solution.chain.transition, values, axes=(1, 0))
            u = np.tensordot(self._cov, values, axes=(1, 0)) if self._correlated else w
            self._fields = (k, np.ascontiguousarray(w), np.ascontiguousarray(u))
        return self._fields[1], self._fields[2]

    def act(self, states: np.ndarray, uniforms: np.ndarray | None = None) -> np.ndarray:
        """Action indices (deterministic: ``uniforms`` are ignored)."""
        sol, p = self.solution, self.physics
        n = states.shape[0]
        if n == 0:
            return np.zeros(0, np.int64)
        t0 = float(states[0, 2])
        k = int(round(t0 / p.decision_dt))
        last = k + 1 >= p.max_decisions
        w_v, u_v = self._next_fields(min(k + 1, p.max_decisions - 1))
        chain = sol.chain
        n_act = self.angles.shape[0]
        c = chain.mean_factor
        if self.controller == "observe_psi":
            psi = states[:, 3]
            idx, wts = _node_pairs(chain.nodes, psi)
            row_nodes = np.repeat(idx, n_act, axis=0)
            row_wts = np.repeat(wts, n_act, axis=0)
            fwd = np.repeat(chain.forward_shortening(p.v0, psi), n_act)
            x0 = np.repeat(states[:, 0], n_act)
            y0 = np.repeat(states[:, 1], n_act)
            theta = (c * psi[:, None] + self.angles[None, :]).ravel()
            weights = None
        else:
            law = chain.laws[min(k, chain.laws.shape[0] - 1)]
            nodes = np.flatnonzero(law > 1e-9)
            weights = law[nodes] / law[nodes].sum()
            n_nodes = nodes.shape[0]
            per = np.repeat(nodes, n_act)  # the rows of one particle: (node, action)
            row_nodes = np.tile(np.column_stack([per, per]), (n, 1))
            row_wts = np.tile(np.column_stack([np.ones(per.shape[0]), np.zeros(per.shape[0])]),
                              (n, 1))
            fwd = np.tile(chain.forward_shortening(p.v0, chain.nodes[per]), n)
            x0 = np.repeat(states[:, 0], n_nodes * n_act)
            y0 = np.repeat(states[:, 1], n_nodes * n_act)
            theta = np.tile((c * chain.nodes[nodes][:, None] + self.angles[None, :]).ravel(), n)
        m = x0.shape[0]
        x, y = x0.copy(), y0.copy()
        event = np.zeros(m, np.int8)
        event_time = np.zeros(m)
        self._integ.advance(x, y, np.zeros(m), theta, np.ones(m, bool), t0,
                            self._integ.draw_normals(None, m), event, event_time,
                            np.zeros(m), np.zeros(m, bool))
        q = np.empty(m)
        g = sol.grid
        _lookahead_q(event, event_time, x0, y0, x, y, np.cos(theta), np.sin(theta), fwd,
                     np.ascontiguousarray(row_nodes), np.ascontiguousarray(row_wts),
                     self._lat, self._lat_w, t0, last, w_v, u_v, g.lo, g.h, g.n, p.goal[0],
                     p.goal[1], p.target_radius(sol.a_p) ** 2, p.box_half_width, p.substeps,
                     p.decision_dt, TRAIN_GAMMA, REWARD_TARGET, PENALTY_PER_DISTANCE,
                     HIT_TIE_BREAK, self._correlated, sol.settings.within_step, q)
        if weights is None:
            return np.argmax(q.reshape(n, n_act), axis=1).astype(np.int64)
        q = q.reshape(n, weights.shape[0], n_act)
        return np.argmax(np.einsum("j,ija->ia", weights, q), axis=1).astype(np.int64)


def _node_pairs(nodes: np.ndarray, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(indices, weights), each (n, 2): psi as linear weights on its two nearest nodes
    (clamped at the ends)."""
    n = psi.shape[0]
    if nodes.shape[0] == 1:
        return np.zeros((n, 2), np.int64), np.column_stack([np.ones(n), np.zeros(n)])
    d = nodes[1] - nodes[0]
    u = np.clip((psi - nodes[0]) / d, 0.0, nodes.shape[0] - 1.0)
    i = np.minimum(np.floor(u).astype(np.int64), nodes.shape[0] - 2)
    f = u - i
    return np.column_stack([i, i + 1]), np.column_stack([1.0 - f, f])


class HeadingSequencePolicy:
    """A heading sequence replayed open loop (A*'s noise-free path under noise): heading k at
    decision k; after the sequence, the heading nearest the direction to G."""

    state_input = "exact"

    def __init__(self, headings: np.ndarray, physics: PhysicsParams):
        self.physics = physics
        self.angles = physics.action_angles()
        diff = np.angle(np.exp(1j * (np.asarray(headings, float)[:, None]
                                     - self.angles[None, :])))
        self.sequence = np.argmin(np.abs(diff), axis=1).astype(np.int64)

    def features(self, x: np.ndarray, y: np.ndarray, t: float, psi: np.ndarray) -> np.ndarray:
        return np.column_stack([x, y, np.full(x.shape[0], float(t)), psi])

    def act(self, states: np.ndarray, uniforms: np.ndarray | None = None) -> np.ndarray:
        n = states.shape[0]
        if n == 0:
            return np.zeros(0, np.int64)
        k = int(round(float(states[0, 2]) / self.physics.decision_dt))
        if k < self.sequence.shape[0]:
            return np.full(n, self.sequence[k], np.int64)
        gx, gy = self.physics.goal
        want = np.arctan2(gy - states[:, 1], gx - states[:, 0])
        diff = np.angle(np.exp(1j * (want[:, None] - self.angles[None, :])))
        return np.argmin(np.abs(diff), axis=1).astype(np.int64)


def simulate_training_mdp(policy: Any, physics: PhysicsParams, omega: float, a_p: float,
                          pe: float, n: int,
                          rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(outcome, end time) of n trajectories of the training MDP (the target disc ends them,
    the wall does not) under ``policy``, with the project's integrator at Pe label ``pe``:
    what the DP optimises, as the simulation stage's Swarm runs it. ``policy``: a DP
    controller, a heading sequence (deterministic) or a learned ``NumpyPolicy`` (its actions
    sampled, as in training and in the simulation stage: ``sabp.rollout.decide``)."""
    from sabp.rollout import decide
    from sabp.swarm import Swarm

    greedy = hasattr(policy, "features")  # the exact-state policies ignore uniforms
    swarm = Swarm(training_integrator(physics, omega, pe, a_p), n)
    while not swarm.done:
        swarm.step(policy.angles[decide(policy, swarm, physics, omega, rng, greedy)], rng)
    return swarm.outcome.copy(), swarm.end_time.copy()


# the columns of results/tables/noise_optimum.csv after a case's keys (docs/noise_optimum.md)
TABLE_COLUMNS = ("controller", "algorithm", "pe_train", "seed", "trajectories", "n_wall",
                 "T_w_mean", "T_w_std", "T_w_sem", "Y_w_mean", "Y_w_std", "success_rate",
                 "wall_rate", "dp_value", "dp_success", "dp_time")
LEARNER = "learner"  # the controller of the learners' rows
_SUMMARY_NAMES = {"n": "trajectories", "frac_target": "success_rate", "frac_wall": "wall_rate"}


def rollout_summary(optima: list[tuple[dict[str, Any], dict[str, float], Any]],
                    learners: list[tuple[dict[str, Any], dict[str, Any], Any]] = ()):
    """The table of results/tables/noise_optimum.csv: per case (its keys: omega, the physics
    axes, noise_reading, pe) and controller the simulation stage's statistics
    (``sabp.metrics.summary_table``: <T_w>, std T_w, std Y_w over the wall arrivals,
    ``success_rate`` = the target disc touched, ``wall_rate``), and the DP's own prediction
    (value, success, E[target time | success]) for the DP controllers.

    ``optima``: (case keys, predictions, rollout table with a ``controller`` column) of each
    case. ``learners``: (case keys, learner keys, rollout table) of each learned policy
    simulated at the case's Pe: its rows have controller ``learner`` and the learner's keys
    (``pe_train``, ``seed``, ``algorithm``, and its parameter axes other than the case's)."""
    import pandas as pd

    from sabp.metrics import summary_table

    rows = []
    for keys, predictions, table in optima:
        summary = summary_table(table, "controller")
        for row in summary.to_dict("records"):
            c = str(row["controller"])
            rows.append({**keys, **row, **{f"dp_{what}": predictions.get(f"{c}_{what}", math.nan)
                                           for what in ("value", "success", "time")}})
    for keys, learner, table in learners:
        (row,) = summary_table(table.assign(controller=LEARNER), "controller").to_dict("records")
        rows.append({**keys, **row, **learner})
    out = pd.DataFrame(rows).rename(columns=_SUMMARY_NAMES)
    # the case's keys in NoiseOptimumKey.keys' order (omega, the A* search's axes, the
    # reading, Pe) whatever order they come in (a file's provenance has them sorted)
    given = {k for keys, _, _ in [*optima, *learners] for k in keys}
    ends = ("omega", "noise_reading", "pe")
    case = ([k for k in ends[:1] if k in given] + sorted(given - set(ends))
            + [k for k in ends[1:] if k in given])
    extra = sorted({k for _, learner, _ in learners for k in learner} - set(TABLE_COLUMNS))
    for c in (*TABLE_COLUMNS, *extra):
        if c not in out:
            out[c] = math.nan
    # the DP controllers first (in CONTROLLERS' order, then the A* path), then the learners by
    # pe_train (inf first, as the paper's ladder) and seed
    order = {c: i for i, c in enumerate((*CONTROLLERS, "astar_replay"))}
    out["_c"] = out["controller"].map(lambda c: order.get(c, len(order)))
    out["_p"] = -out["pe_train"].astype(float)
    out = out.sort_values([*case, "_c", *extra, "_p", "seed"], kind="stable",
                          na_position="first")
    columns = [*TABLE_COLUMNS[:4], *extra, *TABLE_COLUMNS[4:]]
    return out[[*case, *columns]].reset_index(drop=True)


# ------------------------------------------------------------------------------------------
# Claim 6: the DP's controllers of (x, y, t) over the radii beside the learners' ladder
# the columns of results/tables/claim6_dp.csv after a comparison's keys (docs/noise_optimum.md)
CLAIM6_COLUMNS = ("controller", "pe_design", "seed", "esm_mean", "n_radii", "t_min",
                  "trajectories", "a_p_train", "success_rate", "T_w_mean", "T_w_std")
_NO_SEED = -1  # the DP rows' seed inside claim6_table (NaN in the table)


def claim6_table(comparisons: list[tuple[dict[str, Any], Any]], t_max: float, bins: int,
                 early_arrivals: str = "clip", a_p_train: float = 1.0):
    """The table of results/tables/claim6_dp.csv: per comparison (one noise reading, the DP
    rungs and the learners' ladder) and row (``controller``, ``pe_design``, ``seed``) the
    mean ESM over the radii on **common bins**: one T_min for every row of the comparison,
    the ``auto`` rule (``sabp.metrics.auto_t_min``: the smallest mean wall-arrival time over
    the radii) taken over all its rows together, ``t_max`` and ``bins`` as given
    (``sabp.metrics.metrics_by_group`` with that fixed T_min), and the simulation stage's
    statistics at the training radius ``a_p_train``: ``success_rate`` (the target disc
    touched before the wall), ``T_w_mean``, ``T_w_std`` (over the wall arrivals).

    ``comparisons``: (keys of the comparison, e.g. omega, noise_reading, pe_sim; a rollout
    table of all its rows: the simulation stage's columns plus ``controller``,
    ``pe_design`` (Pe_train for the learners), ``seed`` (NaN for the DP) and ``a_p``)."""
    import pandas as pd

    from sabp.metrics import comparison_metrics

    rows = []
    by = ["controller", "pe_design", "seed"]
    for keys, rollouts in comparisons:
        frame = rollouts.copy()
        frame["seed"] = frame["seed"].fillna(_NO_SEED).astype(np.int64)
        frame["pe_design"] = frame["pe_design"].astype(float)
        # one comparison: every row of it on the edges of the auto rule over all of them
        m = comparison_metrics(frame, comparison_keys=[], group_keys=by, t_min="auto",
                               t_max=t_max, bins=bins, early_arrivals=early_arrivals)
        summary, esm = m.summary, m.esm
        per_row = (esm.groupby(by, sort=False)
                   .agg(esm_mean=("esm", "mean"), n_radii=("esm", "count"),
                        t_min=("t_min", "first"))
                   .reset_index())
        at_ref = summary[np.isclose(summary["a_p"].astype(float), a_p_train)]
        at_ref = at_ref[[*by, "n", "frac_target", "T_w_mean", "T_w_std"]].rename(
            columns={"n": "trajectories", "frac_target": "success_rate"})
        part = per_row.merge(at_ref, on=by, how="left")
        part["a_p_train"] = float(a_p_train)
        for k, v in reversed(list(keys.items())):
            part.insert(0, k, v)
        rows.append(part)
    if not rows:
        return pd.DataFrame(columns=list(CLAIM6_COLUMNS))
    out = pd.concat(rows, ignore_index=True)
    key_cols = [c for c in out.columns if c not in CLAIM6_COLUMNS]
    # qmdp by pe_design (inf first, the paper's ladder), then observe_psi, then the learners
    order = {"qmdp": 0, "observe_psi": 1, LEARNER: 2}
    out["_c"] = out["controller"].map(lambda c: order.get(c, len(order)))
    out["_p"] = -out["pe_design"].astype(float)
    out = out.sort_values([*key_cols, "_c", "_p", "seed"], kind="stable")
    out["seed"] = out["seed"].astype(float).where(out["seed"] != _NO_SEED, math.nan)
    out["trajectories"] = out["trajectories"].astype("Int64")
    return out[[*key_cols, *CLAIM6_COLUMNS]].reset_index(drop=True)


def claim6_ladder(table: Any, level: float = 0.95):
    """Per (comparison, controller, pe_design) of a claim-6 table: ``esm_mean`` averaged
    over its rows (seeds for the learners, one row for a DP rung), ``n_seeds``, the std and
    a ``level`` t-interval over seeds (``esm_lo``, ``esm_hi``; NaN with one row)."""
    key_cols = [c for c in table.columns if c not in CLAIM6_COLUMNS]
    by = [*key_cols, "controller", "pe_design"]
    g = table.groupby(by, sort=False, dropna=False)["esm_mean"]
    out = g.agg(esm="mean", esm_std="std", n_seeds="count").reset_index()
    from sabp.stats import interval_half_width

    half = interval_half_width(out["esm_std"], out["n_seeds"], level)
    out["esm_lo"], out["esm_hi"] = out["esm"] - half, out["esm"] + half
    return out
