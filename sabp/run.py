"""The run loop's plumbing, shared by every learner (ours, ``sabp.training``, and the
stable-baselines3 ones, ``sabp.sb3``): the log rows, the progress rows and the wall-clock
budget, a run's identity (fingerprint) and random stream, and its outputs."""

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

import numpy as np
import pandas as pd

from sabp.io import atomic_write, write_parquet
from sabp.io import provenance as make_provenance
from sabp.params import PhysicsParams, TrainingParams, format_key, omega_key
from sabp.policy import WEIGHT_NAMES, NumpyPolicy
from sabp.seeding import seed_sequence
from sabp.torch_file import state_file_bytes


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

    def __init__(self, training: TrainingParams, greedy_time: Callable[[NumpyPolicy], float],
                 state: Mapping[str, Any] | None = None):
        self.every, self.budget = training.eval_every_steps, training.wall_budget_s
        self.greedy_time = greedy_time  # the greedy policy's noise-free time to the target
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
            greedy = self.greedy_time(policy())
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


def run_fingerprint(physics: PhysicsParams, training: TrainingParams, omega: float,
                    pe_train: float, seed: int, code_version: Any = None) -> str:
    """Identity of a training run: checkpoints of another configuration are never resumed.
    ``code_version`` (the workflow's, from the provenance): a checkpoint of another code
    version is not resumed either, so that a version bump retrains (a finished run's last
    checkpoint would otherwise be "resumed" at its end and rewrite the old weights)."""
    identity = {"physics": physics.to_dict(), "training": training.to_dict(),
                "omega": float(omega).hex(), "pe_train": format_key(pe_train),
                "seed": int(seed)}
    if code_version is not None:  # absent: the identity of a run outside the workflow
        identity["code_version"] = code_version
    text = json.dumps(identity, sort_keys=True)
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
    episodes_run: int  # in this call, every pilot's included (0: all from a checkpoint)
    # episode of the checkpoint resumed from (with restarts: the continuation's; None while
    # the pilots ran in this call, whose own resumes are reported on stderr)
    resumed_from: int | None
    pilots: list[dict[str, Any]] | None = None  # with restarts: the pilots' table


def write_run_outputs(outdir: Path, weights: Mapping[str, np.ndarray], policy: NumpyPolicy,
                      log: list[LogRow], physics: PhysicsParams,
                      meta: dict[str, Any]) -> tuple[Path, Path, Path]:
    """A finished run's outputs in ``outdir``: ``policy.pt`` (``weights``, by torch name, in
    torch.save's format), ``policy.npz`` (``policy`` frozen) and ``train_log.parquet``, each
    written atomically with the provenance ``meta``."""
    meta = make_provenance(**meta, physics=physics.to_dict())
    payload = state_file_bytes(dict(weights), meta)  # torch.save's format, without torch
    pt = atomic_write(outdir / "policy.pt", lambda tmp: Path(tmp).write_bytes(payload))
    frozen = NumpyPolicy({k: v.copy() for k, v in zip(WEIGHT_NAMES, policy.w, strict=True)},
                         policy.angles, policy.state_input, physics, meta)
    npz = frozen.save(outdir / "policy.npz")
    log_df = pd.DataFrame(log, columns=list(LOG_COLUMNS)).astype({"episode": "int64",
                                                                    "decision_steps": "int64"})
    log_path = write_parquet(log_df, outdir / "train_log.parquet", meta)
    return pt, npz, log_path
