"""The branch-free elementary functions of sabp.fastmath hold the accuracy their docstring
states, compiled with the flags of each family of kernels that calls them (the production
flags, ``sabp.fastmath.KERNEL_FLAGS``: the network's and the integrators')."""

import math

import numba as nb
import numpy as np
import pytest

from sabp.fastmath import EXP_NEG_ZMAX, KERNEL_FLAGS, exp_neg, exp_neg_wide, sincos, tanh


def _compiled(flags: dict) -> tuple:
    """The loops that apply each function, compiled with ``flags``."""

    @nb.njit(**flags)
    def tanh_all(x, out):
        for i in range(x.shape[0]):
            out[i] = tanh(x[i])

    @nb.njit(**flags)
    def exp_all(z, out, wide):
        for i in range(z.shape[0]):
            out[i] = exp_neg_wide(z[i]) if wide else exp_neg(z[i])

    @nb.njit(**flags)
    def sincos_all(x, s, c):
        for i in range(x.shape[0]):
            s[i], c[i] = sincos(x[i])

    return tanh_all, exp_all, sincos_all


KERNELS = {name: _compiled(flags) for name, flags in KERNEL_FLAGS.items()}
FAMILIES = pytest.mark.parametrize("family", sorted(KERNEL_FLAGS))


def test_the_two_kernel_families_have_different_flags():
    # the point of testing both: the integrators' flags are not the network's
    assert KERNEL_FLAGS["network"]["fastmath"] != KERNEL_FLAGS["integrator"]["fastmath"]


@FAMILIES
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_tanh_within_3e_7_for_float32_and_float64_arguments(dtype, family):
    _tanh_all = KERNELS[family][0]
    x = np.concatenate([np.linspace(-12, 12, 400_001), [0.0, 1e-30, -1e-30, 50.0, -50.0]])
    x = x.astype(dtype)
    out = np.empty_like(x)
    _tanh_all(x, out)
    np.testing.assert_allclose(out, np.tanh(x.astype(np.float64)), rtol=0, atol=3e-7)
    assert np.all(np.abs(out) <= 1.0)
    np.testing.assert_array_equal(np.sign(out), np.sign(x))  # odd, 0 at 0


@FAMILIES
def test_exp_neg_and_exp_neg_wide_relative_error(family):
    _exp_all = KERNELS[family][1]
    z = np.linspace(0.0, EXP_NEG_ZMAX, 100_001)
    out = np.empty_like(z)
    _exp_all(z, out, False)
    np.testing.assert_allclose(out, np.exp(-z), rtol=5e-15, atol=0)
    z = np.linspace(0.0, 64.0, 100_001)
    _exp_all(z, out, True)
    np.testing.assert_allclose(out, np.exp(-z), rtol=5e-14, atol=0)
    beyond = np.array([64.0, 100.0, 1e6])
    out = np.empty_like(beyond)
    _exp_all(beyond, out, True)
    np.testing.assert_allclose(out, math.exp(-64.0), rtol=5e-14)


@FAMILIES
def test_sincos_absolute_error_below_1e_14_for_x_below_1e6(family):
    _sincos_all = KERNELS[family][2]
    x = np.concatenate([np.linspace(-20, 20, 100_001), np.linspace(-1e6, 1e6, 100_001)])
    s = np.empty_like(x)
    c = np.empty_like(x)
    _sincos_all(x, s, c)
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=1e-14)
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=1e-14)
