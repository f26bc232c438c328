"""The simulation stage: a trained policy steering n particles of one radius and noise level.

Trajectories start at S and end when they cross the wall x = wall_x (the crossing point is
interpolated inside the substep), leave the box, or reach T_max. Actions are sampled from the
policy (the paper's error bars at Pe_sim = inf need that) unless ``greedy``. Torch-free.

``write_rollouts`` is the work of one rollout job of the workflow: every radius of one
(training run, Pe_sim) in one process, one file per radius, each seeded from its own keys.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from sabp.io import is_current, write_parquet
from sabp.params import PhysicsParams, omega_rad
from sabp.physics import OUTCOME_NAMES, WALL, Integrator
from sabp.policy import NumpyPolicy, state_features
from sabp.seeding import rng_for
from sabp.swarm import Swarm

ROLLOUT_COLUMNS = ("traj", "T_w", "Y_w", "reached_wall", "reached_target", "outcome", "T_end")
PATH_COLUMNS = ("traj", "t", "x", "y", "theta")


def simulate(policy: NumpyPolicy, physics: PhysicsParams, omega: float, a_p: float,
             pe_sim: float, n: int, rng: np.random.Generator, greedy: bool = False,
             n_paths: int = 0) -> tuple[pd.DataFrame, pd.DataFrame | None]:
    """Simulate n trajectories; returns the rollout table and (if n_paths) the first paths.

    ``physics`` is the environment of the simulation (it may differ from the training one
    only in settings such as ``noise_scaling``); the policy sees the same state features as
    in training.
    """
    if n < 1:
        raise ValueError(f"n (trajectories) must be >= 1, got {n!r}")
    swarm = Swarm(Integrator(physics, omega, a_p, pe_sim, stop_at_wall=True, stop_at_target=False),
                  n)
    n_paths = min(int(n_paths), n)
    path_rows: list[np.ndarray] = []
    while not swarm.done:
        theta = policy.angles[decide(policy, swarm, physics, omega, rng, greedy)]
        if n_paths:
            tracked = swarm.ids < n_paths  # ids are sorted: the tracked ones come first
            k = int(tracked.sum())
            if k:
                path_rows.append(np.column_stack([swarm.ids[:k], np.full(k, swarm.t),
                                                  swarm.x[:k], swarm.y[:k], theta[:k]]))
        swarm.step(theta, rng)

    reached_wall = swarm.outcome == WALL
    table = pd.DataFrame({
        "traj": np.arange(n, dtype=np.int64),
        "T_w": np.where(reached_wall, swarm.end_time, np.nan),
        "Y_w": np.where(reached_wall, swarm.end_y, np.nan),
        "reached_wall": reached_wall,
        "reached_target": swarm.touched_target.copy(),
        "outcome": pd.Series([OUTCOME_NAMES[int(c)] for c in swarm.outcome], dtype="string"),
        "T_end": swarm.end_time.copy(),
    })
    paths = None
    if n_paths:
        ends = np.column_stack([np.arange(n_paths), swarm.end_time[:n_paths],
                                swarm.end_x[:n_paths], swarm.end_y[:n_paths],
                                np.full(n_paths, np.nan)])
        arr = np.concatenate(path_rows + [ends]) if path_rows else ends
        arr = arr[np.lexsort((arr[:, 1], arr[:, 0]))]
        paths = pd.DataFrame(arr, columns=list(PATH_COLUMNS)).astype({"traj": "int64"})
    return table, paths


def decide(policy: Any, swarm: Swarm, physics: PhysicsParams, omega: float,
           rng: np.random.Generator, greedy: bool = False) -> np.ndarray:
    """The action indices of the swarm's running particles: a policy of the exact state (one
    with ``features``, sabp.noise_optimum) gets (x, y, t, psi), a network policy its state
    features; actions are sampled with uniforms drawn from ``rng`` unless ``greedy``."""
    if hasattr(policy, "features"):
        feats = policy.features(swarm.x, swarm.y, swarm.t, swarm.psi)
    else:
        feats = state_features(swarm.x, swarm.y, swarm.t, physics, policy.state_input,
                               omega, dtype=policy.w[0].dtype)
    return policy.act(feats, None if greedy else rng.random(swarm.n_running))


def rollout_metadata(keys: Mapping[str, Any], settings: Mapping[str, Any],
                     physics: PhysicsParams, code_version: Any,
                     policy_file: str) -> dict[str, Any]:
    """The provenance of one rollout file (``sabp.io.write_parquet`` adds the version)."""
    return {"stage": "rollout", "keys": dict(keys), "rollout": dict(settings),
            "physics": physics.to_dict(), "code_version": code_version,
            "policy": str(policy_file)}


def write_rollouts(policy_file: str, targets: Sequence[tuple[str, Mapping[str, Any]]],
                   physics: PhysicsParams, settings: Mapping[str, Any], code_version: Any,
                   reuse: bool = True,
                   log: Callable[[str], None] = print) -> dict[str, str]:
    """Simulate ``settings["trajectories"]`` trajectories of the policy in ``policy_file``
    for every ``(path, keys)`` of ``targets`` and write them, one Parquet file per path.

    ``keys`` are a file's keys (``omega`` in units of pi, ``pe_train``, ``seed``,
    ``pe_sim``, ``a_p``, ``noise_scaling``); its generator is ``rng_for("rollout",
    settings["root_seed"], **keys)``, so a file does not depend on the other targets of the
    call. With ``reuse``, a file that already holds exactly this result
    (``sabp.io.is_current``: the same provenance, not older than the policy) is kept as it
    is. Returns ``{path: "simulated" | "kept"}``.
    """
    policy: NumpyPolicy | None = None
    done: dict[str, str] = {}
    for path, keys in targets:
        meta = rollout_metadata(keys, settings, physics, code_version, policy_file)
        if reuse and is_current(path, meta, inputs=[policy_file]):
            done[path] = "kept"
            log(f"{path}: kept (up to date)")
            continue
        if policy is None:
            policy = NumpyPolicy.load(policy_file)
        rng = rng_for("rollout", settings["root_seed"], **keys)
        table, _ = simulate(policy, physics, omega_rad(keys["omega"]),
                            float(keys["a_p"]), float(keys["pe_sim"]),
                            int(settings["trajectories"]), rng)
        write_parquet(table, path, meta)
        done[path] = "simulated"
        log(f"{path}: {len(table)} trajectories, {table['reached_wall'].mean():.3f} reached "
            "the wall")
    return done


def reuse_enabled() -> bool:
    """Whether a rollout job keeps its up-to-date files (``SABP_ROLLOUT_REUSE=0``: no)."""
    return os.environ.get("SABP_ROLLOUT_REUSE", "1") != "0"
