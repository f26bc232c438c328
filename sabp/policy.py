"""The actor-critic network: torch's definition and the compiled forward pass everyone runs.

The architecture is torch's actor-critic of nn.Linear layers (its torch definition is the
tests' reference, ``tests/torch_reference.py``; training initialises it without torch,
``sabp.training.torch_linear_init``, to torch's bits). The numba kernels here are the
forward pass that runs, one function of two rows (``_network_pair``: two tanh layers
``_layer`` over transposed float32 weights, then the output layer) in ``forward_rows`` (the
training episode, which keeps the activations for the update, ``sabp.training``) and
``_act_rows`` (``NumpyPolicy.act``, the torch-free policy of the simulation stage: ``import
torch`` alone costs about a second; it keeps no activations and evaluates a low-rank policy
layer in factored form). Files and the training parameters keep torch's names and layout;
``pack_network`` lays them out for the kernels.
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

from sabp.fastmath import NETWORK_FLAGS, exp_neg_f32, tanh
from sabp.io import write_npz
from sabp.params import STATE_INPUTS, PhysicsParams

WEIGHT_NAMES = ("body.0.weight", "body.0.bias", "body.2.weight", "body.2.bias",
                "policy_head.weight", "policy_head.bias", "value_head.weight", "value_head.bias")




ALIGN = 64  # bytes: a cache line, so that a row of 64 float32 is whole lines


def aligned_empty(shape: int | tuple[int, ...], dtype=np.float32) -> np.ndarray:
    """``np.empty`` whose first element is on an ALIGN-byte boundary. numpy's own arrays are
    16-byte aligned: the kernels' 8-lane float32 loads of a row then straddle cache lines,
    which costs the backward pass's row-streaming loops a third of their time."""
    dtype = np.dtype(dtype)
    n = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(n + ALIGN, np.uint8)
    start = -raw.ctypes.data % ALIGN
    return raw[start:start + n].view(dtype).reshape(shape)


def n_features(state_input: str) -> int:
    return {"xyt": 3, "xy": 2, "xyt_phase": 5, "xy_phase": 4, "xy_phase_goal": 6}[state_input]


@nb.njit(inline="always")
def features_row(x, y, t, mode, inv_box, t_max, omega, goal_x, goal_y, out):
    """One state's network input (mode = index in STATE_INPUTS: xyt, xy, xyt_phase, xy_phase,
    xy_phase_goal)."""
    out[0] = x * inv_box
    out[1] = y * inv_box
    if mode == 0 or mode == 2:
        out[2] = 2.0 * t / t_max - 1.0
    if mode == 2:
        out[3] = np.cos(omega * t)
        out[4] = np.sin(omega * t)
    if mode == 3 or mode == 4:
        out[2] = np.cos(omega * t)
        out[3] = np.sin(omega * t)
    if mode == 4:
        # the unit vector from the particle to G (G itself is inside the terminal disc)
        gx = goal_x - x
        gy = goal_y - y
        d = math.hypot(gx, gy)
        out[4] = gx / d if d > 0 else 0.0
        out[5] = gy / d if d > 0 else 0.0


@nb.njit(cache=True, nogil=True)
def features_rows(x, y, t, mode, inv_box, t_max, omega, goal_x, goal_y, out):
    for i in range(x.shape[0]):
        features_row(x[i], y[i], t, mode, inv_box, t_max, omega, goal_x, goal_y, out[i])


def state_features(x: np.ndarray, y: np.ndarray, t: float, physics: PhysicsParams,
                   state_input: str, omega: float, dtype=np.float32) -> np.ndarray:
    """Network input: position over the box half-width; for "xyt", time mapped to [-1, 1];
    "xyt_phase" adds the barrier's phase (cos wt, sin wt); "xy_phase" is position and phase
    without the clock; "xy_phase_goal" adds the unit vector towards G (docs/physics.md,
    decision 6).
    """
    out = np.empty((x.shape[0], n_features(state_input)), dtype=dtype)
    features_rows(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float),
              float(t), STATE_INPUTS.index(state_input), 1.0 / physics.box_half_width,
              physics.t_max, float(omega), physics.goal[0], physics.goal[1], out)
    return out


