"""stable-baselines3's on-policy algorithms (A2C, PPO, ...) on the training MDP, writing the
outputs of our A2C: the train function of the registry's SB3 learners (``sabp.learners``).

The environment is ``RotatingBarrierVectorEnv`` (one compiled kernel for all sub-
environments) behind a thin SB3 ``VecEnv`` adapter (``SB3VecEnv``). The network is ours
(``tests/torch_reference.py``): a shared trunk of two tanh layers (``SharedTrunk``, SB3's
features extractor, shared by actor and critic) with a linear policy head (SB3's
``action_net``) and value head (``value_net``), started from our A2C's initial weights for the
same keys; so ``export_weights`` is a renaming and ``policy.npz`` is read by
``NumpyPolicy.load`` like ours. The algorithm class is the learner's ``algorithm_class``, an
import path (``stable_baselines3:PPO``; ``sb3_contrib:TRPO`` works the same way). Settings,
budget, log rows and resume: docs/workflow.md, "Learners".

This module needs stable-baselines3, gymnasium and torch (the ``workflow`` extra) and imports
them at once; nothing else in sabp imports it (``sabp.learners`` names its train function by
import path), so ``import sabp``, our A2C and rollouts work without them.
"""

from __future__ import annotations

import hashlib
import inspect
import io
import json
import math
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

try:
    import stable_baselines3
    import torch
    from gymnasium.vector import AutoresetMode
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
    from stable_baselines3.common.utils import LinearSchedule
    from stable_baselines3.common.vec_env import VecEnv
    from torch import nn
except ImportError as err:
    raise ImportError(f"sabp.sb3 needs stable-baselines3, gymnasium and torch (the 'workflow' "
                      f"extra: pip install -e '.[workflow]'): {err}") from err

from sabp.checkpoint import load_newest_valid, save_checkpoint
from sabp.envs import RotatingBarrierVectorEnv
from sabp.io import atomic_write_bytes
from sabp.learners import Learner, get_learner
from sabp.params import PhysicsParams, SB3Params, TrainingParams, format_key
from sabp.physics import TARGET
from sabp.policy import WEIGHT_NAMES, NumpyPolicy, n_features
from sabp.run import (
    LogRow,
    Progress,
    TrainResult,
    report_stop,
    run_fingerprint,
    training_seed_sequence,
    write_run_outputs,
)
from sabp.training import Parameters, initial_parameters, policy_head, run_progress

_NAN_LOSSES = (math.nan,) * 4
_BATCH_STATE = ("x", "y", "psi", "steps", "obs", "rewards", "events", "end_times")


class SharedTrunk(BaseFeaturesExtractor):
    """Our ``body``: Linear, tanh, Linear, tanh (shared by the policy and value heads)."""

    def __init__(self, observation_space, hidden: tuple[int, int] = (64, 64)):
        super().__init__(observation_space, int(hidden[1]))
        n_in = int(observation_space.shape[0])
        self.body = nn.Sequential(nn.Linear(n_in, hidden[0]), nn.Tanh(),
                                  nn.Linear(hidden[0], hidden[1]), nn.Tanh())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.body(observations)


