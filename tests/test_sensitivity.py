"""The claims under each histogram variant (sabp.sensitivity): the rule aggregate's metrics
made under another T_min or early-arrivals rule, the claims decided on them."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from sabp import sensitivity
from tests.test_metrics import make_rollouts


def sorting_rollouts() -> pd.DataFrame:
    """Three seeds, three Pe_sim, four radii: the fastest radius' arrivals spread about
    its mean, so that some of a comparison's arrivals come before T_min = auto."""
    rng = np.random.default_rng(3)
    parts = []
    for seed in (0, 1, 2):
        for pe_sim, spread in ((math.inf, 0.05), (100.0, 0.3), (10.0, 0.6)):
            for a in (0.5, 1.0, 2.0, 3.0):
                t = rng.normal(2.0 + 0.5 * a, spread, 200)
                parts.append(make_rollouts(a, t, omega=1.0, pe_train=math.inf, seed=seed,
                                           pe_sim=pe_sim, noise_scaling="fixed"))
    return pd.concat(parts, ignore_index=True)


def test_every_variant_decides_the_claims_and_says_how_many_arrive_early():
    table = sensitivity.metric_sensitivity({"sorting": sorting_rollouts()}, None, None,
                                           {"bins": 51, "t_max": 20.0})
    assert list(table.columns) == list(sensitivity.COLUMNS)
    assert table["variant"].unique().tolist() == list(sensitivity.VARIANTS)
    ids = set(table["id"])
    assert {"2a", "4a", "5b"} <= ids
    for variant, part in table.groupby("variant"):
        assert set(part["id"]) == ids, variant  # every variant decides the same claims
        assert part["verdict"].isin(["reproduced", "contradicted", "undecided"]).all()
    share = table.groupby("variant")["early_share"].first()
    assert 0.05 < share["auto, clip (default)"] < 0.5  # T_min: the fastest mean, not its tail
    assert share["earliest"] == pytest.approx(0.0)  # nothing arrives before the earliest
    # the claims that read the histograms move with the variant; those that read means do not
    esm = table[table["id"] == "5b"].set_index("variant")["effect"]
    assert esm["auto, clip (default)"] != pytest.approx(esm["earliest"])
    mean = table[table["id"] == "2a"].set_index("variant")["effect"]
    assert mean.nunique() == 1
