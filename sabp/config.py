"""The workflow's config, the Snakefile's first step: YAML numbers normalised, seeds applied,
the JSON schema (config/schema.yaml with the sections of the settings dataclasses generated
from their fields: config_schema) with its defaults set (validate_config), and the rules across
keys that the schema cannot express (check_config), each problem naming its key before any job
runs."""

from __future__ import annotations

import copy
import dataclasses
import difflib
import math
import os
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml

from sabp.checks import field_type, spec_of
from sabp.learners import LEARNERS, split_training
from sabp.params import (
    DEFAULT_ALGORITHM,
    DEFAULT_NOISE_READING,
    PhysicsParams,
    TrainingParams,
    format_key,
    parse_pe,
)
from sabp.workflow_grid.axes import NOISE_AXES, apply_axes
from sabp.workflow_grid.expand import (
    CELL_SEEDS,
    NOISE_OPTIMUM_STUDY,
    STUDIES,
    dense_grids,
    noise_optimum_runs,
    noise_optimum_solver_settings,
    study_axes,
    study_grids,
    study_rollouts,
)
from sabp.workflow_grid.values import ConfigError, canon

__all__ = [
    "MIN_DECISIONS",
    "PER_STUDY_FIELDS",
    "SCHEMA_FILE",
    "apply_seeds",
    "check_config",
    "check_yaml",
    "coerce_numbers",
    "config_schema",
    "nan_keys",
    "section_schema",
    "validate_config",
]

# --------------------------------------------------------------------------------------------
# Config normalisation
# --------------------------------------------------------------------------------------------
# YAML 1.1 (PyYAML, Snakemake's loader) reads 1e2 and 1e-4 as strings: no dot, no float.
_SCI = re.compile(r"^[-+]?(\d+(\.\d*)?|\.\d+)[eE][-+]?\d+$")


def coerce_numbers(obj: Any) -> Any:
    """Turn strings in scientific notation ("1e2", "1e-4") into floats, recursively."""
    if isinstance(obj, Mapping):
        return {k: coerce_numbers(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [coerce_numbers(v) for v in obj]
    if isinstance(obj, str) and _SCI.match(obj.strip()):
        return float(obj)
    return obj


def apply_seeds(config: Mapping[str, Any]) -> dict[str, Any]:
    """The config with a top-level ``seeds`` list in place of every study's seeds (and
    without the key), or the config as it is when it has none.

    ``snakemake --config 'seeds=[0,1,2,3,4]'`` reruns the default grid with five seeds:
    seeds are keys of the result paths, so the runs of seeds 0-2 stay up to date and only
    the new seeds' jobs run. Studies keep their other settings; a bad value is named.
    """
    if "seeds" not in config:
        return dict(config)
    given = config["seeds"]
    # --config gives the items as text ('seeds=[0,1]' arrives as ['0', '1'])
    seeds = ([int(s) if isinstance(s, str) and s.strip().isdigit() else s for s in given]
             if isinstance(given, list) else given)
    if (not isinstance(seeds, list) or not seeds
            or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                       for s in seeds)):
        raise ConfigError(f"seeds must be a non-empty list of integers >= 0 (every study's "
                          f"seeds), got {given!r}")
    out = {k: v for k, v in config.items() if k != "seeds"}
    out["studies"] = {name: {**spec, "seeds": list(seeds), **(
        {"cells": [{k: v for k, v in c.items() if k != CELL_SEEDS} if isinstance(c, Mapping)
                   else c for c in spec["cells"]]} if isinstance(spec.get("cells"), list)
        else {})} for name, spec in (config.get("studies") or {}).items()}
    return out


MIN_DECISIONS = 10  # an episode of fewer decisions than this is not a steering problem


def check_yaml(path: str) -> None:
    """Raise ConfigError naming the line and column of a YAML syntax error in ``path``
    (Snakemake's own message for a config file that does not parse names neither)."""
    with open(path) as fh:
        text = fh.read()
    try:
        yaml.safe_load(text)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}{where}: YAML syntax error: {err.problem or err}") from None