class PolicyFileError(ValueError):
    """A policy file that cannot be read (the message names it and what is wrong)."""


class NumpyPolicy:
    """Softmax policy and value of the two-hidden-layer tanh network, torch-free (numba)."""

    def __init__(self, weights: dict[str, np.ndarray], angles: np.ndarray, state_input: str,
                 physics: PhysicsParams, metadata: dict[str, Any] | None = None):
        self.w = [weights[k] for k in WEIGHT_NAMES]
        self.angles = np.asarray(angles, dtype=float)
        self.state_input = state_input
        self.physics = physics
        self.metadata = dict(metadata or {})
        self._packed: tuple[np.ndarray, ...] | None = None  # act's weights (_act_weights)
        self._packed_of: list[np.ndarray] | None = None  # the weights they are of

    # --- evaluation ---------------------------------------------------------------------
    def forward(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                   np.ndarray]:
        """(h1, h2, logits, value) of every row of ``states`` (the kernel training uses)."""
        states = np.ascontiguousarray(states, dtype=self.w[0].dtype)
        n, hidden = states.shape[0], (self.w[0].shape[0], self.w[2].shape[0])
        dtype = self.w[0].dtype
        h1 = np.empty((n, hidden[0]), dtype)
        h2 = np.empty((n, hidden[1]), dtype)
        logits = np.empty((n, self.w[4].shape[0]), dtype)
        values = np.empty(n, dtype)
        forward_rows(states, *pack_network(*self.w), np.zeros((0, 0), dtype), h1, h2, logits,
                     values)
        return h1, h2, logits, values

    def logits(self, states: np.ndarray) -> np.ndarray:
        return self.forward(states)[2]

    def probabilities(self, states: np.ndarray) -> np.ndarray:
        logits = self.logits(states).astype(float)
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        return p

    def value(self, states: np.ndarray) -> np.ndarray:
        return self.forward(states)[3]

    def act(self, states: np.ndarray, uniforms: np.ndarray | None) -> np.ndarray:
        """Action indices: sampled by inverse CDF from ``uniforms``, or greedy when None.

        A policy layer of low rank (the von Mises head's) is evaluated in its factored form
        (``low_rank_head``), whose logits equal ``logits``' up to float rounding.
        """
        states = np.ascontiguousarray(states, dtype=self.w[0].dtype)
        out = np.empty(states.shape[0], dtype=np.int64)
        greedy = uniforms is None
        uniforms = np.zeros(0) if greedy else np.ascontiguousarray(uniforms, dtype=float)
        if not greedy and uniforms.shape[0] != states.shape[0]:
            raise ValueError(f"{uniforms.shape[0]} uniforms for {states.shape[0]} states")
        _act_rows(states, *self._act_weights(), uniforms, greedy, out)
        return out

    def _act_weights(self) -> tuple[np.ndarray, ...]:
        """``pack_network``'s weights and the basis of act's forward pass (transposed,
        ``_logits_row``): the policy layer in its factored form (``low_rank_head``) when it
        has one. Recomputed when a weight has changed (a policy over live training weights
        moves under it); the check costs a few us."""
        if self._packed is None or not all(
                np.array_equal(a, b) for a, b in zip(self._packed_of, self.w, strict=True)):
            wp, bp = self.w[4], self.w[5]
            basis, head_w, head_b = low_rank_head(wp, bp)
            if basis.shape[0] > 0:
                wp, bp = head_w, head_b
            w = self.w
            self._packed = (*pack_network(w[0], w[1], w[2], w[3], wp, bp, w[6], w[7]),
                            np.ascontiguousarray(basis.T))
            self._packed_of = [v.copy() for v in w]
        return self._packed

    # --- files --------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        arrays = {k: np.asarray(v) for k, v in zip(WEIGHT_NAMES, self.w, strict=True)}
        meta = {**self.metadata, "state_input": self.state_input,
                "physics": self.physics.to_dict()}
        arrays["angles"] = self.angles
        return write_npz(path, arrays, meta)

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


