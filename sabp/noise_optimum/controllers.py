"""The DP's controllers in the simulation stage (``DPPolicy``: one-step lookahead with the real
integrator from the particle's exact state), A*'s headings replayed open loop, and a
simulation of the training MDP under any of them."""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from sabp.checks import check_choice
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET, training_integrator
from sabp.noise_optimum.dp import NoiseOptimum, bilinear, grad_dot, segment_hit
from sabp.noise_optimum.settings import (
    CONTROLLERS,
    EXIT_KIND,
    HIT_TIE_BREAK,
    RUNNING_KIND,
    TARGET_KIND,
    TRAIN_GAMMA,
)
from sabp.params import PhysicsParams
from sabp.physics import OUTSIDE_BOX, TARGET
from sabp.rollout import decide
from sabp.swarm import Swarm

__all__ = [
    "DPPolicy",
    "HeadingSequencePolicy",
    "simulate_training_mdp",
]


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
            kind, f, x1, y1 = RUNNING_KIND, 1.0, xc + lat[g] * nx, yc + lat[g] * ny
            if within:
                kind, f, x1, y1 = segment_hit(x0[r], y0[r], x1, y1, goal_x, goal_y, r2, box,
                                           substeps, True)
            if kind == TARGET_KIND:
                qg = -decision_dt + reward_target - tie * f
            elif kind == EXIT_KIND or last:
                qg = -decision_dt - penalty * math.hypot(x1 - goal_x, y1 - goal_y)
            else:
                acc = 0.0
                for c in range(row_nodes.shape[1]):
                    wgt = row_wts[r, c]
                    if wgt > 0.0:
                        acc += wgt * bilinear(w_v, row_nodes[r, c], x1, y1, lo, inv_h, n)
                qg = -decision_dt + gamma * acc
                running += lat_w[g]
            q += lat_w[g] * qg
        if correlated and running > 0.0:
            acc = 0.0
            for c in range(row_nodes.shape[1]):
                wgt = row_wts[r, c]
                if wgt > 0.0:
                    acc += wgt * grad_dot(u_v, row_nodes[r, c], xc, yc, nx, ny, lo, inv_h, n)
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
        check_choice("controller", controller, CONTROLLERS)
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
    greedy = hasattr(policy, "features")  # the exact-state policies ignore uniforms
    swarm = Swarm(training_integrator(physics, omega, pe, a_p), n)
    while not swarm.done:
        swarm.step(policy.angles[decide(policy, swarm, physics, omega, rng, greedy)], rng)
    return swarm.outcome.copy(), swarm.end_time.copy()