def nan_keys(obj: Any, prefix: str = "") -> list[str]:
    """Dotted keys of the NaN values in a config (``a.b[2]`` for list items)."""
    if isinstance(obj, Mapping):
        return [k for key, v in obj.items()
                for k in nan_keys(v, f"{prefix}.{key}" if prefix else str(key))]
    if isinstance(obj, list):
        return [k for i, v in enumerate(obj) for k in nan_keys(v, f"{prefix}[{i}]")]
    return [prefix] if isinstance(obj, float) and math.isnan(obj) else []


def check_config(config: Mapping[str, Any],
                 validate: Callable[[Mapping[str, Any]], None] | None = None) -> None:
    """Check a config before any job (the Snakefile calls it): NaN values first (named by
    key; a schema's message for them is obscure), then ``validate`` (the schema, which also
    sets defaults), then the rules across keys that the schema cannot express. Raises
    ConfigError naming the keys."""
    problems = [f"{k} is NaN; expected a number" for k in nan_keys(config)]
    if problems:  # the rules below would only compare NaN
        raise ConfigError("; ".join(problems))
    if validate is not None:
        validate(config)
    metrics = config.get("metrics") or {}
    t_min, t_max = metrics.get("t_min", "auto"), metrics.get("t_max")
    if not isinstance(t_min, str) and t_max is not None and not float(t_min) < float(t_max):
        problems.append(f"metrics.t_min ({t_min}) must be below metrics.t_max ({t_max})")
    # the claims' own ranges, beside the schema's (here, not at module level: sabp.claims
    # imports pandas, which the Snakefile does without)
    from sabp.claims import ClaimSettings

    try:
        ClaimSettings.from_dict(config.get("claims"))
    except ValueError as err:
        problems.append(str(err))
    physics = PhysicsParams.from_dict(config.get("physics"))
    if physics.decision_dt * MIN_DECISIONS > physics.t_max:
        problems.append(
            f"physics.decision_dt ({physics.decision_dt:g}) must be at most physics.t_max / "
            f"{MIN_DECISIONS} ({physics.t_max / MIN_DECISIONS:g}): an episode needs at least "
            f"{MIN_DECISIONS} decisions")
    studies = config.get("studies") or {}
    problems += _study_problems(config, studies)
    if config.get("noise_optimum"):
        # the solver's rules that its schema cannot express (psi_nodes odd, ...), with or
        # without claim 6 (here, not at module level: the noise_optimum package loads pandas)
        from sabp.noise_optimum.settings import NoiseOptimumSettings

        try:
            NoiseOptimumSettings.from_dict(noise_optimum_solver_settings(config))
        except ValueError as err:
            problems.append(str(err))
    problems += _claim6_problems(config)
    hist = ((config.get("plots") or {}).get("settings") or {}).get("hist_radii")
    if "sorting" in studies and hist is not None:  # Fig. 4 draws the sorting study's radii
        radii = sorted({k.a_p for k in study_rollouts("sorting", studies["sorting"])})
        missing = [a for a in hist if canon(a) not in radii]
        if missing:
            problems.append(f"plots.settings.hist_radii {missing} are not radii of the study "
                            f"sorting, which Fig. 4 draws (its a_p: {radii})")
    if problems:
        raise ConfigError("; ".join(problems))


def _study_problems(config: Mapping[str, Any], studies: Mapping[str, Any]) -> list[str]:
    """Study names that look like a misspelt one of the paper's (a study of its own needs a
    name of its own), and parameter axes that are no field or give settings the package
    rejects: every combination is checked, so that no job fails on one later."""
    problems = []
    physics = config.get("physics") or {}
    training = split_training(config.get("training"))[1]
    for name, spec in studies.items():
        close = difflib.get_close_matches(name, STUDIES, n=1, cutoff=0.8)
        if name not in STUDIES and close:
            problems.append(f"studies.{name}: not a study the figures read (did you mean "
                            f"{close[0]!r}?); a study of its own needs another name")
            continue
        try:
            problems += _noise_reading_problems(name, spec)
            for axes in study_axes(name, spec):
                where = ", ".join(f"{k} = {v}" for k, v in axes)
                try:
                    PhysicsParams.from_dict(apply_axes(physics, axes, "physics"))
                    TrainingParams.from_dict(apply_axes(training, axes, "training"))
                except ValueError as err:
                    problems.append(f"studies.{name} at {where}: {err}")
                    break
        except ConfigError as err:
            problems.append(str(err))
    return problems