def pack_network(w1: np.ndarray, b1: np.ndarray, w2: np.ndarray, b2: np.ndarray,
                 wp: np.ndarray, bp: np.ndarray, wv: np.ndarray,
                 bv: np.ndarray) -> tuple[np.ndarray, ...]:
    """The weights as the forward pass reads them: (w1t, b1, w2t, b2, wo, bo).

    The hidden layers transposed to (in, out), so that a row's outputs are contiguous
    (``_layer``: out += x[k] w_t[k, :], vectorised over the outputs, no horizontal sums);
    the output layer is the policy layer's rows (the logits, or a low-rank layer's r
    outputs) with the value's row below them (dot products over the last hidden layer).
    New arrays, 32-byte aligned (numba's), in one compiled call (``_pack``: a training
    episode packs its weights anew).
    """
    return _pack(w1, b1, w2, b2, wp, bp, wv, bv)


@nb.njit(cache=True, nogil=True)
def _pack(w1, b1, w2, b2, wp, bp, wv, bv):
    n_p = wp.shape[0]
    wo = np.empty((n_p + 1, wp.shape[1]), wp.dtype)
    wo[:n_p] = wp
    wo[n_p] = wv[0]
    bo = np.empty(n_p + 1, bp.dtype)
    bo[:n_p] = bp
    bo[n_p] = bv[0]
    return (np.ascontiguousarray(w1.T), b1.copy(), np.ascontiguousarray(w2.T), b2.copy(), wo,
            bo)


@nb.njit(inline="always")
def accumulate_pair(xa, xb, wt, outa, outb):
    """outa += xa wt and outb += xb wt for two rows xa, xb; wt is (in, out), so that the
    outputs are contiguous.

    out[:] += x[k] wt[k, :], four inputs per pass over out and two rows per pass over wt (six
    loads and two stores per eight multiply-adds: the weights are read once for both rows),
    vectorised over the outputs with no horizontal sums, in the dtype of the arrays (float32:
    eight lanes per instruction). Each row's arithmetic is its own: a row's result does not
    depend on the row beside it. The forward pass's layers (``_layer``, wt the torch weight
    transposed) and the update's backward pass through them (``sabp.training._gradient``, wt
    the torch weight itself: the gradient at a layer's input is d W) are this loop.
    """
    n_in, n_out = wt.shape
    k4 = n_in - n_in % 4
    for k in range(0, k4, 4):
        a0 = xa[k]
        a1 = xa[k + 1]
        a2 = xa[k + 2]
        a3 = xa[k + 3]
        c0 = xb[k]
        c1 = xb[k + 1]
        c2 = xb[k + 2]
        c3 = xb[k + 3]
        w0 = wt[k]
        w1 = wt[k + 1]
        w2 = wt[k + 2]
        w3 = wt[k + 3]
        for j in range(n_out):
            # the weights read once for both rows (the store to outa could alias them)
            u0 = w0[j]
            u1 = w1[j]
            u2 = w2[j]
            u3 = w3[j]
            outa[j] = outa[j] + a0 * u0 + a1 * u1 + a2 * u2 + a3 * u3
            outb[j] = outb[j] + c0 * u0 + c1 * u1 + c2 * u2 + c3 * u3
    for k in range(k4, n_in):
        ak = xa[k]
        ck = xb[k]
        wk = wt[k]
        for j in range(n_out):
            u = wk[j]
            outa[j] += ak * u
            outb[j] += ck * u


@nb.njit(inline="always")
def _layer(xa, xb, wt, b, outa, outb):
    """outa = tanh(xa wt + b) and outb = tanh(xb wt + b) for two rows xa, xb; wt is
    (in, out), the torch weight transposed (``accumulate_pair``), tanh in the weights'
    dtype (float32)."""
    for j in range(wt.shape[1]):
        outa[j] = b[j]
        outb[j] = b[j]
    accumulate_pair(xa, xb, wt, outa, outb)
    for j in range(wt.shape[1]):
        outa[j] = tanh(outa[j])
        outb[j] = tanh(outb[j])


@nb.njit(inline="always")
def _output_layer(h2_row, wo, bo, out_row):
    for c in range(wo.shape[0]):
        acc = bo[c]
        for k in range(h2_row.shape[0]):
            acc += wo[c, k] * h2_row[k]
        out_row[c] = acc


