"""The stochastic DP: backward induction over the decisions of an episode on the (x, y, psi)
grid (``solve``), its solution (``NoiseOptimum``) and the transitions' fit error."""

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
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET
from sabp.noise_optimum.psi import PsiChain, psi_chain
from sabp.noise_optimum.settings import (
    EXIT_KIND,
    HIT_TIE_BREAK,
    RUNNING_KIND,
    TARGET_KIND,
    TRAIN_GAMMA,
    NoiseOptimumSettings,
)
from sabp.noise_optimum.transitions import (
    Grid,
    fit_transitions,
    harmonic_table,
    make_grid,
    phase_schedule,
)
from sabp.params import PhysicsParams, omega_key
from sabp.physics import Integrator

__all__ = [
    "NoiseOptimum",
    "bilinear",
    "check_inputs",
    "fit_error",
    "grad_dot",
    "segment_hit",
    "solve",
]


# ------------------------------------------------------------------------------------------
# numba kernels
@nb.njit(inline="always")
def segment_hit(x0, y0, x1, y1, goal_x, goal_y, r2, box, substeps, segment_test):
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
        return TARGET_KIND, f, x0 + f * dx, y0 + f * dy
    if f_exit <= 1.0:
        return EXIT_KIND, f_exit, x0 + f_exit * dx, y0 + f_exit * dy
    return RUNNING_KIND, 1.0, x1, y1


@nb.njit(inline="always")
def _cell(x, y, lo, inv_h, n):
    """(i, k, fu, fv): the grid cell of (x, y) and the position in it, clamped to the grid."""
    u = (x - lo) * inv_h
    v = (y - lo) * inv_h
    i = min(max(int(math.floor(u)), 0), n - 2)
    k = min(max(int(math.floor(v)), 0), n - 2)
    return i, k, min(max(u - i, 0.0), 1.0), min(max(v - k, 0.0), 1.0)


@nb.njit(inline="always")
def bilinear(field, j, x, y, lo, inv_h, n):
    """field[j] (n x n nodes, [ix, iy]) at (x, y), bilinear; clamped to the grid."""
    i, k, fu, fv = _cell(x, y, lo, inv_h, n)
    return ((1.0 - fu) * ((1.0 - fv) * field[j, i, k] + fv * field[j, i, k + 1])
            + fu * ((1.0 - fv) * field[j, i + 1, k] + fv * field[j, i + 1, k + 1]))


@nb.njit(inline="always")
def grad_dot(field, j, x, y, nx, ny, lo, inv_h, n):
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
                        kind, f, x1, y1 = segment_hit(x0, y0, xe[g, ja], ye[g, ja], goal_x,
                                                   goal_y, r2, box, substeps, segment_test)
                        kinds[g, ja] = kind
                        fr[g, ja] = f
                        xe[g, ja] = x1
                        ye[g, ja] = y1
                elif last:
                    for ja in range(n_ja):
                        kinds[g, ja] = RUNNING_KIND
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
        acc += lat_w[g] * bilinear(w_v, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
    if correlated:
        acc += grad_dot(u_v, j, xc, yc, nx, ny, lo, inv_h, n)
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
        if kind == TARGET_KIND:
            q += wg * (-decision_dt + reward_target - tie * fr[g, ja])
        elif kind == EXIT_KIND or last:
            q += wg * (-decision_dt - penalty * math.hypot(xe[g, ja] - goal_x,
                                                           ye[g, ja] - goal_y))
        else:
            q += wg * (-decision_dt + gamma * bilinear(w_v, j, xe[g, ja], ye[g, ja], lo,
                                                        inv_h, n))
            running += wg
    if correlated and running > 0.0:
        q += gamma * running * grad_dot(u_v, j, xc, yc, nx, ny, lo, inv_h, n)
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
        kind = kinds[g, ja] if events else RUNNING_KIND
        wg = lat_w[g]
        if kind == TARGET_KIND:
            s_out += wg
            m_out += wg * (t_k + fr[g, ja] * decision_dt)
        elif not (kind == EXIT_KIND or last):
            s_out += wg * bilinear(w_s, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
            m_out += wg * bilinear(w_m, j, xe[g, ja], ye[g, ja], lo, inv_h, n)
            running += wg
    if correlated and running > 0.0:
        s_out += running * grad_dot(u_s, j, xc, yc, nx, ny, lo, inv_h, n)
        m_out += running * grad_dot(u_m, j, xc, yc, nx, ny, lo, inv_h, n)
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
    at_start = [float(bilinear(f, j0, sx, sy, grid.lo, 1.0 / grid.h, n)) for f in fields]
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
