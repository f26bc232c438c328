"""A2C training of the steering policy, with checkpoints and exact resume.

One episode = N trajectories from S with the current policy, run to termination (target disc,
leaving the box, or T_max). The episode is simulated with numpy on views of the live weights
(no autograd per step); then one batched forward and backward pass over all of the episode's
states gives the loss of the paper's Appendix A and one optimiser step follows.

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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np
import pandas as pd

from sabp.checkpoint import load_newest_valid, save_checkpoint
from sabp.env import Swarm, distance_to_goal
from sabp.io import atomic_write, write_parquet
from sabp.io import provenance as make_provenance
from sabp.params import PhysicsParams, TrainingParams, format_key
from sabp.physics import OUTSIDE_BOX, TARGET, TIME_LIMIT, Integrator
from sabp.policy import (
    WEIGHT_NAMES,
    NumpyPolicy,
    build_network,
    n_features,
    numpy_views,
    state_features,
)
from sabp.seeding import seed_sequence

REWARD_TARGET = 100.0  # +100 for reaching the target domain
PENALTY_PER_DISTANCE = 100.0  # -100 R_g for leaving the box or running out of time

LOG_COLUMNS = ("episode", "mean_return", "mean_arrival_time", "success_rate", "policy_loss",
               "value_loss", "entropy", "total_loss")


@dataclass
class Episode:
    """What one episode produced: the learning batch and the statistics to log."""

    states: np.ndarray  # (m, n_features) float32: every (step, trajectory) visited, in time order
    actions: np.ndarray  # (m,) int64
    returns: np.ndarray  # (m,) discounted returns G_t, unscaled
    total_reward: np.ndarray  # (N,) undiscounted return per trajectory
    outcome: np.ndarray  # (N,) event codes
    end_time: np.ndarray  # (N,)


def training_integrator(physics: PhysicsParams, omega: float, pe: float,
                        a_p: float) -> Integrator:
    """The environment of training: episodes end in the target disc, not at the wall."""
    return Integrator(physics, omega, a_p, pe, stop_at_wall=False, stop_at_target=True)


def run_episode(policy: NumpyPolicy, integrator: Integrator, n: int, gamma: float,
                rng: np.random.Generator, greedy: bool = False) -> Episode:
    """Simulate n trajectories from S with ``policy``; rewards as in Sec. 'Utilizing DRL'."""
    physics = integrator.params
    swarm = Swarm(integrator, n)
    dt = physics.decision_dt
    angles = policy.angles
    step_ids, step_states, step_actions, step_rewards = [], [], [], []
    while not swarm.done:
        feats = state_features(swarm.x, swarm.y, swarm.t, physics, policy.state_input)
        a = policy.act(feats, None if greedy else rng.random(swarm.n_running))
        ids, event, x_after, y_after = swarm.step(angles[a], rng)
        r = np.full(ids.shape[0], -dt)
        if event.any():
            r[event == TARGET] += REWARD_TARGET
            failed = (event == OUTSIDE_BOX) | (event == TIME_LIMIT)
            r[failed] -= PENALTY_PER_DISTANCE * distance_to_goal(physics, x_after[failed],
                                                                 y_after[failed])
        step_ids.append(ids)
        step_states.append(feats)
        step_actions.append(a)
        step_rewards.append(r)
    traj = np.concatenate(step_ids)
    rewards = np.concatenate(step_rewards)
    return Episode(states=np.concatenate(step_states), actions=np.concatenate(step_actions),
                   returns=discounted_returns(traj, rewards, gamma, n),
                   total_reward=np.bincount(traj, weights=rewards, minlength=n),
                   outcome=swarm.outcome, end_time=swarm.end_time)


@nb.njit(cache=True)
def discounted_returns(traj: np.ndarray, rewards: np.ndarray, gamma: float,
                       n: int) -> np.ndarray:
    """G_t = r_t + gamma G_{t+1} per trajectory, for (traj, reward) rows in time order."""
    out = np.empty(rewards.shape[0])
    g = np.zeros(n)
    for i in range(rewards.shape[0] - 1, -1, -1):
        k = traj[i]
        g[k] = rewards[i] + gamma * g[k]
        out[i] = g[k]
    return out


def greedy_target_time(policy: NumpyPolicy, physics: PhysicsParams, omega: float,
                       a_p: float = 1.0) -> float:
    """Noise-free arrival time in the target disc under the greedy policy (inf if missed).

    The training MDP's objective (T_DRL of Fig. 3, compared with A*'s target time).
    """
    ep = run_episode(policy, training_integrator(physics, omega, math.inf, a_p), 1, 1.0,
                     np.random.default_rng(0), greedy=True)  # greedy and noise-free: no draws
    return float(ep.end_time[0]) if ep.outcome[0] == TARGET else math.inf


def run_fingerprint(physics: PhysicsParams, training: TrainingParams, omega: float,
                    pe_train: float, seed: int) -> str:
    """Identity of a training run: checkpoints of another configuration are never resumed."""
    text = json.dumps({"physics": physics.to_dict(), "training": training.to_dict(),
                       "omega": float(omega).hex(), "pe_train": format_key(pe_train),
                       "seed": int(seed)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def training_seed_sequence(omega: float, pe_train: float, seed: int) -> np.random.SeedSequence:
    """Keys of a training run -> SeedSequence (omega in units of pi, as in the result paths)."""
    return seed_sequence("train", int(seed), omega=round(omega / math.pi, 12),
                         pe_train=pe_train)


@dataclass
class TrainResult:
    policy_pt: Path
    policy_npz: Path
    train_log: Path
    episodes_run: int  # in this call (0 when everything came from a checkpoint)
    resumed_from: int | None  # episode of the checkpoint resumed from


def train(physics: PhysicsParams, training: TrainingParams, omega: float, pe_train: float,
          seed: int, outdir: str | os.PathLike, provenance: dict[str, Any] | None = None,
          progress_every: int = 0) -> TrainResult:
    """Train one policy; resume from ``outdir/checkpoints`` when a valid checkpoint exists.

    Writes ``policy.pt`` (state dict + metadata), ``policy.npz`` (torch-free weights) and
    ``train_log.parquet`` (one row per episode) into ``outdir``.
    """
    import torch

    torch.set_num_threads(1)  # one core per training job, and run-to-run reproducible sums
    outdir = Path(outdir)
    ckdir = outdir / "checkpoints"
    fingerprint = run_fingerprint(physics, training, omega, pe_train, seed)
    seq = training_seed_sequence(omega, pe_train, seed)
    torch_seed_seq, episode_seq = seq.spawn(2)

    angles = physics.action_angles()
    torch.manual_seed(int(torch_seed_seq.generate_state(1, dtype=np.uint64)[0] >> 1))
    net = build_network(n_features(training.state_input), training.hidden, angles.shape[0])
    # fused: one kernel for all parameters (a third of the per-episode update cost here)
    opt = torch.optim.Adam(net.parameters(), lr=training.learning_rate, fused=True)
    rng = np.random.Generator(np.random.PCG64(episode_seq))
    log: list[tuple] = []
    start_episode = 0
    resumed_from = None

    state = load_newest_valid(ckdir, fingerprint)
    if state is not None:
        net.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        rng.bit_generator.state = state["numpy_rng"]
        torch.set_rng_state(state["torch_rng"])
        log = [tuple(row) for row in state["log"]]
        start_episode = resumed_from = int(state["episode"])
        print(f"sabp: resuming {outdir} from episode {start_episode}", file=sys.stderr)

    policy = NumpyPolicy(numpy_views(net), angles, training.state_input, physics)
    integrator = training_integrator(physics, omega, pe_train, training.a_p)
    t_start = time.perf_counter()
    for episode in range(start_episode, training.episodes):
        ep = run_episode(policy, integrator, training.trajectories_per_episode, training.gamma,
                         rng)
        states = torch.from_numpy(ep.states)
        actions = torch.from_numpy(ep.actions)
        returns = torch.from_numpy((ep.returns * training.reward_scale).astype(np.float32))
        logits, values = net(states)
        logp = torch.log_softmax(logits, dim=1)
        logp_taken = logp.gather(1, actions[:, None])[:, 0]
        advantage = returns - values
        policy_loss = -(logp_taken * advantage.detach()).mean()
        entropy = -(logp.exp() * logp).sum(dim=1).mean()
        value_loss = advantage.pow(2).mean()
        total = (training.policy_loss_weight * policy_loss
                 + training.value_loss_weight * value_loss
                 - training.entropy_weight * entropy)
        opt.zero_grad(set_to_none=True)
        total.backward()
        if training.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(net.parameters(), training.grad_clip)
        opt.step()

        success = ep.outcome == TARGET
        log.append((episode, float(ep.total_reward.mean()),
                    float(ep.end_time[success].mean()) if success.any() else math.nan,
                    float(success.mean()), policy_loss.item(), value_loss.item(),
                    entropy.item(), total.item()))
        done = episode + 1
        if done % training.checkpoint_every == 0 or done == training.episodes:
            save_checkpoint(ckdir, done, {
                "fingerprint": fingerprint, "episode": done, "model": net.state_dict(),
                "optimizer": opt.state_dict(), "numpy_rng": rng.bit_generator.state,
                "torch_rng": torch.get_rng_state(), "log": log,
            }, keep=training.keep_checkpoints)
        if progress_every and done % progress_every == 0:
            rate = (done - start_episode) / (time.perf_counter() - t_start)
            recent = log[-progress_every:]
            print(f"episode {done}: success {np.mean([r[3] for r in recent]):.2f} "
                  f"arrival {pd.Series([r[2] for r in recent]).mean():.3f} "
                  f"({rate:.0f} episodes/s)", file=sys.stderr)

    meta = {**(provenance or {}), "omega": float(omega), "pe_train": format_key(pe_train),
            "seed": int(seed), "episodes": training.episodes, "fingerprint": fingerprint,
            "training": training.to_dict()}
    return TrainResult(*_write_outputs(outdir, net, policy, log, physics, meta),
                       episodes_run=training.episodes - start_episode, resumed_from=resumed_from)


def _write_outputs(outdir: Path, net, policy: NumpyPolicy, log: list[tuple],
                   physics: PhysicsParams, meta: dict[str, Any]) -> tuple[Path, Path, Path]:
    import io

    import torch

    meta = make_provenance(**meta, physics=physics.to_dict())
    state_dict = {k: v.detach().clone() for k, v in net.state_dict().items()}
    buf = io.BytesIO()  # in memory: torch.save to a path records its (temporary) name
    torch.save({"state_dict": state_dict, "metadata": meta}, buf)
    pt = atomic_write(outdir / "policy.pt", lambda tmp: Path(tmp).write_bytes(buf.getvalue()))
    frozen = NumpyPolicy({k: v.copy() for k, v in zip(WEIGHT_NAMES, policy.w, strict=True)},
                         policy.angles, policy.state_input, physics, meta)
    npz = frozen.save(outdir / "policy.npz")
    log_df = pd.DataFrame(log, columns=list(LOG_COLUMNS)).astype({"episode": "int64"})
    log_path = write_parquet(log_df, outdir / "train_log.parquet", meta)
    return pt, npz, log_path