def _noise_reading_problems(name: str, spec: Mapping[str, Any]) -> list[str]:
    """A noise axis (NOISE_AXES: physics.noise_reading, heading_noise) in a study without
    noise contradicts it: it changes nothing but the runs' keys, so every run would be
    trained again for nothing."""
    axes = study_axes(name, spec)
    named = sorted({n for combo in axes for n, _ in combo if n in NOISE_AXES})
    if not named:
        return []
    pes = [canon(parse_pe(p, f"studies.{name}.{k}"))
           for grid in (spec, *dense_grids(name, spec)) for k in ("pe_train", "pe_sim")
           for p in grid.get(k) or []]
    if all(math.isinf(p) for p in pes):
        return [f"studies.{name}: {', '.join(named)} is set but pe_train and pe_sim are all "
                "inf; a setting of the noise changes nothing without noise"]
    return []


def _claim6_problems(config: Mapping[str, Any]) -> list[str]:
    """The ``noise_optimum.claim6`` settings that no job could run: before any job, each
    naming its key."""
    section = (config.get("noise_optimum") or {}).get("claim6")
    if not section:
        return []
    where = "noise_optimum.claim6"
    studies = config.get("studies") or {}
    if NOISE_OPTIMUM_STUDY not in studies:
        return [f"{where}: needs the study {NOISE_OPTIMUM_STUDY} (its learners are the "
                "ladder the DP's controllers are compared with)"]
    # here, not at module level: the noise_optimum package loads pandas, which the Snakefile
    # does without
    from sabp.noise_optimum.psi import psi_chain
    from sabp.noise_optimum.settings import NoiseOptimumSettings
    problems = []
    spec = studies[NOISE_OPTIMUM_STUDY]
    grid = study_grids(NOISE_OPTIMUM_STUDY, spec)[0]
    try:
        pe_sim = canon(parse_pe(section.get("pe_sim", 100), f"{where}.pe_sim"))
    except ValueError as err:
        return [str(err)]
    if pe_sim not in grid["pe_sim"]:
        known = [format_key(p) for p in grid["pe_sim"]]
        problems.append(f"{where}.pe_sim ({format_key(pe_sim)}) is not a pe_sim of "
                        f"studies.{NOISE_OPTIMUM_STUDY} ({known}): the learners' ladder "
                        "would have no rollouts there")
    if len(set(grid["a_p"])) < 2:
        problems.append(f"{where}: studies.{NOISE_OPTIMUM_STUDY}.a_p has one radius; the "
                        "ESM needs at least two")
    default = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    readings = {dict(r.axes).get("noise_reading", default) for r in noise_optimum_runs(config)}
    bad = [r for r in section.get("noise_readings") or [] if r not in readings]
    if bad:
        problems.append(f"{where}.noise_readings {bad} are not noise readings of the runs of "
                        f"studies.{NOISE_OPTIMUM_STUDY} ({sorted(readings)})")
    psi = section.get("observe_psi", [100])
    if any(math.isinf(parse_pe(p, f"{where}.observe_psi")) for p in psi):
        problems.append(f"{where}.observe_psi: inf is no psi-aware controller (without "
                        "noise in its DP it has no psi to use); the noise-free DP is the "
                        "qmdp rung at pe_design inf")
    try:
        settings = NoiseOptimumSettings.from_dict(noise_optimum_solver_settings(config))
    except ValueError:  # named by check_config
        return problems
    physics = config.get("physics") or {}
    training = split_training(config.get("training"))[1]
    a_p = TrainingParams.from_dict(training).a_p
    for reading in sorted(set(section.get("noise_readings") or []) & readings):
        p = PhysicsParams.from_dict({**physics, "noise_reading": reading})
        for name, values in (("pe_design", section.get("pe_design") or []),
                             ("observe_psi", psi)):
            for pe in values:
                value = parse_pe(pe, f"{where}.{name}")
                if math.isinf(value):
                    continue
                try:
                    psi_chain(p, value, a_p, settings)
                except ValueError as err:
                    problems.append(f"{where}.{name} = {format_key(value)} under "
                                    f"noise_reading {reading}: "
                                    + str(err).replace("noise_optimum.pe = ", "Pe ", 1))
    return problems


