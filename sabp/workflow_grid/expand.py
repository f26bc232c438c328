"""Expanding the studies of a config into keys: pure, so that a key two studies share is one job.

A *study* is a grid (lists ``omega``, ``pe_train``, ``pe_sim``, ``a_p``, ``seeds``; optional
``noise_scaling`` and a ``dense`` sub-grid that overrides ``pe_train`` and/or ``a_p`` and
shares the rest). omega is in units of pi everywhere here (as in the config and the paths);
Pe values are floats (``math.inf`` for no noise)."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Mapping
from itertools import product
from typing import Any

from sabp.figures import Figure
from sabp.learners import split_training
from sabp.params import (
    DEFAULT_ALGORITHM,
    DEFAULT_NOISE_READING,
    TrainingParams,
    format_key,
    parse_pe,
)
from sabp.workflow_grid.axes import AXES, BARRIER_STRENGTH, KEY_FOLDER
from sabp.workflow_grid.keys import (
    CLAIM6_CONTROLLERS,
    FIXED,
    AStarKey,
    Claim6Comparison,
    Claim6Key,
    GroupKey,
    NoiseOptimumKey,
    RolloutKey,
    RunKey,
)
from sabp.workflow_grid.paths import astar_from_wildcards
from sabp.workflow_grid.values import ConfigError, canon

__all__ = [
    "CELL_OPTIONS",
    "CELL_SEEDS",
    "CELL_TRAJECTORIES",
    "CLAIM_STUDIES",
    "DEFAULT_NOISE_SCALING",
    "GROUP_DIR_REGEX",
    "NOISE_OPTIMUM_STUDY",
    "NOISE_OPTIMUM_WORKFLOW_KEYS",
    "STOKES_CLAIM_STUDIES",
    "STUDIES",
    "cell_seeds",
    "cell_trajectories",
    "claim6_comparisons",
    "claim6_file",
    "claim6_from_wildcards",
    "dense_grids",
    "drawn_figures",
    "effective_noise_scaling",
    "group_trajectories",
    "groups_by_radii",
    "noise_optimum_dir",
    "noise_optimum_from_wildcards",
    "noise_optimum_keys",
    "noise_optimum_learners",
    "noise_optimum_runs",
    "noise_optimum_solver_settings",
    "radii_by_group",
    "radii_of_group",
    "rollout_keys",
    "rollout_rule_name",
    "run_keys",
    "study_axes",
    "study_grids",
    "study_rollout_counts",
    "study_rollouts",
]

STUDIES = ("trajectories", "sorting", "noisy_training", "static", "omega_scan",
           "stokes_sorting", "stokes_noisy_training", "learners")
DEFAULT_NOISE_SCALING = {"stokes_sorting": "stokes", "stokes_noisy_training": "stokes"}
# the studies whose tables the claims read (the union of sabp.claims.CLAIMS' studies; kept
# here so that the Snakefile need not import pandas; a test checks the two agree)
CLAIM_STUDIES = ("sorting", "noisy_training", "static")
# studies whose tables are a claim study's under the Stokes friction law (D_R ~ a_p^-3 in the
# rollouts): the readings decide that study's claims on them too (sabp.readings.reading_rows)
STOKES_CLAIM_STUDIES = {"stokes_sorting": "sorting", "stokes_noisy_training": "noisy_training"}

NOISE_OPTIMUM_STUDY = "noisy_training"  # the study whose runs it serves


def noise_optimum_runs(config: Mapping[str, Any]) -> list[RunKey]:
    """The runs of the ``noisy_training`` study that the noise optima and claim 6's ladder
    serve: the config's learner and physics but for the noise reading (the study's other
    cells, a barrier strength or a learner of their own, would need a DP solve each or are
    not the ladder's learner; docs/noise_optimum.md)."""
    return [run for run in run_keys(config, NOISE_OPTIMUM_STUDY)
            if all(name == "noise_reading" for name, _ in run.axes)]


# the keys of the config's noise_optimum section that are the workflow's (the Pe labels to
# solve, the simulation stage's count, the claim-6 comparisons); the rest are the solver's
# settings (sabp.noise_optimum.NoiseOptimumSettings)
NOISE_OPTIMUM_WORKFLOW_KEYS = ("pe", "trajectories", "claim6")


def noise_optimum_solver_settings(config: Mapping[str, Any]) -> dict[str, Any]:
    """The solver's settings of a config's ``noise_optimum`` section: the section without
    ``NOISE_OPTIMUM_WORKFLOW_KEYS`` (empty without the section)."""
    return {k: v for k, v in (config.get("noise_optimum") or {}).items()
            if k not in NOISE_OPTIMUM_WORKFLOW_KEYS}


