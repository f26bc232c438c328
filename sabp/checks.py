"""The one check of a setting against its choices, for every module that names its choices."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


def check_choice(key: str, value: Any, choices: Iterable[Any]) -> None:
    """Raise ValueError naming ``key``, its choices and the bad ``value`` unless ``value`` is
    one of ``choices``."""
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(f"{key} must be one of {choices}, got {value!r}")