# --------------------------------------------------------------------------------------------
# The schema
# --------------------------------------------------------------------------------------------
# The schema of everything that is not a settings dataclass; its sections physics, training
# (with training.algorithm and the learners' settings) and claims, the settings of
# noise_optimum and the learners' names are generated
SCHEMA_FILE = Path(__file__).resolve().parents[1] / "config" / "schema.yaml"
# dataclass fields that a study sets (studies.<name>.noise_scaling), not the config's section
PER_STUDY_FIELDS = {"physics": ("noise_scaling",)}
_NUMBER = {"float": {"$ref": "#/$defs/finite"}, "int": {"type": "integer"}}
_BOUNDS = (("gt", "exclusiveMinimum"), ("ge", "minimum"), ("lt", "exclusiveMaximum"),
           ("le", "maximum"))
_CLAIMS_DESCRIPTION = (
    "how the paper's claims are decided (sabp.claims, docs/metrics.md \"Claims\"): each "
    "claim's effect per seed, its mean over seeds with a Student-t interval at `level`, and a "
    "verdict from the interval; practical sizes below which an effect is too small for the "
    "paper's figures to show, and the tolerances of the claims that give a value")


def config_schema(path: str | os.PathLike = SCHEMA_FILE) -> dict[str, Any]:
    """The config's JSON schema: the file at ``path`` (config/schema.yaml) with the sections
    ``physics`` (PhysicsParams), ``training`` (TrainingParams, ``algorithm`` and each
    learner's settings section, e.g. ``sb3``: SB3Params) and ``claims`` (ClaimSettings, with
    each field's default, which validation sets), the settings of ``noise_optimum``
    (NoiseOptimumSettings; the file has the section's own keys) and the learners' names
    (``$defs.algorithm``: sabp.learners.LEARNERS) generated from the dataclasses' fields
    (``section_schema``). ``python -m sabp schema`` prints it."""
    # here, not at module level: sabp.claims loads pandas, sabp.noise_optimum numba, which
    # importing sabp.config does without
    from sabp.claims import ClaimSettings
    from sabp.noise_optimum.settings import NoiseOptimumSettings

    schema = yaml.safe_load(Path(path).read_text())
    noise_optimum = schema["properties"]["noise_optimum"]
    twice = [f"properties.{k}" for k in ("physics", "training", "claims")
             if k in schema["properties"]]
    twice += [f"properties.noise_optimum.properties.{f.name}"
              for f in dataclasses.fields(NoiseOptimumSettings)
              if f.name in noise_optimum["properties"]]
    twice += ["$defs.algorithm"] if "algorithm" in schema["$defs"] else []
    if twice:
        raise ValueError(f"{path}: defines {', '.join(twice)}, which "
                         "sabp.config.config_schema generates from the settings dataclasses")
    omitted = PER_STUDY_FIELDS["physics"]
    physics = {"description": "overrides of sabp.params.PhysicsParams "
                              f"({', '.join(omitted)} is set per study)",
               "default": {}, **section_schema(PhysicsParams, omitted)}
    training = {"description": "overrides of sabp.params.TrainingParams", "default": {},
                **section_schema(TrainingParams)}
    training["properties"]["algorithm"] = {
        "description": f"the learner of studies that name none (default {DEFAULT_ALGORITHM}, "
                       "ours)",
        "$ref": "#/$defs/algorithm"}
    for section, (settings, names) in _learner_sections().items():
        # no default: a learner reads an absent section as {} (sabp.learners.split_training)
        training["properties"][section] = {
            "description": f"overrides of {settings.__module__}.{settings.__qualname__}, the "
                           f"settings of the learners {', '.join(names)}",
            **section_schema(settings)}
    # with its defaults, set into the config (validate_config): the claims' rules take the
    # filled section as params (common.smk, CLAIMS), so the defaults keep them as they are
    claims = {"description": _CLAIMS_DESCRIPTION, "default": {},
              **section_schema(ClaimSettings, defaults=True)}
    # no defaults: the rule noise_optimum's params are the section as written (a default
    # set into it would change them and rerun the solves)
    noise_optimum["properties"].update(section_schema(NoiseOptimumSettings)["properties"])
    schema["properties"] = {"physics": physics, "training": training, "claims": claims,
                            **schema["properties"]}
    schema["$defs"]["algorithm"] = {
        "description": "a learner of sabp.learners.LEARNERS: " + "; ".join(
            f"{name}, {lr.description}" for name, lr in LEARNERS.items()),
        "type": "string",
        "enum": list(LEARNERS)}
    return schema


