"""Paths of the workflow's outputs (relative to its working directory) and the keys read back
from wildcards, paths and file metadata. Path text goes through ``sabp.params.format_key``;
the layout is documented in docs/workflow.md."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from sabp.params import (
    DEFAULT_ALGORITHM,
    format_key,
    omega_key,
    parse_pe,
)
from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.keys import FIXED, AStarKey, GroupKey, RolloutKey, RunKey

__all__ = [
    "astar_file",
    "astar_from_path",
    "astar_from_wildcards",
    "group_dir",
    "group_from_dir",
    "key_columns",
    "keys_from_path",
    "noise_scaling_of_dir",
    "paths_file",
    "results_root",
    "rollout_file",
    "rollout_from_path",
    "rollouts_dir",
    "run_from_metadata",
    "run_from_path",
    "run_from_wildcards",
    "study_file",
    "train_dir",
    "train_file",
    "unique",
]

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



