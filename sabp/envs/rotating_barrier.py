"""The training MDP as Gymnasium environments: one particle, and N particles in one kernel.

Both are ``sabp.envs.core.ParticleBatch`` (the integrator, rewards and features of
``sabp.training``); the MDP and its equivalence with the training episode: docs/envs.md.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sabp.envs.core import ParticleBatch
from sabp.envs.render import render_frame
from sabp.params import PhysicsParams, TrainingParams
from sabp.physics import RUNNING

Seed = int | np.random.SeedSequence | None


def _physics(physics: PhysicsParams | dict[str, Any] | None) -> PhysicsParams:
    # a dict too, so that gym.make(..., physics={...}) and a spec's kwargs stay plain data
    if isinstance(physics, PhysicsParams):
        return physics
    return PhysicsParams.from_dict(physics)


def _generator(seed: int | np.random.SeedSequence | None) -> np.random.Generator:
    """PCG64 from SeedSequence(seed), as gymnasium's seeding and np.random.default_rng (and a
    SeedSequence as sabp's seeding makes, e.g. a training run's episode stream)."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.Generator(np.random.PCG64(seed))
    return seeding.np_random(seed)[0]


def _spaces(batch: ParticleBatch) -> tuple[spaces.Box, spaces.Discrete]:
    bound = batch.observation_bound()
    low = np.full(batch.n_features, -1.0, np.float32)
    high = np.full(batch.n_features, 1.0, np.float32)
    low[:2], high[:2] = -bound, bound
    return spaces.Box(low, high, dtype=np.float32), spaces.Discrete(batch.angles.shape[0])


# the step info: key, ParticleBatch attribute, Python type (the vector env's arrays then get
# the dtypes gymnasium's _add_info gives these types)
_INFO_KEYS = (("outcome", "events", int), ("time", "end_times", float), ("x", "x", float),
              ("y", "y", float))


def _info(batch: ParticleBatch, i: int) -> dict[str, Any]:
    return {key: kind(getattr(batch, attr)[i]) for key, attr, kind in _INFO_KEYS}


class RotatingBarrierEnv(gym.Env):
    """One sABP from S to the target disc through the rotating barrier (the training MDP).

    Observation: the policy's input features for ``state_input`` (float32); action: the index
    of the heading ``physics.action_angles()[a]``; reward: -Delta t per decision, +100 in the
    target disc, -100 R_g on leaving the box or at the time limit. All three end the episode
    with ``terminated=True`` (training bootstraps none of them); ``truncated`` is never set.
    info: outcome (``sabp.physics`` code), time (of the event, or the clock), x, y.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, physics: PhysicsParams | dict[str, Any] | None = None,
                 omega: float = math.pi, pe_train: float = math.inf,
                 a_p: float = TrainingParams.a_p,
                 state_input: str = TrainingParams.state_input,
                 render_mode: str | None = None, render_size: int = 320):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.batch = ParticleBatch(_physics(physics), omega, pe_train, a_p, state_input, 1)
        self.physics = self.batch.physics
        self.observation_space, self.action_space = _spaces(self.batch)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.physics.decision_dt)}
        self.render_mode = render_mode
        self.render_size = int(render_size)
        self._all = np.ones(1, np.bool_)
        self._action = np.zeros(1, np.int64)
        self._started = False
        self._path: list[tuple[float, float]] = []

    def reset(self, *, seed: Seed = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Back to S at t = 0. ``seed`` (int or SeedSequence) starts a new PCG64 stream;
        None keeps the stream, as training's episodes share one generator."""
        if isinstance(seed, np.random.SeedSequence):
            super().reset()
            self.np_random = _generator(seed)
        else:
            super().reset(seed=seed)
        self.batch.reset()
        self._started = True
        self._path = [(self.batch.x[0], self.batch.y[0])]
        return self.batch.obs[0].copy(), {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("step() before reset(), or after the episode ended")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, {self.action_space.n}), "
                             f"got {action!r}")
        self._action[0] = action
        b = self.batch
        b.step(self._action, self._all, [self.np_random])
        terminated = bool(b.events[0] != RUNNING)
        self._started = not terminated
        self._path.append((b.x[0], b.y[0]))
        return b.obs[0].copy(), float(b.rewards[0]), terminated, False, _info(b, 0)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        path = np.asarray(self._path).reshape(-1, 2)
        t = self.batch.steps[0] * self.physics.decision_dt
        return render_frame(self.physics, self.batch.omega, t, self.batch.a_p, path[:, 0],
                            path[:, 1], self.render_size)