def section_schema(cls: type, omitted: tuple[str, ...] = (), *,
                   defaults: bool = False) -> dict[str, Any]:
    """The schema of a config section that a settings dataclass reads: a closed object with a
    property per field but ``omitted``, each from the field's annotation (a finite number, an
    integer, a pair, a boolean, a string; or null too where it takes None) and its
    ``setting`` (description, bounds, choices); with ``defaults``, each field's default as
    the property's ``default`` (which validate_config sets in the config)."""
    properties = {f.name: _field_schema(f, defaults) for f in dataclasses.fields(cls)
                  if f.name not in omitted}
    return {"type": "object", "additionalProperties": False, "properties": properties}


def _field_schema(f: dataclasses.Field, with_default: bool) -> dict[str, Any]:
    spec, ftype = spec_of(f), field_type(f)
    bounds = {key: getattr(spec, name) for name, key in _BOUNDS
              if getattr(spec, name) is not None}
    if ftype.kind == "tuple":
        value = {"type": "array", "minItems": len(ftype.items), "maxItems": len(ftype.items),
                 "items": {**_NUMBER[ftype.items[0]], **bounds}}
    elif ftype.kind in _NUMBER:
        value = {**_NUMBER[ftype.kind], **bounds}
    else:
        value = {"type": {"bool": "boolean", "str": "string"}[ftype.kind]}
    if spec.choices is not None:
        value["enum"] = list(spec.choices)
    if ftype.optional:
        value = {"anyOf": [value, {"type": "null"}]}
    if with_default:  # a pair as the list that YAML and JSON give
        value["default"] = list(f.default) if ftype.kind == "tuple" else f.default
    return {"description": spec.description, **value}


def _learner_sections() -> dict[str, tuple[type, list[str]]]:
    """Each settings section of ``training`` -> (its dataclass, the learners that read it)."""
    sections: dict[str, tuple[type, list[str]]] = {}
    for lr in LEARNERS.values():
        if lr.section is None:
            continue
        settings, names = sections.setdefault(lr.section, (lr.settings, []))
        if settings is not lr.settings:
            raise ValueError(f"training.{lr.section}: read by {names[0]} as "
                             f"{settings.__qualname__} and by {lr.name} as "
                             f"{lr.settings.__qualname__}; a section has one dataclass")
        names.append(lr.name)
    return sections


def validate_config(config: dict[str, Any], schema: Mapping[str, Any] | None = None) -> None:
    """Validate ``config`` against ``schema`` (default: ``config_schema()``) and set the
    defaults it declares in place, as ``snakemake.utils.validate(..., set_default=True)``
    does: a property's ``default`` is set where the object lacks it, before the object is
    validated. Raises ConfigError naming the key of every problem."""
    # jsonschema comes with Snakemake (the workflow extra), not with the package
    import jsonschema

    if schema is None:
        schema = config_schema()
    base = jsonschema.Draft202012Validator
    check_properties = base.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, subschema):
        if validator.is_type(instance, "object"):
            for name, prop in properties.items():
                if "default" in prop:  # a copy: the schema's own default stays as declared
                    instance.setdefault(name, copy.deepcopy(prop["default"]))
        yield from check_properties(validator, properties, instance, subschema)

    validator = jsonschema.validators.extend(base, {"properties": set_defaults})(schema)
    # once each: a study of the paper's is checked by its name's schema and by the pattern
    problems = dict.fromkeys(f"{_key(err.absolute_path)}: {err.message}"
                             for err in validator.iter_errors(config))
    if problems:
        raise ConfigError("; ".join(problems))


def _key(path: Any) -> str:
    """A JSON path as a dotted config key (``training.sb3.n_envs``, ``a_p[0]``)."""
    text = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")
    return text or "the config"