class SB3VecEnv(VecEnv):
    """SB3's VecEnv over ``RotatingBarrierVectorEnv`` in SAME_STEP autoreset (SB3's
    semantics: a finished sub-environment restarts at once, its last observation in
    ``info["terminal_observation"]``). Rewards are multiplied by ``reward_scale`` (as our
    A2C learns); ``info["sabp"]`` of a finished trajectory holds its unscaled return,
    outcome code and end time. The first reset seeds the sub-environments from
    ``seed`` (a SeedSequence: sabp's seeding); SB3's integer seeds are not used."""

    def __init__(self, n_envs: int, physics: PhysicsParams, omega: float, pe_train: float,
                 training: TrainingParams, seed: np.random.SeedSequence):
        self.venv = RotatingBarrierVectorEnv(
            n_envs, physics, omega, pe_train, training.a_p, training.state_input,
            autoreset_mode=AutoresetMode.SAME_STEP)
        super().__init__(n_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self.reward_scale = float(training.reward_scale)
        self.returns = np.zeros(n_envs)  # unscaled, of the running trajectories
        self._seed_seq: np.random.SeedSequence | None = seed
        self._actions = np.zeros(n_envs, np.int64)

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed_seq)
        self._seed_seq = None  # later resets keep the streams
        self.returns[:] = 0.0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, np.int64).reshape(self.num_envs)

    def step_wait(self):
        obs, rewards, terminated, _, info = self.venv.step(self._actions)
        self.returns += rewards
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(terminated):
            final = info["final_info"]
            infos[i] = {"terminal_observation": info["final_obs"][i],
                        "sabp": (float(self.returns[i]), int(final["outcome"][i]),
                                 float(final["time"][i]))}
        self.returns[terminated] = 0.0
        return obs, (rewards * self.reward_scale).astype(np.float32), terminated, infos

    def get_state(self) -> dict[str, Any]:
        b = self.venv.batch
        return {"arrays": {k: getattr(b, k).copy() for k in _BATCH_STATE},
                "rngs": [g.bit_generator.state for g in self.venv.np_random],
                "done": self.venv._done.copy(), "returns": self.returns.copy()}

    def set_state(self, state: dict[str, Any]) -> None:
        b = self.venv.batch
        for k, v in state["arrays"].items():
            getattr(b, k)[...] = v
        for g, s in zip(self.venv.np_random, state["rngs"], strict=True):
            g.bit_generator.state = s
        self.venv._done[...] = state["done"]
        self.venv._started = True
        self.returns[...] = state["returns"]
        self._seed_seq = None

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise NotImplementedError("the sub-environments are one kernel, not objects")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]