class RotatingBarrierVectorEnv(VectorEnv):
    """``num_envs`` copies of ``RotatingBarrierEnv`` stepped by one compiled call.

    Sub-environment i is the single environment seeded with ``seed + i`` (a list: its own
    seed each; a SeedSequence: its i-th spawned child), bit for bit, and the whole equals
    ``gym.make_vec(..., vectorization_mode="sync")`` with the same ``autoreset_mode``:
    NEXT_STEP (default: the step after a terminal one resets that sub-environment, returning
    its start observation with reward 0 and ignoring its action), SAME_STEP (a terminal step
    returns the start observation at once, the terminal one in ``info["final_obs"]`` and its
    info in ``info["final_info"]``), DISABLED (the caller resets with
    ``reset(options={"reset_mask": mask})``; stepping a finished sub-environment raises).
    """

    def __init__(self, num_envs: int, physics: PhysicsParams | dict[str, Any] | None = None,
                 omega: float = math.pi, pe_train: float = math.inf,
                 a_p: float = TrainingParams.a_p,
                 state_input: str = TrainingParams.state_input,
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None):
        if render_mode is not None:
            raise ValueError("the vector environment does not render; render a single one")
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.batch = ParticleBatch(_physics(physics), omega, pe_train, a_p, state_input,
                                   self.num_envs)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": [],
                         "render_fps": round(1.0 / self.batch.physics.decision_dt)}
        self.single_observation_space, self.single_action_space = _spaces(self.batch)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: list[np.random.Generator] | None = None
        self._done = np.zeros(self.num_envs, np.bool_)  # ended at the last step
        self._started = False

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The sub-environments' generators (as ``SyncVectorEnv.np_random``)."""
        if self._rngs is None:
            self._rngs = [_generator(None) for _ in range(self.num_envs)]
        return tuple(self._rngs)

    def _seed(self, seed: Seed | list[Seed], mask: np.ndarray) -> None:
        if seed is None:
            self.np_random  # noqa: B018 -- random streams on first use, else keep them
            return
        if isinstance(seed, int):
            seeds: list[Seed] = [seed + i for i in range(self.num_envs)]
        elif isinstance(seed, np.random.SeedSequence):
            seeds = list(seed.spawn(self.num_envs))
        else:
            seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        rngs = list(self.np_random)
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                rngs[i] = _generator(seeds[i])
        self._rngs = rngs

    def reset(self, *, seed: Seed | list[Seed] = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-environments, or those of ``options["reset_mask"]``."""
        mask = np.ones(self.num_envs, np.bool_)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape "
                                 f"({self.num_envs},) with a True, got {mask!r}")
        self._seed(seed, mask)
        self.batch.reset(mask)
        self._done[mask] = False
        self._started = True
        return self.batch.obs.copy(), {}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("step() before reset()")
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs,) or not np.all(
                (actions >= 0) & (actions < self.single_action_space.n)):
            raise ValueError(f"actions must be {self.num_envs} integers in "
                             f"[0, {self.single_action_space.n}), got {actions!r}")
        b = self.batch
        mode = self.autoreset_mode
        if mode == AutoresetMode.DISABLED and self._done.any():
            raise RuntimeError(f"sub-environments {np.flatnonzero(self._done).tolist()} have "
                               "ended: reset them (options={'reset_mask': ...}) first")
        stepping = ~self._done if mode == AutoresetMode.NEXT_STEP else np.ones_like(self._done)
        b.step(actions, stepping, self._rngs)
        rewards = np.where(stepping, b.rewards, 0.0)
        terminated = stepping & (b.events != RUNNING)
        infos: dict[str, Any] = {}
        shown = stepping.copy()  # sub-environments whose step info is the top-level info
        if mode == AutoresetMode.SAME_STEP and terminated.any():
            for i in np.flatnonzero(terminated):
                infos = self._add_info(infos, {"final_obs": b.obs[i].copy(),
                                               "final_info": _info(b, i)}, i)
            shown &= ~terminated
            b.reset(terminated)
        if shown.any():  # as gymnasium's _add_info: no key where no sub-environment has it
            for key, attr, kind in _INFO_KEYS:
                infos[key] = np.where(shown, getattr(b, attr), 0).astype(kind)
                infos[f"_{key}"] = shown.copy()
        if mode == AutoresetMode.NEXT_STEP:
            b.reset(self._done)  # their reset step: start observation, reward 0
        self._done = terminated if mode != AutoresetMode.SAME_STEP else np.zeros_like(
            terminated)
        return (b.obs.copy(), rewards, terminated, np.zeros(self.num_envs, np.bool_), infos)
