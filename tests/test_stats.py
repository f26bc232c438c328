import math

import numpy as np
import pytest

from sabp.stats import mean_interval, t_quantile


@pytest.mark.parametrize("df, quantile", [(1, 12.7062047), (2, 4.3026527), (4, 2.7764451),
                                          (10, 2.2281389), (100, 1.9839715)])
def test_t_quantile_matches_the_tables(df, quantile):
    assert t_quantile(0.975, df) == pytest.approx(quantile, abs=1e-6)


def test_mean_interval_is_the_student_t_interval():
    mean, low, high, n = mean_interval([1.0, 2.0, 3.0, math.nan], 0.95)
    assert (mean, n) == (2.0, 3)
    assert high - mean == pytest.approx(4.3026527 * 1.0 / math.sqrt(3), abs=1e-6)
    assert mean - low == pytest.approx(high - mean)
    assert np.isnan(mean_interval([1.0], 0.95)[1])


def test_interval_half_width_is_the_mean_intervals():
    from sabp.stats import interval_half_width

    values = [1.0, 2.0, 4.0]
    mean, low, high, n = mean_interval(values, 0.95)
    half = interval_half_width(np.array([np.std(values, ddof=1), 1.0]), np.array([n, 1]))
    assert half[0] == pytest.approx(high - mean) and np.isnan(half[1])
