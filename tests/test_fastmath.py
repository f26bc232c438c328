"""The branch-free elementary functions of sabp.fastmath hold the accuracy their docstring
states, compiled with the flags of each family of kernels that calls them (the production
flags, ``sabp.fastmath.KERNEL_FLAGS``: the network's and the integrators')."""

import math

import numba as nb
import numpy as np
import pytest

from sabp.fastmath import (
    EXP_NEG_ZMAX,
    KERNEL_FLAGS,
    exp_neg,
    exp_neg_f32,
    log_f32,
    mix64,
    normal_pair,
    sincos_f32,
    sincos_turn_f32,
    tanh,
)


def _compiled(flags: dict) -> tuple:
    """The loops that apply each function, compiled with ``flags``."""

    @nb.njit(**flags)
    def tanh_all(x, out):
        for i in range(x.shape[0]):
            out[i] = tanh(x[i])

    @nb.njit(**flags)
    def exp_all(z, out):
        for i in range(z.shape[0]):
            out[i] = exp_neg(z[i])

    return tanh_all, exp_all


KERNELS = {name: _compiled(flags) for name, flags in KERNEL_FLAGS.items()}
FAMILIES = pytest.mark.parametrize("family", sorted(KERNEL_FLAGS))


def test_the_two_kernel_families_have_different_flags():
    # the point of testing both: the integrators' flags are not the network's
    assert KERNEL_FLAGS["network"]["fastmath"] != KERNEL_FLAGS["integrator"]["fastmath"]


@FAMILIES
@pytest.mark.parametrize(("dtype", "atol"), [(np.float32, 4e-7), (np.float64, 3e-7)])
def test_tanh_within_4e_7_for_float32_and_3e_7_for_float64_arguments(dtype, atol, family):
    """A float32 argument is evaluated in float32: 3e-7 with FMAs, 3.3e-7 measured without
    (NUMBA_CPU_NAME=generic)."""
    _tanh_all = KERNELS[family][0]
    x = np.concatenate([np.linspace(-12, 12, 400_001), [0.0, 1e-30, -1e-30, 50.0, -50.0]])
    x = x.astype(dtype)
    out = np.empty_like(x)
    _tanh_all(x, out)
    np.testing.assert_allclose(out, np.tanh(x.astype(np.float64)), rtol=0, atol=atol)
    assert np.all(np.abs(out) <= 1.0)
    np.testing.assert_array_equal(np.sign(out), np.sign(x))  # odd, 0 at 0


@FAMILIES
def test_exp_neg_relative_error(family):
    _exp_all = KERNELS[family][1]
    z = np.linspace(0.0, EXP_NEG_ZMAX, 100_001)
    out = np.empty_like(z)
    _exp_all(z, out)
    np.testing.assert_allclose(out, np.exp(-z), rtol=5e-15, atol=0)


def _compiled_f32(flags: dict) -> tuple:
    """The loops of the float32 pieces and the counter-based normals, compiled with
    ``flags``."""

    @nb.njit(**flags)
    def f32_all(z, t, e, lg, s, c):
        for i in range(z.shape[0]):
            e[i] = exp_neg_f32(z[i])
            lg[i] = log_f32(t[i])
            s[i], c[i] = sincos_turn_f32(t[i])

    @nb.njit(**flags)
    def pairs(key, n, a, b):
        seed = mix64(np.uint64(key))
        for i in range(n):
            a[i], b[i] = normal_pair(seed, i)

    @nb.njit(**flags)
    def sincos_f32_all(x, s, c):
        for i in range(x.shape[0]):
            s[i], c[i] = sincos_f32(x[i])

    return f32_all, pairs, sincos_f32_all


KERNELS_F32 = {name: _compiled_f32(flags) for name, flags in KERNEL_FLAGS.items()}


@FAMILIES
def test_float32_exp_log_and_sincos_of_a_turn(family):
    _f32_all = KERNELS_F32[family][0]
    z = np.linspace(0.0, 87.0, 200_001).astype(np.float32)
    t = np.linspace(2.0**-32, 1.0, 200_001).astype(np.float32)
    e, lg, s, c = (np.empty_like(z) for _ in range(4))
    _f32_all(z, t, e, lg, s, c)
    np.testing.assert_allclose(e, np.exp(-z.astype(np.float64)), rtol=1e-6, atol=0)
    np.testing.assert_allclose(lg, np.log(t.astype(np.float64)), rtol=1e-6, atol=1e-6)
    angle = 2.0 * np.pi * (t.astype(np.float64) - 0.5)
    np.testing.assert_allclose(s, np.sin(angle), rtol=0, atol=1e-6)
    np.testing.assert_allclose(c, np.cos(angle), rtol=0, atol=1e-6)


@FAMILIES
def test_normal_pairs_are_standard_normal_and_reproducible(family):
    _pairs = KERNELS_F32[family][1]
    n = 500_000
    a, b = np.empty(n, np.float32), np.empty(n, np.float32)
    _pairs(12345, n, a, b)
    x = np.concatenate([a, b]).astype(np.float64)
    se = 1.0 / math.sqrt(x.shape[0])
    assert abs(x.mean()) < 5 * se
    assert abs(x.var() - 1.0) < 5 * math.sqrt(2.0) * se
    assert abs(np.mean(x**3)) < 5 * math.sqrt(15.0) * se
    assert abs(np.mean(x**4) - 3.0) < 5 * math.sqrt(96.0) * se
    assert abs(np.corrcoef(a, b)[0, 1]) < 5 * se * math.sqrt(2.0)
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < 5 * se * math.sqrt(2.0)
    assert np.all(np.isfinite(x)) and np.abs(x).max() < 6.7  # the tail is cut at 6.66 sigma
    a2, b2 = np.empty_like(a), np.empty_like(b)
    _pairs(12345, n, a2, b2)
    np.testing.assert_array_equal(a, a2)
    _pairs(12346, n, a2, b2)  # another key: another stream
    assert abs(np.corrcoef(a, a2)[0, 1]) < 5 * se * math.sqrt(2.0)


@FAMILIES
def test_sincos_f32_absolute_error_below_1e_6(family):
    _sincos_f32_all = KERNELS_F32[family][2]
    x = np.concatenate([np.linspace(-20, 20, 100_001), np.linspace(-1e4, 1e4, 100_001)])
    s = np.empty(x.shape, np.float32)
    c = np.empty(x.shape, np.float32)
    _sincos_f32_all(x, s, c)
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=1e-6)
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=1e-6)
