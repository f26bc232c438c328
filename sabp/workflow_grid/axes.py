"""Parameter axes: the fields of physics and training that a study varies, their path text and
how a run's settings are built from them."""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from sabp.params import (
    DEFAULT_NOISE_READING,
    PhysicsParams,
    TrainingParams,
    format_key,
)
from sabp.workflow_grid.values import ConfigError, canon, canonical

__all__ = [
    "AXES",
    "AXIS_FOLDER",
    "Axis",
    "BARRIER_STRENGTH",
    "KEY_FOLDER",
    "NOISE_AXES",
    "apply_axes",
    "axes_of",
    "axes_text",
    "with_noise_reading",
]

_AXIS_TEXT = re.compile(r"^[A-Za-z0-9_.+-]+$")
# regular expressions of one key folder after a run's seed (the rules' wildcards): any, and
# a parameter axis (not the learner)
KEY_FOLDER = r"/[a-zA-Z][a-zA-Z0-9_]*=[A-Za-z0-9_.+-]+"
AXIS_FOLDER = r"/(?!algorithm=)[a-zA-Z][a-zA-Z0-9_]*=[A-Za-z0-9_.+-]+"


@dataclass(frozen=True)
class Axis:
    """A field of ``physics`` or ``training`` that a study may list values of (docs/workflow.md,
    "Parameter axes"). Its values are a hive key of the run's paths (after the seed), a key
    of the run's seeds and a column of its tables; ``parse`` and ``text`` are the one
    conversion between a value and its path text."""

    name: str
    section: str  # "physics" or "training"
    kind: type  # float, int or str

    def value(self, raw: Any, where: str) -> Any:
        """A config value of this axis, checked (``where`` names it in the message)."""
        if self.kind is str:
            if not isinstance(raw, str) or not _AXIS_TEXT.match(raw):
                raise ConfigError(f"{where}: {raw!r} is not a value of {self.section}."
                                  f"{self.name} (text of letters, digits and _ . + -)")
            return raw
        if isinstance(raw, bool) or not isinstance(raw, (int, float)) or not math.isfinite(raw):
            raise ConfigError(f"{where}: {raw!r} is not a finite number")
        if self.kind is int:
            if int(raw) != raw:
                raise ConfigError(f"{where}: {raw!r} is not an integer")
            return int(raw)
        return canon(raw)

    def text(self, value: Any) -> str:
        return value if self.kind is str else format_key(value)

    def parse(self, text: str) -> Any:
        return text if self.kind is str else self.kind(float(text))


# Keys of the grid itself, never axes: a_p is the study's radii (training.a_p, the training
# particle's radius, would be the same path key); noise_scaling is a study key of its own.
_GRID_KEYS = {"omega", "pe_train", "pe_sim", "a_p", "seed", "seeds", "algorithm",
              "noise_scaling", "dense"}
# training fields that do not change what is learnt (or are no single value)
_NOT_AXES = {"checkpoint_every", "keep_checkpoints", "hidden", "start", "goal"}
BARRIER_STRENGTH = "barrier_strength"  # lambda: a derived axis, set through friction_ratio
# physics axes that act only through the noise: not keys of the (noise-free) A* search
NOISE_AXES = ("noise_reading", "heading_noise")


def _axes() -> dict[str, Axis]:
    out: dict[str, Axis] = {}
    for section, cls in (("physics", PhysicsParams), ("training", TrainingParams)):
        for f in dataclasses.fields(cls):
            if f.name in _GRID_KEYS or f.name in _NOT_AXES:
                continue
            type_text = str(f.type).split("|")[0].strip()  # "float | None": optional settings
            kind = {"str": str, "int": int, "float": float}.get(type_text)
            if kind is not None:
                out[f.name] = Axis(f.name, section, kind)
    out[BARRIER_STRENGTH] = Axis(BARRIER_STRENGTH, "physics", float)
    return out


AXES = _axes()


def axes_of(axes: Iterable[tuple[str, Any]], section: str) -> dict[str, Any]:
    return {name: value for name, value in axes if AXES[name].section == section}


def apply_axes(base: Mapping[str, Any], axes: Iterable[tuple[str, Any]],
               section: str) -> dict[str, Any]:
    """The ``physics`` or ``training`` settings of a run: ``base`` (the config's section)
    with the run's axis values of that section, in canonical order. ``barrier_strength``
    (lambda, PhysicsParams.barrier_strength) is set by scaling ``friction_ratio``: lambda is
    proportional to 1 / friction_ratio at fixed v0, sigma and cutoff."""
    values = axes_of(axes, section)
    out = {**base, **{k: v for k, v in values.items() if k != BARRIER_STRENGTH}}
    if BARRIER_STRENGTH in values:
        physics = PhysicsParams.from_dict(out)
        if physics.barrier_strength <= 0:
            raise ConfigError("barrier_strength cannot be an axis with physics.U0 = 0")
        out["friction_ratio"] = (physics.friction_ratio * physics.barrier_strength
                                 / values[BARRIER_STRENGTH])
    return canonical(out)


def with_noise_reading(physics: Mapping[str, Any], noisy: bool) -> dict[str, Any]:
    """A job's physics settings with ``noise_reading`` resolved (the package default where
    the config and the axes leave it out) when the job has noise; a noise-free job's as
    given. So a change of the default reading reruns the noisy jobs only (their settings
    change), and the noise-free ones keep their settings, paths and random streams."""
    if not noisy or "noise_reading" in physics:
        return dict(physics)
    return canonical({**physics, "noise_reading": DEFAULT_NOISE_READING})


def axes_text(axes: Iterable[tuple[str, Any]]) -> str:
    return "".join(f"/{name}={AXES[name].text(value)}" for name, value in axes)


