"""The simulation stage: a trained policy steering n particles of one radius and noise level.

Trajectories start at S and end when they cross the wall x = wall_x (the crossing point is
interpolated inside the substep), leave the box, or reach T_max. Actions are sampled from the
policy (the paper's error bars at Pe_sim = inf need that) unless ``greedy``. Torch-free.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sabp.env import Swarm
from sabp.params import PhysicsParams
from sabp.physics import OUTCOME_NAMES, WALL, Integrator
from sabp.policy import NumpyPolicy, state_features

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
        feats = state_features(swarm.x, swarm.y, swarm.t, physics, policy.state_input, omega,
                               dtype=policy.w[0].dtype)
        a = policy.act(feats, None if greedy else rng.random(swarm.n_running))
        theta = policy.angles[a]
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
