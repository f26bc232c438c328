"""The actor-critic network and its torch-free twin.

``ActorCritic`` (torch) is trained; ``NumpyPolicy`` evaluates the same weights with numpy only,
so the simulation stage never imports torch (``import torch`` alone costs about a second and
rollout jobs are many and short). During training the episode is also run with
``NumpyPolicy`` on views of the live torch parameters (no autograd, no framework overhead per
step); the gradient comes from one batched forward and backward over the episode's states.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from sabp.io import atomic_write
from sabp.params import PhysicsParams

WEIGHT_NAMES = ("body.0.weight", "body.0.bias", "body.2.weight", "body.2.bias",
                "policy_head.weight", "policy_head.bias", "value_head.weight", "value_head.bias")


def n_features(state_input: str) -> int:
    return 3 if state_input == "xyt" else 2


def state_features(x: np.ndarray, y: np.ndarray, t: float, physics: PhysicsParams,
                   state_input: str, dtype=np.float32) -> np.ndarray:
    """Network input: position over the box half-width and, for "xyt", time mapped to [-1, 1].

    The time input carries the barrier's phase (docs/physics.md, decision 6).
    """
    n = x.shape[0]
    out = np.empty((n, n_features(state_input)), dtype=dtype)
    out[:, 0] = x / physics.box_half_width
    out[:, 1] = y / physics.box_half_width
    if state_input == "xyt":
        out[:, 2] = 2.0 * t / physics.t_max - 1.0
    return out


class PolicyFileError(ValueError):
    """A policy file that cannot be read (the message names it and what is wrong)."""


class NumpyPolicy:
    """Softmax policy and value of the two-hidden-layer tanh network, in numpy."""

    def __init__(self, weights: dict[str, np.ndarray], angles: np.ndarray, state_input: str,
                 physics: PhysicsParams, metadata: dict[str, Any] | None = None):
        self.w = [weights[k] for k in WEIGHT_NAMES]
        self.angles = np.asarray(angles, dtype=float)
        self.state_input = state_input
        self.physics = physics
        self.metadata = dict(metadata or {})

    # --- evaluation ---------------------------------------------------------------------
    def _hidden(self, states: np.ndarray) -> np.ndarray:
        w1, b1, w2, b2 = self.w[:4]
        h = np.tanh(states @ w1.T + b1)
        return np.tanh(h @ w2.T + b2)

    def logits(self, states: np.ndarray) -> np.ndarray:
        return self._hidden(states) @ self.w[4].T + self.w[5]

    def probabilities(self, states: np.ndarray) -> np.ndarray:
        logits = self.logits(states)
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        return p

    def value(self, states: np.ndarray) -> np.ndarray:
        h = self._hidden(states)
        return (h @ self.w[6].T + self.w[7])[:, 0]

    def act(self, states: np.ndarray, uniforms: np.ndarray | None) -> np.ndarray:
        """Action indices: sampled by inverse CDF from ``uniforms``, or greedy when None."""
        logits = self.logits(states)
        if uniforms is None:
            return logits.argmax(axis=1)
        out = np.empty(logits.shape[0], dtype=np.int64)
        _sample_categorical(logits, uniforms, out)
        return out

    # --- files --------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        arrays = {k: np.asarray(v) for k, v in zip(WEIGHT_NAMES, self.w, strict=True)}
        meta = {**self.metadata, "state_input": self.state_input,
                "physics": self.physics.to_dict()}
        arrays["angles"] = self.angles
        arrays["metadata_json"] = np.frombuffer(json.dumps(meta, sort_keys=True).encode(),
                                                dtype=np.uint8)

        def _write(tmp: str) -> None:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)

        return atomic_write(path, _write)

    @classmethod
    def load(cls, path: str | os.PathLike) -> NumpyPolicy:
        """Read a ``policy.npz``; raises ``PolicyFileError`` (one line, naming the file and
        what is wrong) for a missing, truncated or foreign file."""
        try:
            with np.load(path) as data:
                meta = json.loads(bytes(data["metadata_json"]).decode())
                weights = {k: data[k].copy() for k in WEIGHT_NAMES}
                angles = data["angles"].copy()
        except FileNotFoundError:
            raise PolicyFileError(f"{path}: no such file") from None
        except IsADirectoryError:
            raise PolicyFileError(f"{path}: is a directory, not a policy.npz file") from None
        except KeyError as err:
            raise PolicyFileError(f"{path}: not a sabp policy.npz (no entry {err})") from None
        except (OSError, ValueError, EOFError, zipfile.BadZipFile,
                pickle.UnpicklingError) as err:
            raise PolicyFileError(f"{path}: not a readable policy.npz (truncated, or another "
                                  f"kind of file; {type(err).__name__})") from None
        physics = PhysicsParams.from_dict(meta.pop("physics"))
        return cls(weights, angles, meta.pop("state_input"), physics, meta)


@nb.njit(cache=True, nogil=True)
def _sample_categorical(logits, uniforms, out):
    """Inverse-CDF draw from softmax(logits) per row: the first j with cdf_j >= u."""
    n, k = logits.shape
    weights = np.empty(k)
    for i in range(n):
        top = logits[i, 0]
        for j in range(1, k):
            top = max(top, logits[i, j])
        total = 0.0
        for j in range(k):
            weights[j] = math.exp(logits[i, j] - top)
            total += weights[j]
        threshold = uniforms[i] * total
        acc = 0.0
        out[i] = k - 1
        for j in range(k):
            acc += weights[j]
            if acc >= threshold:
                out[i] = j
                break


def build_network(n_in: int, hidden: tuple[int, int], n_actions: int):
    """The torch actor-critic: shared tanh body, softmax-logit head and value head."""
    import torch
    from torch import nn

    class ActorCritic(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.body = nn.Sequential(nn.Linear(n_in, hidden[0]), nn.Tanh(),
                                      nn.Linear(hidden[0], hidden[1]), nn.Tanh())
            self.policy_head = nn.Linear(hidden[1], n_actions)
            self.value_head = nn.Linear(hidden[1], 1)

        def forward(self, states: torch.Tensor):
            h = self.body(states)
            return self.policy_head(h), self.value_head(h)[:, 0]

    return ActorCritic()


def numpy_views(net) -> dict[str, np.ndarray]:
    """numpy arrays sharing memory with the network's parameters (they follow each update)."""
    state = dict(net.named_parameters())
    return {k: state[k].detach().numpy() for k in WEIGHT_NAMES}
