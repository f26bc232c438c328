"""sabp.torch_file: torch.save's format written without torch, read back by torch."""

import io
import subprocess
import sys

import numpy as np
import pytest
import torch

from sabp.torch_file import state_file_bytes

STATE = {"body.0.weight": np.arange(12, dtype=np.float32).reshape(4, 3) / 7,
         "body.0.bias": np.array([1.5, -2.0, 0.0, 3e-8], np.float32),
         "value_head.weight": np.ones((1, 4), np.float32),
         "counts": np.array([1, -2, 3], np.int64)}
META = {"stage": "train", "keys": {"omega": "1", "seed": "0"}, "code_version": 3,
        "physics": {"v0": 25.0, "start": (-25.0, 0.0)}, "none": None}


@pytest.mark.parametrize("weights_only", [False, True])
def test_torch_loads_the_state_and_metadata(weights_only):
    data = torch.load(io.BytesIO(state_file_bytes(STATE, META)), weights_only=weights_only)
    assert set(data) == {"state_dict", "metadata"}
    assert data["metadata"] == META
    assert list(data["state_dict"]) == list(STATE)
    for name, array in STATE.items():
        tensor = data["state_dict"][name]
        assert tensor.dtype == torch.from_numpy(array).dtype, name
        np.testing.assert_array_equal(tensor.numpy(), array, err_msg=name)


def test_the_same_arrays_give_the_same_bytes_and_torch_memory_maps_them(tmp_path):
    payload = state_file_bytes(STATE, META)
    assert state_file_bytes({k: v.copy() for k, v in STATE.items()}, META) == payload
    path = tmp_path / "policy.pt"
    path.write_bytes(payload)
    mapped = torch.load(path, mmap=True, weights_only=True)["state_dict"]["body.0.weight"]
    np.testing.assert_array_equal(mapped.numpy(), STATE["body.0.weight"])


def test_a_strided_array_is_stored_as_its_values():
    strided = np.arange(20, dtype=np.float32).reshape(4, 5)[:, ::2]
    tensor = torch.load(io.BytesIO(state_file_bytes({"w": strided}, {})))["state_dict"]["w"]
    np.testing.assert_array_equal(tensor.numpy(), strided)


def test_an_unsupported_dtype_names_the_tensor():
    with pytest.raises(TypeError, match="flags: dtype bool"):
        state_file_bytes({"flags": np.zeros(3, bool)}, {})


def test_our_training_never_imports_torch(tmp_path):
    # the point of the module: a training job of our learner (initialisation, checkpoints,
    # policy.pt) runs without torch
    code = ("import math, sys\n"
            "from sabp.params import PhysicsParams, TrainingParams\n"
            "from sabp.training import train\n"
            f"train(PhysicsParams(), TrainingParams(episodes=6, checkpoint_every=3), math.pi,"
            f" 1e3, 0, {str(tmp_path)!r})\n"
            "print('torch' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().splitlines()[-1] == "False"
    assert (tmp_path / "policy.pt").is_file()
    assert len(list((tmp_path / "checkpoints").iterdir())) == 2
