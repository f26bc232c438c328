import copy
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

import sabp.config as sabp_config
from sabp.params import PhysicsParams
from sabp.policy import WEIGHT_NAMES, NumpyPolicy, n_features, weight_shapes


def constant_policy(physics: PhysicsParams, action: int = 0, hidden: int = 4) -> NumpyPolicy:
    """A torch-free policy that always prefers one action (greedy) -- for physics tests."""
    n_act = physics.action_angles().shape[0]
    shapes = weight_shapes(n_features("xyt"), (hidden, hidden), n_act)
    w = {k: np.zeros(shapes[k]) for k in WEIGHT_NAMES}
    w["policy_head.bias"][action] = 50.0
    return NumpyPolicy(w, physics.action_angles(), "xyt", physics, {"omega": math.pi})


@pytest.fixture
def physics() -> PhysicsParams:
    return PhysicsParams()


REPO = Path(__file__).resolve().parents[1]
WORKFLOW = ["Snakefile", "workflow", "config", "profiles"]  # what a workflow run needs


def copy_workflow(dst: Path) -> Path:
    """A copy of the workflow (not the package: that is installed) to run in isolation."""
    dst.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dst / name)
    return dst


def _rollouts(rng, n, t_mean, y_std, target, wall=1.0):
    """A rollout table of the simulation stage's columns (sabp.rollout.ROLLOUT_COLUMNS)."""
    import pandas as pd

    reached = rng.random(n) < wall
    return pd.DataFrame({
        "traj": np.arange(n), "T_w": np.where(reached, rng.normal(t_mean, 0.05, n), np.nan),
        "Y_w": np.where(reached, rng.normal(0.0, y_std, n), np.nan), "reached_wall": reached,
        "reached_target": rng.random(n) < target,
        "outcome": pd.Series(np.where(reached, "wall", "time"), dtype="string"),
        "T_end": rng.normal(t_mean, 0.05, n)})


def noise_optimum_table(readings=("rescaled", "paper"), pes=(1e4, 1e3, 100.0),
                        pe_trains=(math.inf, 100.0), seeds=(0, 1), n=200):
    """results/tables/noise_optimum.csv as its rule makes it: rollout_summary of synthetic
    rollouts; with the (case keys, predictions, table) and (case keys, learner keys, table)
    it was made from."""
    import pandas as pd

    from sabp.noise_optimum import rollout_summary

    rng = np.random.default_rng(1)
    optima, learners = [], []
    for reading in readings:
        for pe in pes:
            keys = {"noise_reading": reading, "omega": 1.0, "pe": pe}  # sorted, as read back
            spread = 10.0 / math.sqrt(pe)
            table = pd.concat([_rollouts(rng, n, 1.76, spread / 5, 1.0).assign(controller=c)
                               for c in ("observe_psi", "qmdp")]
                              + [_rollouts(rng, n, 1.78, spread * 2, 0.3, wall=0.9)
                                 .assign(controller="astar_replay")], ignore_index=True)
            predictions = {"observe_psi_value": 90.0, "observe_psi_success": 1.0,
                           "observe_psi_time": 1.74, "qmdp_value": 89.0,
                           "qmdp_success": 0.99, "qmdp_time": 1.75}
            optima.append((keys, predictions, table))
            for pt in pe_trains:
                for seed in seeds:
                    learners.append((keys, {"algorithm": "a2c", "pe_train": pt, "seed": seed},
                                     _rollouts(rng, n, 1.9 + seed * 0.01, spread, 0.8)))
    return rollout_summary(optima, learners), optima, learners


def _overlay(base: dict, extra: dict) -> dict:
    """Snakemake's --configfile overlay: nested mappings updated key by key."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _overlay(out[key], value)
        else:
            out[key] = value
    return out


def effective_config(name: str) -> dict:
    """A shipped config as the Snakefile sees it: a file without `studies` overlays
    config/config.yaml, one with `studies` is a whole config."""
    cfg = yaml.safe_load((REPO / "config" / name).read_text())
    if "studies" not in cfg:
        cfg = _overlay(yaml.safe_load((REPO / "config" / "config.yaml").read_text()), cfg)
    return sabp_config.apply_seeds(sabp_config.coerce_numbers(cfg))
