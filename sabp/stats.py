"""Small statistics the package needs without scipy: Student's t quantile and the t interval
of a mean (the claims' intervals over seeds, docs/metrics.md "Claims")."""

from __future__ import annotations

import math

import numpy as np


def t_quantile(p: float, df: int) -> float:
    """The p-quantile of Student's t with df degrees of freedom (bisection on the regularised
    incomplete beta function; |error| < 1e-10). Here so that the package needs no scipy."""
    if not 0.5 <= p < 1 or df < 1:
        raise ValueError(f"t_quantile: need 0.5 <= p < 1 and df >= 1, got {p}, {df}")

    def upper_tail(t: float) -> float:  # P(T > t) for t >= 0
        return 0.5 * _incomplete_beta(df / 2, 0.5, df / (df + t * t))

    lo, hi = 0.0, 1.0
    while upper_tail(hi) > 1 - p:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if upper_tail(mid) > 1 - p else (lo, mid)
        if hi - lo < 1e-12:
            break
    return 0.5 * (lo + hi)


def _incomplete_beta(a: float, b: float, x: float) -> float:
    """I_x(a, b), the regularised incomplete beta function (Lentz's continued fraction)."""
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    log_front = (math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                 + a * math.log(x) + b * math.log1p(-x))
    if x > (a + 1) / (a + b + 2):  # the fraction converges fast below this point
        return 1.0 - _incomplete_beta(b, a, 1.0 - x)
    tiny, c, d = 1e-300, 1.0, 1.0 - (a + b) * x / (a + 1)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    f = d
    for m in range(1, 500):
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            f *= c * d
        if abs(c * d - 1.0) < 1e-15:
            break
    return math.exp(log_front) * f / a


def mean_interval(values: list[float], level: float) -> tuple[float, float, float, int]:
    """(mean, low, high, n) of the finite ``values``: the two-sided Student-t interval of
    their mean at ``level``; low = high = NaN with fewer than two values."""
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    n = int(v.size)
    if n == 0:
        return math.nan, math.nan, math.nan, 0
    mean = float(v.mean())
    if n < 2:
        return mean, math.nan, math.nan, n
    half = t_quantile(0.5 + level / 2, n - 1) * float(v.std(ddof=1)) / math.sqrt(n)
    return mean, mean - half, mean + half, n


SEED_LEVEL = 0.95  # the figures' intervals over seeds (the claims' default level)


def interval_half_width(std: np.ndarray, n: np.ndarray, level: float = SEED_LEVEL
                        ) -> np.ndarray:
    """Half-widths of the Student-t intervals of means over ``n`` values with sample std
    ``std`` (elementwise; NaN with fewer than two values)."""
    std, n = np.asarray(std, dtype=float), np.asarray(n, dtype=float)
    t = np.array([t_quantile(0.5 + level / 2, int(k) - 1) if k >= 2 else np.nan
                  for k in n.ravel()]).reshape(n.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t * std / np.sqrt(n)
