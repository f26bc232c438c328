"""Config values as the workflow compares them: the error of a config it cannot run, settings
in one key order, and the number a path key stands for."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from sabp.params import format_key

__all__ = [
    "ConfigError",
    "canon",
    "canonical",
]


class ConfigError(ValueError):
    """A config the schema accepts but the workflow cannot run (check_config)."""


def canonical(obj: Any) -> Any:
    """A config value with the keys of every mapping sorted, recursively. Snakemake compares
    a rule's params by their repr, so the same settings written in another key order (or
    flow style, or with anchors) would otherwise rerun every job that gets them."""
    if isinstance(obj, Mapping):
        return {k: canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, list):
        return [canonical(v) for v in obj]
    return obj


def canon(value: float) -> float:
    """The value a path key stands for (so 0.30000000000000004 and 0.3 are one key)."""
    return float(format_key(value)) if math.isfinite(float(value)) else math.inf
