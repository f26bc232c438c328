"""n training particles, each on its own clock, stepped by one compiled call (no gymnasium).

The state of the Gymnasium environments (``sabp.envs.rotating_barrier``): the training MDP of
``sabp.training._episode`` with the actions given from outside. A decision step advances the
chosen particles with the shared integrator ``sabp.physics.advance_particles`` (particles on the
same clock in one call, as the episode does), then scores them with
``sabp.mdp.step_outcome`` and writes their next observation with the policy's own feature
kernel."""

from __future__ import annotations

import numba as nb
import numpy as np

from sabp.checks import check_choice
from sabp.fastmath import NETWORK_FLAGS
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET, step_outcome, training_integrator
from sabp.params import STATE_INPUTS, PhysicsParams
from sabp.physics import RUNNING, advance_particles
from sabp.policy import features_rows, n_features, state_features


class ParticleBatch:
    """n independent episodes of the training MDP; particle i draws its noise from rngs[i].

    Noise: a stepping particle draws its noise key of the decision from its own generator
    (none when noise-free), the same draw as ``Integrator.draw_normals`` for one particle in
    a one-trajectory training episode, so particle i with generator g follows exactly
    ``run_episode(..., n=1, rng=g)`` given the same actions.
    """

    def __init__(self, physics: PhysicsParams, omega: float, pe_train: float, a_p: float,
                 state_input: str, n: int):
        check_choice("state_input", state_input, STATE_INPUTS)
        self.physics = physics
        self.omega = float(omega)
        self.a_p = float(a_p)
        self.state_input = state_input
        self.integrator = training_integrator(physics, omega, pe_train, a_p)
        self.angles = physics.action_angles()
        self.n = int(n)
        self.n_features = n_features(state_input)
        self.x = np.full(n, physics.start[0])
        self.y = np.full(n, physics.start[1])
        self.psi = np.zeros(n)
        self.steps = np.zeros(n, np.int64)  # decisions taken in the current episode
        self.obs = np.empty((n, self.n_features), np.float32)  # the policy's dtype
        self.rewards = np.zeros(n)
        self.events = np.zeros(n, np.int8)
        self.end_times = np.zeros(n)
        # particle i's noise key of one step (sabp.physics.advance_particles)
        self._noise = np.zeros(n if self.integrator.noisy else 0, np.int64)

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Put the particles of ``mask`` (all when None) back at S at t = 0."""
        sel = slice(None) if mask is None else mask
        p = self.physics
        self.x[sel] = p.start[0]
        self.y[sel] = p.start[1]
        self.psi[sel] = 0.0
        self.steps[sel] = 0
        self.events[sel] = RUNNING
        self.obs[sel] = state_features(self.x[sel], self.y[sel], 0.0, p, self.state_input,
                                       self.omega)

    def step(self, actions: np.ndarray, stepping: np.ndarray,
             rngs: list[np.random.Generator]) -> None:
        """One decision for the particles of ``stepping`` (bool mask) with heading indices
        ``actions``; fills obs, rewards, events, end_times of those particles."""
        integ = self.integrator
        p = self.physics
        if integ.noisy:
            for i in np.flatnonzero(stepping):
                self._noise[i] = integ.draw_normals(rngs[i], 1)[0]
        grid_cx, grid_cy = integ.grid_centers
        _step_batch(self.x, self.y, self.psi, self.steps, np.asarray(actions, np.int64),
                    np.asarray(stepping, np.bool_), self._noise, self.angles, grid_cx, grid_cy,
                    integ.constants_before_normals, integ.constants_after_normals, integ.noisy,
                    p.heading_noise == "reset", p.substeps, p.decision_dt, p.max_decisions,
                    REWARD_TARGET, PENALTY_PER_DISTANCE, STATE_INPUTS.index(self.state_input),
                    1.0 / p.box_half_width, p.t_max, self.omega, self.obs, self.rewards,
                    self.events, self.end_times)

    def observation_bound(self) -> float:
        """Largest |x| / L, |y| / L an observation can show: a particle is in the box until
        its last substep, which moves it at most dt (v0 + largest drift) further."""
        p = self.physics
        reach = p.substep_dt * p.v0 * (1.0 + p.barrier_strength / self.a_p)
        return (p.box_half_width + reach) / p.box_half_width


# the flags of sabp.training._episode: step_outcome (inlined) then gives the same bits
@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _step_batch(x, y, psi, steps, actions, stepping, noise, angles, grid_cx, grid_cy,
                before_normals, after_normals, noisy, reset_psi, substeps, decision_dt,
                max_decisions, reward_target, penalty, feature_mode, inv_box, t_max, omega,
                obs, rewards, events, end_times):
    """Advance the stepping particles by one decision, grouped by clock (one ``advance_particles``
    call per distinct step index, in compact arrays as in the training episode)."""
    # the Integrator's constants_after_normals, by name (their order is advance_particles's)
    _wall_x, goal_x, goal_y, _target_r2, _box_half, _stop_wall, _stop_target = after_normals
    sel = np.flatnonzero(stepping)
    order = sel[np.argsort(steps[sel], kind="mergesort")]  # stable: index order per clock
    m_max = order.shape[0]
    xs = np.empty(m_max)
    ys = np.empty(m_max)
    ps = np.empty(m_max)
    th = np.empty(m_max)
    active = np.ones(m_max, np.bool_)
    ev = np.zeros(m_max, np.int8)
    evt = np.zeros(m_max)
    evy = np.zeros(m_max)
    touched = np.zeros(m_max, np.bool_)
    feats = np.empty((m_max, obs.shape[1]), obs.dtype)
    keys = np.empty(m_max if noisy else 0, np.int64)
    g = 0
    while g < m_max:
        k = steps[order[g]]
        h = g
        while h < m_max and steps[order[h]] == k:
            h += 1
        m = h - g
        for j in range(m):
            i = order[g + j]
            xs[j] = x[i]
            ys[j] = y[i]
            ps[j] = 0.0 if reset_psi else psi[i]
            th[j] = angles[actions[i]]
            ev[j] = 0
            touched[j] = False
            if noisy:
                keys[j] = noise[i]
        t0 = k * decision_dt
        advance_particles(xs[:m], ys[:m], ps[:m], th[:m], active[:m], t0, grid_cx[k], grid_cy[k],
                 *before_normals, keys[:m], *after_normals,
                 ev[:m], evt[:m], evy[:m], touched[:m])
        for j in range(m):
            i = order[g + j]
            x[i] = xs[j]
            y[i] = ys[j]
            psi[i] = ps[j]
            steps[i] = k + 1
            e, end_times[i], rewards[i] = step_outcome(
                ev[j], evt[j], k + 1, xs[j], ys[j], decision_dt, max_decisions, goal_x,
                goal_y, reward_target, penalty)
            events[i] = e
            if e == RUNNING:
                end_times[i] = (k + 1) * decision_dt
        features_rows(xs[:m], ys[:m], (k + 1) * decision_dt, feature_mode, inv_box, t_max, omega,
                  goal_x, goal_y, feats[:m])
        for j in range(m):
            obs[order[g + j]] = feats[j]
        g = h