@nb.njit(inline="always")
def _network_pair(sa, sb, w1t, b1, w2t, b2, wo, bo, h1a, h1b, h2a, h2b, outa, outb):
    """The network on two rows (sa, sb; an odd row last is paired with itself): the two
    tanh layers into h1, h2, and the output layer (``pack_network``'s wo, bo: policy
    outputs, then the value) into out."""
    _layer(sa, sb, w1t, b1, h1a, h1b)
    _layer(h1a, h1b, w2t, b2, h2a, h2b)
    _output_layer(h2a, wo, bo, outa)
    _output_layer(h2b, wo, bo, outb)


@nb.njit(inline="always")
def _logits_row(out_row, basis_t, logits_row):
    """The logits from the output layer's policy outputs: themselves (an empty ``basis_t``),
    or basis z for a low-rank layer's r outputs z (the von Mises head: r = 2), with the
    basis transposed, (r, n_actions): the sum over c runs per logit in order c = 0, 1, ...,
    each pass a loop over the logits (contiguous, so it vectorises)."""
    if basis_t.shape[0] == 0:
        for k in range(logits_row.shape[0]):
            logits_row[k] = out_row[k]
    else:
        z0 = out_row[0]
        b0 = basis_t[0]
        for k in range(logits_row.shape[0]):
            logits_row[k] = b0[k] * z0
        for c in range(1, basis_t.shape[0]):
            zc = out_row[c]
            bc = basis_t[c]
            for k in range(logits_row.shape[0]):
                logits_row[k] = logits_row[k] + bc[k] * zc


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def forward_rows(states, w1t, b1, w2t, b2, wo, bo, basis_t, h1, h2, logits, values):
    """The network on every row of ``states``: hidden layers, policy logits and value.

    The one forward pass of the project (``_network_pair``): rollouts (``_act_rows``), the
    training episodes (whose activations the update then reuses) and the torch twin's test
    all go through it. Weights as ``pack_network`` lays them out; ``basis_t`` (r, n_actions),
    the low-rank layer's basis transposed, or empty when the output layer gives the logits
    themselves (``_logits_row``).
    ``reassoc`` lets the output layer's dot products vectorise (their sums are then taken in
    a machine-dependent order); ``error_model="numpy"`` drops the zero-division checks that
    would keep tanh scalar.
    """
    dtype = h1.dtype
    n = states.shape[0]
    outa = np.empty(wo.shape[0], dtype)
    outb = np.empty(wo.shape[0], dtype)
    h1_spare = np.empty(h1.shape[1], dtype)  # the partner of an odd row last
    h2_spare = np.empty(h2.shape[1], dtype)
    for i in range(0, n, 2):
        ib = i + 1 if i + 1 < n else i
        h1b = h1[ib] if ib != i else h1_spare
        h2b = h2[ib] if ib != i else h2_spare
        _network_pair(states[i], states[ib], w1t, b1, w2t, b2, wo, bo, h1[i], h1b, h2[i], h2b,
                      outa, outb)
        _logits_row(outa, basis_t, logits[i])
        values[i] = outa[wo.shape[0] - 1]
        if ib != i:
            _logits_row(outb, basis_t, logits[ib])
            values[ib] = outb[wo.shape[0] - 1]


@nb.njit(inline="always")
def softmax_weights(logits_row, weights):
    """weights_j = exp(l_j - max l), the softmax's numerators (the largest is 1); returns
    their sum."""
    k = logits_row.shape[0]
    top = logits_row[0]
    for j in range(1, k):
        top = max(top, logits_row[j])
    total = 0.0
    for j in range(k):
        weights[j] = exp_neg_f32(top - logits_row[j])  # float32: relative error below 1e-6
        total += weights[j]
    return total


@nb.njit(inline="always")
def sample_row(logits_row, u, weights):
    """Inverse-CDF draw from softmax(logits_row): the first j with cdf_j >= u (u in [0, 1)).
    ``weights`` receives the softmax's numerators (``softmax_weights``)."""
    k = logits_row.shape[0]
    total = softmax_weights(logits_row, weights)
    threshold = u * total
    acc = 0.0
    for j in range(k):
        acc += weights[j]
        if acc >= threshold:
            return j
    return k - 1