class Recorder(BaseCallback):
    """Our log's rows from SB3's run, the budget, and the checkpoints.

    A row ("episode") is the next ``trajectories_per_episode`` trajectories to finish
    (over all sub-environments, in the order they end), as one episode of ours; its
    losses are those of the last update before it (NaN before the first, and where the
    algorithm records none of that name), ``decision_steps`` the environment steps since
    the row before. Training stops after ``budget`` steps (rounded up to whole vector
    steps). Checkpoints: at the start of a rollout (after an update) once
    ``checkpoint_every`` rows have been added."""

    def __init__(self, budget: int, per_row: int, coefs: tuple[float, float],
                 checkpoint_every: int, save: Callable[..., None],
                 progress: Progress | None = None, physics: PhysicsParams | None = None,
                 state_input: str = "xy_phase_goal"):
        super().__init__()
        # progress rows and the wall-clock budget (sabp.run.Progress), as ours
        self.progress, self.physics, self.state_input = progress, physics, state_input
        self.stopped = False
        self.budget, self.per_row = int(budget), int(per_row)
        self.vf_coef, self.ent_coef = coefs
        self.checkpoint_every, self.save = checkpoint_every, save
        self.rows: list[LogRow] = []
        self.pending: list[tuple[float, int, float]] = []
        self.steps = 0  # since the last row
        self.losses = _NAN_LOSSES
        self.rows_at_checkpoint = 0

    def get_state(self) -> dict[str, Any]:
        state = {k: getattr(self, k) for k in ("rows", "pending", "steps", "losses",
                                               "rows_at_checkpoint")}
        if self.progress is not None and self.progress.active:
            state["progress"] = self.progress.state()
        return state

    def set_state(self, state: dict[str, Any]) -> None:
        for k, v in state.items():
            if k == "progress":
                self.progress.restore(v)
                continue
            setattr(self, k, list(v) if isinstance(v, list) else v)
        self.stopped = bool(self.rows and self.rows[-1].stop)

    def _policy(self) -> NumpyPolicy:
        return NumpyPolicy(export_weights(self.model), self.physics.action_angles(),
                           self.state_input, self.physics)

    def _weights(self) -> np.ndarray:
        return np.concatenate([w.ravel() for w in export_weights(self.model).values()])

    def _emit(self, trajectories: list[tuple[float, int, float]]) -> None:
        ret = np.array([t[0] for t in trajectories])
        success = np.array([t[1] == TARGET for t in trajectories], bool)
        times = np.array([t[2] for t in trajectories])
        row = LogRow(
            len(self.rows), float(ret.mean()) if ret.size else math.nan,
            float(times[success].mean()) if success.any() else math.nan,
            float(success.mean()) if ret.size else math.nan, *self.losses, self.steps,
            self.ent_coef)
        if self.progress is not None:
            row = self.progress.record(row, self._policy, self._weights)
            self.stopped = self.stopped or bool(row.stop)
        self.rows.append(row)
        self.steps = 0

    def _on_rollout_start(self) -> None:
        values = self.model.logger.name_to_value
        if "train/value_loss" in values:  # after an update (SB3 records its losses)
            policy = values.get("train/policy_loss",
                                values.get("train/policy_gradient_loss", math.nan))
            entropy = -values.get("train/entropy_loss", math.nan)
            value = values["train/value_loss"]
            self.losses = (policy, value, entropy,
                           policy + self.vf_coef * value - self.ent_coef * entropy)
        if len(self.rows) - self.rows_at_checkpoint >= self.checkpoint_every:
            self.rows_at_checkpoint = len(self.rows)
            self.save(finished=False)

    def _on_step(self) -> bool:
        self.steps += self.training_env.num_envs
        for info in self.locals["infos"]:
            if "sabp" in info:
                self.pending.append(info["sabp"])
                if len(self.pending) == self.per_row:
                    self._emit(self.pending)
                    self.pending = []
        return self.model.num_timesteps < self.budget and not self.stopped

    def _on_training_end(self) -> None:
        if (self.pending or self.steps) and not self.stopped:  # the tail: fewer trajectories
            self._emit(self.pending)
            self.pending = []


# --- SB3's internals, in one place: there is no public API for them. Written against
# stable-baselines3 2.x (2.9.2; the workflow extra takes >=2.4,<3): OnPolicyAlgorithm keeps
# the observations and episode-start flags of its next rollout step in `_last_obs` and
# `_last_episode_starts` (set by `learn`'s setup, advanced by `collect_rollouts`; not in
# `model.save`), its update count in `_n_updates` (in `model.save`).
def _rollout_state(model: BaseAlgorithm) -> dict[str, np.ndarray]:
    return {"last_obs": np.array(model._last_obs),
            "last_episode_starts": np.array(model._last_episode_starts)}


def _set_rollout_state(model: BaseAlgorithm, state: Mapping[str, Any]) -> None:
    model._last_obs = state["last_obs"]
    model._last_episode_starts = state["last_episode_starts"]


def _n_updates(model: BaseAlgorithm) -> int:
    return int(model._n_updates)


def _learner(learner: Learner | str) -> Learner:
    learner = get_learner(learner) if isinstance(learner, str) else learner
    if learner.algorithm_class is None or learner.settings is not SB3Params:
        raise ValueError(f"not a stable-baselines3 learner: {learner.name!r}")
    return learner


