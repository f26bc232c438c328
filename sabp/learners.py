"""The learners of ``training.algorithm``: one registry entry each (docs/workflow.md, "Learners").

A learner is a module with a train function and a line in ``LEARNERS``: its name (the value of
``training.algorithm``, and ``algorithm=<name>`` in its runs' paths unless it is ours), the
section of ``training`` holding its settings and the dataclass that parses it, the train
function (an import path, so that this module imports none of the learners' dependencies),
its budget, and, for a stable-baselines3-style learner, its algorithm class by import path.
The command line (``sabp.cli``), ``split_training`` and the workflow's training
rules (workflow/rules/train.smk) dispatch through ``get_learner``.

A train function is called as ``train(learner, physics, training, settings, omega, pe_train,
seed, outdir, budget, *, provenance=None, axes=None, progress_every=0)`` and writes
``policy.npz`` (read by ``sabp.policy.NumpyPolicy.load``) and ``train_log.parquet``
(``sabp.run.LOG_COLUMNS``) into ``outdir`` (and ``policy.pt``, as ours does, for the
workflow's outputs), returning a ``sabp.run.TrainResult``.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from sabp.params import DEFAULT_ALGORITHM, PhysicsParams, SB3Params, TrainingParams

if TYPE_CHECKING:
    from sabp.run import TrainResult


class TrainFunction(Protocol):
    def __call__(self, learner: Learner, physics: PhysicsParams, training: TrainingParams,
                 settings: Any, omega: float, pe_train: float, seed: int,
                 outdir: str | os.PathLike, budget: int | None = None, *,
                 provenance: dict[str, Any] | None = None,
                 axes: Mapping[str, Any] | None = None,
                 progress_every: int = 0) -> TrainResult: ...


class LearnerImportError(ImportError):
    """A learner's train function or algorithm class cannot be imported (its package is
    missing, or the import path names nothing)."""


def import_object(path: str, what: str) -> Any:
    """The object at an import path ``"package.module:name"`` (``name`` may be dotted).
    ``what`` names the setting the path belongs to, for the error messages."""
    module_name, sep, attr = path.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"{what}: {path!r} is not an import path 'module:name'")
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as err:
        raise LearnerImportError(f"{what}: cannot import {module_name!r} for {path!r} "
                                 f"({err}); is its package installed?",
                                 name=module_name) from err
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise LearnerImportError(f"{what}: {module_name!r} has no {attr!r} (import "
                                     f"path {path!r})", name=module_name) from None
    return obj


@dataclass(frozen=True)
class Learner:
    """One learner of ``training.algorithm``.

    ``trainer``: the train function (module docstring), an import path "module:function" or
    the function. ``section``: the key of ``training`` with the learner's settings (shared by
    learners that take the same settings: ``sb3``), parsed by ``settings.from_dict``, a
    dataclass whose fields are ``sabp.checks.setting``s (the config schema's section is
    generated from them); None: the learner has no settings beyond ``training``'s.
    ``budget_key``: the settings field of the run's budget in decision steps; when it is
    None (null in the config) the run takes the decision steps of our A2C's run with the
    same keys, which then trains first (None: the learner's budget is in its settings, as
    ours' ``training.episodes``).
    ``algorithm_class``: the import path of its algorithm class ("stable_baselines3:PPO",
    "sb3_contrib:TRPO"), for learners that wrap one. ``code_version``: bump it to retrain the
    learner's runs after a change of its module that changes results (with
    ``TRAIN`` of sabp/versions.py, a param of its jobs; ours: that alone).
    """

    name: str
    trainer: str | TrainFunction
    description: str = ""
    section: str | None = None
    settings: type | None = None
    budget_key: str | None = None
    algorithm_class: str | None = None
    code_version: int | None = None
    # settings that the entry fixes over its section's ((key, value), ...): one algorithm at
    # other settings is another learner (its own name and paths)
    preset: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if (self.section is None) != (self.settings is None):
            raise ValueError(f"learner {self.name!r}: a settings section needs its dataclass")
        if self.budget_key is not None and (
                self.settings is None
                or self.budget_key not in {f.name for f in dataclasses.fields(self.settings)}):
            raise ValueError(f"learner {self.name!r}: budget_key {self.budget_key!r} is no "
                             "field of its settings")

    @property
    def is_default(self) -> bool:
        """Ours: its runs' paths carry no learner key."""
        return self.name == DEFAULT_ALGORITHM

    def parse_settings(self, sections: Mapping[str, Any] | None) -> Any:
        """The learner's settings from the sections split off ``training``
        (``split_training``); None for a learner without a section."""
        if self.settings is None:
            return None
        return self.settings.from_dict({**((sections or {}).get(self.section) or {}),
                                        **dict(self.preset)})

    def with_preset(self, settings: Any) -> Any:
        """``settings`` with the entry's preset over them (a train function given settings
        directly, not through ``parse_settings``)."""
        return dataclasses.replace(settings, **dict(self.preset)) if self.preset else settings

    def needs_ours_run(self, settings: Any) -> bool:
        """Whether a run takes its budget from our A2C's run of the same keys."""
        return self.budget_key is not None and getattr(settings, self.budget_key) is None

    def budget(self, settings: Any, ours_log: str | os.PathLike | None = None) -> int | None:
        """A run's budget in decision steps: its settings', else those of our A2C's run
        (``ours_log``, its train_log.parquet); None for a learner without ``budget_key``."""
        if self.budget_key is None:
            return None
        own = getattr(settings, self.budget_key)
        if own is not None:
            return int(own)
        if ours_log is None:
            raise ValueError(f"training.{self.section}.{self.budget_key} must be set to train "
                             f"{self.name} without a run of our A2C (the workflow takes the "
                             "decision steps of that run)")
        return decision_steps_of(ours_log)

    def algorithm(self) -> Any:
        """The algorithm class, imported from ``algorithm_class``."""
        if self.algorithm_class is None:
            raise ValueError(f"learner {self.name!r} names no algorithm class")
        return import_object(self.algorithm_class,
                             f"training.algorithm {self.name!r} (its algorithm class)")

    def train(self, physics: PhysicsParams, training: TrainingParams, settings: Any,
              omega: float, pe_train: float, seed: int, outdir: str | os.PathLike,
              budget: int | None = None, *, provenance: dict[str, Any] | None = None,
              axes: Mapping[str, Any] | None = None, progress_every: int = 0) -> TrainResult:
        """One run (omega in rad per time unit): the trainer's outputs in ``outdir``."""
        trainer = self.trainer
        if isinstance(trainer, str):
            trainer = import_object(trainer, f"training.algorithm {self.name!r} (its trainer)")
        return trainer(self, physics, training, settings, omega, pe_train, seed, outdir,
                       budget, provenance=provenance, axes=axes, progress_every=progress_every)


