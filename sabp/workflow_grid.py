"""Pure helpers of the Snakemake workflow: expand the studies of a config into jobs, build paths.

A *study* is a grid (lists ``omega``, ``pe_train``, ``pe_sim``, ``a_p``, ``seeds``; optional
``noise_scaling`` and a ``dense`` sub-grid that overrides ``pe_train`` and/or ``a_p`` and
shares the rest). Expanding every study gives sets of keys; a job shared by two studies is one
key, so it runs once. omega is in units of pi everywhere here (as in the config and the paths);
Pe values are floats (``math.inf`` for no noise). Path text goes through
``sabp.params.format_key``. The layout is documented in docs/workflow.md.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from itertools import product
from typing import Any

from sabp.learners import split_training
from sabp.params import (
    DEFAULT_ALGORITHM,
    format_key,
    omega_key,
    omega_rad,
    parse_pe,
)

STUDIES = ("trajectories", "sorting", "noisy_training", "static", "omega_scan",
           "stokes_sorting", "stokes_noisy_training", "learners")
DEFAULT_NOISE_SCALING = {"stokes_sorting": "stokes", "stokes_noisy_training": "stokes"}
# the studies whose tables the claims read (the union of sabp.claims.CLAIMS' studies; kept
# here so that the Snakefile need not import pandas; a test checks the two agree)
CLAIM_STUDIES = ("sorting", "noisy_training", "static")
# studies whose tables are a claim study's under the Stokes friction law (D_R ~ a_p^-3 in the
# rollouts): the readings decide that study's claims on them too (sabp.claims.reading_rows)
STOKES_CLAIM_STUDIES = {"stokes_sorting": "sorting", "stokes_noisy_training": "noisy_training"}
FIXED = "fixed"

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


class ConfigError(ValueError):
    """A config the schema accepts but the workflow cannot run (check_config)."""


def check_yaml(path: str) -> None:
    """Raise ConfigError naming the line and column of a YAML syntax error in ``path``
    (Snakemake's own message for a config file that does not parse names neither)."""
    import yaml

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
    from sabp.params import PhysicsParams

    problems = [f"{k} is NaN; expected a number" for k in nan_keys(config)]
    if problems:  # the rules below would only compare NaN
        raise ConfigError("; ".join(problems))
    if validate is not None:
        validate(config)
    metrics = config.get("metrics") or {}
    t_min, t_max = metrics.get("t_min", "auto"), metrics.get("t_max")
    if not isinstance(t_min, str) and t_max is not None and not float(t_min) < float(t_max):
        problems.append(f"metrics.t_min ({t_min}) must be below metrics.t_max ({t_max})")
    from sabp.claims import ClaimSettings  # the claims' own ranges, beside the schema's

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
    problems += _claim6_problems(config)
    hist = ((config.get("plots") or {}).get("settings") or {}).get("hist_radii")
    if "sorting" in studies and hist is not None:  # Fig. 4 draws the sorting study's radii
        radii = sorted({k.a_p for k in study_rollouts("sorting", studies["sorting"])})
        missing = [a for a in hist if _canon(a) not in radii]
        if missing:
            problems.append(f"plots.settings.hist_radii {missing} are not radii of the study "
                            f"sorting, which Fig. 4 draws (its a_p: {radii})")
    if problems:
        raise ConfigError("; ".join(problems))


def _study_problems(config: Mapping[str, Any], studies: Mapping[str, Any]) -> list[str]:
    """Study names that look like a misspelt one of the paper's (a study of its own needs a
    name of its own), and parameter axes that are no field or give settings the package
    rejects: every combination is checked, so that no job fails on one later."""
    import difflib

    from sabp.params import PhysicsParams, TrainingParams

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
    pes = [_canon(parse_pe(p, f"studies.{name}.{k}"))
           for grid in (spec, *dense_grids(name, spec)) for k in ("pe_train", "pe_sim")
           for p in grid.get(k) or []]
    if all(math.isinf(p) for p in pes):
        return [f"studies.{name}: {', '.join(named)} is set but pe_train and pe_sim are all "
                "inf; a setting of the noise changes nothing without noise"]
    return []


def canonical(obj: Any) -> Any:
    """A config value with the keys of every mapping sorted, recursively. Snakemake compares
    a rule's params by their repr, so the same settings written in another key order (or
    flow style, or with anchors) would otherwise rerun every job that gets them."""
    if isinstance(obj, Mapping):
        return {k: canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, list):
        return [canonical(v) for v in obj]
    return obj


# --------------------------------------------------------------------------------------------
# Parameter axes: fields of physics and training that a study varies
# --------------------------------------------------------------------------------------------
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
        return _canon(raw)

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
    from sabp.params import PhysicsParams, TrainingParams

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
    from sabp.params import PhysicsParams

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
    from sabp.params import DEFAULT_NOISE_READING

    if not noisy or "noise_reading" in physics:
        return dict(physics)
    return canonical({**physics, "noise_reading": DEFAULT_NOISE_READING})


def _axes_text(axes: Iterable[tuple[str, Any]]) -> str:
    return "".join(f"/{name}={AXES[name].text(value)}" for name, value in axes)


# --------------------------------------------------------------------------------------------
# Keys
# --------------------------------------------------------------------------------------------
# The folders of a run, of its learner (not ours) and of a simulation group, as Snakemake
# wildcard patterns: the keys' paths below and the rules' outputs (workflow/rules) are both
# built from them. The seed wildcard carries the axes folders (``_axes_text``).
RUN_PATTERN = "omega={omega}/pe_train={pe_train}/seed={seed}"
LEARNER_PATTERN = "algorithm={algorithm}"
PE_SIM_PATTERN = "pe_sim={pe_sim}"
GROUP_PATTERN = f"{RUN_PATTERN}/{PE_SIM_PATTERN}"

@dataclass(frozen=True, order=True)
class RunKey:
    """One training run: the job identity of training and of everything downstream.

    omega in units of pi (``omega_rad``: rad per time unit); ``algorithm``: the learner (a
    name of sabp.learners.LEARNERS), in the path only when it is not ours, so ours keep their
    paths and every learner's run has its own (docs/workflow.md, "Learners"); ``axes``: the values
    of the parameter axes its study varies, ((name, value), ...) sorted by name, in the path
    after the seed (none: today's paths).
    """

    omega: float
    pe_train: float
    seed: int
    algorithm: str = DEFAULT_ALGORITHM
    axes: tuple[tuple[str, Any], ...] = ()

    @property
    def path(self) -> str:
        path = RUN_PATTERN.format(omega=format_key(self.omega),
                                  pe_train=format_key(self.pe_train),
                                  seed=f"{int(self.seed)}{_axes_text(self.axes)}")
        if self.algorithm == DEFAULT_ALGORITHM:
            return path
        return f"{path}/{LEARNER_PATTERN.format(algorithm=self.algorithm)}"

    @property
    def omega_rad(self) -> float:
        return omega_rad(self.omega)

    @property
    def keys(self) -> dict[str, Any]:
        """The run's keys for seeds, provenance and tables, without the learner (every
        learner's run sees the same random numbers): omega (units of pi), pe_train, seed
        and the axes."""
        return {"omega": self.omega, "pe_train": self.pe_train, "seed": int(self.seed),
                **dict(self.axes)}

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The run's physics settings (``base``: the config's); a noisy training's with its
        noise reading resolved (``with_noise_reading``)."""
        return with_noise_reading(apply_axes(base, self.axes, "physics"),
                                  noisy=math.isfinite(self.pe_train))

    def training(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The run's training settings (``base``: the config's)."""
        return apply_axes(base, self.axes, "training")

    @property
    def astar(self) -> AStarKey:
        """The A* search this run is compared with: its omega and noise-free physics."""
        return AStarKey(self.omega, tuple((n, v) for n, v in self.axes
                                          if AXES[n].section == "physics"
                                          and n not in NOISE_AXES))