def sb3_settings(learner: Learner | str, training: TrainingParams,
                 sb3: SB3Params) -> dict[str, Any]:
    """The algorithm constructor's keyword arguments: ``sb3``'s values, else ours (docs);
    only those its constructor takes (PPO's ``batch_size`` is not passed to A2C). With
    ``sb3.defaults == "sb3"``: our network, discount and the values set in ``sb3`` only, the
    rest SB3's documented defaults (``sb3_defaults_settings``)."""
    sb3 = _learner(learner).with_preset(sb3)
    if sb3.defaults == "sb3":
        return sb3_defaults_settings(learner, training, sb3)
    cls = _learner(learner).algorithm()
    lr = sb3.learning_rate if sb3.learning_rate is not None else training.learning_rate
    # ours: linear to learning_rate_final; here over the whole budget (SB3's progress)
    lr_schedule = (lr if training.learning_rate_final is None
                   else LinearSchedule(lr, training.learning_rate_final, 1.0))
    clip = sb3.max_grad_norm if sb3.max_grad_norm is not None else training.grad_clip
    kwargs: dict[str, Any] = {
        "learning_rate": lr_schedule,
        "gamma": training.gamma,
        "gae_lambda": sb3.gae_lambda if sb3.gae_lambda is not None else training.gae_lambda,
        "ent_coef": sb3.ent_coef if sb3.ent_coef is not None else training.entropy_weight,
        "vf_coef": sb3.vf_coef if sb3.vf_coef is not None else training.value_loss_weight,
        "max_grad_norm": clip if clip > 0 else math.inf,  # ours: 0 = no clipping
        "policy_kwargs": _our_network(training),
        "device": "cpu", "verbose": 0, "seed": None,
        "use_rms_prop": sb3.use_rms_prop,  # A2C
        "batch_size": sb3.batch_size, "n_epochs": sb3.n_epochs,  # PPO
        "clip_range": sb3.clip_range,
    }
    if sb3.n_steps is not None:
        kwargs["n_steps"] = sb3.n_steps
    if sb3.normalize_advantage is not None:
        kwargs["normalize_advantage"] = sb3.normalize_advantage
    taken = inspect.signature(cls.__init__).parameters
    kwargs = {k: v for k, v in kwargs.items() if k in taken}
    if not kwargs.get("use_rms_prop", False):
        kwargs["policy_kwargs"]["optimizer_kwargs"] = {"eps": 1e-8}  # Adam's, as ours (SB3: 1e-5)
    return kwargs


def _our_network(training: TrainingParams) -> dict[str, Any]:
    # our trunk as SB3's features extractor; no layers of SB3's own after it: action_net
    # and value_net are our heads (no orthogonal init: our initial weights are loaded)
    return {"features_extractor_class": SharedTrunk,
            "features_extractor_kwargs": {"hidden": tuple(training.hidden)},
            "share_features_extractor": True, "net_arch": {"pi": [], "vf": []},
            "ortho_init": False}


# The values sb3_defaults_settings may pass: those set in training.sb3 (not None)
_SB3_OWN_FIELDS = ("n_steps", "learning_rate", "ent_coef", "vf_coef", "max_grad_norm",
                   "gae_lambda", "normalize_advantage")


def sb3_defaults_settings(learner: Learner | str, training: TrainingParams,
                          sb3: SB3Params) -> dict[str, Any]:
    """The constructor's keyword arguments at SB3's documented defaults (A2C: RMSprop, lr
    7e-4, n_steps 5, ent_coef 0, vf_coef 0.5, max_grad_norm 0.5; PPO: lr 3e-4, n_steps 2048,
    batch 64, 10 epochs, GAE 0.95, clip 0.2, ent_coef 0; stable-baselines3 2.x API docs):
    our network and discount, and only what ``sb3`` sets explicitly (the fields of
    ``_SB3_OWN_FIELDS`` that are not None)."""
    cls = _learner(learner).algorithm()
    kwargs: dict[str, Any] = {"gamma": training.gamma,
                              "policy_kwargs": _our_network(training),
                              "device": "cpu", "verbose": 0, "seed": None}
    kwargs.update({k: getattr(sb3, k) for k in _SB3_OWN_FIELDS if getattr(sb3, k) is not None})
    taken = inspect.signature(cls.__init__).parameters
    return {k: v for k, v in kwargs.items() if k in taken}


