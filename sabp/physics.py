"""The rotating barrier and the integrator of one decision step.

One integrator serves training, the simulation stage and A*: ``advance`` moves every active
particle through one decision step of ``substeps`` Euler substeps (exact Ornstein-Uhlenbeck
update for the heading fluctuation psi), and stops a particle at the first event inside the
step (wall crossing, target disc, leaving the box). The barrier's shape (force, potential,
largest drift) is ``sabp.barrier``'s; this module moves it round its orbit. Conventions:
docs/physics.md.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sabp.barrier import drift_factors
from sabp.fastmath import EXP_NEG_ZMAX, INTEGRATOR_FLAGS, mix64, normal_pair, sincos_f32
from sabp.params import PhysicsParams

# Event codes written by the integrator (per particle, per decision step).
RUNNING = 0
WALL = 1
TARGET = 2
OUTSIDE_BOX = 3
TIME_LIMIT = 4  # set by the caller when the clock runs out
OUTCOME_NAMES = {RUNNING: "running", WALL: "wall", TARGET: "target", OUTSIDE_BOX: "outside_box",
                 TIME_LIMIT: "time_limit"}


def barrier_center(params: PhysicsParams, omega: float, t: float | np.ndarray):
    """Peak position x_c(t) = r_orbit (cos wt, sin wt)."""
    t = np.asarray(t, dtype=float)
    return params.r_orbit * np.cos(omega * t), params.r_orbit * np.sin(omega * t)


def potential(params: PhysicsParams, omega: float, x, y, t):
    """U(x, t) = U0 u(|x - x_c|^2 / 2 sigma^2) inside the cutoff, 0 outside (u the barrier's
    profile: ``sabp.barrier``)."""
    cx, cy = barrier_center(params, omega, t)
    r2 = (np.asarray(x) - cx) ** 2 + (np.asarray(y) - cy) ** 2
    return params.barrier.potential(r2)


def force(params: PhysicsParams, omega: float, x, y, t):
    """F = -grad U (analytic), in units of U0 per length."""
    cx, cy = barrier_center(params, omega, t)
    dx = np.asarray(x, dtype=float) - cx
    dy = np.asarray(y, dtype=float) - cy
    mag = params.barrier.force_factor(dx * dx + dy * dy)
    return mag * dx, mag * dy


NOISE_KEY_END = 1 << 62  # a particle's noise key of a decision step is in [0, NOISE_KEY_END)
_CHUNK = 256  # particles advanced together (their state stays in L1 cache)


@nb.njit(cache=True, nogil=True, **INTEGRATOR_FLAGS)
def advance_particles(x, y, psi, theta_pref, active, t0, centers_x, centers_y, dt, v0, kappa_over_a,
             inv_two_sigma2, inv_sigma2, cutoff2, shape, alpha, noise_std_exact, noise,
             wall_x, goal_x, goal_y, target_r2, box_l, stop_at_wall, stop_at_target,
             event, event_time, event_y, touched_target):
    """Advance active particles by one decision step in place.

    centers_x/y[s] is the barrier peak at t0 + s dt (s = 0..substeps-1). ``noise`` holds one
    random key per particle (int64, ``Integrator.draw_normals``), or is empty for the
    noise-free case (no draws at all): particle i's normals of the step are the pairs
    ``normal_pair(mix64(noise[i]), c)``, c = 0, 1, ..., one pair for substeps 2c and 2c + 1,
    computed here (counter-based: no stream to keep, and a loop over the chunk vectorises).
    The target disc is tested on every substep; the wall crossing is interpolated linearly
    inside the substep. Particles are taken a chunk at a time with the substep loop outside
    the particle loop, and each substep has three passes: a branch-free Euler pass
    (vectorised by the compiler), the heading noise (branch-free too) and a cheap scalar pass
    for the events.
    """
    n = x.shape[0]
    substeps = centers_x.shape[0]
    noisy = noise.shape[0] > 0
    decay = math.exp(-alpha * dt)
    fast_exp = cutoff2 * inv_two_sigma2 <= EXP_NEG_ZMAX
    f_scale = kappa_over_a * inv_sigma2
    idx = np.empty(_CHUNK, np.int64)
    xs = np.empty(_CHUNK)
    ys = np.empty(_CHUNK)
    xn = np.empty(_CHUNK)
    yn = np.empty(_CHUNK)
    ps = np.empty(_CHUNK)
    cths = np.empty(_CHUNK)
    sths = np.empty(_CHUNK)
    exs = np.empty(_CHUNK)
    eys = np.empty(_CHUNK)
    fs = np.empty(_CHUNK)
    alive = np.empty(_CHUNK, np.bool_)
    seeds = np.empty(_CHUNK if noisy else 0, np.uint64)
    z_even = np.empty(seeds.shape[0], np.float32)
    z_odd = np.empty(seeds.shape[0], np.float32)
    i = 0
    while i < n:
        m = 0
        while i < n and m < _CHUNK:
            if active[i]:
                idx[m] = i
                xs[m] = x[i]
                ys[m] = y[i]
                ps[m] = psi[i]
                cths[m] = math.cos(theta_pref[i])
                sths[m] = math.sin(theta_pref[i])
                exs[m] = v0 * math.cos(theta_pref[i] + psi[i])
                eys[m] = v0 * math.sin(theta_pref[i] + psi[i])
                alive[m] = True
                if noisy:
                    seeds[m] = mix64(np.uint64(noise[i]))
                m += 1
            i += 1
        n_alive = m
        for s in range(substeps):
            if n_alive == 0:
                break
            cxs = centers_x[s]
            cys = centers_y[s]
            # pass 1: Euler step for the whole chunk (finished particles are moved too and
            # ignored; branch-free so that it vectorises)
            drift_factors(xs, ys, cxs, cys, m, f_scale, inv_two_sigma2, cutoff2, fast_exp, shape,
                          fs)
            for j in range(m):
                ddx = xs[j] - cxs
                ddy = ys[j] - cys
                f = fs[j]
                xn[j] = xs[j] + dt * (exs[j] + f * ddx)
                yn[j] = ys[j] + dt * (eys[j] + f * ddy)
            # pass 2: heading noise for the next substep (branch-free, polynomial sin/cos in
            # float32 so that it vectorises eight lanes wide; psi itself stays float64;
            # finished particles keep their psi)
            if noisy:
                if s % 2 == 0:  # the pair of normals of substeps s and s + 1
                    c = s // 2
                    for j in range(m):
                        z_even[j], z_odd[j] = normal_pair(seeds[j], c)
                zs = z_even if s % 2 == 0 else z_odd
                for j in range(m):
                    p_new = ps[j] * decay + noise_std_exact * np.float64(zs[j])
                    sin_psi, cos_psi = sincos_f32(p_new)  # float32: 1e-6 of a unit vector
                    live = alive[j]
                    ps[j] = p_new if live else ps[j]
                    exs[j] = v0 * (cths[j] * cos_psi - sths[j] * sin_psi) if live else exs[j]
                    eys[j] = v0 * (sths[j] * cos_psi + cths[j] * sin_psi) if live else eys[j]
            # pass 3: events (scalar)
            for j in range(m):
                if not alive[j]:
                    continue
                xi = xs[j]
                yi = ys[j]
                xj = xn[j]
                yj = yn[j]
                if stop_at_wall and xj >= wall_x and xi < wall_x:
                    k = idx[j]
                    frac = (wall_x - xi) / (xj - xi)
                    yw = yi + frac * (yj - yi)
                    event[k] = 1
                    event_time[k] = t0 + (s + frac) * dt
                    event_y[k] = yw
                    gx = wall_x - goal_x
                    gy = yw - goal_y
                    if gx * gx + gy * gy <= target_r2:
                        touched_target[k] = True
                    xs[j] = wall_x
                    ys[j] = yw
                    alive[j] = False
                    n_alive -= 1
                    continue
                xs[j] = xj
                ys[j] = yj
                gx = xj - goal_x
                gy = yj - goal_y
                if gx * gx + gy * gy <= target_r2:
                    k = idx[j]
                    touched_target[k] = True
                    if stop_at_target:
                        event[k] = 2
                        event_time[k] = t0 + (s + 1) * dt
                        event_y[k] = yj
                        alive[j] = False
                        n_alive -= 1
                        continue
                if xj > box_l or xj < -box_l or yj > box_l or yj < -box_l:
                    k = idx[j]
                    event[k] = 3
                    event_time[k] = t0 + (s + 1) * dt
                    event_y[k] = yj
                    alive[j] = False
                    n_alive -= 1
        for j in range(m):
            k = idx[j]
            x[k] = xs[j]
            y[k] = ys[j]
            psi[k] = ps[j]


class Integrator:
    """Decision-step integrator for a batch of particles of one radius and noise level."""

    def __init__(self, params: PhysicsParams, omega: float, a_p: float, pe: float,
                 stop_at_wall: bool, stop_at_target: bool):
        if a_p <= 0:
            raise ValueError(f"a_p must be > 0, got {a_p!r}")
        if not pe > 0:
            raise ValueError(f"Pe must be > 0 (inf for no noise), got {pe!r}")
        self.params = params
        self.omega = float(omega)
        self.a_p = float(a_p)
        # the Pe label's rates in our time unit (physics.noise_reading, decision 9)
        self.alpha, self.pe = params.heading_noise_rates(float(pe), float(a_p))
        self.noisy = math.isfinite(self.pe)
        self.stop_at_wall = bool(stop_at_wall)
        self.stop_at_target = bool(stop_at_target)
        self.dt = params.substep_dt
        self._substep_offsets = np.arange(params.substeps) * self.dt
        # Barrier peak on every substep of the decision grid k Delta t (k < max_decisions):
        # the same for all particles and all episodes, so computed once.
        grid = (np.arange(params.max_decisions)[:, None] * params.decision_dt
                + self._substep_offsets[None, :])
        self._grid_cx = params.r_orbit * np.cos(self.omega * grid)
        self._grid_cy = params.r_orbit * np.sin(self.omega * grid)
        a = self.alpha
        # Exact OU update over a substep: var(psi) -> 1/(alpha Pe) (persistent mode).
        self.noise_std_exact = (math.sqrt((1.0 - math.exp(-2.0 * a * self.dt)) / (a * self.pe))
                                if self.noisy else 0.0)
        self._no_normals = np.zeros(0, np.int64)
        # advance_particles's arguments that do not change from step to step, in its order: those
        # before ``normals`` and those after it (the compiled training episode uses them too)
        p = params
        inv_two_sigma2, cutoff2, _, shape = p.barrier.kernel_constants()
        self.constants_before_normals = (
            self.dt, p.v0, p.drift_coefficient / self.a_p, inv_two_sigma2,
            1.0 / p.sigma**2, cutoff2, shape, self.alpha, self.noise_std_exact)
        self.constants_after_normals = (
            p.wall_x, p.goal[0], p.goal[1], p.target_radius(self.a_p) ** 2, p.box_half_width,
            self.stop_at_wall, self.stop_at_target)

    @property
    def grid_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """Barrier peak (x, y) on every substep of decision k: arrays (max_decisions, substeps)."""
        return self._grid_cx, self._grid_cy

    def draw_normals(self, rng: np.random.Generator | None, n: int) -> np.ndarray:
        """The noise of one decision step for n particles: one random key each (int64 in
        [0, 2^62)), from which ``advance_particles`` derives the particle's normals of the step
        (counter-based, ``sabp.fastmath.normal_pair``); none when noise-free."""
        if not self.noisy:
            return self._no_normals
        return rng.integers(0, NOISE_KEY_END, size=n)

    def advance(self, x, y, psi, theta_pref, active, t0: float, normals, event, event_time,
                event_y, touched_target) -> None:
        """Move all active particles through the decision step [t0, t0 + Delta t)."""
        p = self.params
        k = round(t0 / p.decision_dt)
        if 0 <= k < self._grid_cx.shape[0] and t0 == k * p.decision_dt:
            cx, cy = self._grid_cx[k], self._grid_cy[k]
        else:
            times = t0 + self._substep_offsets
            cx = p.r_orbit * np.cos(self.omega * times)
            cy = p.r_orbit * np.sin(self.omega * times)
        if p.heading_noise == "reset":
            psi[active] = 0.0  # e <- e_pref at every decision (the paper's literal reading)
        advance_particles(x, y, psi, theta_pref, active, float(t0), cx, cy,
                 *self.constants_before_normals, normals, *self.constants_after_normals,
                 event, event_time, event_y, touched_target)