@dataclass(frozen=True, order=True)
class AStarKey:
    """One A* search: omega (units of pi) and the physics axes of the runs it serves."""

    omega: float
    axes: tuple[tuple[str, Any], ...] = ()

    @property
    def path(self) -> str:
        return f"omega={format_key(self.omega)}{_axes_text(self.axes)}"

    @property
    def omega_rad(self) -> float:
        return omega_rad(self.omega)

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        return apply_axes(base, self.axes, "physics")


@dataclass(frozen=True, order=True)
class NoiseOptimumKey:
    """One noise-aware optimum (sabp.noise_optimum): the A* search's omega and physics axes,
    the noise reading and the Pe label. The reading is always in the path (it sets what Pe
    means), even where the runs it serves take the config's."""

    astar: AStarKey
    noise_reading: str
    pe: float

    @property
    def path(self) -> str:
        return (f"{self.astar.path}/noise_reading={self.noise_reading}/"
                f"pe={format_key(self.pe)}")

    @property
    def keys(self) -> dict[str, Any]:
        """Keys of its random stream and table rows (omega in units of pi)."""
        return {"omega": self.astar.omega, **dict(self.astar.axes),
                "noise_reading": self.noise_reading, "pe": self.pe}

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        return canonical({**self.astar.physics(base), "noise_reading": self.noise_reading})


NOISE_OPTIMUM_STUDY = "noisy_training"  # the study whose runs it serves


def noise_optimum_runs(config: Mapping[str, Any]) -> list[RunKey]:
    """The runs of the ``noisy_training`` study that the noise optima and claim 6's ladder
    serve: the config's learner and physics but for the noise reading (the study's other
    cells, a barrier strength or a learner of their own, would need a DP solve each or are
    not the ladder's learner; docs/noise_optimum.md)."""
    return [run for run in run_keys(config, NOISE_OPTIMUM_STUDY)
            if all(name == "noise_reading" for name, _ in run.axes)]


def noise_optimum_keys(config: Mapping[str, Any]) -> list[NoiseOptimumKey]:
    """The noise optima of a config: one per (A* search, noise reading) of the
    ``noisy_training`` study's runs and Pe of ``noise_optimum.pe``; none without the key."""
    section = config.get("noise_optimum")
    studies = config.get("studies") or {}
    if not section or NOISE_OPTIMUM_STUDY not in studies:
        return []
    from sabp.params import DEFAULT_NOISE_READING

    default_reading = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    pes = [_canon(parse_pe(p, "noise_optimum.pe")) for p in section.get("pe") or []]
    out = set()
    for run in noise_optimum_runs(config):
        reading = dict(run.axes).get("noise_reading", default_reading)
        out.update(NoiseOptimumKey(run.astar, reading, pe) for pe in pes)
    return sorted(out)


def noise_optimum_learners(config: Mapping[str, Any]) -> dict[NoiseOptimumKey, list[RolloutKey]]:
    """The learners beside each noise optimum (its table's learner rows): every run of the
    ``noisy_training`` study with the optimum's A* search and noise reading, simulated at
    the optimum's Pe (fixed noise scaling, the DP's) at the training radius
    (``training.a_p``). Where the study simulates a run at that Pe it is the study's own
    rollout; ``rollout_keys`` adds the others (one radius each)."""
    keys = noise_optimum_keys(config)
    if not keys:
        return {}
    from sabp.params import DEFAULT_NOISE_READING, TrainingParams

    default_reading = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    a_p = _canon(TrainingParams.from_dict(split_training(config.get("training"))[1]).a_p)
    runs = noise_optimum_runs(config)
    return {key: [RolloutKey(GroupKey(run, key.pe, FIXED), a_p) for run in runs
                  if run.astar == key.astar
                  and dict(run.axes).get("noise_reading", default_reading) == key.noise_reading]
            for key in keys}


def noise_optimum_dir(key: NoiseOptimumKey) -> str:
    return f"results/noise_optimum/{key.path}"


def noise_optimum_from_wildcards(wc: Mapping[str, str]) -> NoiseOptimumKey:
    """The noise optimum of the ``noise_optimum`` wildcard
    ("omega=1/noise_reading=rescaled/pe=100")."""
    text = str(wc["noise_optimum"])
    head, sep, pe = text.rpartition("/pe=")
    astar_text, sep2, reading = head.rpartition("/noise_reading=")
    if not sep or not sep2:
        raise ValueError(f"noise_optimum wildcard {text!r}: expected "
                         "omega=<value>[/axes]/noise_reading=<r>/pe=<Pe>")
    return NoiseOptimumKey(astar_from_wildcards({"astar": astar_text}), reading, parse_pe(pe))


