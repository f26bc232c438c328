"""Branch-free elementary functions for numba kernels (the loops that call them vectorise).

libm's exp and tanh are scalar calls that stop the compiler from vectorising a loop; these
are pure arithmetic. Accuracy: ``exp_neg`` relative error below 5e-15 on [0, 8]; ``tanh``
below 3e-7 for a float64 argument and 4e-7 for a float32 one
(absolute; six float32 ulps near 1, 3e-7 where the compiler contracts to FMAs), which is
evaluated in float32 throughout (the network it serves is float32); ``exp_neg_f32`` (float32, the
softmax's numerators) relative error below 1e-6 on [0, 87]; ``normal_pair`` two standard
normals from a 64-bit key and a counter (SplitMix64 and Box-Muller in float32; the tail is
cut at 6.6 sigma, a probability of 4e-11 per draw).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

# The compile flags of the project's kernels, written once (the kernels and the tests of these
# functions use them): the network's and the learner's loops may reassociate (their sums
# vectorise); the integrators' only contract and drop signed zeros, so that their order of
# operations, hence their bits, stays fixed.
NETWORK_FLAGS = {"error_model": "numpy", "fastmath": {"reassoc", "contract"}}
INTEGRATOR_FLAGS = {"error_model": "numpy", "fastmath": {"contract", "nsz"}}
KERNEL_FLAGS = {"network": NETWORK_FLAGS, "integrator": INTEGRATOR_FLAGS}

EXP_NEG_ZMAX = 8.0  # exp_neg is valid on [0, EXP_NEG_ZMAX]
_EXP_COEFFS = tuple(1.0 / math.factorial(k) for k in range(15))
# tanh(x) = x P(x^2) / Q(x^2) on |x| <= _TANH_CLAMP: the rational approximation of Eigen's
# generic_fast_tanh_float (float32 accuracy). The constants are float32, so that a float32
# argument is evaluated in float32 (8 lanes per AVX2 instruction); a float64 one in float64.
_TANH_CLAMP = np.float32(7.90531110763549805)
_TANH_P = tuple(np.float32(c) for c in (
    4.89352455891786e-03, 6.37261928875436e-04, 1.48572235717979e-05, 5.12229709037114e-08,
    -8.60467152213735e-11, 2.00018790482477e-13, -2.76076847742355e-16))
_TANH_Q = tuple(np.float32(c) for c in (
    4.89352518554385e-03, 2.26843463243900e-03, 1.18534705686654e-04, 1.19825839466702e-06))


@nb.njit(inline="always")
def exp_neg(z):
    """exp(-z) for 0 <= z <= 8, as (Taylor_14(-z / 16))^16."""
    w = -z * 0.0625
    p = _EXP_COEFFS[14]
    for k in range(13, -1, -1):
        p = p * w + _EXP_COEFFS[k]
    p = p * p
    p = p * p
    p = p * p
    return p * p


@nb.njit(inline="always")
def tanh(x):
    """tanh(x) for the float32 network: absolute error below 3e-7 (float64 x) or 4e-7
    (float32 x, evaluated in float32: a few float32 ulps)."""
    c = min(max(x, -_TANH_CLAMP), _TANH_CLAMP)
    c2 = c * c
    p = _TANH_P[6]
    for k in range(5, -1, -1):
        p = p * c2 + _TANH_P[k]
    q = _TANH_Q[3]
    for k in range(2, -1, -1):
        q = q * c2 + _TANH_Q[k]
    return c * p / q


# 2 pi in two parts (sincos_f32's float64 reduction): k _TWO_PI_HI is rounded without FMAs,
# an error of |k| 4e-16, far below float32's
_TWO_PI_HI = 6.283185307179586
_TWO_PI_LO = 2.4492935982947064e-16
_INV_TWO_PI = 0.15915494309189535
# --- float32 pieces: bit casts, exp, log, sin/cos of a turn, and the counter-based normals ---


@intrinsic
def _f32_as_i32(typingctx, x):
    """The bits of a float32 as an int32 (a register move; vectorises)."""
    sig = types.int32(types.float32)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))

    return sig, codegen


@intrinsic
def _i32_as_f32(typingctx, x):
    """The float32 whose bits are the int32 x."""
    sig = types.float32(types.int32)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.FloatType())

    return sig, codegen


_F32 = np.float32
_LOG2E_F32 = _F32(1.4426950408889634)
_LN2_HI_F32 = _F32(0.693359375)  # ln 2 in two parts (Cody-Waite): hi has 9 bits
_LN2_LO_F32 = _F32(-2.12194440e-4)
_EXP_F32_ZMAX = _F32(87.0)  # exp(-87) = 1.6e-38, above float32's smallest normal
_EXP_F32_COEFFS = tuple(_F32(1.0 / math.factorial(k)) for k in range(8))


@nb.njit(inline="always")
def exp_neg_f32(z):
    """exp(-z) in float32 for z >= 0 (z clamped at 87): 2^-n exp(-r), |r| <= ln 2 / 2,
    exp(-r) by its Taylor polynomial to r^7, 2^-n through the exponent bits."""
    zc = min(max(_F32(z), _F32(0.0)), _EXP_F32_ZMAX)
    ni = np.int32(zc * _LOG2E_F32 + _F32(0.5))  # rounded (zc >= 0: truncation is floor)
    n = _F32(ni)
    r = (zc - n * _LN2_HI_F32) - n * _LN2_LO_F32
    w = -r
    p = _EXP_F32_COEFFS[7]
    for k in range(6, -1, -1):
        p = p * w + _EXP_F32_COEFFS[k]
    scale = _i32_as_f32((np.int32(127) - ni) << np.int32(23))
    return p * scale


_SQRT_HALF_F32 = _F32(0.70710678118654752)
_LN2_F32 = _F32(0.69314718055994531)
_ATANH_COEFFS = tuple(_F32(2.0 / (2 * k + 1)) for k in range(6))  # log(1+f) = 2 atanh(s)


@nb.njit(inline="always")
def log_f32(u):
    """ln u for a positive normal float32 u: u = 2^e m with m in [sqrt(1/2), sqrt(2)), and
    ln m = 2 atanh((m - 1) / (m + 1)) by its series to the 11th power (|s| < 0.172)."""
    bits = _f32_as_i32(u)
    e = (bits >> np.int32(23)) - np.int32(127)
    m = _i32_as_f32((bits & np.int32(0x7FFFFF)) | np.int32(0x3F800000))  # in [1, 2)
    big = m > _F32(1.0) / _SQRT_HALF_F32
    m = m * _F32(0.5) if big else m
    e = e + np.int32(1) if big else e
    s = (m - _F32(1.0)) / (m + _F32(1.0))
    s2 = s * s
    p = _ATANH_COEFFS[5]
    for k in range(4, -1, -1):
        p = p * s2 + _ATANH_COEFFS[k]
    return _F32(e) * _LN2_F32 + s * p


_HALF_PI_F32 = _F32(math.pi / 2.0)
_SIN_COEFFS_F32 = tuple(_F32((-1.0) ** k / math.factorial(2 * k + 1)) for k in range(5))
_COS_COEFFS_F32 = tuple(_F32((-1.0) ** k / math.factorial(2 * k)) for k in range(6))


@nb.njit(inline="always")
def _sincos_quarter_f32(h):
    """(sin 4h, cos 4h) for |h| <= pi / 4, float32: Taylor at h, two double-angle steps."""
    h2 = h * h
    s = _SIN_COEFFS_F32[4]
    for i in range(3, -1, -1):
        s = s * h2 + _SIN_COEFFS_F32[i]
    c = _COS_COEFFS_F32[5]
    for i in range(4, -1, -1):
        c = c * h2 + _COS_COEFFS_F32[i]
    s *= h
    s, c = _F32(2.0) * s * c, (c - s) * (c + s)
    return _F32(2.0) * s * c, (c - s) * (c + s)


@nb.njit(inline="always")
def sincos_turn_f32(t):
    """(sin, cos) of 2 pi (t - 1/2) for t in [0, 1], float32. Absolute error below 1e-6."""
    return _sincos_quarter_f32((_F32(t) - _F32(0.5)) * _HALF_PI_F32)


@nb.njit(inline="always")
def sincos_f32(x):
    """(sin x, cos x) as float32 for a float64 x (|x| < 1e6): the reduction to [-pi, pi] in
    float64 (2 pi in two parts), the polynomial in float32. Absolute error below 1e-6."""
    k = np.floor(x * _INV_TWO_PI + 0.5)
    h = ((x - k * _TWO_PI_HI) - k * _TWO_PI_LO) * 0.25
    return _sincos_quarter_f32(_F32(h))


_U64 = np.uint64
_GOLDEN = _U64(0x9E3779B97F4A7C15)
_MIX1 = _U64(0xBF58476D1CE4E5B9)
_MIX2 = _U64(0x94D049BB133111EB)
_TWO_M31 = _F32(2.0**-31)
_TWO_M32 = _F32(2.0**-32)
_TWO_M24 = _F32(2.0**-24)


@nb.njit(inline="always")
def mix64(z):
    """SplitMix64's output function (a bijection of the 64-bit words)."""
    z = (z ^ (z >> _U64(30))) * _MIX1
    z = (z ^ (z >> _U64(27))) * _MIX2
    return z ^ (z >> _U64(31))


@nb.njit(inline="always")
def normal_pair(seed, counter):
    """Two independent standard normals (float32), the ``counter``-th pair of the stream
    ``seed`` (a uint64, already mixed: ``mix64`` of a random key): SplitMix64's word
    ``seed + (counter + 1) golden`` gives 31 bits for the radius and 24 for the angle of
    Box-Muller. Branch-free, so a loop over particles vectorises."""
    z = mix64(seed + (_U64(counter) + _U64(1)) * _GOLDEN)
    u = _F32(np.int32(z >> _U64(33))) * _TWO_M31 + _TWO_M32  # in (0, 1]
    t = _F32(np.int32(z & _U64(0xFFFFFF))) * _TWO_M24  # in [0, 1)
    r = math.sqrt(_F32(-2.0) * log_f32(u))
    s, c = sincos_turn_f32(t)
    return r * c, r * s
