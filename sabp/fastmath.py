"""Branch-free elementary functions for numba kernels (the loops that call them vectorise).

libm's exp and tanh are scalar calls that stop the compiler from vectorising a loop; these
are pure arithmetic. Accuracy: ``exp_neg`` relative error below 5e-15 on [0, 8];
``exp_neg_wide`` below 5e-14 on [0, 64] (and exp(-64) beyond, where any caller's result no
longer changes); ``tanh`` below 3e-7 (absolute; the network it serves is float32).
"""

from __future__ import annotations

import math

import numba as nb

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
# generic_fast_tanh_float (float32 accuracy), evaluated in float64
_TANH_CLAMP = 7.90531110763549805
_TANH_P = (4.89352455891786e-03, 6.37261928875436e-04, 1.48572235717979e-05,
           5.12229709037114e-08, -8.60467152213735e-11, 2.00018790482477e-13,
           -2.76076847742355e-16)
_TANH_Q = (4.89352518554385e-03, 2.26843463243900e-03, 1.18534705686654e-04,
           1.19825839466702e-06)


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
def exp_neg_wide(z):
    """exp(-z) for z >= 0: exp_neg(z / 8)^8, z clamped at 64 (exp(-64) = 1.6e-28)."""
    p = exp_neg(min(z, 64.0) * 0.125)
    p = p * p
    p = p * p
    return p * p


@nb.njit(inline="always")
def tanh(x):
    """tanh(x) for the float32 network: absolute error below 3e-7 (a few float32 ulps)."""
    c = min(max(x, -_TANH_CLAMP), _TANH_CLAMP)
    c2 = c * c
    p = _TANH_P[6]
    for k in range(5, -1, -1):
        p = p * c2 + _TANH_P[k]
    q = _TANH_Q[3]
    for k in range(2, -1, -1):
        q = q * c2 + _TANH_Q[k]
    return c * p / q


_TWO_PI_HI = 6.283185307179586  # 2 pi split in two (Cody-Waite) for the range reduction
_TWO_PI_LO = 2.4492935982947064e-16
_INV_TWO_PI = 0.15915494309189535
# Taylor coefficients of sin (odd, to h^15) and cos (even, to h^14) for |h| <= pi / 4
_SIN_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(8))
_COS_COEFFS = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(8))


@nb.njit(inline="always")
def sincos(x):
    """(sin x, cos x): reduced to [-pi, pi], Taylor at x / 4, two double-angle steps.

    Absolute error below 1e-14 for |x| < 1e6 (the heading fluctuation psi is of order
    1 / sqrt(alpha Pe)).
    """
    k = math.floor(x * _INV_TWO_PI + 0.5)
    h = ((x - k * _TWO_PI_HI) - k * _TWO_PI_LO) * 0.25
    h2 = h * h
    s = _SIN_COEFFS[7]
    c = _COS_COEFFS[7]
    for i in range(6, -1, -1):
        s = s * h2 + _SIN_COEFFS[i]
        c = c * h2 + _COS_COEFFS[i]
    s *= h
    s, c = 2.0 * s * c, (c - s) * (c + s)
    return 2.0 * s * c, (c - s) * (c + s)
