"""psi, the Ornstein-Uhlenbeck fluctuation of the heading, as a Markov chain on nodes: the
Rouwenhorst chain of its update per decision, with its moments within a step."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sabp.noise_optimum.settings import NoiseOptimumSettings
from sabp.params import PhysicsParams

__all__ = [
    "PsiChain",
    "StepMoments",
    "psi_chain",
    "rouwenhorst",
    "step_moments",
]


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
