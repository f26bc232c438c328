"""The config schema's settings sections are generated from the settings dataclasses.

Each field of PhysicsParams, TrainingParams, SB3Params, ClaimSettings and
NoiseOptimumSettings declares its description, bounds and choices once
(``sabp.checks.setting``); the dataclasses check them (``__post_init__``) and
``sabp.config.config_schema`` writes them into the JSON schema that stops a bad config
before any job. The generator is code and can be wrong: value by value over a probe set,
the schema and the dataclass must give the same verdict (accepted by both or rejected by
both) for types, bounds and choices.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp import learners
from sabp.checks import check_field_types, check_settings, setting, spec_of
from sabp.claims import ClaimSettings
from sabp.learners import LEARNERS, Learner, settings_sections
from sabp.noise_optimum.settings import NoiseOptimumSettings
from sabp.params import PhysicsParams, TrainingParams

REPO = Path(__file__).parents[1]
SCHEMA = sabp_config.config_schema()
# keys of a schema section that are not fields of its dataclass, and why
NOT_FIELDS = {  # split off by sabp.learners.split_training: the learner and its settings
    "training": {"algorithm", *settings_sections()},
    # the workflow's keys, beside the solver's settings (noise_optimum.smk leaves them out)
    "noise_optimum": set(wg.NOISE_OPTIMUM_WORKFLOW_KEYS),
}
# constraints between fields, which the schema does not express: a field is probed with
# these other fields set so that only its own bounds decide
CONTEXT = {
    "training.anneal_episodes": {"episodes": 10**9},  # at most training.episodes
    "training.entropy_anneal_episodes": {"episodes": 10**9},
    "training.pilot_episodes": {"episodes": 10**9},
    "training.policy_head": {"concentration_gain_final": 1.0},  # a gain needs von_mises
    # fit_headings >= 2 harmonics + 2
    "noise_optimum.harmonics": {"fit_headings": 10**10},
    "noise_optimum.fit_headings": {"harmonics": 1},
}


def _even(value: Any) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value % 2 == 0)


# rules of a field alone that the schema does not express: the probes they reject (odd node
# counts: the centre is a node) are left out, the others must agree
OWN_RULES = {
    "noise_optimum.psi_nodes": _even,
    "noise_optimum.lateral_points": _even,
}
SECTIONS = {
    "physics": (PhysicsParams, SCHEMA["properties"]["physics"]),
    "training": (TrainingParams, SCHEMA["properties"]["training"]),
    # each learner's settings section (sabp.learners)
    **{f"training.{lr.section}": (lr.settings,
                                  SCHEMA["properties"]["training"]["properties"][lr.section])
       for lr in LEARNERS.values() if lr.section is not None},
    "claims": (ClaimSettings, SCHEMA["properties"]["claims"]),
    "noise_optimum": (NoiseOptimumSettings, SCHEMA["properties"]["noise_optimum"]),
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


def _probes(cls, name: str) -> list[Any]:
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    probes = list(PAIR_PROBES if isinstance(f.default, tuple) else SCALAR_PROBES)
    return probes + list(spec_of(f).choices or ()) + ["no_such_choice"]


def _disagreements(cls, section_schema: dict, name: str, context: dict | None,
                   own_rule: Callable[[Any], bool] | None = None) -> list[str]:
    validator = _field_validator(section_schema, name)
    out = []
    for value in _probes(cls, name):
        if own_rule is not None and own_rule(value):
            continue
        by_schema = validator.is_valid(value)
        by_params = _accepted_by_params(cls, name, value, context)
        if by_schema != by_params:
            out.append(f"{value!r}: schema {'accepts' if by_schema else 'rejects'}, "
                       f"{cls.__name__} {'accepts' if by_params else 'rejects'}")
    return out


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_the_schema_offers_exactly_the_dataclass_fields(section):
    cls, section_schema = SECTIONS[section]
    fields = {f.name for f in dataclasses.fields(cls)}
    keys = set(section_schema["properties"])
    per_study = set(sabp_config.PER_STUDY_FIELDS.get(section, ()))
    assert keys - NOT_FIELDS.get(section, set()) == fields - per_study
    assert section_schema.get("additionalProperties") is False  # a misspelt key stops it


def test_a_field_a_study_sets_is_not_in_its_section():
    assert sabp_config.PER_STUDY_FIELDS == {"physics": ("noise_scaling",)}
    assert "noise_scaling" not in SCHEMA["properties"]["physics"]["properties"]
    assert "noise_scaling" in SCHEMA["$defs"]["grid"]["properties"]


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_every_field_has_a_description(section):
    cls, section_schema = SECTIONS[section]
    missing = [f.name for f in dataclasses.fields(cls) if not spec_of(f).description.strip()]
    assert not missing, f"{section}: no description for {missing}"
    missing = [k for k, v in section_schema["properties"].items() if not v.get("description")]
    assert not missing, f"{section}: no description in the schema for {missing}"


def test_a_setting_without_a_description_or_a_field_without_a_spec_is_refused():
    with pytest.raises(ValueError, match="needs a description"):
        setting(1.0, " ")

    @dataclass(frozen=True)
    class Bare:
        size: int = 3

    with pytest.raises(TypeError, match="'size' is not declared with sabp.checks.setting"):
        sabp_config.section_schema(Bare)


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
    key = f"{section}.{name}"
    disagree = _disagreements(cls, section_schema, name, CONTEXT.get(key), OWN_RULES.get(key))
    assert not disagree, f"{section}.{name}: " + "; ".join(disagree)


def test_the_contexts_are_needed():
    """Each CONTEXT entry stands for a real cross-field rule: without it the dataclass
    rejects a value the schema accepts (so the context is not hiding a disagreement)."""
    assert not _accepted_by_params(TrainingParams, "anneal_episodes", 10**9)
    assert not _accepted_by_params(TrainingParams, "pilot_episodes", 10**9)
    assert not _accepted_by_params(TrainingParams, "policy_head", "softmax")
    assert not _accepted_by_params(NoiseOptimumSettings, "harmonics", 64)
    assert not _accepted_by_params(NoiseOptimumSettings, "fit_headings", 4)


def test_the_own_rules_are_needed_and_leave_probes_to_compare():
    """Each OWN_RULES entry stands for a rule of the dataclass alone: it rejects a value the
    schema accepts, and the values it keeps (odd ones) are still compared."""
    for key, rule in OWN_RULES.items():
        section, name = key.rsplit(".", 1)
        cls, section_schema = SECTIONS[section]
        assert _field_validator(section_schema, name).is_valid(10)
        assert rule(10) and not _accepted_by_params(cls, name, 10)
        assert _accepted_by_params(cls, name, 3) and not rule(3)


def test_the_agreement_test_can_fail():
    """A schema entry looser than its dataclass (U0 >= 0 written as any number) is caught."""
    cls, section_schema = SECTIONS["physics"]
    loose = {**section_schema, "properties": {**section_schema["properties"],
                                              "U0": {"type": "number"}}}
    validator = _field_validator(loose, "U0")
    assert validator.is_valid(-1) and not _accepted_by_params(cls, "U0", -1)
    assert _disagreements(cls, loose, "U0", None)


@dataclass(frozen=True)
class Throwaway:
    """A params dataclass of a test: every kind of field a setting may have."""

    rate: float = setting(0.5, "a rate in (0, 1]", gt=0, le=1)
    share: float = setting(0.5, "a share in [0, 1)", ge=0, lt=1)
    count: int = setting(3, "a count", ge=2)
    cap: float | None = setting(None, "a cap (null: none)", ge=0)
    sizes: tuple[int, int] = setting((4, 4), "two sizes", ge=1)
    mode: str = setting("a", "a mode", choices=("a", "b"))
    flag: bool = setting(False, "a flag")

    def __post_init__(self) -> None:
        check_field_types(self, "throwaway")
        check_settings(self, "throwaway")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Throwaway:
        return cls(**d)


def test_a_new_field_appears_in_the_schema_with_its_bounds():
    section = sabp_config.section_schema(Throwaway)
    props = section["properties"]
    assert list(props) == [f.name for f in dataclasses.fields(Throwaway)]
    assert section["additionalProperties"] is False
    assert props["rate"] == {"description": "a rate in (0, 1]", "$ref": "#/$defs/finite",
                             "exclusiveMinimum": 0, "maximum": 1}
    assert props["share"] == {"description": "a share in [0, 1)", "$ref": "#/$defs/finite",
                              "minimum": 0, "exclusiveMaximum": 1}
    assert props["count"] == {"description": "a count", "type": "integer", "minimum": 2}
    assert props["cap"] == {"description": "a cap (null: none)", "anyOf": [
        {"$ref": "#/$defs/finite", "minimum": 0}, {"type": "null"}]}
    assert props["sizes"] == {"description": "two sizes", "type": "array", "minItems": 2,
                              "maxItems": 2, "items": {"type": "integer", "minimum": 1}}
    assert props["mode"] == {"description": "a mode", "type": "string", "enum": ["a", "b"]}
    assert props["flag"] == {"description": "a flag", "type": "boolean"}
    for name in props:
        assert not _disagreements(Throwaway, section, name, None), name


@pytest.mark.parametrize(("changes", "message"), [
    ({"rate": 1.5}, r"throwaway.rate must be in \(0, 1\], got 1.5"),
    ({"share": 1}, r"throwaway.share must be in \[0, 1\), got 1"),
    ({"count": 1}, r"throwaway.count must be an integer >= 2, got 1"),
    ({"cap": -1}, r"throwaway.cap must be >= 0 or null, got -1"),
    ({"sizes": [0, 4]}, r"throwaway.sizes must be 2 items, each a positive integer, got \[0, 4\]"),
    ({"mode": "c"}, r"throwaway.mode must be one of \('a', 'b'\), got 'c'"),
])
def test_the_checks_come_from_the_spec(changes, message):
    with pytest.raises(ValueError, match=message):
        Throwaway(**changes)


def test_a_section_with_defaults_declares_each_fields_default():
    props = sabp_config.section_schema(Throwaway, defaults=True)["properties"]
    assert {name: prop["default"] for name, prop in props.items()} == {
        "rate": 0.5, "share": 0.5, "count": 3, "cap": None, "sizes": [4, 4], "mode": "a",
        "flag": False}
    assert "default" not in sabp_config.section_schema(Throwaway)["properties"]["rate"]


def test_a_setting_takes_one_bound_of_each_side():
    with pytest.raises(ValueError, match="lower bound is gt or ge"):
        setting(1.0, "a value", gt=0, ge=0)
    with pytest.raises(ValueError, match="upper bound is lt or le"):
        setting(1.0, "a value", lt=2, le=2)


def test_the_claims_defaults_are_set_and_the_solvers_settings_have_none():
    """Validation fills the claims section with ClaimSettings' defaults (the claims' rules
    read it filled) and sets none of NoiseOptimumSettings' (the solves' params are the section
    as written)."""
    config = {"studies": {"sorting": {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"],
                                      "a_p": [1], "seeds": [0]}},
              "noise_optimum": {"pe": [100]}}
    sabp_config.validate_config(config, SCHEMA)
    assert config["claims"] == ClaimSettings().__dict__
    assert config["noise_optimum"] == {"pe": [100], "trajectories": 10000}


def test_whole_numbers_and_pairs_are_stored_in_their_annotations_type():
    value = Throwaway(count=5.0, sizes=[2, 3.0])
    assert value == Throwaway(count=5, sizes=(2, 3)) and type(value.count) is int


def test_the_learners_names_come_from_the_registry(monkeypatch):
    assert SCHEMA["$defs"]["algorithm"]["enum"] == list(LEARNERS)
    training = SCHEMA["properties"]["training"]["properties"]
    assert training["algorithm"] == {"description": training["algorithm"]["description"],
                                     "$ref": "#/$defs/algorithm"}
    # a learner added to the registry is a value of training.algorithm, its section a key
    extra = Learner("throwaway", "m:f", "a test's", section="throwaway", settings=Throwaway)
    monkeypatch.setitem(learners.LEARNERS, extra.name, extra)
    schema = sabp_config.config_schema()
    assert schema["$defs"]["algorithm"]["enum"] == [*LEARNERS]
    assert "throwaway" in schema["$defs"]["algorithm"]["enum"]
    section = schema["properties"]["training"]["properties"]["throwaway"]
    assert section["properties"]["count"]["minimum"] == 2


def test_the_schema_file_leaves_the_generated_sections_out(tmp_path):
    text = (REPO / "config" / "schema.yaml").read_text()
    on_file = yaml.safe_load(text)
    assert not {"physics", "training", "claims"} & set(on_file["properties"])
    assert set(on_file["properties"]["noise_optimum"]["properties"]) == NOT_FIELDS[
        "noise_optimum"]
    assert "algorithm" not in on_file["$defs"]
    twice = tmp_path / "schema.yaml"
    twice.write_text(text.replace("properties:\n  rollout:",
                                  "properties:\n  physics: {type: object}\n  rollout:", 1))
    with pytest.raises(ValueError, match="defines properties.physics"):
        sabp_config.config_schema(twice)
    twice.write_text(text.replace("    properties:\n      pe:\n",
                                  "    properties:\n      spacing: {type: number}\n      pe:\n",
                                  1))
    with pytest.raises(ValueError, match="defines properties.noise_optimum.properties.spacing"):
        sabp_config.config_schema(twice)


def test_the_printed_schema_parses_and_validates_the_paper_config():
    proc = subprocess.run([sys.executable, "-m", "sabp", "schema"], capture_output=True,
                          text=True, check=True, cwd=REPO)
    printed = yaml.safe_load(proc.stdout)
    assert printed == SCHEMA
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    sabp_config.validate_config(config, printed)
    assert config["physics"] == {} and config["rollout"]["trajectories"] == 10000  # defaults


def test_validation_sets_defaults_and_names_every_bad_key():
    studies = {"sorting": {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1],
                           "seeds": [0]}}
    config = {"studies": studies, "training": {"sb3": {"n_envs": 0}, "epsiodes": 5},
              "physics": {"U0": -1}}
    with pytest.raises(sabp_config.ConfigError) as err:
        sabp_config.validate_config(config)
    text = str(err.value)
    assert "training: Additional properties are not allowed ('epsiodes' was unexpected)" in text
    assert "training.sb3.n_envs: 0 is less than the minimum of 1" in text
    assert "physics.U0: -1 is less than the minimum of 0" in text
    config = {"studies": studies}
    sabp_config.validate_config(config)
    assert config["physics"] == config["training"] == {}
    assert config["metrics"]["optimality_tolerance"] == {"rotating": 0.02, "static": 0.05}
    assert "sb3" not in config["training"]  # a learner's section has no default
    schema = sabp_config.config_schema()
    sabp_config.validate_config({"studies": studies}, schema)
    assert schema["properties"]["metrics"]["default"] == {}  # the defaults were copies
