"""A2C training of the steering policy, with checkpoints and exact resume.

One episode = N trajectories from S with the current policy, run to termination (target disc,
leaving the box, or T_max), in one compiled call (``_episode``: features, forward pass, action
draw, the shared integrator ``sabp.physics._advance``, rewards). The update (``a2c_update``)
then backpropagates the loss of the paper's Appendix A by hand through the episode's own
activations (the weights do not change during an episode) and takes one Adam step; torch only
initialises the weights and writes ``policy.pt``. The tests check the forward pass, the
gradient and Adam against torch (``tests/test_learner.py``).

Exact resume: a checkpoint (every ``checkpoint_every`` episodes, atomic, checksummed) holds
the weights, the optimiser state, the episode counter, the numpy generator state and the log
so far; a run restarted from it computes exactly what the uninterrupted run computes.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numba as nb
import numpy as np
import pandas as pd

from sabp.checkpoint import load_newest_valid, save_checkpoint
from sabp.fastmath import NETWORK_FLAGS
from sabp.io import atomic_write, write_parquet
from sabp.io import provenance as make_provenance
from sabp.params import STATE_INPUTS, PhysicsParams, TrainingParams, format_key, omega_key
from sabp.physics import (
    NOISE_KEY_END,
    OUTSIDE_BOX,
    RUNNING,
    TARGET,
    TIME_LIMIT,
    Integrator,
    _advance,
)
from sabp.policy import (
    WEIGHT_NAMES,
    NumpyPolicy,
    _features,
    argmax_row,
    build_network,
    forward_rows,
    n_features,
    numpy_views,
    pack_network,
    sample_row,
    softmax_weights,
    weight_shapes,
)
from sabp.seeding import seed_sequence

REWARD_TARGET = 100.0  # +100 for reaching the target domain
PENALTY_PER_DISTANCE = 100.0  # -100 R_g for leaving the box or running out of time


class LogRow(NamedTuple):
    """One row of a training log (``train_log.parquet``): an episode of any learner."""

    episode: int
    mean_return: float
    mean_arrival_time: float  # over the trajectories that reached the target (NaN: none)
    success_rate: float
    policy_loss: float
    value_loss: float
    entropy: float
    total_loss: float
    decision_steps: int
    entropy_weight: float
    # progress rows only (training.eval_every_steps; NaN elsewhere): the greedy policy's
    # noise-free time to the target (inf: missed) and the run's training wall time so far
    greedy_target_time: float = math.nan
    wall_time_s: float = math.nan
    stop: str = ""  # the last row of a run that stopped early: why (Progress.STOPS)


LOG_COLUMNS = LogRow._fields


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
    weights: np.ndarray  # (m, n_actions) softmax numerators exp(logit - max logit) per row
    values: np.ndarray  # (m,) V(s) of the critic
    total_reward: np.ndarray  # (N,) undiscounted return per trajectory
    outcome: np.ndarray  # (N,) event codes
    end_time: np.ndarray  # (N,)


def training_integrator(physics: PhysicsParams, omega: float, pe: float,
                        a_p: float) -> Integrator:
    """The environment of training: episodes end in the target disc, not at the wall."""
    return Integrator(physics, omega, a_p, pe, stop_at_wall=False, stop_at_target=True)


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
        self.states = np.empty((cap, n_features(policy.state_input)), dtype)
        self.hidden1 = np.empty((cap, w[0].shape[0]), dtype)
        self.hidden2 = np.empty((cap, w[2].shape[0]), dtype)
        self.logits = np.empty((cap, policy.angles.shape[0]), dtype)
        self.weights = np.empty(self.logits.shape)
        self.values = np.empty(cap, dtype)
        self.actions = np.empty(cap, np.int64)
        self.rewards = np.empty(cap)
        self.traj = np.empty(cap, np.int64)
        self.outcome = np.empty(n, np.int8)
        self.end_time = np.empty(n)
        self.total_reward = np.empty(n)
        self.basis = np.zeros((0, 0), dtype) if head is None else head.basis_network_dtype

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
                and (self.basis.shape[0] == 0) == (head is None))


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
        n, *pack_network(*w), b.basis, policy.angles,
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


@nb.njit(inline="always")
def step_outcome(event, event_time, steps_done, x, y, decision_dt, max_decisions, goal_x, goal_y,
                 reward_target, penalty):
    """(event, end time, reward) of one particle's decision step, (x, y) its position after it.

    The clock turns a running particle into TIME_LIMIT after ``max_decisions`` steps; the
    reward is -Delta t, plus ``reward_target`` in the target disc, minus ``penalty`` R_g on
    leaving the box or at the time limit (docs/physics.md, decision 7). Shared by the training
    episode and the Gymnasium environment (``sabp.envs``), which must compile it with the same
    fastmath flags to give the same bits.
    """
    ev = event
    t_end = event_time
    if ev == RUNNING and steps_done >= max_decisions:
        ev = TIME_LIMIT
        t_end = steps_done * decision_dt
    r = -decision_dt
    if ev == TARGET:
        r += reward_target
    elif ev == OUTSIDE_BOX or ev == TIME_LIMIT:
        r -= penalty * math.hypot(x - goal_x, y - goal_y)
    return ev, t_end, r


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _episode(n, w1t, b1, w2t, b2, wo, bo, basis, angles, feature_mode, inv_box, t_max,
             omega, grid_cx, grid_cy, before_normals, after_normals, noisy, reset_psi, substeps,
             decision_dt, max_decisions, start_x, start_y, reward_target, penalty, greedy, rng,
             states, hidden1, hidden2, logits, weights, values, actions, rewards, traj, outcome,
             end_time, total_reward):
    """The episode loop of ``run_episode``, compiled; returns the number of rows written.

    The weights as ``sabp.policy.pack_network`` lays them out. ``basis`` (n_actions, r) with
    r > 0: the output layer's policy rows are a low-rank policy layer's, logits = basis
    (wp h + bp); an empty ``basis``: they are the softmax layer.
    """
    # the Integrator's constants_after_normals, by name (their order is _advance's)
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
        _features(x[:n_run], y[:n_run], t, feature_mode, inv_box, t_max, omega, goal_x, goal_y,
                  states[r0:r0 + n_run])
        forward_rows(states[r0:r0 + n_run], w1t, b1, w2t, b2, wo, bo, basis,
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
        _advance(x[:n_run], y[:n_run], psi[:n_run], theta[:n_run], active[:n_run], t,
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


class Progress:
    """A run's progress rows and wall-clock budget (``training.eval_every_steps``,
    ``wall_budget_s``), the same for every learner: after each log row, ``after`` counts the
    row's decision steps; at every ``eval_every_steps`` it measures the greedy policy's time
    to the target and the training wall time (summed over resumes, from each process's
    first row on), and says whether the run stops there: its wall time reached the budget,
    or it diverged (non-finite weights, or an infinite loss) or collapsed (entropy below
    ``COLLAPSED_ENTROPY`` nats while most trajectories miss the target). Without
    ``eval_every_steps`` only the budget is checked, at every row. Where the run stops
    depends on the machine's speed; the rows before it do not."""

    STOPS = ("wall_budget", "diverged", "entropy_collapse")
    COLLAPSED_ENTROPY = 1e-3

    def __init__(self, training: TrainingParams, physics: PhysicsParams, omega: float,
                 state: Mapping[str, Any] | None = None):
        self.every, self.budget = training.eval_every_steps, training.wall_budget_s
        self.physics, self.omega, self.a_p = physics, omega, training.a_p
        self.restore(state)

    def restore(self, state: Mapping[str, Any] | None) -> None:
        """Continue from ``state`` (``Progress.state`` of a checkpoint; None: the start)."""
        state = state or {}
        self.steps = int(state.get("steps", 0))
        self.next_eval = int(state.get("next_eval", self.every or 0))
        self.wall_before = float(state.get("wall_time_s", 0.0))
        self.started = time.perf_counter()
        # the clock runs from the end of the process's first row: the compilation of the
        # kernels (about 18 s on a cold numba cache, 1 s warm) is not training
        self.clock_started = False

    @property
    def active(self) -> bool:
        return self.every is not None or self.budget is not None

    def wall_time(self) -> float:
        return self.wall_before + (time.perf_counter() - self.started)

    def state(self) -> dict[str, Any]:
        """For the checkpoints (the wall time so far: a resumed run keeps its budget)."""
        return {"steps": self.steps, "next_eval": self.next_eval,
                "wall_time_s": self.wall_time()}

    def after(self, decision_steps: int, policy: Callable[[], NumpyPolicy],
              weights: Callable[[], np.ndarray], total_loss: float, entropy: float,
              success_rate: float) -> tuple[float, float, str]:
        """The row's (greedy_target_time, wall_time_s, stop); ``policy`` and ``weights``
        give the current policy and its flat weights (called only at a progress row)."""
        self.steps += int(decision_steps)
        if not self.clock_started:
            self.clock_started = True
            self.started = time.perf_counter()
        due = self.every is not None and self.steps >= self.next_eval
        if not (due or (self.every is None and self.budget is not None)):
            return math.nan, math.nan, ""
        wall = self.wall_time()
        greedy = math.nan
        stop = ""
        # NaN losses before a first update (SB3's rows) are no divergence; NaN gradients
        # leave non-finite weights
        if not np.isfinite(weights()).all() or math.isinf(total_loss):
            stop = "diverged"
        elif due:
            while self.next_eval <= self.steps:
                self.next_eval += self.every
            greedy = greedy_target_time(policy(), self.physics, self.omega, self.a_p)
            if entropy < self.COLLAPSED_ENTROPY and success_rate < 0.5:
                stop = "entropy_collapse"
        if not stop and self.budget is not None and wall >= self.budget:
            stop = "wall_budget"
        return greedy, wall, stop

    def record(self, row: LogRow, policy: Callable[[], NumpyPolicy],
               weights: Callable[[], np.ndarray]) -> LogRow:
        """``row`` with its progress fields (``after``); unchanged when neither setting is."""
        if not self.active:
            return row
        greedy, wall, stop = self.after(row.decision_steps, policy, weights, row.total_loss,
                                        row.entropy, row.success_rate)
        return row._replace(greedy_target_time=greedy, wall_time_s=wall, stop=stop)


