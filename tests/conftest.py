import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from sabp.params import PhysicsParams
from sabp.policy import WEIGHT_NAMES, NumpyPolicy


def constant_policy(physics: PhysicsParams, action: int = 0, hidden: int = 4) -> NumpyPolicy:
    """A torch-free policy that always prefers one action (greedy) -- for physics tests."""
    n_act = physics.action_angles().shape[0]
    shapes = {"body.0.weight": (hidden, 3), "body.0.bias": (hidden,),
              "body.2.weight": (hidden, hidden), "body.2.bias": (hidden,),
              "policy_head.weight": (n_act, hidden), "policy_head.bias": (n_act,),
              "value_head.weight": (1, hidden), "value_head.bias": (1,)}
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