# --- claim 6: the DP's controllers of (x, y, t) over the radii (docs/noise_optimum.md) -------
CLAIM6_CONTROLLERS = ("qmdp", "observe_psi")
CLAIM6_PATTERN = "claim6/pe_sim={pe_sim}/controller={controller}"


@dataclass(frozen=True, order=True)
class Claim6Key:
    """One DP rung of the claim-6 comparison: a noise optimum (A* search, noise reading and
    Pe_design, the Pe its DP was solved at) and one of its controllers, simulated at Pe_sim
    over the radii of the ``noisy_training`` study."""

    case: NoiseOptimumKey
    controller: str
    pe_sim: float

    @property
    def path(self) -> str:
        return f"{self.case.path}/" + CLAIM6_PATTERN.format(
            pe_sim=format_key(self.pe_sim), controller=self.controller)

    @property
    def keys(self) -> dict[str, Any]:
        """Keys of its random streams and provenance: the case's (``pe`` = Pe_design), the
        controller and Pe_sim."""
        return {**self.case.keys, "controller": self.controller, "pe_sim": self.pe_sim}


@dataclass(frozen=True)
class Claim6Comparison:
    """The rows of claim 6 on one set of bin edges: per (A* search, noise reading) the DP
    rungs and the learners' ladder, all simulated at ``pe_sim`` over ``radii``."""

    astar: AStarKey
    noise_reading: str
    pe_sim: float
    radii: tuple[float, ...]
    rungs: tuple[Claim6Key, ...]
    learners: tuple[RolloutKey, ...]  # the study's own rollouts, ``radii`` of every run

    @property
    def keys(self) -> dict[str, Any]:
        """The comparison's table keys: omega (units of pi), the A* search's axes, the
        reading, Pe_sim."""
        return {"omega": self.astar.omega, **dict(self.astar.axes),
                "noise_reading": self.noise_reading, "pe_sim": self.pe_sim}


def claim6_file(key: Claim6Key, a_p: float) -> str:
    return f"results/noise_optimum/{key.path}/a_p={format_key(a_p)}/rollout.parquet"


def claim6_from_wildcards(wc: Mapping[str, str]) -> Claim6Key:
    """The claim-6 rung of the wildcards ``noise_optimum``, ``pe_sim``, ``controller``."""
    controller = str(wc["controller"])
    if controller not in CLAIM6_CONTROLLERS:
        raise ValueError(f"controller {controller!r}: expected one of {CLAIM6_CONTROLLERS}")
    return Claim6Key(noise_optimum_from_wildcards(wc), controller,
                     parse_pe(str(wc["pe_sim"])))


def _claim6_learner_runs(config: Mapping[str, Any], astar: AStarKey,
                         reading: str) -> list[RunKey]:
    """The study's runs of one A* search and noise reading. Where runs name the reading as
    an axis and others take it as the config's default, the named ones (one set of runs per
    reading: two sets of the same physics would count as twice the seeds)."""
    from sabp.params import DEFAULT_NOISE_READING

    default = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    runs = [r for r in noise_optimum_runs(config) if r.astar == astar
            and dict(r.axes).get("noise_reading", default) == reading]
    named = [r for r in runs if "noise_reading" in dict(r.axes)]
    return named or runs


def claim6_comparisons(config: Mapping[str, Any]) -> list[Claim6Comparison]:
    """The claim-6 comparisons of a config (``noise_optimum.claim6``): per A* search of the
    ``noisy_training`` study's runs and reading of ``claim6.noise_readings``, the QMDP
    controller at every ``pe_design`` and ``observe_psi`` at every ``observe_psi`` Pe
    (solved at the training radius), simulated at ``pe_sim`` over the study's radii (its
    main grid's ``a_p``), beside the study's runs of that reading simulated at ``pe_sim``
    over those radii (fixed noise scaling, as the DP's). None without the section."""
    section = (config.get("noise_optimum") or {}).get("claim6")
    studies = config.get("studies") or {}
    if not section or NOISE_OPTIMUM_STUDY not in studies:
        return []
    spec = studies[NOISE_OPTIMUM_STUDY]
    where = "noise_optimum.claim6"
    pe_sim = _canon(parse_pe(section.get("pe_sim", 100), f"{where}.pe_sim"))
    radii = tuple(sorted({_canon(a) for a in spec["a_p"]}))
    qmdp = [_canon(parse_pe(p, f"{where}.pe_design")) for p in section.get("pe_design") or []]
    psi = [_canon(parse_pe(p, f"{where}.observe_psi"))
           for p in section.get("observe_psi", [100])]
    study_keys = rollout_keys(config, NOISE_OPTIMUM_STUDY)
    group_radii = radii_by_group(study_keys)
    out = []
    astars = sorted({r.astar for r in noise_optimum_runs(config)})
    for astar in astars:
        for reading in section.get("noise_readings") or []:
            runs = set(_claim6_learner_runs(config, astar, reading))
            # the groups simulated at every radius (not the dense grid's one-radius runs)
            learners = tuple(k for k in study_keys if k.group.run in runs
                             and k.group.pe_sim == pe_sim and k.group.noise_scaling == FIXED
                             and k.a_p in radii
                             and set(radii) <= set(group_radii[k.group]))
            rungs = tuple([Claim6Key(NoiseOptimumKey(astar, reading, p), "qmdp", pe_sim)
                           for p in qmdp]
                          + [Claim6Key(NoiseOptimumKey(astar, reading, p), "observe_psi",
                                       pe_sim) for p in psi])
            out.append(Claim6Comparison(astar, reading, pe_sim, radii, rungs, learners))
    return out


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
    from sabp.noise_optimum import NoiseOptimumSettings, psi_chain
    from sabp.params import DEFAULT_NOISE_READING, PhysicsParams, TrainingParams

    problems = []
    spec = studies[NOISE_OPTIMUM_STUDY]
    grid = study_grids(NOISE_OPTIMUM_STUDY, spec)[0]
    try:
        pe_sim = _canon(parse_pe(section.get("pe_sim", 100), f"{where}.pe_sim"))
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
    settings_dict = {k: v for k, v in config["noise_optimum"].items()
                     if k not in ("pe", "trajectories", "claim6")}
    try:
        settings = NoiseOptimumSettings.from_dict(settings_dict)
    except ValueError as err:
        return [*problems, str(err)]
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