def report_stop(outdir: str | os.PathLike, row: LogRow) -> None:
    """The log line of a run that stopped early (Progress)."""
    print(f"sabp: {outdir}: stopped after {row.episode + 1} rows ({row.stop}): wall time "
          f"{row.wall_time_s:.1f} s, entropy {row.entropy:.3g}, success {row.success_rate:.2f}, "
          f"total loss {row.total_loss:.3g}", file=sys.stderr)


# --- the A2C update ---------------------------------------------------------------------------


class Parameters:
    """The actor-critic's weights in one flat vector, with a view per tensor (torch's names,
    order and shapes, ``WEIGHT_NAMES``), so that the optimiser is one loop over the vector."""

    def __init__(self, shapes: list[tuple[int, ...]], dtype=np.float32):
        self.shapes = [tuple(s) for s in shapes]
        sizes = [int(np.prod(s)) for s in self.shapes]
        self.flat = np.zeros(sum(sizes), dtype)
        offsets = np.cumsum([0, *sizes])
        self.views = [self.flat[o:o + n].reshape(s)
                      for o, n, s in zip(offsets[:-1], sizes, self.shapes, strict=True)]

    def like(self, dtype=np.float64) -> Parameters:
        return Parameters(self.shapes, dtype)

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
    the learning rate should be small (docs/physics.md, "What converges").
    """

    def __init__(self, network: Parameters, angles: np.ndarray):
        self.network = network
        self.basis = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (n_actions, 2)
        # in the network's dtype, for the episode's forward pass and the backward products
        self.basis_network_dtype = self.basis.astype(network.flat.dtype)
        self.basis_t = np.ascontiguousarray(self.basis_network_dtype.T)  # (2, n_actions)
        shapes = list(network.shapes)
        shapes[4], shapes[5] = (2, shapes[4][1]), (2,)
        self.trainable = Parameters(shapes, network.flat.dtype)
        self.grad = self.trainable.like(np.float64)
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
    """torch.optim.Adam (no weight decay, no amsgrad), on flat vectors."""

    m: np.ndarray
    v: np.ndarray
    step: int = 0
    beta1: float = 0.9
    beta2: float = 0.999
    eps: float = 1e-8

    @classmethod
    def zeros(cls, n: int) -> Adam:
        return cls(np.zeros(n), np.zeros(n))

    def update(self, params: np.ndarray, grad: np.ndarray, lr: float) -> None:
        self.step += 1
        _adam_step(params, grad, self.m, self.v, self.step, lr, self.beta1, self.beta2,
                   self.eps)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _adam_step(params, grad, m, v, step, lr, beta1, beta2, eps):
    # torch's formulation: step_size = lr / bc1, denominator sqrt(v) / sqrt(bc2) + eps
    step_size = lr / (1.0 - beta1**step)
    sqrt_bc2 = math.sqrt(1.0 - beta2**step)
    for i in range(params.shape[0]):
        m[i] = beta1 * m[i] + (1.0 - beta1) * grad[i]
        v[i] = beta2 * v[i] + (1.0 - beta2) * grad[i] * grad[i]
        params[i] -= step_size * m[i] / (math.sqrt(v[i]) / sqrt_bc2 + eps)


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


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _output_gradients(logits, weights, values, actions, adv_policy, value_target, coef_policy,
                      coef_value, coef_entropy, basis_t, d_head, d_values):
    """Mean losses over the rows, and the gradient of
    coef_policy L_pi + coef_value L_V - coef_entropy H with respect to the network's outputs:
    L_pi = -mean(ln pi(a|s) A), L_V = mean((target - V)^2), H = mean entropy of pi(.|s).
    d/dz_j: coef_policy A (p_j - [j = a]) + coef_entropy p_j (ln p_j + H_s), over m rows.
    ``weights``: the episode's softmax numerators of the logits (``Episode.weights``).

    ``d_head`` (m, r) receives the gradient of the policy layer's outputs: the logits' own
    (r = n_actions) for an empty ``basis_t``, else that of a low-rank layer's r outputs,
    d_logits basis, where ``basis_t`` is the (r, n_actions) transpose of its basis, without
    an (m, n_actions) array (the von Mises head: r = 2).
    """
    m, n_act = logits.shape
    low_rank = basis_t.shape[0] > 0
    inv_m = 1.0 / m
    logp = np.empty(n_act)
    prob = np.empty(n_act)
    d_logit = np.empty(n_act)  # the row's gradient of the logits, times m
    policy_loss = 0.0
    value_loss = 0.0
    entropy = 0.0
    for s in range(m):
        top = logits[s, 0]
        for j in range(1, n_act):
            top = max(top, logits[s, j])
        total = 0.0
        for j in range(n_act):
            total += weights[s, j]
        inv_total = 1.0 / total
        log_z = top + math.log(total)
        h = 0.0
        for j in range(n_act):
            prob[j] = weights[s, j] * inv_total
            logp[j] = logits[s, j] - log_z
            h -= prob[j] * logp[j]
        a = actions[s]
        adv = adv_policy[s]
        resid = value_target[s] - values[s]
        policy_loss -= logp[a] * adv
        value_loss += resid * resid
        entropy += h
        for j in range(n_act):
            d_logit[j] = prob[j] * (coef_policy * adv + coef_entropy * (logp[j] + h))
        d_logit[a] -= coef_policy * adv
        if low_rank:
            for c in range(d_head.shape[1]):
                acc = 0.0
                for j in range(n_act):
                    acc += d_logit[j] * basis_t[c, j]
                d_head[s, c] = inv_m * acc
        else:
            for j in range(n_act):
                d_head[s, j] = inv_m * d_logit[j]
        d_values[s] = -2.0 * inv_m * coef_value * resid
    return policy_loss * inv_m, value_loss * inv_m, entropy * inv_m


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _head_backward(h2, d_head, d_values, head_weight, wv, gp, gbp, gv, gbv, d_h2):
    """The policy and value layers' gradients (gp, gbp, gv, gbv: zeroed here) and the
    gradient at the second hidden layer's input, d_h2 = (d_head W_pi + d_V w_V) (1 - h2^2)."""
    m, n_h = h2.shape
    r = d_head.shape[1]
    gp[...] = 0.0
    gbp[...] = 0.0
    gv[...] = 0.0
    gbv[...] = 0.0
    for s in range(m):
        dv = d_values[s]
        gbv[0] += dv
        for k in range(n_h):
            d_h2[s, k] = dv * wv[0, k]
            gv[0, k] += dv * h2[s, k]
        for j in range(r):
            dj = d_head[s, j]
            gbp[j] += dj
            for k in range(n_h):
                gp[j, k] += dj * h2[s, k]
                d_h2[s, k] += dj * head_weight[j, k]
        for k in range(n_h):
            d_h2[s, k] *= 1.0 - h2[s, k] * h2[s, k]


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _body_backward(h1, d_h2, d_h1, gb1, gb2):
    """d_h1 = d_h2 W_2 (BLAS, before this call) becomes the gradient at the first layer's
    input, d_h1 (1 - h1^2), in place; the two layers' bias gradients gb1, gb2 are the sums
    over the rows."""
    gb1[...] = 0.0
    gb2[...] = 0.0
    for s in range(h1.shape[0]):
        for k in range(d_h2.shape[1]):
            gb2[k] += d_h2[s, k]
        for k in range(h1.shape[1]):
            d_h1[s, k] *= 1.0 - h1[s, k] * h1[s, k]
            gb1[k] += d_h1[s, k]