def decision_steps_of(train_log: str | os.PathLike) -> int:
    """The environment (decision) steps a training run took: the sum over its log."""
    from sabp.io import read_parquet

    return int(read_parquet(train_log, columns=["decision_steps"])["decision_steps"].sum())


def train_ours(learner: Learner, physics: PhysicsParams, training: TrainingParams,
               settings: None, omega: float, pe_train: float, seed: int,
               outdir: str | os.PathLike, budget: int | None = None, *,
               provenance: dict[str, Any] | None = None, axes: Mapping[str, Any] | None = None,
               progress_every: int = 0) -> TrainResult:
    """Our A2C (``sabp.training.train``): ``training.episodes`` episodes."""
    from sabp.training import train

    return train(physics, training, omega, pe_train, seed, outdir, provenance=provenance,
                 progress_every=progress_every, axes=axes)


def _sb3(name: str, algorithm_class: str, description: str,
         preset: tuple[tuple[str, Any], ...] = ()) -> Learner:
    """A stable-baselines3 on-policy algorithm on our network (sabp.sb3), settings
    ``training.sb3``."""
    return Learner(name, "sabp.sb3:train_sb3", description, section="sb3", settings=SB3Params,
                   budget_key="total_timesteps", algorithm_class=algorithm_class,
                   code_version=1, preset=preset)


_SB3_DEFAULTS = (("defaults", "sb3"),)  # SB3's documented defaults (sabp.sb3)


# The registry. The names are path keys (algorithm=<name>) and config values: renaming one
# moves its results. The config schema's `algorithm` enum is these names
# (sabp.config.config_schema), each learner's settings section its dataclass's fields.
LEARNERS: dict[str, Learner] = {learner.name: learner for learner in (
    Learner(DEFAULT_ALGORITHM, train_ours, "ours (sabp.training)"),
    _sb3("sb3_a2c", "stable_baselines3:A2C", "stable-baselines3's A2C"),
    _sb3("sb3_ppo", "stable_baselines3:PPO", "stable-baselines3's PPO"),
    _sb3("sb3_a2c_defaults", "stable_baselines3:A2C", "stable-baselines3's A2C at its defaults",
         _SB3_DEFAULTS),
    _sb3("sb3_ppo_defaults", "stable_baselines3:PPO", "stable-baselines3's PPO at its defaults",
         _SB3_DEFAULTS),
    # e.g. _sb3("sb3_trpo", "sb3_contrib:TRPO", "sb3-contrib's TRPO")
)}


def get_learner(name: str) -> Learner:
    """The registry entry of ``training.algorithm`` = ``name``."""
    try:
        return LEARNERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"training.algorithm must be one of {tuple(LEARNERS)}, got "
                         f"{name!r}") from None


def settings_sections() -> tuple[str, ...]:
    """The keys of ``training`` that hold a learner's settings (not TrainingParams fields)."""
    return tuple(sorted({lr.section for lr in LEARNERS.values() if lr.section is not None}))


def split_training(d: dict[str, Any] | None) -> tuple[str, dict[str, Any],
                                                   dict[str, dict[str, Any]]]:
    """A config's training section -> (algorithm, TrainingParams keys, the learners' sections).

    ``algorithm`` (checked against ``LEARNERS``) and the learners' settings
    sections (``sb3``: every key of ``settings_sections``, ``{}`` where absent)
    are not fields of TrainingParams, so our A2C's settings (its jobs' params and its
    checkpoints' fingerprint) do not change when they are set.
    """
    d = dict(d or {})
    algorithm = d.pop("algorithm", DEFAULT_ALGORITHM)
    get_learner(algorithm)
    sections = {name: dict(d.pop(name, None) or {}) for name in settings_sections()}
    return algorithm, d, sections