@dataclass(frozen=True, order=True)
class GroupKey:
    """One set of trajectories whose radii are compared: (run, pe_sim, noise_scaling)."""

    run: RunKey
    pe_sim: float
    noise_scaling: str = FIXED

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The simulation's physics (``base``: the config's): the run's, its noise scaling,
        and the noise reading resolved where the simulation is noisy."""
        return {**with_noise_reading(self.run.physics(base), math.isfinite(self.pe_sim)),
                "noise_scaling": self.noise_scaling}

    @property
    def path(self) -> str:
        # GROUP_PATTERN, after the run's folders (the learner's included)
        return f"{self.run.path}/{PE_SIM_PATTERN.format(pe_sim=format_key(self.pe_sim))}"


@dataclass(frozen=True, order=True)
class RolloutKey:
    group: GroupKey
    a_p: float

    @property
    def path(self) -> str:
        return f"{self.group.path}/a_p={format_key(self.a_p)}"

    @property
    def keys(self) -> dict[str, Any]:
        """The keys of the rollout's random stream and provenance (``rng_for("rollout",
        root_seed, **keys)``): the run's keys (not the learner), noise_scaling, pe_sim, a_p;
        the workflow's rollout jobs and ``python -m sabp rollout`` both use them."""
        return {"noise_scaling": self.group.noise_scaling, **self.group.run.keys,
                "pe_sim": self.group.pe_sim, "a_p": self.a_p}


def effective_noise_scaling(noise_scaling: str, pe_sim: float) -> str:
    """Without noise the scaling of the noise changes nothing: such jobs are the fixed ones."""
    return FIXED if math.isinf(pe_sim) else noise_scaling


def _canon(value: float) -> float:
    """The value a path key stands for (so 0.30000000000000004 and 0.3 are one key)."""
    return float(format_key(value)) if math.isfinite(float(value)) else math.inf


