"""Result tables read with the keys of their paths as columns (hive-style folders)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from sabp.params import (
    DEFAULT_ALGORITHM,
)
from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.expand import claim6_file
from sabp.workflow_grid.keys import Claim6Comparison
from sabp.workflow_grid.paths import key_columns, rollout_file

__all__ = [
    "METRIC_COLUMNS",
    "SHADOWED_PREFIX",
    "claim6_rollouts",
    "read_study_rollouts",
    "read_with_keys",
    "study_group_keys",
]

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