def _backpropagate(ep: Episode, params: Parameters, d_head: np.ndarray, d_values: np.ndarray,
                   grad: Parameters, head: VonMisesHead | None = None) -> Parameters:
    """Gradient of the weights from the output gradients, through the two tanh layers, from
    the episode's activations. The products over the rows' hidden units (the two layers'
    weight gradients, the backward pass through the second) go to BLAS, the rest to two
    compiled loops.

    ``d_head`` is the gradient of the policy layer's outputs (``_output_gradients``). With
    a von Mises ``head`` it is that of the head's two outputs, and the gradient formed is
    that of the head's trainable weights (U, c in place of the softmax layer), written to
    ``head.grad``; the softmax layer's gradient is never formed. Returns the gradient
    written.
    """
    if head is not None:
        params, grad = head.trainable, head.grad
    w1, b1, w2, b2, wp, bp, wv, bv = params.views
    g1, gb1, g2, gb2, gp, gbp, gv, gbv = grad.views
    h1, h2 = ep.hidden1, ep.hidden2
    d_h2 = np.empty_like(h2)
    _head_backward(h2, d_head, d_values, wp, wv, gp, gbp, gv, gbv, d_h2)
    g2[...] = d_h2.T @ h1
    d_h1 = d_h2 @ w2
    _body_backward(h1, d_h2, d_h1, gb1, gb2)
    g1[...] = d_h1.T @ ep.states
    return grad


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
       the entropy weight's schedule);
    4. with a von Mises ``head``, the gradient of its trainable weights, which Adam updates
       (the network's weights, ``params``, follow them at ``head.expand()``: the training
       loop calls it before writing the policy);
    5. gradient clipping by global norm (if ``grad_clip`` > 0);
    6. Adam with the learning rate on its schedule.
    """
    n = ep.total_reward.shape[0]
    values = ep.values.astype(np.float64)
    adv = gae_advantages(ep.traj, ep.rewards * training.reward_scale, values, training.gamma,
                         training.gae_lambda, n)
    value_target = adv + values
    adv_policy = adv
    if training.normalize_advantage and adv.shape[0] > 1:
        adv_policy = (adv - adv.mean()) / (adv.std() + 1e-8)
    if entropy_weight is None:
        entropy_weight = entropy_weight_at(training, episode, training.entropy_weight)
    if head is None:  # the softmax layer: the gradient of the logits themselves
        basis = np.zeros((0, 0), ep.logits.dtype)
        d_head = np.empty_like(ep.logits)
    else:
        basis = head.basis_t
        d_head = np.empty((ep.logits.shape[0], basis.shape[0]), ep.logits.dtype)
    d_values = np.empty_like(ep.values)
    policy_loss, value_loss, entropy = _output_gradients(
        ep.logits, ep.weights, ep.values, ep.actions, adv_policy, value_target,
        training.policy_loss_weight, training.value_loss_weight, entropy_weight, basis,
        d_head, d_values)
    grad = _backpropagate(ep, params, d_head, d_values, grad, head)
    trainable = params if head is None else head.trainable
    if training.grad_clip > 0:
        norm = float(np.sqrt(np.dot(grad.flat, grad.flat)))
        if norm > training.grad_clip:
            grad.flat *= training.grad_clip / (norm + 1e-6)  # as torch's clip_grad_norm_
    adam.update(trainable.flat, grad.flat,
                schedule(training.learning_rate, training.learning_rate_final, episode,
                         training.anneal_until))
    total = (training.policy_loss_weight * policy_loss + training.value_loss_weight * value_loss
             - entropy_weight * entropy)
    return policy_loss, value_loss, entropy, total


def run_fingerprint(physics: PhysicsParams, training: TrainingParams, omega: float,
                    pe_train: float, seed: int) -> str:
    """Identity of a training run: checkpoints of another configuration are never resumed."""
    text = json.dumps({"physics": physics.to_dict(), "training": training.to_dict(),
                       "omega": float(omega).hex(), "pe_train": format_key(pe_train),
                       "seed": int(seed)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def training_seed_sequence(omega: float, pe_train: float, seed: int,
                           axes: Mapping[str, Any] | None = None) -> np.random.SeedSequence:
    """Keys of a training run -> SeedSequence (omega in units of pi, as in the result paths;
    ``axes``: the values of the parameter axes of the run's study, keys of the seed too)."""
    return seed_sequence("train", int(seed), omega=omega_key(omega),
                         pe_train=pe_train, **(axes or {}))


@dataclass
class TrainResult:
    policy_pt: Path
    policy_npz: Path
    train_log: Path
    episodes_run: int  # in this call (0 when everything came from a checkpoint)
    resumed_from: int | None  # episode of the checkpoint resumed from


def train(physics: PhysicsParams, training: TrainingParams, omega: float, pe_train: float,
          seed: int, outdir: str | os.PathLike, provenance: dict[str, Any] | None = None,
          progress_every: int = 0, axes: Mapping[str, Any] | None = None) -> TrainResult:
    """Train one policy; resume from ``outdir/checkpoints`` when a valid checkpoint exists.
    ``axes``: the run's parameter-axis values (``sabp.workflow_grid.RunKey.axes``), keys of
    its seeds.

    Writes ``policy.pt`` (state dict + metadata), ``policy.npz`` (torch-free weights) and
    ``train_log.parquet`` (one row per episode) into ``outdir``.
    """
    outdir = Path(outdir)
    ckdir = outdir / "checkpoints"
    fingerprint = run_fingerprint(physics, training, omega, pe_train, seed)
    seq = training_seed_sequence(omega, pe_train, seed, axes)
    torch_seed_seq, episode_seq = seq.spawn(2)

    angles = physics.action_angles()
    params = initial_parameters(n_features(training.state_input), training.hidden,
                                angles.shape[0], torch_seed_seq)
    grad = params.like(np.float64)
    head = policy_head(training, params, angles)
    trainable = head.trainable if head is not None else params  # what Adam and checkpoints hold
    adam = Adam.zeros(trainable.flat.shape[0])
    rng = np.random.Generator(np.random.PCG64(episode_seq))
    log: list[LogRow] = []
    adapted_entropy_weight = training.entropy_weight  # the controller's state (entropy_target)
    start_episode = 0
    resumed_from = None
    progress_state = None

    state = load_newest_valid(ckdir, fingerprint)
    if state is not None:
        trainable.flat[:] = state["params"]
        if head is not None:
            head.expand()
        adam = Adam(state["adam_m"].copy(), state["adam_v"].copy(), int(state["adam_step"]))
        rng.bit_generator.state = state["numpy_rng"]
        log = [LogRow(*row) for row in state["log"]]
        adapted_entropy_weight = float(state["entropy_weight"])
        start_episode = resumed_from = int(state["episode"])
        progress_state = state.get("progress")
        print(f"sabp: resuming {outdir} from episode {start_episode}", file=sys.stderr)

    policy = NumpyPolicy(params.as_dict(), angles, training.state_input, physics)  # live views
    integrator = training_integrator(physics, omega, pe_train, training.a_p)
    buffers = EpisodeBuffers(policy, physics, training.trajectories_per_episode, head)
    progress = Progress(training, physics, omega, progress_state)
    if log and log[-1].stop:  # a run that stopped early and was killed before its outputs
        start_episode = training.episodes

    def greedy_policy() -> NumpyPolicy:
        if head is not None:
            head.expand()  # the network's weights (training reads the trainable set only)
        return policy

    t_start = time.perf_counter()
    for episode in range(start_episode, training.episodes):
        if head is not None and episode > 0 and training.concentration_gain_final != 1.0:
            # the weights hold gain(episode - 1), from the last update or the checkpoint
            head.rescale(concentration_gain_at(training, episode)
                         / concentration_gain_at(training, episode - 1))
        ep = run_episode(policy, integrator, training.trajectories_per_episode, rng, head=head,
                         buffers=buffers)
        entropy_weight = entropy_weight_at(training, episode, adapted_entropy_weight)
        losses = a2c_update(params, grad, adam, ep, training, episode, entropy_weight, head)
        if training.entropy_target is not None:
            adapted_entropy_weight = adapt_entropy_weight(training, episode,
                                                          adapted_entropy_weight, losses[2])
        row = LogRow(episode, *_episode_statistics(ep.total_reward, ep.outcome, ep.end_time),
                     *losses, int(ep.rewards.shape[0]), entropy_weight)
        row = progress.record(row, greedy_policy, lambda: trainable.flat)
        log.append(row)
        done = episode + 1
        if done % training.checkpoint_every == 0 or done == training.episodes or row.stop:
            save_checkpoint(ckdir, done, {
                "fingerprint": fingerprint, "episode": done, "params": trainable.flat.copy(),
                "adam_m": adam.m.copy(), "adam_v": adam.v.copy(), "adam_step": adam.step,
                "numpy_rng": rng.bit_generator.state, "log": log,
                "entropy_weight": adapted_entropy_weight,
                **({"progress": progress.state()} if progress.active else {}),
            }, keep=training.keep_checkpoints)
        if row.stop:
            report_stop(outdir, row)
            break
        if progress_every and done % progress_every == 0:
            rate = (done - start_episode) / (time.perf_counter() - t_start)
            recent = log[-progress_every:]
            print(f"episode {done}: success {np.mean([r.success_rate for r in recent]):.2f} "
                  f"arrival {np.nanmean([r.mean_arrival_time for r in recent]):.3f} "
                  f"({rate:.0f} episodes/s)", file=sys.stderr)

    if head is not None:
        head.expand()  # the network's weights from the trained head, for the policy files
    meta = {**(provenance or {}), "omega": float(omega), "pe_train": format_key(pe_train),
            "seed": int(seed), "episodes": training.episodes, "fingerprint": fingerprint,
            "training": training.to_dict()}
    return TrainResult(*_write_outputs(outdir, params, policy, log, physics, meta),
                       episodes_run=len(log) - (resumed_from or 0), resumed_from=resumed_from)


def initial_parameters(n_in: int, hidden: tuple[int, int], n_actions: int,
                       seed_seq: np.random.SeedSequence) -> Parameters:
    """torch's default initialisation of the network (nn.Linear), seeded from ``seed_seq``."""
    import torch

    torch.manual_seed(int(seed_seq.generate_state(1, dtype=np.uint64)[0] >> 1))
    net = build_network(n_in, hidden, n_actions)
    views = numpy_views(net)
    shapes = weight_shapes(n_in, hidden, n_actions)
    params = Parameters([shapes[k] for k in WEIGHT_NAMES])
    for dst, k in zip(params.views, WEIGHT_NAMES, strict=True):
        dst[...] = views[k]  # torch's layout is weight_shapes' (a mismatch raises here)
    return params


def _write_outputs(outdir: Path, params: Parameters, policy: NumpyPolicy, log: list[LogRow],
                   physics: PhysicsParams, meta: dict[str, Any]) -> tuple[Path, Path, Path]:
    import io

    import torch

    meta = make_provenance(**meta, physics=physics.to_dict())
    state_dict = {k: torch.from_numpy(v.copy()) for k, v in params.as_dict().items()}
    buf = io.BytesIO()  # in memory: torch.save to a path records its (temporary) name
    torch.save({"state_dict": state_dict, "metadata": meta}, buf)
    pt = atomic_write(outdir / "policy.pt", lambda tmp: Path(tmp).write_bytes(buf.getvalue()))
    frozen = NumpyPolicy({k: v.copy() for k, v in zip(WEIGHT_NAMES, policy.w, strict=True)},
                         policy.angles, policy.state_input, physics, meta)
    npz = frozen.save(outdir / "policy.npz")
    log_df = pd.DataFrame(log, columns=list(LOG_COLUMNS)).astype({"episode": "int64",
                                                                    "decision_steps": "int64"})
    log_path = write_parquet(log_df, outdir / "train_log.parquet", meta)
    return pt, npz, log_path