def dense_grids(study: str, spec: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    """The study's ``dense`` sub-grids: one mapping, or a list of them (each may list the
    ``cells`` of the study whose runs it extends; all cells where it lists none)."""
    dense = spec.get("dense")
    if not dense:
        return []
    if isinstance(dense, Mapping):
        return [dense]
    if not isinstance(dense, list) or not all(isinstance(d, Mapping) for d in dense):
        raise ConfigError(f"studies.{study}.dense: expected a mapping or a list of mappings")
    return list(dense)


def study_grids(study: str, spec: Mapping[str, Any],
                default_algorithm: str = DEFAULT_ALGORITHM) -> list[dict[str, list]]:
    """The product grids of one study (the main one, and each ``dense`` sub-grid, whose
    ``axes`` are those of its ``cells`` where it lists some). ``algorithm``: the study's
    learners, else ``default_algorithm`` (training.algorithm)."""
    base = {
        "algorithm": list(spec.get("algorithm") or [default_algorithm]),
        "omega": [_canon(w) for w in spec["omega"]],
        "pe_train": [_canon(parse_pe(p, f"studies.{study}.pe_train")) for p in spec["pe_train"]],
        "pe_sim": [_canon(parse_pe(p, f"studies.{study}.pe_sim")) for p in spec["pe_sim"]],
        "a_p": [_canon(a) for a in spec["a_p"]],
        "seeds": [int(s) for s in spec["seeds"]],
        "noise_scaling": spec.get("noise_scaling", DEFAULT_NOISE_SCALING.get(study, FIXED)),
    }
    base["axes"] = study_axes(study, spec)
    grids = [base]
    for i, dense in enumerate(dense_grids(study, spec)):
        where = f"studies.{study}.dense" + (f"[{i}]" if isinstance(spec["dense"], list) else "")
        sub = dict(base)
        if "pe_train" in dense:
            sub["pe_train"] = [_canon(parse_pe(p, f"{where}.pe_train"))
                               for p in dense["pe_train"]]
        if "a_p" in dense:
            sub["a_p"] = [_canon(a) for a in dense["a_p"]]
        if "cells" in dense:
            sub["axes"] = _dense_cells_axes(study, spec, dense["cells"], where)
        grids.append(sub)
    return grids


def _dense_cells_axes(study: str, spec: Mapping[str, Any], cells: Any,
                      where: str) -> list[tuple[tuple[str, Any], ...]]:
    """The axes of the study's cells that a dense sub-grid lists (each must be a cell)."""
    study_cells = spec.get("cells")
    if not study_cells:
        raise ConfigError(f"{where}.cells: the study has no cells to choose from")
    if not isinstance(cells, list) or not cells:
        raise ConfigError(f"{where}.cells: expected a non-empty list of the study's cells")
    by_cell = _axes_by_cell(study, spec)
    out = []
    for j, cell in enumerate(cells):
        try:
            index = [_cell_axes_only(c) for c in study_cells].index(_cell_axes_only(cell))
        except (ValueError, AttributeError):
            raise ConfigError(f"{where}.cells[{j}]: {cell!r} is not one of "
                              f"studies.{study}.cells") from None
        out += by_cell[index]
    return out


def _cell_axes_only(cell: Mapping[str, Any]) -> dict[str, Any]:
    """A cell's axis values, without its options (its own seeds or trajectories)."""
    return {k: v for k, v in cell.items() if k not in CELL_OPTIONS}


def study_axes(study: str, spec: Mapping[str, Any]) -> list[tuple[tuple[str, Any], ...]]:
    """The study's combinations of parameter axes, each ((name, value), ...) sorted by name:
    the product of its axis lists (``physics: {name: [values]}``, ``training: {name:
    [values]}``), times its ``cells`` (chosen combinations ``[{name: value, ...}, ...]``,
    ``{}`` for the config's own settings) where it has some; [()] for a study without axes.
    Raises ConfigError naming a key that is no axis, or one set twice."""
    product_axes = _product_axes(study, spec)
    cells = spec.get("cells")
    if cells is None:
        return product_axes
    if not isinstance(cells, list) or not cells:
        raise ConfigError(f"studies.{study}.cells: expected a non-empty list of mappings")
    listed = {name for combo in product_axes for name, _ in combo}
    out = []
    for i, cell in enumerate(cells):
        where = f"studies.{study}.cells[{i}]"
        if not isinstance(cell, Mapping):
            raise ConfigError(f"{where}: expected a mapping {{axis: value}}, got {cell!r}")
        values = []
        for name, raw in cell.items():
            if name in CELL_OPTIONS:  # the cell's own seeds or trajectories, not axes
                continue
            axis = AXES.get(name)
            if axis is None:
                raise ConfigError(f"{where}.{name}: not a physics or training field a study "
                                  f"can vary; known: {sorted(AXES)}")
            if name in listed:
                raise ConfigError(f"{where}.{name}: also a list of the study's "
                                  f"{axis.section} axes; set it in one place")
            values.append((name, axis.value(raw, f"{where}.{name}")))
        _check_one_quantity(dict(values), where)
        out += [tuple(sorted(values + list(combo))) for combo in product_axes]
    if len(set(out)) != len(out):
        raise ConfigError(f"studies.{study}.cells: two cells give the same runs")
    return out


CELL_SEEDS = "seeds"  # a cell's own seeds, in place of its study's
CELL_TRAJECTORIES = "trajectories"  # a cell's own trajectories per radius, in place of its study's
CELL_OPTIONS = (CELL_SEEDS, CELL_TRAJECTORIES)


def _axes_by_cell(study: str, spec: Mapping[str, Any]) -> list[list[tuple]]:
    """The combinations of axes (as ``study_axes`` gives them) of each of the study's cells."""
    cells = spec.get("cells") or []
    axes = study_axes(study, spec)
    per_cell = len(axes) // len(cells) if cells else 0
    return [axes[i * per_cell:(i + 1) * per_cell] for i in range(len(cells))]


def cell_seeds(study: str, spec: Mapping[str, Any]) -> dict[tuple, list[int]]:
    """The combinations of axes (as ``study_axes`` gives them) of the cells that list their
    own ``seeds`` (e.g. five where a verdict sits within three seeds' spread), with those
    seeds; the other combinations take the study's."""
    out: dict[tuple, list[int]] = {}
    for i, (cell, combos) in enumerate(zip(spec.get("cells") or [], _axes_by_cell(study, spec),
                                           strict=True)):
        if not isinstance(cell, Mapping) or CELL_SEEDS not in cell:
            continue
        seeds = cell[CELL_SEEDS]
        if (not isinstance(seeds, list) or not seeds or not all(
                isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in seeds)):
            raise ConfigError(f"studies.{study}.cells[{i}].seeds: expected a non-empty list "
                              f"of integers >= 0, got {seeds!r}")
        for combo in combos:
            out[combo] = sorted(set(seeds))
    return out


def cell_trajectories(study: str, spec: Mapping[str, Any],
                      default: int) -> dict[tuple, int]:
    """The trajectories per radius of every combination of axes of the study: its cell's
    ``trajectories``, else the study's, else ``default`` (rollout.trajectories)."""
    own = spec.get(CELL_TRAJECTORIES, default)
    out = {combo: _trajectories(own, f"studies.{study}.trajectories")
           for combo in study_axes(study, spec)}
    for i, (cell, combos) in enumerate(zip(spec.get("cells") or [], _axes_by_cell(study, spec),
                                           strict=True)):
        if isinstance(cell, Mapping) and CELL_TRAJECTORIES in cell:
            count = _trajectories(cell[CELL_TRAJECTORIES],
                                  f"studies.{study}.cells[{i}].trajectories")
            out.update(dict.fromkeys(combos, count))
    return out


def _trajectories(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"{where}: expected an integer >= 1, got {value!r}")
    return value


def _check_one_quantity(names: Iterable[str], where: str) -> None:
    if BARRIER_STRENGTH in names and "friction_ratio" in names:
        raise ConfigError(f"{where}: barrier_strength and friction_ratio set the same "
                          "quantity; vary one of them")


def _product_axes(study: str, spec: Mapping[str, Any]) -> list[tuple[tuple[str, Any], ...]]:
    """The product of the study's axis lists (see study_axes)."""
    lists: dict[str, list] = {}
    for section in ("physics", "training"):
        for name, values in (spec.get(section) or {}).items():
            where = f"studies.{study}.{section}.{name}"
            axis = AXES.get(name)
            if axis is None or axis.section != section:
                known = sorted(n for n, a in AXES.items() if a.section == section)
                raise ConfigError(f"{where}: not a {section} field a study can vary; "
                                  f"known: {known}")
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{where}: expected a non-empty list of values")
            lists[name] = sorted({axis.value(v, where) for v in values})
    _check_one_quantity(lists, f"studies.{study}.physics")
    names = sorted(lists)
    return [tuple(zip(names, combo, strict=True)) for combo in product(*(lists[n] for n in names))]


def _run_order(run: RunKey) -> tuple:
    """RunKey's order (its fields', as the dataclass compares them) as a plain tuple: sorting
    by it gives the same order, faster (tuples compare in C)."""
    return (run.omega, run.pe_train, run.seed, run.algorithm, run.axes)


def _group_order(group: GroupKey) -> tuple:
    return (_run_order(group.run), group.pe_sim, group.noise_scaling)


def _rollout_order(key: RolloutKey) -> tuple:
    return (_group_order(key.group), key.a_p)


# Expanding a study is pure: the Snakefile asks for the same expansions many times while it is
# read (every rule file, the noise optima, claim 6), so they are kept by the settings' text.
_EXPANSIONS: dict[tuple, Any] = {}


def _memo(kind: str, *parts: Any) -> tuple:
    return (kind, json.dumps(parts, sort_keys=True, default=repr))


def study_rollout_counts(study: str, spec: Mapping[str, Any],
                         default_algorithm: str = DEFAULT_ALGORITHM,
                         default_trajectories: int = 1) -> dict[RolloutKey, int]:
    """The study's rollout jobs, each with its trajectories per radius (``cell_trajectories``;
    ``default_trajectories``: rollout.trajectories)."""
    memo = _memo("counts", study, spec, default_algorithm, default_trajectories)
    if memo not in _EXPANSIONS:
        _EXPANSIONS[memo] = _study_rollout_counts(study, spec, default_algorithm,
                                                  default_trajectories)
    return dict(_EXPANSIONS[memo])


def _study_rollout_counts(study: str, spec: Mapping[str, Any], default_algorithm: str,
                          default_trajectories: int) -> dict[RolloutKey, int]:
    counts: dict[RolloutKey, int] = {}
    own_seeds = cell_seeds(study, spec)
    trajectories = cell_trajectories(study, spec, default_trajectories)
    for g in study_grids(study, spec, default_algorithm):
        for w, pt, ps, a, alg, axes in product(g["omega"], g["pe_train"], g["pe_sim"],
                                               g["a_p"], g["algorithm"], g["axes"]):
            ns = effective_noise_scaling(g["noise_scaling"], ps)
            for s in own_seeds.get(axes, g["seeds"]):
                key = RolloutKey(GroupKey(RunKey(w, pt, s, alg, axes), ps, ns), a)
                counts[key] = max(counts.get(key, 0), trajectories[axes])
    return counts


def study_rollouts(study: str, spec: Mapping[str, Any],
                   default_algorithm: str = DEFAULT_ALGORITHM) -> list[RolloutKey]:
    return sorted(study_rollout_counts(study, spec, default_algorithm), key=_rollout_order)


def _studies(config: Mapping[str, Any], study: str | None) -> dict[str, Mapping[str, Any]]:
    studies = config.get("studies") or {}
    if study is None:
        return dict(studies)
    return {study: studies[study]}


def rollout_keys(config: Mapping[str, Any], study: str | None = None) -> list[RolloutKey]:
    """Every rollout job (deduplicated over studies, with the learners beside the noise
    optima: ``noise_optimum_learners``), or those of one study."""
    memo = _memo("rollouts", config.get("studies"), config.get("training"),
                 config.get("noise_optimum"), config.get("physics"), study)
    if memo not in _EXPANSIONS:
        keys = set()
        algorithm = split_training(config.get("training"))[0]
        for name, spec in _studies(config, study).items():
            keys.update(study_rollout_counts(name, spec, algorithm))
        if study is None:
            for learners in noise_optimum_learners(config).values():
                keys.update(learners)
        _EXPANSIONS[memo] = sorted(keys, key=_rollout_order)
    return list(_EXPANSIONS[memo])


def run_keys(config: Mapping[str, Any], study: str | None = None) -> list[RunKey]:
    return sorted({k.group.run for k in rollout_keys(config, study)}, key=_run_order)


def group_trajectories(config: Mapping[str, Any]) -> dict[GroupKey, int]:
    """The trajectories per radius of every rollout group: the most that a study (or cell)
    listing one of its radii asks for (``trajectories`` of a study or a cell), else
    rollout.trajectories. One job simulates a group's radii, so at one count."""
    default = int(config["rollout"]["trajectories"])
    algorithm = split_training(config.get("training"))[0]
    out: dict[GroupKey, int] = {}
    for name, spec in _studies(config, None).items():
        for key, count in study_rollout_counts(name, spec, algorithm, default).items():
            out[key.group] = max(out.get(key.group, 0), count)
    for learners in noise_optimum_learners(config).values():
        for key in learners:
            out.setdefault(key.group, default)
    return dict(sorted(out.items(), key=lambda item: _group_order(item[0])))


def radii_of_group(config: Mapping[str, Any], group: GroupKey) -> list[float]:
    """Radii simulated for one group, union over all studies (the per-run metrics use all)."""
    return sorted({k.a_p for k in rollout_keys(config) if k.group == group})


def radii_by_group(keys: Iterable[RolloutKey]) -> dict[GroupKey, tuple[float, ...]]:
    """The sorted radii of every group of ``keys``."""
    out: dict[GroupKey, set[float]] = {}
    for k in keys:
        out.setdefault(k.group, set()).add(k.a_p)
    return {g: tuple(sorted(radii))
            for g, radii in sorted(out.items(), key=lambda item: _group_order(item[0]))}


def groups_by_radii(keys: Iterable[RolloutKey]) -> dict[tuple[float, ...], list[GroupKey]]:
    """The groups of ``keys`` by their set of radii: one rollout rule per set (rollout.smk),
    since the outputs of a rule (one file per radius) are fixed when the workflow is read."""
    out: dict[tuple[float, ...], list[GroupKey]] = {}
    for group, radii in radii_by_group(keys).items():
        out.setdefault(radii, []).append(group)
    return dict(sorted(out.items()))


def rollout_rule_name(radii: Iterable[float]) -> str:
    """The name of the rollout rule of a set of radii, from the radii alone (the same
    whatever else the config holds): ``rollout_radius_1`` for one radius,
    ``rollout_radii_0p1_to_5_by_0p1`` for an evenly spaced set, else
    ``rollout_<n>_radii_<min>_to_<max>_<4 hex digits of the set>``."""
    radii = sorted({_canon(a) for a in radii})

    def text(a: float) -> str:
        return format_key(a).replace(".", "p").replace("-", "m").replace("+", "")

    if len(radii) == 1:
        return f"rollout_radius_{text(radii[0])}"
    steps = {_canon(b - a) for a, b in zip(radii, radii[1:], strict=False)}
    if len(steps) == 1:
        return f"rollout_radii_{text(radii[0])}_to_{text(radii[-1])}_by_{text(steps.pop())}"
    digest = hashlib.sha256(",".join(format_key(a) for a in radii).encode()).hexdigest()[:4]
    return f"rollout_{len(radii)}_radii_{text(radii[0])}_to_{text(radii[-1])}_{digest}"


# the text of a group's folder (``group_dir``) as a regular expression of its structure, not
# of the config's groups: a file's rule is then found without scanning every group (the
# rollout rules tell their groups apart by their radii; rollout.smk)
GROUP_DIR_REGEX = (r"rollouts(_[a-z]+)?/omega=[0-9][0-9.e+-]*/pe_train=(inf|[0-9][0-9.e+-]*)"
                   rf"/seed=[0-9]+({KEY_FOLDER})*/pe_sim=(inf|[0-9][0-9.e+-]*)")


# --------------------------------------------------------------------------------------------
# Paths (relative to the working directory of the workflow)
# --------------------------------------------------------------------------------------------
def rollouts_dir(noise_scaling: str) -> str:
    return "rollouts" if noise_scaling == FIXED else f"rollouts_{noise_scaling}"


def noise_scaling_of_dir(name: str) -> str:
    """Inverse of rollouts_dir."""
    _, _, suffix = name.partition("_")
    return suffix or FIXED


def train_dir(run: RunKey) -> str:
    return f"results/train/{run.path}"


def train_file(run: RunKey, name: str) -> str:
    return f"{train_dir(run)}/{name}"


def group_dir(group: GroupKey) -> str:
    """A group's folder under results/: ``rollouts[_<scaling>]/omega=../../pe_sim=..``
    (the text of the rollout rules' ``group`` wildcard)."""
    return f"{rollouts_dir(group.noise_scaling)}/{group.path}"


def group_from_dir(text: str) -> GroupKey:
    """Inverse of group_dir."""
    return GroupKey(run_from_path(text), parse_pe(keys_from_path(text)["pe_sim"]),
                    noise_scaling_of_dir(results_root(text)))


def rollout_file(key: RolloutKey) -> str:
    return f"results/{group_dir(key.group)}/a_p={format_key(key.a_p)}/rollout.parquet"


def paths_file(run: RunKey) -> str:
    return f"results/paths/{run.path}/paths.parquet"


def astar_file(key: AStarKey) -> str:
    return f"results/astar/{key.path}/path.parquet"


def study_file(study: str, name: str) -> str:
    return f"results/studies/{study}/{name}.parquet"


# --------------------------------------------------------------------------------------------
# Wildcards -> keys (wildcard values are the path texts)
# --------------------------------------------------------------------------------------------
def _suffix_keys(parts: Iterable[str], where: str) -> tuple[str | None, tuple]:
    """(algorithm, axes) of the key folders after a seed ("barrier_strength=0.7", ...)."""
    algorithm = None
    axes = []
    for part in parts:
        name, sep, value = part.partition("=")
        if not sep:
            raise ValueError(f"{where}: {part!r} is not a key=value folder")
        if name == "algorithm":
            algorithm = value
        elif name in AXES:
            axes.append((name, AXES[name].parse(value)))
        else:
            raise ValueError(f"{where}: {name!r} is not a key of a run (an axis: "
                             f"{sorted(AXES)})")
    return algorithm, tuple(sorted(axes))


def run_from_wildcards(wc: Mapping[str, str]) -> RunKey:
    """The run of a job's wildcards. The ``seed`` wildcard carries the key folders that
    follow the seed in the path: the parameter axes ("0/barrier_strength=0.7") and the
    learner ("0/algorithm=sb3_ppo"), so that the rules' patterns serve every run
    (workflow/rules/common.smk)."""
    seed, *suffix = str(wc["seed"]).split("/")
    algorithm, axes = _suffix_keys(suffix, f"seed wildcard {wc['seed']!r}")
    return RunKey(float(wc["omega"]), parse_pe(wc["pe_train"]), int(seed),
                  wc.get("algorithm") or algorithm or DEFAULT_ALGORITHM, axes)


def astar_from_wildcards(wc: Mapping[str, str]) -> AStarKey:
    """The A* search of the ``astar`` wildcard ("omega=1/barrier_strength=0.7")."""
    first, *suffix = str(wc["astar"]).split("/")
    algorithm, axes = _suffix_keys(suffix, f"astar wildcard {wc['astar']!r}")
    if not first.startswith("omega=") or algorithm is not None:
        raise ValueError(f"astar wildcard {wc['astar']!r}: expected omega=<value>[/axes]")
    return AStarKey(float(first.partition("=")[2]), axes)


def run_from_path(path: str) -> RunKey:
    """The run of a result path below it (train, paths, rollouts, metrics files)."""
    raw = keys_from_path(path)
    return RunKey(float(raw["omega"]), parse_pe(raw["pe_train"]), int(raw["seed"]),
                  raw.get("algorithm", DEFAULT_ALGORITHM), _axes_of(raw))


def rollout_from_path(path: str) -> RolloutKey:
    """The rollout of a file ``results/rollouts[_<scaling>]/.../a_p=<a>/rollout.parquet``."""
    raw = keys_from_path(path)
    group = GroupKey(run_from_path(path), parse_pe(raw["pe_sim"]),
                     noise_scaling_of_dir(results_root(path)))
    return RolloutKey(group, float(raw["a_p"]))


def run_from_metadata(meta: Mapping[str, Any]) -> RunKey:
    """The run of a policy file's metadata (``NumpyPolicy.metadata``): omega (rad),
    pe_train, seed, and the parameter axes where the workflow trained it (its ``keys``)."""
    axes: tuple = ()
    seed_text = str((meta.get("keys") or {}).get("seed", ""))
    if "/" in seed_text:
        axes = _suffix_keys(seed_text.split("/")[1:], f"policy keys {seed_text!r}")[1]
    return RunKey(omega_key(meta["omega"]), parse_pe(meta["pe_train"]),
                  int(meta["seed"]), DEFAULT_ALGORITHM, axes)


def astar_from_path(path: str) -> AStarKey:
    """The A* search of a file below results/astar/."""
    raw = keys_from_path(path)
    return AStarKey(float(raw["omega"]), _axes_of(raw))


def unique(items: Iterable[str]) -> list[str]:
    return sorted(set(items))


def results_root(path: str) -> str:
    """The folder of a result path under results/ (``rollouts_stokes``, ``train``, ...; the
    first folder of a path relative to results/)."""
    parts = str(path).replace("\\", "/").split("/")
    return parts[parts.index("results") + 1] if "results" in parts else parts[0]


def _axes_of(raw: Mapping[str, str]) -> tuple[tuple[str, Any], ...]:
    """The parameter axes among a path's keys (keys_from_path), parsed, sorted by name."""
    return tuple(sorted((n, AXES[n].parse(v)) for n, v in raw.items() if n in AXES))


def keys_from_path(path: str) -> dict[str, str]:
    """The hive keys of a result path: ".../omega=1/pe_train=inf/..." -> {"omega": "1", ...}."""
    out = {}
    for part in str(path).replace("\\", "/").split("/"):
        name, sep, value = part.partition("=")
        if sep and name:
            out[name] = value
    return out


def key_columns(path: str) -> dict[str, Any]:
    """Tidy key columns of a result path (omega in units of pi; Pe and a_p as floats;
    noise_scaling from the results root)."""
    raw = keys_from_path(path)
    out: dict[str, Any] = {}
    root = results_root(path)
    if root.startswith("rollouts"):
        out["noise_scaling"] = noise_scaling_of_dir(root)
    converters = {"omega": float, "pe_train": parse_pe, "seed": int,
                  **{name: axis.parse for name, axis in sorted(AXES.items())},
                  "algorithm": str, "pe_sim": parse_pe, "a_p": float}
    for name, conv in converters.items():  # algorithm and the axes: only where present
        if name in raw:
            out[name] = conv(raw[name])
    return out



# A file's column named like a path key (the training log's ``entropy_weight``, the schedule's
# value at each episode, beside runs whose entropy_weight is a parameter axis) is read as
# SHADOWED_PREFIX + name: the key keeps its name, as in the path.
SHADOWED_PREFIX = "logged_"


def read_with_keys(paths: Iterable[str], columns: list[str] | None = None):
    """Concatenate Parquet result files, the keys of their paths (key_columns) as the
    leading columns; an empty DataFrame for no paths. A file column with the name of a key
    of any of the paths is renamed SHADOWED_PREFIX + name (in every file, so that a column
    means one thing in the concatenation). ``columns``: read only these of each file."""
    import pandas as pd  # here, not at module level: the Snakefile imports this module

    from sabp.io import read_parquet

    keys_of = {p: key_columns(p) for p in paths}
    # a name that is a key of any file is a key in the concatenation: renamed in every file
    key_names = {k for keys in keys_of.values() for k in keys}
    parts = []
    for p, keys in keys_of.items():
        df = read_parquet(p, columns=columns)
        df = df.rename(columns={c: SHADOWED_PREFIX + c for c in df.columns if c in key_names})
        for i, (k, v) in enumerate(keys.items()):
            df.insert(i, k, v)
        parts.append(df)
    if not parts:
        return pd.DataFrame()
    df = pd.concat(parts, ignore_index=True)
    if "algorithm" in df:  # ours' paths have no learner key
        df["algorithm"] = df["algorithm"].fillna(DEFAULT_ALGORITHM)
    return df


# the rollout columns the metrics read (sabp.metrics)
METRIC_COLUMNS = ["T_w", "Y_w", "reached_wall", "reached_target"]


def read_study_rollouts(paths: Iterable[str]):
    """A study's rollout files (one per radius) as one table with their path keys, the
    columns the metrics read only (``algorithm``, the learner, only in a study with learners
    other than ours)."""
    return read_with_keys(list(paths), columns=METRIC_COLUMNS)


def study_group_keys(rollouts) -> tuple[list[str], list[str]]:
    """(group keys, comparison keys) of a study's rollout table (read_study_rollouts): a
    group is one set of trajectories whose radii are compared (run, learner, Pe_sim, noise
    scaling); a comparison is the groups of one training seed, cell of parameter axes and
    learner, across the rungs of omega, Pe_train, Pe_sim and noise scaling, which share their
    bin edges (sabp.metrics.comparison_metrics; docs/metrics.md, "Common bins")."""
    axes = sorted(c for c in rollouts.columns if c in AXES)
    learner = ["algorithm"] if "algorithm" in rollouts.columns else []
    group = ["noise_scaling", "omega", "pe_train", "seed", *axes, *learner, "pe_sim"]
    return group, ["seed", *axes, *learner]


def claim6_rollouts(comparisons: Iterable[Claim6Comparison],
                    available: Iterable[str] | None = None) -> list[tuple[dict[str, Any], Any]]:
    """The rollout tables of each claim-6 comparison (``sabp.noise_optimum.claim6_table``'s
    input): (its keys, every DP rung's and learner's trajectories at every radius, with the
    columns ``controller``, ``pe_design`` (Pe_train for the learners), ``seed`` (NaN for
    the DP) and ``a_p``). ``available``: the files the caller may read (a rule's inputs);
    one outside it raises ValueError."""
    import pandas as pd

    from sabp.io import read_parquet

    allowed = None if available is None else set(available)

    def read(path: str, **cols: Any) -> Any:
        if allowed is not None and path not in allowed:
            raise ValueError(f"{path}: a file of the claim-6 comparison that is not an input")
        return read_parquet(path).assign(**cols)

    out = []
    for comp in comparisons:
        parts = [read(claim6_file(k, a), controller=k.controller, pe_design=k.case.pe,
                      seed=math.nan, a_p=a) for k in comp.rungs for a in comp.radii]
        parts += [read(rollout_file(k), controller="learner", pe_design=k.group.run.pe_train,
                       seed=float(k.group.run.seed), a_p=k.a_p) for k in comp.learners]
        out.append((comp.keys, pd.concat(parts, ignore_index=True)))
    return out


# --------------------------------------------------------------------------------------------
# Scripts
# --------------------------------------------------------------------------------------------
def script_log(path: str, mode: str = "w") -> None:
    """Send a workflow script's stdout and stderr to its rule's log file; a ``CorruptFile``
    (an unreadable input) ends the script with its one-line message instead of a traceback."""
    import sys

    from sabp.io import CorruptFile

    sys.stdout = sys.stderr = open(path, mode, buffering=1)  # noqa: SIM115

    def hook(exc_type, exc, tb) -> None:
        if issubclass(exc_type, CorruptFile):
            print(f"sabp: error: {exc}", file=sys.stderr)
        else:
            sys.__excepthook__(exc_type, exc, tb)

    sys.excepthook = hook
