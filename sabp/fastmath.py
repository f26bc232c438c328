"""Branch-free elementary functions for numba kernels (the loops that call them vectorise).

libm's exp and tanh are scalar calls that stop the compiler from vectorising a loop; these
are pure arithmetic. Accuracy: ``exp_neg`` relative error below 5e-15 on [0, 8];
``exp_neg_wide`` below 5e-14 on [0, 64] (and exp(-64) beyond, where any caller's result no
longer changes); ``tanh`` below 1e-13 (absolute), far below float32 rounding.
"""

from __future__ import annotations

import math

import numba as nb

EXP_NEG_ZMAX = 8.0  # exp_neg is valid on [0, EXP_NEG_ZMAX]
_EXP_COEFFS = tuple(1.0 / math.factorial(k) for k in range(15))
# odd Taylor coefficients of tanh up to x^11 (used for |x| < _TANH_SERIES_MAX)
_TANH_SERIES = (1.0, -1.0 / 3.0, 2.0 / 15.0, -17.0 / 315.0, 62.0 / 2835.0, -1382.0 / 155925.0)
_TANH_SERIES_MAX = 0.0625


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
    """tanh(x) in float64: a Taylor series near 0, (1 - e) / (1 + e), e = exp(-2|x|), beyond."""
    ax = abs(x)
    e = exp_neg_wide(2.0 * ax)
    far = (1.0 - e) / (1.0 + e)
    x2 = ax * ax
    near = _TANH_SERIES[5]
    for k in range(4, -1, -1):
        near = near * x2 + _TANH_SERIES[k]
    near *= ax
    t = near if ax < _TANH_SERIES_MAX else far
    return t if x >= 0.0 else -t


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
