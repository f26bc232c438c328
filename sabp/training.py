"""A2C training of the steering policy, with checkpoints and exact resume.

One episode = N trajectories from S with the current policy, run to termination (target disc,
leaving the box, or T_max), in one compiled call (``_episode``: features, forward pass, action
draw, the shared integrator ``sabp.physics.advance_particles``, rewards). The update
(``a2c_update``) then backpropagates the loss of the paper's Appendix A by hand through the
episode's own activations (the weights do not change during an episode) and takes one Adam step.
No torch runs: the first weights are torch's initialisation computed in numpy
(``torch_linear_init``) and ``policy.pt`` is written in torch's format (``sabp.torch_file``).
The tests check the initialisation, the forward pass, the gradient and Adam against torch
(``tests/test_learner.py``).

Exact resume: a checkpoint (every ``checkpoint_every`` episodes, atomic, checksummed) holds
the weights, the optimiser state, the episode counter, the numpy generator state and the log
so far; a run restarted from it computes exactly what the uninterrupted run computes.

Restarts (``training.restarts``): K pilots of the run, each an ``A2CRun`` with its own seeds
and checkpoints, are scored by their greedy return in the training MDP and the best is
trained on (``train``; docs/physics.md, "Restarts").
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from sabp.checkpoint import load_newest_valid, save_checkpoint
from sabp.fastmath import NETWORK_FLAGS
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET, step_outcome, training_integrator
from sabp.params import STATE_INPUTS, PhysicsParams, TrainingParams, format_key
from sabp.physics import (
    NOISE_KEY_END,
    RUNNING,
    TARGET,
    Integrator,
    advance_particles,
)
from sabp.policy import (
    WEIGHT_NAMES,
    NumpyPolicy,
    accumulate_pair,
    aligned_empty,
    argmax_row,
    features_rows,
    forward_rows,
    n_features,
    pack_network,
    sample_row,
    softmax_weights,
    weight_shapes,
)
from sabp.run import (
    LogRow,
    Progress,
    TrainResult,
    report_stop,
    run_fingerprint,
    training_seed_sequence,
    write_run_outputs,
)

BACKWARD_ROWS = 8  # rows per block of the update's backward pass (even: _through_layer's pairs)


@dataclass
class Episode:
    """What one episode produced: the learning batch and the statistics to log.

    Rows are every (step, trajectory) visited, in time order. The activations are those of
    the forward pass that chose the actions; the weights do not change during an episode, so
    the update reuses them instead of running the network again.
    """

    states: np.ndarray  # (m, n_features) network inputs
    actions: np.ndarray  # (m,) int64
    rewards: np.ndarray  # (m,) unscaled
    traj: np.ndarray  # (m,) trajectory index of each row
    hidden1: np.ndarray  # (m, h1) activations of the forward pass
    hidden2: np.ndarray  # (m, h2)
    logits: np.ndarray  # (m, n_actions)
    weights: np.ndarray  # (m, n_actions) softmax numerators exp(logit - max logit), float32
    values: np.ndarray  # (m,) V(s) of the critic
    total_reward: np.ndarray  # (N,) undiscounted return per trajectory
    outcome: np.ndarray  # (N,) event codes
    end_time: np.ndarray  # (N,)


class EpisodeBuffers:
    """The arrays that episodes of n trajectories write: capacity n x max_decisions rows.

    The training loop allocates them once and passes them to every episode, whose arrays are
    then views of them, valid until the next episode: one allocation per run instead of a
    megabyte per episode, touched anew page by page.
    """

    def __init__(self, policy: NumpyPolicy, physics: PhysicsParams, n: int,
                 head: VonMisesHead | None = None):
        w = policy.w
        dtype = w[0].dtype
        cap = n * physics.max_decisions
        self.n = n
        # the network's rows on cache-line boundaries (aligned_empty)
        self.states = aligned_empty((cap, n_features(policy.state_input)), dtype)
        self.hidden1 = aligned_empty((cap, w[0].shape[0]), dtype)
        self.hidden2 = aligned_empty((cap, w[2].shape[0]), dtype)
        self.logits = aligned_empty((cap, policy.angles.shape[0]), dtype)
        self.weights = aligned_empty(self.logits.shape, dtype)
        self.values = aligned_empty(cap, dtype)
        self.actions = np.empty(cap, np.int64)
        self.rewards = np.empty(cap)
        self.traj = np.empty(cap, np.int64)
        self.outcome = np.empty(n, np.int8)
        self.end_time = np.empty(n)
        self.total_reward = np.empty(n)
        self.basis_t = np.zeros((0, 0), dtype) if head is None else head.basis_t

    def fit(self, policy: NumpyPolicy, physics: PhysicsParams, n: int,
            head: VonMisesHead | None) -> bool:
        """Whether these buffers take an episode of ``n`` trajectories of this policy."""
        w = policy.w
        return (self.n == n and self.states.shape == (n * physics.max_decisions,
                                                      n_features(policy.state_input))
                and self.states.dtype == w[0].dtype
                and self.hidden1.shape[1] == w[0].shape[0]
                and self.hidden2.shape[1] == w[2].shape[0]
                and self.logits.shape[1] == policy.angles.shape[0]
                and (self.basis_t.shape[0] == 0) == (head is None))


def run_episode(policy: NumpyPolicy, integrator: Integrator, n: int,
                rng: np.random.Generator, greedy: bool = False,
                head: VonMisesHead | None = None,
                buffers: EpisodeBuffers | None = None) -> Episode:
    """Simulate n trajectories from S with ``policy``; rewards as in Sec. 'Utilizing DRL'.

    One compiled call (``_episode``): features, forward pass, action draw, integrator and
    rewards of every decision step. The random stream is drawn in a fixed order per step:
    n_running uniforms for the actions, then the noise (none when noise-free or greedy
    actions draw nothing). With the von Mises ``head`` of ``policy``'s weights (training),
    the weights are the head's trainable ones and the logits come from its two outputs
    (``forward_rows`` with the head's basis); ``policy`` gives the angles and the state input.
    ``buffers`` (made for the same policy, physics, n and head) are written in place of new
    arrays.
    """
    physics = integrator.params
    if buffers is None:
        buffers = EpisodeBuffers(policy, physics, n, head)
    elif not buffers.fit(policy, physics, n, head):
        raise ValueError("run_episode: buffers made for another network, physics, n or head")
    b = buffers
    w = policy.w if head is None else head.trainable.views
    grid_cx, grid_cy = integrator.grid_centers
    m = _episode(
        n, *pack_network(*w), b.basis_t, policy.angles,
        STATE_INPUTS.index(policy.state_input),
        1.0 / physics.box_half_width, physics.t_max, integrator.omega, grid_cx, grid_cy,
        integrator.constants_before_normals, integrator.constants_after_normals,
        integrator.noisy, physics.heading_noise == "reset", physics.substeps,
        physics.decision_dt, physics.max_decisions, physics.start[0], physics.start[1],
        REWARD_TARGET, PENALTY_PER_DISTANCE, greedy, rng,
        b.states, b.hidden1, b.hidden2, b.logits, b.weights, b.values, b.actions, b.rewards,
        b.traj, b.outcome, b.end_time, b.total_reward)
    return Episode(states=b.states[:m], actions=b.actions[:m], rewards=b.rewards[:m],
                   traj=b.traj[:m], hidden1=b.hidden1[:m], hidden2=b.hidden2[:m],
                   logits=b.logits[:m], weights=b.weights[:m], values=b.values[:m],
                   total_reward=b.total_reward, outcome=b.outcome, end_time=b.end_time)


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _episode(n, w1t, b1, w2t, b2, wo, bo, basis_t, angles, feature_mode, inv_box, t_max,
             omega, grid_cx, grid_cy, before_normals, after_normals, noisy, reset_psi, substeps,
             decision_dt, max_decisions, start_x, start_y, reward_target, penalty, greedy, rng,
             states, hidden1, hidden2, logits, weights, values, actions, rewards, traj, outcome,
             end_time, total_reward):
    """The episode loop of ``run_episode``, compiled; returns the number of rows written.

    The weights as ``sabp.policy.pack_network`` lays them out. ``basis_t`` (r, n_actions)
    with r > 0: the output layer's policy rows are a low-rank policy layer's, logits =
    basis (wp h + bp) with basis = basis_t^T; an empty ``basis_t``: they are the softmax
    layer.
    """
    # the Integrator's constants_after_normals, by name (their order is advance_particles's)
    _wall_x, goal_x, goal_y, _target_r2, _box_half, _stop_wall, _stop_target = after_normals
    dt = decision_dt
    # running particles, compact
    ids = np.arange(n)
    x = np.full(n, start_x)
    y = np.full(n, start_y)
    psi = np.zeros(n)
    theta = np.empty(n)
    active = np.ones(n, np.bool_)
    event = np.zeros(n, np.int8)
    event_time = np.zeros(n)
    event_y = np.zeros(n)
    touched = np.zeros(n, np.bool_)
    total_reward[:] = 0.0
    no_normals = np.zeros(0, np.int64)
    n_run = n
    row = 0
    step = 0
    while n_run > 0:
        t = step * dt
        r0 = row
        features_rows(x[:n_run], y[:n_run], t, feature_mode, inv_box, t_max, omega, goal_x, goal_y,
                  states[r0:r0 + n_run])
        forward_rows(states[r0:r0 + n_run], w1t, b1, w2t, b2, wo, bo, basis_t,
                     hidden1[r0:r0 + n_run], hidden2[r0:r0 + n_run], logits[r0:r0 + n_run],
                     values[r0:r0 + n_run])
        # the softmax's numerators stay in ``weights`` for the update
        if greedy:
            for i in range(n_run):
                softmax_weights(logits[r0 + i], weights[r0 + i])
                actions[r0 + i] = argmax_row(logits[r0 + i])
        else:
            u = rng.random(n_run)
            for i in range(n_run):
                actions[r0 + i] = sample_row(logits[r0 + i], u[i], weights[r0 + i])
        for i in range(n_run):
            theta[i] = angles[actions[r0 + i]]
        normals = rng.integers(0, NOISE_KEY_END, size=n_run) if noisy else no_normals
        if reset_psi:
            psi[:n_run] = 0.0
        event[:n_run] = 0
        touched[:n_run] = False
        advance_particles(x[:n_run], y[:n_run], psi[:n_run], theta[:n_run], active[:n_run], t,
                 grid_cx[step], grid_cy[step], *before_normals, normals, *after_normals,
                 event[:n_run], event_time[:n_run], event_y[:n_run], touched[:n_run])
        step += 1
        keep = 0
        for i in range(n_run):
            ev, event_time[i], rewards[r0 + i] = step_outcome(
                event[i], event_time[i], step, x[i], y[i], dt, max_decisions, goal_x, goal_y,
                reward_target, penalty)
            traj[r0 + i] = ids[i]
            total_reward[ids[i]] += rewards[r0 + i]
            if ev == RUNNING:
                ids[keep] = ids[i]
                x[keep] = x[i]
                y[keep] = y[i]
                psi[keep] = psi[i]
                keep += 1
            else:
                k = ids[i]
                outcome[k] = ev
                end_time[k] = event_time[i]
        row += n_run
        n_run = keep
    return row


@nb.njit(cache=True, nogil=True)
def _episode_statistics(total_reward, outcome, end_time):
    """The log's (mean_return, mean_arrival_time, success_rate) of an episode: the arrival
    time is the mean over the trajectories that reached the target (NaN if none did)."""
    n = total_reward.shape[0]
    returns = 0.0
    arrivals = 0.0
    successes = 0
    for k in range(n):
        returns += total_reward[k]
        if outcome[k] == TARGET:
            arrivals += end_time[k]
            successes += 1
    mean_arrival = arrivals / successes if successes > 0 else math.nan
    return returns / n, mean_arrival, successes / n


def greedy_target_time(policy: NumpyPolicy, physics: PhysicsParams, omega: float,
                       a_p: float = 1.0) -> float:
    """Noise-free arrival time in the target disc under the greedy policy (inf if missed).

    The training MDP's objective (T_DRL of Fig. 3, compared with A*'s target time).
    """
    ep = run_episode(policy, training_integrator(physics, omega, math.inf, a_p), 1,
                     np.random.default_rng(0), greedy=True)  # greedy and noise-free: no draws
    return float(ep.end_time[0]) if ep.outcome[0] == TARGET else math.inf


def run_progress(training: TrainingParams, physics: PhysicsParams, omega: float) -> Progress:
    """The progress rows and budget of a run of any learner (``sabp.run.Progress``), its
    greedy evaluation the noise-free greedy episode of the training MDP
    (``greedy_target_time``)."""
    return Progress(training, lambda policy: greedy_target_time(policy, physics, omega,
                                                                training.a_p))


# --- the A2C update ---------------------------------------------------------------------------


class Parameters:
    """The actor-critic's weights in one flat vector, with a view per tensor (torch's names,
    order and shapes, ``WEIGHT_NAMES``), so that the optimiser is one loop over the vector."""

    def __init__(self, shapes: list[tuple[int, ...]], dtype=np.float32):
        self.shapes = [tuple(s) for s in shapes]
        sizes = [int(np.prod(s)) for s in self.shapes]
        self.flat = aligned_empty(sum(sizes), dtype)  # the tensors' rows on cache lines
        self.flat[:] = 0
        offsets = np.cumsum([0, *sizes])
        self.views = [self.flat[o:o + n].reshape(s)
                      for o, n, s in zip(offsets[:-1], sizes, self.shapes, strict=True)]

    def like(self, dtype=None) -> Parameters:
        """Zeros of the same shapes, in ``dtype`` (None: this vector's)."""
        return Parameters(self.shapes, self.flat.dtype if dtype is None else dtype)

    def as_dict(self) -> dict[str, np.ndarray]:
        return dict(zip(WEIGHT_NAMES, self.views, strict=True))


_SHARED_TENSORS = (0, 1, 2, 3, 6, 7)  # WEIGHT_NAMES other than the policy head's


class VonMisesHead:
    """The policy head of ``training.policy_head = "von_mises"``.

    The network's last policy layer gives two numbers (a, b) = U h + c instead of one logit
    per heading, and the logit of heading theta_k is a cos theta_k + b sin theta_k =
    kappa cos(theta_k - mu): a von Mises distribution discretised on the same headings, with
    preferred heading mu and concentration kappa = |(a, b)|. The MDP and its actions are
    the paper's; what changes is that neighbouring headings share what is learnt about one.

    The network's weights (``network``: the policy's live views, ``policy.npz``, ``policy.pt``)
    stay the full softmax layer, wp = B U and bp = B c with B = [cos theta, sin theta], so
    rollouts and files do not know the head; Adam updates ``trainable`` (U and c in place of
    wp and bp), which the checkpoints hold. In training, ``trainable`` is the live set: the
    episodes and the update read it, and the network's weights follow at ``expand``, which
    the training loop calls once, before it writes the policy.

    The concentration gain (``concentration_gain_final``) is an inverse temperature that the
    learner raises on a schedule, so that the policy ends near-deterministic whatever the
    strength of the gradient that would sharpen it. It is applied to the weights: before
    episode e, ``rescale`` multiplies U and c by gain(e) / gain(e - 1). Adam's steps on U, c
    are then steps in logit units at every gain; a gain that multiplied the logits instead
    (logits = g B U) made each step move the logits g times further, late in the run when
    the learning rate should be small (docs/experiments/what-converges.md).
    """

    def __init__(self, network: Parameters, angles: np.ndarray):
        self.network = network
        self.basis = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (n_actions, 2)
        # (2, n_actions) in the network's dtype, for the episode's forward pass and the
        # backward products
        self.basis_t = np.ascontiguousarray(self.basis.T.astype(network.flat.dtype))
        shapes = list(network.shapes)
        shapes[4], shapes[5] = (2, shapes[4][1]), (2,)
        self.trainable = Parameters(shapes, network.flat.dtype)
        self.grad = self.trainable.like()
        for i in _SHARED_TENSORS:
            self.trainable.views[i][...] = network.views[i]
        # two rows of torch's Linear(h, n_actions) initialisation: torch's Linear(h, 2)'s law
        self.trainable.views[4][...] = network.views[4][:2]
        self.trainable.views[5][...] = network.views[5][:2]
        self.expand()

    def rescale(self, factor: float) -> None:
        """Multiply (a, b), hence every logit, by ``factor``. The network's softmax layer
        follows at the next ``expand``: episodes compute their logits from U, c and the
        basis."""
        self.trainable.views[4][...] *= factor
        self.trainable.views[5][...] *= factor

    def expand(self) -> None:
        """The network's weights from the trainable ones."""
        for i in _SHARED_TENSORS:
            self.network.views[i][...] = self.trainable.views[i]
        self.network.views[4][...] = self.basis @ self.trainable.views[4]
        self.network.views[5][...] = self.basis @ self.trainable.views[5]


def policy_head(training: TrainingParams, network: Parameters,
                angles: np.ndarray) -> VonMisesHead | None:
    """The head ``training.policy_head`` asks for (None: the network's own softmax layer)."""
    if training.policy_head != "von_mises":
        return None
    return VonMisesHead(network, angles)


def concentration_gain_at(training: TrainingParams, episode: int) -> float:
    """The von Mises head's gain in ``episode``: geometric from 1 to
    ``concentration_gain_final`` at the learning rate's ``anneal_until``, then constant."""
    fraction = min(episode / training.anneal_until, 1.0)
    return float(training.concentration_gain_final ** fraction)


@dataclass
class Adam:
    """torch.optim.Adam (no weight decay, no amsgrad), on flat vectors; the moments in the
    weights' dtype (float32, as torch keeps them for float32 weights)."""

    m: np.ndarray
    v: np.ndarray
    step: int = 0
    beta1: float = 0.9
    beta2: float = 0.999
    eps: float = 1e-8

    @classmethod
    def zeros(cls, n: int, dtype=np.float32) -> Adam:
        return cls(np.zeros(n, dtype), np.zeros(n, dtype))

    def update(self, params: np.ndarray, grad: np.ndarray, lr: float,
               clip: float = 0.0) -> None:
        """One step on ``grad`` clipped to the global norm ``clip`` (0: not clipped), as
        torch's ``clip_grad_norm_`` then ``Adam.step``; ``grad`` itself is left as it is.
        (``a2c_update`` takes this step inside its one compiled call.)"""
        self.step += 1
        _adam_step(params, grad, self.m, self.v, self.step, lr, self.beta1, self.beta2,
                   self.eps, clip)


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _adam_step(params, grad, m, v, step, lr, beta1, beta2, eps, clip):
    """Adam's step on the gradient clipped to global norm ``clip`` (if > 0): torch's
    formulation (step_size = lr / bc1, denominator sqrt(v) / sqrt(bc2) + eps) and torch's
    clipping (the gradient times clip / (norm + 1e-6) when its norm exceeds clip), the scale
    applied in the step's own pass. The norm is summed in float64, the step is taken in the
    moments' dtype (float32: eight lanes per instruction)."""
    f = m.dtype.type
    sq = 0.0
    if clip > 0:
        for i in range(grad.shape[0]):
            sq += grad[i] * grad[i]
    norm = math.sqrt(sq)
    scale = f(clip / (norm + 1e-6) if clip > 0 and norm > clip else 1.0)
    b1 = f(beta1)
    b2 = f(beta2)
    c1 = f(1.0 - beta1)
    c2 = f(1.0 - beta2)
    step_size = f(lr / (1.0 - beta1**step))
    inv_sqrt_bc2 = f(1.0 / math.sqrt(1.0 - beta2**step))
    e = f(eps)
    for i in range(params.shape[0]):
        g = scale * grad[i]
        m[i] = b1 * m[i] + c1 * g
        v[i] = b2 * v[i] + c2 * g * g
        params[i] -= step_size * m[i] / (math.sqrt(v[i]) * inv_sqrt_bc2 + e)


@nb.njit(cache=True, nogil=True)
def gae_advantages(traj, rewards, values, gamma, lam, n):
    """A_t = sum_k (gamma lam)^k delta_{t+k}, delta_t = r_t + gamma V(s_{t+1}) - V(s_t).

    Rows in time order per trajectory; V = 0 after a terminal state (the target, leaving the
    box, the time limit: all terminal in the paper's MDP). lam = 1 gives the Monte-Carlo
    advantage G_t - V(s_t) of the paper's Appendix A.
    """
    adv = np.empty(rewards.shape[0])
    next_value = np.zeros(n)
    acc = np.zeros(n)
    for i in range(rewards.shape[0] - 1, -1, -1):
        k = traj[i]
        v = values[i]
        acc[k] = rewards[i] + gamma * next_value[k] - v + gamma * lam * acc[k]
        adv[i] = acc[k]
        next_value[k] = v
    return adv


@nb.njit(inline="always")
def _tensors(flat, n_in, n_h1, n_h2, r):
    """The eight tensors of a ``Parameters`` flat vector as views (WEIGHT_NAMES' order, torch's
    (out, in) shapes, r policy outputs)."""
    o1 = n_h1 * n_in
    o2 = o1 + n_h1
    o3 = o2 + n_h2 * n_h1
    o4 = o3 + n_h2
    o5 = o4 + r * n_h2
    o6 = o5 + r
    o7 = o6 + n_h2
    return (flat[:o1].reshape((n_h1, n_in)), flat[o1:o2], flat[o2:o3].reshape((n_h2, n_h1)),
            flat[o3:o4], flat[o4:o5].reshape((r, n_h2)), flat[o5:o6],
            flat[o6:o7].reshape((1, n_h2)), flat[o7:o7 + 1])


@nb.njit(inline="always")
def _outer_block(x, y, g):
    """g += x^T y for a block of rows (g[j, :] += sum_r x[r, j] y[r, :]): a weight
    gradient's share of BACKWARD_ROWS rows, as rank-1 updates over g's contiguous rows, the
    block's rows summed in registers (one load and store of g per BACKWARD_ROWS multiply-adds,
    no horizontal sums)."""
    for j in range(g.shape[0]):
        gj = g[j]
        for k in range(g.shape[1]):
            acc = gj[k]
            for r in range(BACKWARD_ROWS):
                acc += x[r, j] * y[r, k]
            gj[k] = acc


@nb.njit(inline="always")
def _through_tanh(h, d, g_bias):
    """d (a block's gradients at a tanh layer's outputs h) becomes that at its input,
    times 1 - h^2; the layer's bias gradient g_bias gathers it."""
    one = h.dtype.type(1.0)
    for r in range(h.shape[0]):
        for k in range(h.shape[1]):
            d[r, k] *= one - h[r, k] * h[r, k]
            g_bias[k] += d[r, k]


@nb.njit(inline="always")
def _through_layer(d_out, wt, d_in):
    """d_in = d_out wt for a block of rows (``accumulate_pair``, two rows per pass over
    wt's contiguous rows; wt is a torch weight (out, in): for the backward pass it is the
    forward pass's transposed layout)."""
    d_in[...] = 0.0
    for r in range(0, d_out.shape[0], 2):
        accumulate_pair(d_out[r], d_out[r + 1], wt, d_in[r], d_in[r + 1])


@nb.njit(inline="always")
def _rows(a, i, pad):
    """Rows i to i + BACKWARD_ROWS of ``a``: a view, or past its end ``pad`` with a's last
    rows and zeros below them."""
    if i + BACKWARD_ROWS <= a.shape[0]:
        return a[i:i + BACKWARD_ROWS]
    pad[...] = 0.0
    for r in range(a.shape[0] - i):
        for k in range(a.shape[1]):
            pad[r, k] = a[i + r, k]
    return pad


@nb.njit(inline="always")
def _policy_output_gradient(logit_row, weight_row, action, adv, coef_policy, coef_entropy,
                            scale, basis_t, d_out):
    """One row's gradient of coef_policy (-ln pi(a|s) A) - coef_entropy H(s), times
    ``scale``, with respect to the policy outputs, into ``d_out``; returns the row's
    (ln pi(a|s), H(s)).

    d/dz_j = coef_policy A (p_j - [j = a]) + coef_entropy p_j (ln p_j + H) for the logits
    z (an empty ``basis_t``), or that times the (r, n_actions) ``basis_t`` for a low-rank
    layer's r outputs (the von Mises head: r = 2), summed as it is formed. ``weight_row``:
    the episode's softmax numerators exp(z - max z). All in the logits' dtype (float32),
    each loop one vectorised pass over the row.
    """
    f = logit_row.dtype.type
    n_act = logit_row.shape[0]
    top = logit_row[0]
    for j in range(1, n_act):
        top = max(top, logit_row[j])
    total = f(0.0)
    for j in range(n_act):
        total += weight_row[j]
    log_z = top + math.log(total)
    inv_total = f(1.0) / total
    h = f(0.0)
    for j in range(n_act):
        h -= weight_row[j] * inv_total * (logit_row[j] - log_z)
    ca = f(coef_policy * adv)
    ce = f(coef_entropy)
    shift = h - log_z  # ln p_j + H = z_j + shift
    if basis_t.shape[0] == 0:
        for j in range(n_act):
            d_out[j] = scale * weight_row[j] * inv_total * (ca + ce * (logit_row[j] + shift))
        d_out[action] -= scale * ca
    else:
        for c in range(basis_t.shape[0]):
            bc = basis_t[c]
            acc = f(0.0)
            for j in range(n_act):
                acc += weight_row[j] * (ca + ce * (logit_row[j] + shift)) * bc[j]
            d_out[c] = scale * (acc * inv_total - ca * bc[action])
    return logit_row[action] - log_z, h


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _gradient(states, hidden1, hidden2, logits, weights, values, actions, adv_policy,
              value_target, coef_policy, coef_value, coef_entropy, basis_t, theta, grad):
    """Mean losses over the m rows and the gradient ``grad`` (flat, ``Parameters``' layout,
    of the weights ``theta``) of coef_policy L_pi + coef_value L_V - coef_entropy H:
    L_pi = -mean(ln pi(a|s) A), L_V = mean((target - V)^2), H = mean entropy of pi(.|s).

    The backward pass through the episode's own activations in one pass over the rows,
    BACKWARD_ROWS rows at a time (the last block padded with rows of zero gradient), in the
    network's dtype (float32): the block's gradients at the outputs
    (``_policy_output_gradient``, the value's), then at each layer's input, d W
    (``_through_layer``: the forward pass's loop, over W's contiguous rows), and through tanh
    (``_through_tanh``), while each weight gradient dW = d^T h gathers the block's rank-1
    updates over its contiguous rows (``_outer_block``; the first layer's gathered
    transposed, (inputs, h1), and written back at the end). ``basis_t`` (r, n_actions)
    non-empty: the policy layer is a low-rank layer's r outputs (the von Mises head's U, c,
    whose gradient is formed in place of the softmax layer's).
    """
    m, n_in = states.shape
    n_h1 = hidden1.shape[1]
    n_h2 = hidden2.shape[1]
    n_act = logits.shape[1]
    r = basis_t.shape[0] if basis_t.shape[0] > 0 else n_act
    f = theta.dtype.type
    dtype = theta.dtype
    _w1, _b1, w2, _b2, wp, _bp, wv, _bv = _tensors(theta, n_in, n_h1, n_h2, r)
    grad[:] = 0.0
    g1, gb1, g2, gb2, gp, gbp, gv, gbv = _tensors(grad, n_in, n_h1, n_h2, r)
    g1t = np.zeros((n_in, n_h1), dtype)
    block = BACKWARD_ROWS
    pad_x = np.empty((block, n_in), dtype)  # the last block's rows, padded
    pad_h1 = np.empty((block, n_h1), dtype)
    pad_h2 = np.empty((block, n_h2), dtype)
    d_p = np.empty((block, r), dtype)  # the block's gradients at the policy outputs,
    d_v = np.empty((block, 1), dtype)  # at the value,
    d_h2 = np.empty((block, n_h2), dtype)  # at the hidden layers' outputs, then inputs
    d_h1 = np.empty((block, n_h1), dtype)
    inv_m = 1.0 / m
    scale = f(inv_m)
    policy_loss = 0.0
    value_loss = 0.0
    entropy = 0.0
    for i in range(0, m, block):
        for s in range(block):
            row = i + s
            if row >= m:
                d_p[s] = 0.0
                d_v[s, 0] = 0.0
                continue
            logp_a, h = _policy_output_gradient(logits[row], weights[row], actions[row],
                                                adv_policy[row], coef_policy, coef_entropy,
                                                scale, basis_t, d_p[s])
            resid = value_target[row] - values[row]
            d_v[s, 0] = f(-2.0 * inv_m * coef_value * resid)
            policy_loss -= logp_a * adv_policy[row]
            value_loss += resid * resid
            entropy += h
        x = _rows(states, i, pad_x)
        h1 = _rows(hidden1, i, pad_h1)
        h2 = _rows(hidden2, i, pad_h2)
        # the output layer (policy rows, value row)
        _through_layer(d_p, wp, d_h2)
        for s in range(block):
            for k in range(n_h2):
                d_h2[s, k] += d_v[s, 0] * wv[0, k]
            for c in range(r):
                gbp[c] += d_p[s, c]
            gbv[0] += d_v[s, 0]
        _outer_block(d_p, h2, gp)
        _outer_block(d_v, h2, gv)
        # the hidden layers
        _through_tanh(h2, d_h2, gb2)
        _outer_block(d_h2, h1, g2)
        _through_layer(d_h2, w2, d_h1)
        _through_tanh(h1, d_h1, gb1)
        _outer_block(x, d_h1, g1t)
    for k in range(n_in):
        for j in range(n_h1):
            g1[j, k] = g1t[k, j]
    return policy_loss * inv_m, value_loss * inv_m, entropy * inv_m


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _a2c_step(states, hidden1, hidden2, logits, weights, values, actions, rewards, traj, n,
              reward_scale, gamma, gae_lambda, normalize, coef_policy, coef_value,
              coef_entropy, basis_t, theta, grad, clip, m, v, step, lr, beta1, beta2, eps):
    """The whole update of ``a2c_update`` in one compiled call: advantages (GAE on the
    scaled rewards, float64), the policy's advantage normalised if asked, the losses and
    gradient (``_gradient``), and Adam's step on the clipped gradient (``_adam_step``).
    Returns the (policy, value, entropy) losses."""
    rows = rewards.shape[0]
    scaled = np.empty(rows)
    for i in range(rows):
        scaled[i] = rewards[i] * reward_scale
    adv = gae_advantages(traj, scaled, values, gamma, gae_lambda, n)
    value_target = adv + values
    adv_policy = adv
    if normalize and rows > 1:
        adv_policy = (adv - adv.mean()) / (adv.std() + 1e-8)
    losses = _gradient(states, hidden1, hidden2, logits, weights, values, actions, adv_policy,
                       value_target, coef_policy, coef_value, coef_entropy, basis_t, theta,
                       grad)
    _adam_step(theta, grad, m, v, step, lr, beta1, beta2, eps, clip)
    return losses


def schedule(start: float, final: float | None, episode: int, anneal_episodes: int) -> float:
    """Linear from ``start`` at episode 0 to ``final`` at ``anneal_episodes``, then constant
    (None: constant ``start``)."""
    if final is None:
        return start
    return start + (final - start) * min(episode / anneal_episodes, 1.0)


def entropy_weight_at(training: TrainingParams, episode: int, adapted: float) -> float:
    """The entropy bonus's weight in ``episode``: the adapted weight where the learner holds
    a target entropy, else the linear schedule."""
    if training.entropy_target is not None:
        return adapted
    return schedule(training.entropy_weight, training.entropy_weight_final, episode,
                    training.entropy_anneal_until)


def adapt_entropy_weight(training: TrainingParams, episode: int, weight: float,
                         entropy: float) -> float:
    """Multiplicative controller: the weight grows while the batch's mean entropy is below
    the target (linear from entropy_target to entropy_target_final) and shrinks above it,
    kept in [1e-6, 1]."""
    target = schedule(training.entropy_target, training.entropy_target_final, episode,
                      training.entropy_anneal_until)
    weight *= math.exp(training.entropy_adapt_rate * (target - entropy))
    return min(max(weight, 1e-6), 1.0)


def a2c_update(params: Parameters, grad: Parameters, adam: Adam, ep: Episode,
               training: TrainingParams, episode: int,
               entropy_weight: float | None = None,
               head: VonMisesHead | None = None) -> tuple[float, float, float, float]:
    """One A2C step on one episode's batch; returns (policy, value, entropy, total) losses.

    1. advantages: GAE(lambda) on the scaled rewards and the critic's values (lambda = 1:
       A = G_t - V(s_t), the paper's Appendix A); the critic's target is A + V;
    2. the policy's advantage, optionally normalised over the batch (mean 0, std 1);
    3. losses and gradient of w_pi L_pi + w_V L_V - w_H H (w_H: ``entropy_weight``, else
       the entropy weight's schedule), into ``grad``;
    4. with a von Mises ``head``, the gradient of its trainable weights, into ``head.grad``
       (``grad`` is then not written), which Adam updates (the network's weights,
       ``params``, follow them at ``head.expand()``: the training loop calls it before
       writing the policy);
    5. gradient clipping by global norm (if ``grad_clip`` > 0; the gradient arrays keep
       the unclipped gradient);
    6. Adam with the learning rate on its schedule.

    All of it is one compiled call (``_a2c_step``), on the episode's own activations.
    """
    if entropy_weight is None:
        entropy_weight = entropy_weight_at(training, episode, training.entropy_weight)
    if head is None:  # the softmax layer: the gradient of the logits themselves
        trainable, basis = params, np.zeros((0, 0), ep.logits.dtype)
    else:
        trainable, grad, basis = head.trainable, head.grad, head.basis_t
    adam.step += 1
    lr = schedule(training.learning_rate, training.learning_rate_final, episode,
                  training.anneal_until)
    policy_loss, value_loss, entropy = _a2c_step(
        ep.states, ep.hidden1, ep.hidden2, ep.logits, ep.weights, ep.values, ep.actions,
        ep.rewards, ep.traj, ep.total_reward.shape[0], training.reward_scale, training.gamma,
        training.gae_lambda, training.normalize_advantage, training.policy_loss_weight,
        training.value_loss_weight, entropy_weight, basis, trainable.flat, grad.flat,
        training.grad_clip, adam.m, adam.v, adam.step, lr, adam.beta1, adam.beta2, adam.eps)
    total = (training.policy_loss_weight * policy_loss + training.value_loss_weight * value_loss
             - entropy_weight * entropy)
    return policy_loss, value_loss, entropy, total


class RestartSeeds(NamedTuple):
    """The seed sequences of a run with ``training.restarts`` pilots, children of the run's
    own (``training_seed_sequence``)."""

    pilots: list[tuple[np.random.SeedSequence, np.random.SeedSequence]]  # (init, episodes)
    evaluation: np.random.SeedSequence  # the noise of every pilot's scoring


def restart_seeds(seq: np.random.SeedSequence, restarts: int) -> RestartSeeds:
    """Pilot 0's (initial weights, episodes) sequences are the plain run's (``seq``'s first
    two children), so a run that chooses pilot 0 is the plain run; the scoring draws from
    child 2 and pilot k > 0 from child 2 + k (split in two): pilot k is the same in a run
    of any K > k. ``seq``: a fresh sequence (spawning counts its children)."""
    children = seq.spawn(2 + restarts)
    pilots = [(children[0], children[1])]
    pilots += [tuple(children[2 + k].spawn(2)) for k in range(1, restarts)]
    return RestartSeeds(pilots, children[2])


def greedy_return(policy: NumpyPolicy, integrator: Integrator, n: int,
                  seed_seq: np.random.SeedSequence) -> dict[str, Any]:
    """The greedy policy's mean return (undiscounted, unscaled: the training log's
    ``mean_return``), success rate and mean arrival time (None: no arrival) over ``n``
    trajectories of the training MDP ``integrator``, its noise drawn from ``seed_seq``
    (greedy actions draw nothing; noise-free, the n trajectories are the same one)."""
    ep = run_episode(policy, integrator, n, np.random.Generator(np.random.PCG64(seed_seq)),
                     greedy=True)
    mean_return, arrival, success = _episode_statistics(ep.total_reward, ep.outcome,
                                                        ep.end_time)
    return {"return": float(mean_return), "success_rate": float(success),
            "mean_arrival_time": None if math.isnan(arrival) else float(arrival)}


def choose_pilot(pilots: Sequence[Mapping[str, Any]]) -> int:
    """Index of the best pilot: the highest ``return``, a pilot that stopped early (its
    ``stop``) after every one that did not, ties to the lowest index (NaN: the lowest
    return)."""
    def rank(k: int) -> tuple[bool, float]:
        r = float(pilots[k]["return"])
        return (not pilots[k]["stop"], -math.inf if math.isnan(r) else r)

    best = 0
    for k in range(1, len(pilots)):
        if rank(k) > rank(best):  # strictly better: a tie keeps the lower index
            best = k
    return best


class A2CRun:
    """One learner's state along its episodes: the weights (with the von Mises head's
    trainable set), Adam, the episodes' generator, the log, the entropy controller's weight
    and the progress rows; ``train_to`` trains it on, writing checkpoints; ``restore``
    continues from one. A plain run is one of these; with restarts each pilot is one and the
    chosen pilot's continues."""

    def __init__(self, physics: PhysicsParams, training: TrainingParams, omega: float,
                 pe_train: float, init_seq: np.random.SeedSequence,
                 episode_seq: np.random.SeedSequence):
        self.training = training
        angles = physics.action_angles()
        self.params = initial_parameters(n_features(training.state_input), training.hidden,
                                         angles.shape[0], init_seq)
        self.grad = self.params.like()
        self.head = policy_head(training, self.params, angles)
        # what Adam and checkpoints hold
        self.trainable = self.head.trainable if self.head is not None else self.params
        self.adam = Adam.zeros(self.trainable.flat.shape[0], self.trainable.flat.dtype)
        self.rng = np.random.Generator(np.random.PCG64(episode_seq))
        self.log: list[LogRow] = []
        self.adapted_entropy_weight = training.entropy_weight  # the controller's state
        self.episode = 0  # episodes done
        self.policy = NumpyPolicy(self.params.as_dict(), angles, training.state_input,
                                  physics)  # live views
        self.integrator = training_integrator(physics, omega, pe_train, training.a_p)
        self.buffers = EpisodeBuffers(self.policy, physics, training.trajectories_per_episode,
                                      self.head)
        self.progress = run_progress(training, physics, omega)

    @property
    def stopped(self) -> str:
        """Why the run stopped early (Progress.STOPS), "" if it did not."""
        return self.log[-1].stop if self.log else ""

    def restore(self, state: Mapping[str, Any]) -> None:
        """Continue from a checkpoint's ``state`` (``checkpoint_state``)."""
        self.trainable.flat[:] = state["params"]
        if self.head is not None:
            self.head.expand()
        self.adam = Adam(state["adam_m"].astype(self.adam.m.dtype),
                         state["adam_v"].astype(self.adam.v.dtype), int(state["adam_step"]))
        self.rng.bit_generator.state = state["numpy_rng"]
        rows = state["log"]
        if isinstance(rows, bytes):  # pickled on its own (see checkpoint_state)
            rows = pickle.loads(rows)
        self.log = [LogRow(*row) for row in rows]
        self.adapted_entropy_weight = float(state["entropy_weight"])
        self.episode = int(state["episode"])
        self.progress.restore(state.get("progress"))

    def resume(self, ckdir: Path, fingerprint: str, label: str) -> dict[str, Any] | None:
        """Restore the newest valid checkpoint of ``fingerprint`` in ``ckdir``; returns its
        state (None: there is none, the run starts at episode 0)."""
        state = load_newest_valid(ckdir, fingerprint)
        if state is not None:
            self.restore(state)
            print(f"sabp: resuming {label} from episode {self.episode}", file=sys.stderr)
        return state

    def checkpoint_state(self, fingerprint: str) -> dict[str, Any]:
        """What a checkpoint holds to continue this run exactly (``restore``)."""
        return {
            "fingerprint": fingerprint, "episode": self.episode,
            "params": self.trainable.flat.copy(),
            "adam_m": self.adam.m.copy(), "adam_v": self.adam.v.copy(),
            "adam_step": self.adam.step, "numpy_rng": self.rng.bit_generator.state,
            # the log as one bytes object: torch.save's pickler calls a Python hook per
            # object, 2.8 CPU s per 20,000-episode training for the rows, 0.6 s this way
            "log": pickle.dumps([tuple(r) for r in self.log], protocol=pickle.HIGHEST_PROTOCOL),
            "entropy_weight": self.adapted_entropy_weight,
            **({"progress": self.progress.state()} if self.progress.active else {}),
        }

    def greedy_policy(self) -> NumpyPolicy:
        """The policy with the network's weights of now (training reads only the head's
        trainable set, from which they follow)."""
        if self.head is not None:
            self.head.expand()
        return self.policy

    def train_to(self, until: int, ckdir: Path, fingerprint: str, label: str,
                 extra: Mapping[str, Any] | None = None, progress_every: int = 0) -> int:
        """Train episodes ``self.episode`` to ``until`` (fewer if the run stops early),
        checkpointing in ``ckdir`` every ``checkpoint_every`` episodes, at ``until`` and at
        a stop, with ``extra`` in every checkpoint; returns the episodes trained."""
        training, head = self.training, self.head
        if self.stopped:  # a run that stopped early and was killed before its outputs
            return 0
        start = self.episode
        t_start = time.perf_counter()
        for episode in range(start, until):
            if head is not None and episode > 0 and training.concentration_gain_final != 1.0:
                # the weights hold gain(episode - 1), from the last update or the checkpoint
                head.rescale(concentration_gain_at(training, episode)
                             / concentration_gain_at(training, episode - 1))
            ep = run_episode(self.policy, self.integrator, training.trajectories_per_episode,
                             self.rng, head=head, buffers=self.buffers)
            entropy_weight = entropy_weight_at(training, episode, self.adapted_entropy_weight)
            losses = a2c_update(self.params, self.grad, self.adam, ep, training, episode,
                                entropy_weight, head)
            if training.entropy_target is not None:
                self.adapted_entropy_weight = adapt_entropy_weight(
                    training, episode, self.adapted_entropy_weight, losses[2])
            row = LogRow(episode,
                         *_episode_statistics(ep.total_reward, ep.outcome, ep.end_time),
                         *losses, int(ep.rewards.shape[0]), entropy_weight)
            row = self.progress.record(row, self.greedy_policy, lambda: self.trainable.flat)
            self.log.append(row)
            done = self.episode = episode + 1
            if done % training.checkpoint_every == 0 or done == until or row.stop:
                save_checkpoint(ckdir, done, {**self.checkpoint_state(fingerprint),
                                              **(extra or {})},
                                keep=training.keep_checkpoints)
            if row.stop:
                report_stop(label, row)
                break
            if progress_every and done % progress_every == 0:
                rate = (done - start) / (time.perf_counter() - t_start)
                recent = self.log[-progress_every:]
                print(f"episode {done}: success {np.mean([r.success_rate for r in recent]):.2f} "
                      f"arrival {np.nanmean([r.mean_arrival_time for r in recent]):.3f} "
                      f"({rate:.0f} episodes/s)", file=sys.stderr)
        return self.episode - start


PILOTS_FOLDER = "pilot-{k}"  # a pilot's checkpoints, in the run's checkpoints folder


def _canonical(table: list[dict[str, Any]] | None) -> list[dict[str, Any]] | None:
    """The pilots' table as fresh JSON values: pickle writes a string that another part of
    the metadata holds too (a key such as "episodes") as a reference to it, so the table made
    in this process and the one read from a checkpoint would pickle to other bytes."""
    return None if table is None else json.loads(json.dumps(table))


def train(physics: PhysicsParams, training: TrainingParams, omega: float, pe_train: float,
          seed: int, outdir: str | os.PathLike, provenance: dict[str, Any] | None = None,
          progress_every: int = 0, axes: Mapping[str, Any] | None = None) -> TrainResult:
    """Train one policy; resume from ``outdir/checkpoints`` when a valid checkpoint exists.
    ``axes``: the run's parameter-axis values (``sabp.workflow_grid.RunKey.axes``), keys of
    its seeds.

    With ``training.restarts`` K > 1: K pilots (``restart_seeds``) train the first
    ``pilot_episodes`` episodes of the run's schedules, each resumable from its own
    checkpoints (``checkpoints/pilot-<k>``); each is scored by its greedy policy's mean
    return over ``pilot_evaluations`` trajectories of the training MDP (``greedy_return``,
    the same noise for all), the best (``choose_pilot``) is written as the run's
    checkpoint at that episode with the pilots' table, and trained on to ``episodes``. The
    table is in every later checkpoint and in the outputs' metadata (``pilots``).

    Writes ``policy.pt`` (state dict + metadata), ``policy.npz`` (torch-free weights) and
    ``train_log.parquet`` (one row per episode of the chosen run) into ``outdir``.
    """
    outdir = Path(outdir)
    ckdir = outdir / "checkpoints"
    fingerprint = run_fingerprint(physics, training, omega, pe_train, seed,
                                  (provenance or {}).get("code_version"))
    seeds = restart_seeds(training_seed_sequence(omega, pe_train, seed, axes),
                          training.restarts)

    def new_run(k: int) -> A2CRun:
        return A2CRun(physics, training, omega, pe_train, *seeds.pilots[k])

    run = new_run(0)
    state = run.resume(ckdir, fingerprint, str(outdir))
    resumed_from = None if state is None else run.episode
    episodes_run = 0
    pilots = None if state is None else _canonical(state.get("pilots"))
    if training.restarts > 1 and state is None:
        pilots, chosen, episodes_run = [], None, 0
        for k in range(training.restarts):
            pilot = new_run(k)
            label = f"{outdir} pilot {k}"
            pilot.resume(ckdir / PILOTS_FOLDER.format(k=k), fingerprint, label)
            episodes_run += pilot.train_to(training.pilot_until,
                                           ckdir / PILOTS_FOLDER.format(k=k), fingerprint,
                                           label, progress_every=progress_every)
            score = greedy_return(pilot.greedy_policy(), pilot.integrator,
                                  training.pilot_evaluations, seeds.evaluation)
            pilots.append({"pilot": k, "episodes": pilot.episode, **score,
                           "stop": pilot.stopped})
            print(f"sabp: {label}: greedy return {score['return']:.4f} (success "
                  f"{score['success_rate']:.2f} over {training.pilot_evaluations} "
                  f"trajectories)", file=sys.stderr)
            if choose_pilot(pilots) == k:
                run, chosen = pilot, k
        for row in pilots:
            row["chosen"] = row["pilot"] == chosen
        pilots = _canonical(pilots)
        print(f"sabp: {outdir}: pilot {chosen} continues", file=sys.stderr)
        # the choice, made once: from here the run resumes as the chosen pilot's state
        save_checkpoint(ckdir, run.episode,
                        {**run.checkpoint_state(fingerprint), "pilots": pilots},
                        keep=training.keep_checkpoints)
    extra = None if pilots is None else {"pilots": pilots}
    episodes_run += run.train_to(training.episodes, ckdir, fingerprint, str(outdir), extra,
                                 progress_every)

    policy = run.greedy_policy()  # the network's weights from the trained head
    meta = {**(provenance or {}), "omega": float(omega), "pe_train": format_key(pe_train),
            "seed": int(seed), "episodes": training.episodes, "fingerprint": fingerprint,
            "training": training.to_dict(), **(extra or {})}
    outputs = write_run_outputs(outdir, run.params.as_dict(), policy, run.log, physics, meta)
    return TrainResult(*outputs, episodes_run=episodes_run, resumed_from=resumed_from,
                       pilots=pilots)


def initial_parameters(n_in: int, hidden: tuple[int, int], n_actions: int,
                       seed_seq: np.random.SeedSequence) -> Parameters:
    """torch's default initialisation of the network (nn.Linear), seeded from ``seed_seq``,
    computed without torch (``torch_linear_init``): a training job need not import it."""
    seed = int(seed_seq.generate_state(1, dtype=np.uint64)[0] >> 1)  # torch.manual_seed's
    shapes = {k: weight_shapes(n_in, hidden, n_actions)[k] for k in WEIGHT_NAMES}
    params = Parameters(list(shapes.values()))
    for dst, values in zip(params.views, torch_linear_init(shapes, seed), strict=True):
        dst[...] = values
    return params


# torch's uniform_ on a float32 tensor: 24 random bits per value, u (to - from) + from
_UNIFORM_BITS = 24


def torch_linear_init(shapes: Mapping[str, tuple[int, ...]], seed: int) -> list[np.ndarray]:
    """The tensors ``torch.manual_seed(seed)`` and nn.Linear's ``reset_parameters`` give, in
    ``shapes``' order (module order: each layer's weight, then its bias), as float32.

    torch's CPU generator is MT19937 seeded with ``seed``'s low 32 bits (init_genrand);
    ``uniform_(lo, hi)`` turns each 32-bit word w into u = (w & (2^24 - 1)) 2^-24 and
    u (hi - lo) + lo, fused (one rounding: torch's AVX2 kernel contracts it; exact in
    float64 here, then rounded once, so these are the same on every machine, where torch's
    own would differ on a CPU it serves with its kernel without FMA). The weight's bound is
    kaiming_uniform_'s with a = sqrt(5), the bias's 1/sqrt(fan_in).
    ``tests/test_learner.py`` checks the bits against torch.
    """
    names = list(shapes)
    sizes = [math.prod(shapes[k]) for k in names]
    generator = np.random.MT19937(0)
    generator._legacy_seeding(seed & 0xFFFFFFFF)  # init_genrand, as torch's mt19937
    words = generator.random_raw(sum(sizes)).astype(np.uint32)
    out, start = [], 0
    for name, size in zip(names, sizes, strict=True):
        fan_in = shapes[name.rsplit(".", 1)[0] + ".weight"][1]  # the layer's input width
        if name.endswith("weight"):
            gain = math.sqrt(2.0 / (1 + math.sqrt(5) ** 2))  # calculate_gain("leaky_relu")
            bound = math.sqrt(3.0) * (gain / math.sqrt(fan_in))
        else:
            bound = 1 / math.sqrt(fan_in)
        lo, hi = np.float32(-bound), np.float32(bound)
        u = ((words[start:start + size] & np.uint32((1 << _UNIFORM_BITS) - 1))
             .astype(np.float32) * np.float32(2.0 ** -_UNIFORM_BITS))
        values = u.astype(np.float64) * np.float64(hi - lo) + np.float64(lo)
        out.append(values.astype(np.float32).reshape(shapes[name]))
        start += size
    return out