def noise_optimum_keys(config: Mapping[str, Any]) -> list[NoiseOptimumKey]:
    """The noise optima of a config: one per (A* search, noise reading) of the
    ``noisy_training`` study's runs and Pe of ``noise_optimum.pe``; none without the key."""
    section = config.get("noise_optimum")
    studies = config.get("studies") or {}
    if not section or NOISE_OPTIMUM_STUDY not in studies:
        return []
    default_reading = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    pes = [canon(parse_pe(p, "noise_optimum.pe")) for p in section.get("pe") or []]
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
    default_reading = (config.get("physics") or {}).get("noise_reading", DEFAULT_NOISE_READING)
    a_p = canon(TrainingParams.from_dict(split_training(config.get("training"))[1]).a_p)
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
    pe_sim = canon(parse_pe(section.get("pe_sim", 100), f"{where}.pe_sim"))
    radii = tuple(sorted({canon(a) for a in spec["a_p"]}))
    qmdp = [canon(parse_pe(p, f"{where}.pe_design")) for p in section.get("pe_design") or []]
    psi = [canon(parse_pe(p, f"{where}.observe_psi"))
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


def effective_noise_scaling(noise_scaling: str, pe_sim: float) -> str:
    """Without noise the scaling of the noise changes nothing: such jobs are the fixed ones."""
    return FIXED if math.isinf(pe_sim) else noise_scaling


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
        "omega": [canon(w) for w in spec["omega"]],
        "pe_train": [canon(parse_pe(p, f"studies.{study}.pe_train")) for p in spec["pe_train"]],
        "pe_sim": [canon(parse_pe(p, f"studies.{study}.pe_sim")) for p in spec["pe_sim"]],
        "a_p": [canon(a) for a in spec["a_p"]],
        "seeds": [int(s) for s in spec["seeds"]],
        "noise_scaling": spec.get("noise_scaling", DEFAULT_NOISE_SCALING.get(study, FIXED)),
    }
    base["axes"] = study_axes(study, spec)
    grids = [base]
    for i, dense in enumerate(dense_grids(study, spec)):
        where = f"studies.{study}.dense" + (f"[{i}]" if isinstance(spec["dense"], list) else "")
        sub = dict(base)
        if "pe_train" in dense:
            sub["pe_train"] = [canon(parse_pe(p, f"{where}.pe_train"))
                               for p in dense["pe_train"]]
        if "a_p" in dense:
            sub["a_p"] = [canon(a) for a in dense["a_p"]]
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
    radii = sorted({canon(a) for a in radii})

    def text(a: float) -> str:
        return format_key(a).replace(".", "p").replace("-", "m").replace("+", "")

    if len(radii) == 1:
        return f"rollout_radius_{text(radii[0])}"
    steps = {canon(b - a) for a, b in zip(radii, radii[1:], strict=False)}
    if len(steps) == 1:
        return f"rollout_radii_{text(radii[0])}_to_{text(radii[-1])}_by_{text(steps.pop())}"
    digest = hashlib.sha256(",".join(format_key(a) for a in radii).encode()).hexdigest()[:4]
    return f"rollout_{len(radii)}_radii_{text(radii[0])}_to_{text(radii[-1])}_{digest}"


# the text of a group's folder (``group_dir``) as a regular expression of its structure, not
# of the config's groups: a file's rule is then found without scanning every group (the
# rollout rules tell their groups apart by their radii; rollout.smk)
GROUP_DIR_REGEX = (r"rollouts(_[a-z]+)?/omega=[0-9][0-9.e+-]*/pe_train=(inf|[0-9][0-9.e+-]*)"
                   rf"/seed=[0-9]+({KEY_FOLDER})*/pe_sim=(inf|[0-9][0-9.e+-]*)")


def drawn_figures(registry: Mapping[str, Figure], config: Mapping[str, Any]) -> list[Figure]:
    """The figures of ``registry`` (``sabp.figures.load_registry``) that a config draws, in
    the registry's order: those whose studies it has, the optimality figure where it has
    noise-free trainings, and the figures of axis cells, noise optima and claim 6 where it
    has them (plots.smk builds a rule for each)."""
    studies = config.get("studies") or {}
    runs = run_keys(config)
    facts = {
        "needs_noise_free_runs": any(math.isinf(r.pe_train) for r in runs),
        "needs_cells": any(r.axes for s in CLAIM_STUDIES if s in studies
                           for r in run_keys(config, s)),
        "needs_noise_optimum": bool(noise_optimum_keys(config)),
    }
    drawn = [f for f in registry.values() if all(s in studies for s in f.studies)
             and all(facts[need] or not getattr(f, need) for need in facts)]
    # claim 6's comparisons expand a study's rollouts: only where a figure needs them
    if any(f.needs_claim6 for f in drawn) and not claim6_comparisons(config):
        drawn = [f for f in drawn if not f.needs_claim6]
    return drawn
