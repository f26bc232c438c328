"""The checks of settings: a setting's spec, declared once with its dataclass field
(``setting``: description, bounds, choices), the checks of a params dataclass's fields from
their annotations (``check_field_types``) and specs (``check_settings``), and the one check
of a value against its choices (``check_choice``) for every module that names its choices.

The config's JSON schema for the same fields is generated from these specs and annotations
(``sabp.config.config_schema``), so a field's rules are written once.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

# the key of a field's metadata that holds its Spec
SPEC_KEY = "sabp.setting"
# the annotations a setting may have (``X | None`` of each too): float, int, bool, str, and
# a tuple of floats or of ints
KINDS = ("float", "int", "bool", "str", "tuple")


@dataclass(frozen=True)
class Spec:
    """A setting's description and constraints: > ``gt``, >= ``ge``, < ``lt``, <= ``le``
    (None: no such bound; a tuple's bounds hold for each item) and ``choices`` (None: any
    value of its type).
    """

    description: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple[Any, ...] | None = None


@dataclass(frozen=True)
class FieldType:
    """A field's annotation, read: ``kind`` (one of KINDS), a tuple's item kinds, and whether
    None is allowed (``X | None``: a setting that is off)."""

    kind: str
    items: tuple[str, ...] = ()
    optional: bool = False


def setting(default: Any, description: str, *, gt: float | None = None,
            ge: float | None = None, lt: float | None = None, le: float | None = None,
            choices: Iterable[Any] | None = None) -> Any:
    """A dataclass field with its default and its Spec (``Spec``'s arguments), the one place a
    setting's description, bounds and choices are written."""
    if not description.strip():
        raise ValueError("a setting needs a description")
    if gt is not None and ge is not None:
        raise ValueError("a setting's lower bound is gt or ge, not both")
    if lt is not None and le is not None:
        raise ValueError("a setting's upper bound is lt or le, not both")
    spec = Spec(description, gt, ge, lt, le, None if choices is None else tuple(choices))
    return dataclasses.field(default=default, metadata={SPEC_KEY: spec})


def spec_of(f: dataclasses.Field) -> Spec:
    """The Spec of a field declared with ``setting``; TypeError for any other field."""
    try:
        return f.metadata[SPEC_KEY]
    except KeyError:
        raise TypeError(f"field {f.name!r} is not declared with sabp.checks.setting (no "
                        "description, bounds or choices)") from None


def field_type(f: dataclasses.Field) -> FieldType:
    """The FieldType of a field's annotation, which is text (``from __future__ import
    annotations``): "float", "int | None", "tuple[float, float]", ...; TypeError for any
    other annotation."""
    text = str(f.type)
    optional = text.endswith(" | None")
    text = text.removesuffix(" | None")
    items: tuple[str, ...] = ()
    kind = text
    if text.startswith("tuple[") and text.endswith("]"):
        kind, items = "tuple", tuple(text[len("tuple["):-1].split(", "))
    if kind not in KINDS or (kind == "tuple" and set(items) not in ({"float"}, {"int"})):
        raise TypeError(f"field {f.name!r}: annotation {f.type!r} is none of {KINDS} "
                        "(a tuple of floats or of ints), with or without | None")
    return FieldType(kind, items, optional)


def check_choice(key: str, value: Any, choices: Iterable[Any]) -> None:
    """Raise ValueError naming ``key``, its choices and the bad ``value`` unless ``value`` is
    one of ``choices``."""
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(f"{key} must be one of {choices}, got {value!r}")


def check_field_types(params: Any, section: str) -> None:
    """The type of every field of a params dataclass, from its annotation, checked once for
    all of them: a number (``float``, ``int``) is a finite int or float and not a bool (NaN
    passes every ``<= 0`` test, so it is stopped here; no field gives infinity a meaning, Pe
    is not one of them), an ``int`` is whole, a pair (``tuple[float, float]``) has two such
    numbers, a ``bool`` is true or false, a ``str`` a string; ``X | None`` also takes None (a
    setting that is off). An ``int``, a ``bool`` and a tuple are then stored as that Python
    type (5.0 as 5, a list as a tuple); a ``float`` is kept as given, since its JSON text is
    part of provenance records and checkpoint fingerprints."""
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        ftype = field_type(f)
        if value is None and ftype.optional:
            continue
        name = f"{section}.{f.name}"
        if ftype.kind == "tuple":
            items = ftype.items
            if (not isinstance(value, (tuple, list)) or len(value) != len(items)
                    or not all(_is_number(v, item) for v, item in zip(value, items, strict=True))):
                raise ValueError(f"{name} must be {len(items)} finite "
                                 f"{'integers' if items[0] == 'int' else 'numbers'}, "
                                 f"got {value!r}")
            value = tuple(int(v) if item == "int" else float(v)
                          for v, item in zip(value, items, strict=True))
        elif ftype.kind in ("float", "int"):
            if not _is_number(value, "float"):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
            if not _is_number(value, ftype.kind):
                raise ValueError(f"{name} must be a whole number, got {value!r}")
            if ftype.kind == "int":
                value = int(value)
        elif ftype.kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{name} must be true or false, got {value!r}")
            value = bool(value)
        elif not isinstance(value, str):
            raise ValueError(f"{name} must be a string, got {value!r}")
        object.__setattr__(params, f.name, value)


def check_settings(params: Any, section: str) -> None:
    """Every field of a params dataclass against its Spec (after ``check_field_types``): its
    bounds (each item's, for a tuple), then its choices; ValueError naming the field, what it
    must be and the value (``training.gamma must be in (0, 1], got 1.5``)."""
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        spec = spec_of(f)
        if value is None:  # allowed by check_field_types: the annotation takes None
            continue
        ftype = field_type(f)
        values = value if ftype.kind == "tuple" else (value,)
        if not all(_within(spec, v) for v in values):
            item_kind = ftype.items[0] if ftype.kind == "tuple" else ftype.kind
            wanted = _bounds_text(spec, item_kind)
            if ftype.kind == "tuple":
                wanted = f"{len(ftype.items)} items, each {wanted}"
            elif ftype.optional:
                wanted += " or null"
            shown = list(value) if ftype.kind == "tuple" else value
            raise ValueError(f"{section}.{f.name} must be {wanted}, got {shown!r}")
        if spec.choices is not None:
            check_choice(f"{section}.{f.name}", value, spec.choices)


def _bounds_text(spec: Spec, kind: str) -> str:
    """What a Spec's bounds ask of a number of ``kind`` ("int" or "float"), as the messages
    say it: "a positive integer", "an integer >= 2", "> 0", "in (0, 1]", "in (0.5, 1)"."""
    low, closed = (spec.gt, False) if spec.gt is not None else (spec.ge, True)
    high, high_closed = (spec.lt, False) if spec.lt is not None else (spec.le, True)
    if low is not None and high is not None:
        text = f"in {'[' if closed else '('}{low}, {high}{']' if high_closed else ')'}"
    elif low is not None:
        text = f"{'>=' if closed else '>'} {low}"
    else:
        text = f"{'<=' if high_closed else '<'} {high}"
    if kind != "int":
        return text
    if high is None and (low, closed) in ((1, True), (0, False)):
        return "a positive integer"
    return f"an integer {text}"


def _within(spec: Spec, value: float) -> bool:
    return ((spec.gt is None or value > spec.gt) and (spec.ge is None or value >= spec.ge)
            and (spec.lt is None or value < spec.lt) and (spec.le is None or value <= spec.le))


def _is_number(value: Any, kind: str) -> bool:
    """``value`` is a finite number (not a bool), and whole when ``kind`` is "int"."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)):
        return False
    return math.isfinite(value) and (kind != "int" or int(value) == value)