@nb.njit(inline="always")
def argmax_row(logits_row):
    best = 0
    for j in range(1, logits_row.shape[0]):
        if logits_row[j] > logits_row[best]:
            best = j
    return best


@nb.njit(cache=True, nogil=True, **NETWORK_FLAGS)
def _act_rows(states, w1t, b1, w2t, b2, wo, bo, basis_t, uniforms, greedy, actions):
    """The action of every row of ``states``: the network (``_network_pair``, as in
    ``forward_rows`` and ``sabp.training._episode``) and the draw (``sample_row`` from
    ``uniforms``, or ``argmax_row`` when ``greedy``), two rows at a time: the activations are
    not kept, so a rollout's decision step touches no arrays of size (rows, hidden).
    Compiled with the training episode's flags, so the draw gives the same bits as there.
    """
    dtype = b1.dtype
    n = states.shape[0]
    h1a = np.empty(w1t.shape[1], dtype)
    h1b = np.empty(w1t.shape[1], dtype)
    h2a = np.empty(w2t.shape[1], dtype)
    h2b = np.empty(w2t.shape[1], dtype)
    outa = np.empty(wo.shape[0], dtype)
    outb = np.empty(wo.shape[0], dtype)
    n_logits = basis_t.shape[1] if basis_t.shape[0] > 0 else wo.shape[0] - 1
    logits = np.empty(n_logits, dtype)
    weights = np.empty(n_logits)
    for i in range(0, n, 2):
        ib = i + 1 if i + 1 < n else i
        _network_pair(states[i], states[ib], w1t, b1, w2t, b2, wo, bo, h1a, h1b, h2a, h2b,
                      outa, outb)
        for r in range(2 if ib != i else 1):
            _logits_row(outa if r == 0 else outb, basis_t, logits)
            if greedy:
                actions[i + r] = argmax_row(logits)
            else:
                actions[i + r] = sample_row(logits, uniforms[i + r], weights)


LOW_RANK_RTOL = 1e-5  # singular values below this fraction of the largest are rounding
LOW_RANK_MAX = 8  # above this rank the factored product costs about as much as the layer


def low_rank_head(wp: np.ndarray, bp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(basis, head_w, head_b) with [wp | bp] = basis [head_w | head_b] up to float rounding,
    when the policy layer's numerical rank r is at most ``LOW_RANK_MAX``; else empty arrays.

    The von Mises head's files hold wp = B U, bp = B c with B = [cos theta, sin theta]
    (``sabp.training.VonMisesHead``): rank 2, so a decision costs 2 dot products over the
    hidden layer and a (64, 2) product in place of 64 dot products. The factors come from
    the SVD of the file's layer (which is already rounded to float32), so any file works and
    a full-rank layer is left as it is.
    """
    layer = np.column_stack([wp, bp]).astype(np.float64)
    u, s, vt = np.linalg.svd(layer, full_matrices=False)
    rank = int(np.sum(s > LOW_RANK_RTOL * s[0])) if s[0] > 0 else 0
    if not 0 < rank <= LOW_RANK_MAX:
        empty = np.zeros((0, 0), wp.dtype)
        return empty, empty, np.zeros(0, wp.dtype)
    head = s[:rank, None] * vt[:rank]
    return (np.ascontiguousarray(u[:, :rank], dtype=wp.dtype),
            np.ascontiguousarray(head[:, :-1], dtype=wp.dtype),
            np.ascontiguousarray(head[:, -1], dtype=wp.dtype))


def weight_shapes(n_in: int, hidden: tuple[int, int], n_actions: int) -> dict[str, tuple]:
    """The network's weights by name (WEIGHT_NAMES) and shape, in nn.Linear's (out, in)
    layout: what torch's network holds and a policy file stores."""
    h1, h2 = hidden
    return {"body.0.weight": (h1, n_in), "body.0.bias": (h1,),
            "body.2.weight": (h2, h1), "body.2.bias": (h2,),
            "policy_head.weight": (n_actions, h2), "policy_head.bias": (n_actions,),
            "value_head.weight": (1, h2), "value_head.bias": (1,)}

