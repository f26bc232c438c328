"""The config schema and the params dataclasses agree field by field.

Two layers validate a config: the JSON schema (config/schema.yaml, before any job) and the
dataclasses' ``__post_init__`` (sabp.params, wherever a setting is built). The dataclasses
are the source; these tests keep the schema in step with them: the same field names, a
``description`` for every field, and, value by value over a probe set, the same verdict
(accepted by both or rejected by both) for types, bounds and choices.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

from sabp.learners import LEARNERS, settings_sections
from sabp.params import PhysicsParams, TrainingParams

SCHEMA = yaml.safe_load((Path(__file__).parents[1] / "config" / "schema.yaml").read_text())
# keys of a schema section that are not fields of its dataclass, and why
NOT_FIELDS = {  # split off by sabp.learners.split_training: the learner and its settings
    "training": {"algorithm", *settings_sections()},
}
# fields of a dataclass that its schema section does not offer, and why
NOT_IN_SCHEMA = {
    "physics": {"noise_scaling"},  # set per study (studies.<name>.noise_scaling)
}
# constraints between fields, which the schema does not express: a field is probed with
# these other fields set so that only its own bounds decide
CONTEXT = {
    "training.anneal_episodes": {"episodes": 10**9},  # at most training.episodes
    "training.entropy_anneal_episodes": {"episodes": 10**9},
    "training.pilot_episodes": {"episodes": 10**9},
    "training.policy_head": {"concentration_gain_final": 1.0},  # a gain needs von_mises
}
SECTIONS = {
    "physics": (PhysicsParams, SCHEMA["properties"]["physics"]),
    "training": (TrainingParams, SCHEMA["properties"]["training"]),
    # each learner's settings section (sabp.learners)
    **{f"training.{lr.section}": (lr.settings,
                                  SCHEMA["properties"]["training"]["properties"][lr.section])
       for lr in LEARNERS.values() if lr.section is not None},
}
# Probes for every field: numbers around the usual bounds (0, 1, integers, fractions), the
# non-finite ones, and values of other types; strings add their choices, pairs their shapes.
SCALAR_PROBES: list[Any] = [-1, -0.5, 0, 0.5, 1, 1.5, 2, 3, 64, 20000, 1e9, math.nan, math.inf,
                            -math.inf, None, True, False, "x", [1, 2]]
PAIR_PROBES: list[Any] = [[0, 0], [-25.0, 0.0], [1], [1, 2, 3], [math.nan, 0], [1, "x"],
                          [0, 64], [64, 0], [1.5, 2], "x", 1]


def _field_validator(section_schema: dict, name: str) -> jsonschema.Draft202012Validator:
    field_schema = {"$defs": SCHEMA["$defs"], **section_schema["properties"][name]}
    return jsonschema.Draft202012Validator(field_schema)


def _accepted_by_params(cls, name: str, value: Any, context: dict | None = None) -> bool:
    try:
        cls.from_dict({**(context or {}), name: value})
    except (ValueError, TypeError):
        return False
    return True


def _probes(cls, section_schema: dict, name: str) -> list[Any]:
    field_schema = section_schema["properties"][name]
    default = {f.name: f.default for f in dataclasses.fields(cls)}[name]
    probes = list(PAIR_PROBES if isinstance(default, tuple) else SCALAR_PROBES)
    probes += list(field_schema.get("enum", [])) + ["no_such_choice"]
    return probes


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_the_schema_offers_exactly_the_dataclass_fields(section):
    cls, section_schema = SECTIONS[section]
    fields = {f.name for f in dataclasses.fields(cls)}
    keys = set(section_schema["properties"])
    assert keys - NOT_FIELDS.get(section, set()) == fields - NOT_IN_SCHEMA.get(section, set())
    assert section_schema.get("additionalProperties") is False  # a misspelt key stops it


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_every_schema_field_has_a_description(section):
    _, section_schema = SECTIONS[section]
    missing = [k for k, v in section_schema["properties"].items() if not v.get("description")]
    assert not missing, f"{section}: no description for {missing}"


def _cases():
    for section, (_cls, section_schema) in sorted(SECTIONS.items()):
        for name in sorted(section_schema["properties"]):
            if name in NOT_FIELDS.get(section, set()):
                continue
            yield pytest.param(section, name, id=f"{section}.{name}")


@pytest.mark.parametrize(("section", "name"), list(_cases()))
def test_schema_and_dataclass_give_the_same_verdict(section, name):
    """For every probe value: the schema accepts it if and only if the dataclass does."""
    cls, section_schema = SECTIONS[section]
    validator = _field_validator(section_schema, name)
    disagree = []
    for value in _probes(cls, section_schema, name):
        by_schema = validator.is_valid(value)
        by_params = _accepted_by_params(cls, name, value, CONTEXT.get(f"{section}.{name}"))
        if by_schema != by_params:
            disagree.append(f"{value!r}: schema {'accepts' if by_schema else 'rejects'}, "
                            f"{cls.__name__} {'accepts' if by_params else 'rejects'}")
    assert not disagree, f"{section}.{name}: " + "; ".join(disagree)


def test_the_contexts_are_needed():
    """Each CONTEXT entry stands for a real cross-field rule: without it the dataclass
    rejects a value the schema accepts (so the context is not hiding a disagreement)."""
    assert not _accepted_by_params(TrainingParams, "anneal_episodes", 10**9)
    assert not _accepted_by_params(TrainingParams, "pilot_episodes", 10**9)
    assert not _accepted_by_params(TrainingParams, "policy_head", "softmax")


def test_the_agreement_test_can_fail():
    """A schema entry looser than its dataclass (U0 >= 0 written as any number) is caught."""
    cls, section_schema = SECTIONS["physics"]
    loose = {**section_schema, "properties": {**section_schema["properties"],
                                              "U0": {"type": "number"}}}
    validator = _field_validator(loose, "U0")
    assert validator.is_valid(-1) and not _accepted_by_params(cls, "U0", -1)


def test_the_schema_names_the_registrys_learners():
    # config/schema.yaml's enum of training.algorithm (and of a study's `algorithm` list) is
    # sabp.learners.LEARNERS: a new learner adds its name to both
    assert SCHEMA["$defs"]["algorithm"]["enum"] == list(LEARNERS)
    training = SCHEMA["properties"]["training"]["properties"]
    assert training["algorithm"] == {"description": training["algorithm"]["description"],
                                     "$ref": "#/$defs/algorithm"}