def export_weights(model: BaseAlgorithm) -> dict[str, np.ndarray]:
    """An SB3 model's weights (``SharedTrunk`` network) in our names and layout, float32."""
    policy = model.policy
    body = policy.features_extractor.body
    modules = (body[0], body[2], policy.action_net, policy.value_net)
    arrays = [t.detach().cpu().numpy().astype(np.float32).copy()
              for m in modules for t in (m.weight, m.bias)]
    return dict(zip(WEIGHT_NAMES, arrays, strict=True))


def load_weights(model: BaseAlgorithm, weights: dict[str, np.ndarray]) -> None:
    """Set an SB3 model's network from weights in our names (the inverse of export)."""
    policy = model.policy
    body = policy.features_extractor.body
    modules = (body[0], body[2], policy.action_net, policy.value_net)
    tensors = [t for m in modules for t in (m.weight, m.bias)]
    with torch.no_grad():
        for t, k in zip(tensors, WEIGHT_NAMES, strict=True):
            t.copy_(torch.from_numpy(np.asarray(weights[k])))


def sb3_fingerprint(algorithm: str, physics: PhysicsParams, training: TrainingParams,
                    sb3: SB3Params, omega: float, pe_train: float, seed: int,
                    total_timesteps: int, code_version: Any = None) -> str:
    """Identity of an SB3 run (its checkpoints are never resumed by another); ``algorithm``:
    the learner's name; ``code_version`` as in ``run_fingerprint``."""
    text = json.dumps({"ours": run_fingerprint(physics, training, omega, pe_train, seed,
                                               code_version),
                       "algorithm": algorithm, "sb3": sb3.to_dict(),
                       "total_timesteps": int(total_timesteps)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def build_model(learner: Learner | str, physics: PhysicsParams, training: TrainingParams,
                sb3: SB3Params, omega: float, pe_train: float, seed: int,
                axes: Mapping[str, Any] | None = None) -> BaseAlgorithm:
    """The SB3 model of a run on its vector env (``learner``: a registry entry or its name):
    our initial weights for the same keys, the torch and numpy global generators seeded from
    the run's own stream."""
    learner = _learner(learner)
    sb3 = learner.with_preset(sb3)
    torch.set_num_threads(1)  # a training job has one core (and results do not depend on it)
    torch_seq, episode_seq, sampler_seq = training_seed_sequence(omega, pe_train, seed,
                                                                  axes).spawn(3)
    env = SB3VecEnv(sb3.n_envs, physics, omega, pe_train, training, episode_seq)
    model = learner.algorithm()("MlpPolicy", env, **sb3_settings(learner, training, sb3))
    params = initial_parameters(n_features(training.state_input), training.hidden,
                                physics.action_angles().shape[0], torch_seq)
    # our initial policy: with the von Mises head its layer is B U, which SB3's softmax layer
    # then learns freely from (SB3 has no such head)
    policy_head(training, params, physics.action_angles())
    load_weights(model, params.as_dict())
    _seed_globals(sampler_seq)
    return model


def _seed_globals(seq: np.random.SeedSequence) -> None:
    # SB3 samples actions with torch's global generator, PPO's minibatches with numpy's
    torch.manual_seed(int(seq.generate_state(1, np.uint64)[0] >> 1))
    np.random.seed(seq.generate_state(4))


def train_sb3(learner: Learner | str, physics: PhysicsParams, training: TrainingParams,
              sb3: SB3Params, omega: float, pe_train: float, seed: int,
              outdir: str | os.PathLike, budget: int | None = None, *,
              provenance: dict[str, Any] | None = None,
              axes: Mapping[str, Any] | None = None, progress_every: int = 0) -> TrainResult:
    """Train one SB3 policy for ``budget`` decision steps (the train function of the
    registry's SB3 learners; ``learner``: an entry or its name); resume from
    ``outdir/checkpoints``. Writes ``policy.pt``, ``policy.npz`` and ``train_log.parquet``
    as ``sabp.training.train`` does, and SB3's own ``sb3_model.zip``. ``progress_every`` is
    not used."""
    learner = _learner(learner)
    sb3 = learner.with_preset(sb3)
    if budget is None:
        raise ValueError(f"{learner.name}: no budget (decision steps) given")
    total_timesteps = int(budget)
    outdir = Path(outdir)
    ckdir = outdir / "checkpoints"
    fingerprint = sb3_fingerprint(learner.name, physics, training, sb3, omega, pe_train, seed,
                                  total_timesteps, (provenance or {}).get("code_version"))
    model = build_model(learner, physics, training, sb3, omega, pe_train, seed, axes)
    env = model.get_env()

    def save(finished: bool) -> None:
        buf = io.BytesIO()
        model.save(buf)
        save_checkpoint(ckdir, model.num_timesteps, {
            "fingerprint": fingerprint, "model_zip": buf.getvalue(), "finished": finished,
            **_rollout_state(model), "env": env.get_state(),
            "torch_rng": torch.get_rng_state(), "numpy_rng": np.random.get_state(),
            "recorder": recorder.get_state()}, keep=training.keep_checkpoints)

    # the model's own coefficients (SB3's defaults where none were passed); an algorithm
    # without one (TRPO has no ent_coef): NaN in the log
    coefs = tuple(float(getattr(model, k, math.nan)) for k in ("vf_coef", "ent_coef"))
    recorder = Recorder(total_timesteps, training.trajectories_per_episode, coefs,
                        training.checkpoint_every, save,
                        run_progress(training, physics, omega), physics, training.state_input)
    state = load_newest_valid(ckdir, fingerprint)
    resumed_from = None
    if state is not None:
        model = learner.algorithm().load(io.BytesIO(state["model_zip"]), env=env,
                                         device="cpu")
        _set_rollout_state(model, state)
        env.set_state(state["env"])
        torch.set_rng_state(state["torch_rng"])
        np.random.set_state(state["numpy_rng"])
        recorder.set_state(state["recorder"])
        resumed_from = int(model.num_timesteps)
        print(f"sabp: resuming {outdir} from step {resumed_from}", file=sys.stderr)
    model.set_logger(Logger(None, []))  # SB3 records its losses here; nothing is written
    rows_before = len(recorder.rows)
    if state is None or not (state["finished"] or recorder.stopped):
        model.learn(total_timesteps - model.num_timesteps, callback=recorder,
                    log_interval=None, reset_num_timesteps=state is None)
        save(finished=True)
    if recorder.stopped:
        report_stop(outdir, recorder.rows[-1])
    meta = {**(provenance or {}), "algorithm": learner.name, "omega": float(omega),
            "pe_train": format_key(pe_train), "episodes": len(recorder.rows),
            "seed": int(seed), "fingerprint": fingerprint, "training": training.to_dict(),
            "sb3": sb3.to_dict(), "total_timesteps": total_timesteps,
            "decision_steps": int(model.num_timesteps), "updates": _n_updates(model),
            "stable_baselines3": stable_baselines3.__version__}
    weights = export_weights(model)
    params = Parameters([weights[k].shape for k in WEIGHT_NAMES])
    for dst, k in zip(params.views, WEIGHT_NAMES, strict=True):
        dst[...] = weights[k]
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), training.state_input,
                         physics)
    buf = io.BytesIO()
    model.save(buf)
    atomic_write_bytes(outdir / "sb3_model.zip", buf.getvalue())
    pt, npz, log = write_run_outputs(outdir, params.as_dict(), policy, recorder.rows, physics,
                                     meta)
    # episodes: log rows; resumed_from: the checkpoint's step count
    return TrainResult(pt, npz, log, episodes_run=len(recorder.rows) - rows_before,
                       resumed_from=resumed_from)
