"""The figures' table queries: the rows of a tidy table matching conditions, the reference
subset of the settings, the mean over seeds and the values present."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from sabp import metrics
from sabp.stats import interval_half_width


def is_empty(df: pd.DataFrame | None) -> bool:
    """No table, or no rows."""
    return df is None or len(df) == 0


def match(col: pd.Series, value: Any) -> np.ndarray:
    """The rows of ``col`` equal to ``value`` (strings as text, numbers within 1e-9, inf, nan)."""
    if isinstance(value, str) or col.dtype == object:
        return (col.astype(str) == str(value)).to_numpy()
    arr = col.to_numpy(dtype=float)
    v = float(value)
    if math.isinf(v) or math.isnan(v):
        return (arr == v) | (np.isnan(arr) & math.isnan(v))
    return np.isclose(arr, v, rtol=1e-9, atol=1e-12)


SOFT = ("noise_scaling",)


def select(df: pd.DataFrame | None, *, _soft: Sequence[str] = SOFT, **conds: Any) -> pd.DataFrame:
    """Rows matching every condition on a column present in ``df`` (absent columns: no filter).

    A condition value may be a scalar or a list/tuple of accepted values; None means no filter.
    A condition on a column of ``_soft`` (default: noise_scaling) that matches no row is
    ignored: the table holds another value only, and the plot draws what is there.
    """
    if df is None:
        return pd.DataFrame()
    mask = np.ones(len(df), dtype=bool)
    for col, value in conds.items():
        if value is None or col not in df.columns:
            continue
        if isinstance(value, (list, tuple, set, np.ndarray)):
            m = np.zeros(len(df), dtype=bool)
            for v in value:
                m |= match(df[col], v)
            mask &= m
        else:
            m = match(df[col], value)
            if col in _soft and not m.any():
                continue  # a table of another noise scaling only: draw what is there
            mask &= m
    return df[mask]


def reference_rows(df: pd.DataFrame | None, s: dict[str, Any], **extra: Any) -> pd.DataFrame:
    """The reference subset: noise_scaling, omega, pe_train from settings, plus ``extra``."""
    conds = {"noise_scaling": s["noise_scaling"], "omega": s["omega"], "pe_train": s["pe_train"]}
    conds.update(extra)
    return select(df, **conds)


def over_seeds(df: pd.DataFrame, value_cols: Sequence[str], keys: Sequence[str]) -> pd.DataFrame:
    """Mean over seeds (same column names), <col>_seed_std, <col>_seed_ci (the half-width of
    the 95 % Student-t interval of the mean: the figures' error bars and bands) and n_seeds,
    per ``keys``."""
    value_cols = [c for c in value_cols if c in df.columns]
    keys = [k for k in keys if k in df.columns]
    out = metrics.aggregate_over_seeds(df, value_cols, keys=keys)
    for c in value_cols:
        out[f"{c}_seed_ci"] = interval_half_width(out[f"{c}_seed_std"], out["n_seeds"])
    return out.sort_values(keys).reset_index(drop=True) if keys else out


def values_present(df: pd.DataFrame, col: str, wanted: Iterable[Any] | None) -> list[float]:
    """The wanted values of ``col`` that occur in ``df`` (all present values if None)."""
    if is_empty(df) or col not in df:
        return []
    present = np.unique(df[col].to_numpy(dtype=float))
    if wanted is None:
        return [float(v) for v in present]
    out = []
    for w in wanted:
        hit = present[match(pd.Series(present), w)]
        if hit.size:
            out.append(float(hit[0]))
    return out
