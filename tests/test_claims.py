import math

import numpy as np
import pandas as pd

from sabp.claims import StudyTables, claim_rows

RADII = [0.2, 0.4, 0.6, 0.8, 1.0, 2.0, 3.0]


def _summary(pe_sim, t_of_a, std_of_a, y_std=1.0, pe_train=math.inf, omega=1.0, seeds=(0, 1)):
    rows = []
    for seed in seeds:
        for a in RADII:
            rows.append({"noise_scaling": "fixed", "omega": omega, "pe_train": pe_train,
                         "seed": seed, "pe_sim": pe_sim, "a_p": a, "T_w_mean": t_of_a(a),
                         "T_w_std": std_of_a(a), "T_w_sem": 0.001, "Y_w_mean": 0.0,
                         "Y_w_std": y_std, "frac_wall": 1.0, "frac_target": 1.0})
    return pd.DataFrame(rows)


def _esm(pe_sim, value, pe_train=math.inf, omega=1.0, seeds=(0, 1)):
    return pd.DataFrame([{"noise_scaling": "fixed", "omega": omega, "pe_train": pe_train,
                          "seed": s, "pe_sim": pe_sim, "a_p": a, "esm": value}
                         for s in seeds for a in RADII])


def _by_claim(table):
    return {(r.claim, r.statistic): r for r in table.itertuples()}


def test_claims_hold_on_data_shaped_like_the_paper():
    def v_shape(a):
        return 2.0 + abs(a - 0.6)

    summary = pd.concat([_summary(math.inf, v_shape, lambda a: 0.01 * a),
                         _summary(100.0, lambda a: v_shape(a) + 0.05, lambda a: 0.1 * a)])
    esm = pd.concat([_esm(math.inf, 0.8), _esm(100.0, 0.5), _esm(10.0, 0.2)])
    rsm = pd.DataFrame([{"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf,
                         "seed": s, "pe_sim": math.inf, "a_p": 2.0, "a_p_other": 3.0,
                         "rsm": 0.3} for s in (0, 1)])
    opt = pd.DataFrame({"omega": [0.5, 1, 2, 4], "pe_train": [math.inf] * 4, "seed": [0] * 4,
                        "ratio": [1.0, 1.01, 0.995, 1.019]})
    table = claim_rows({"sorting": StudyTables(summary=summary, esm=esm, rsm=rsm)}, opt, None)
    got = _by_claim(table)
    assert got[("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")].value == 0.6
    assert got[("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")].holds
    assert got[("1 Fig.3 T_DRL/T_A* in [0.98, 1.02]", "|T_DRL/T_A* - 1| per run")].holds
    assert got[("4 Fig.4a spread of T_w grows above a*_p", "Spearman(std T_w, a_p)")].holds
    assert got[("4 Fig.4b histograms at a_p = 2 and 3 overlap", "RSM(2, 3)")].holds
    esm_row = got[("5 Fig.5a mean ESM falls as Pe_sim: inf -> 100 -> 10",
                   "mean ESM(inf) - mean ESM(lowest Pe_sim)")]
    assert esm_row.holds and np.isclose(esm_row.value, 0.6)
    assert set(table.columns) >= {"claim", "statistic", "value", "holds"}


def test_claims_fail_when_the_data_contradict_them():
    summary = _summary(math.inf, lambda a: 2.0 + a, lambda a: 0.01)  # monotonic, flat spread
    esm = pd.concat([_esm(math.inf, 0.2), _esm(100.0, 0.5)])  # ESM rises with noise
    opt = pd.DataFrame({"omega": [1.0], "pe_train": [math.inf], "seed": [0], "ratio": [1.05]})
    got = _by_claim(claim_rows({"sorting": StudyTables(summary=summary, esm=esm)}, opt, None))
    assert not got[("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")].holds
    assert not got[("1 Fig.3 T_DRL/T_A* in [0.98, 1.02]", "|T_DRL/T_A* - 1| per run")].holds
    assert not got[("5 Fig.5a mean ESM falls as Pe_sim: inf -> 100 -> 10",
                    "mean ESM(inf) - mean ESM(lowest Pe_sim)")].holds
    assert not got[("4 Fig.4a spread of T_w grows above a*_p", "Spearman(std T_w, a_p)")].holds


def test_one_seed_failing_makes_the_claim_fail():
    good = _summary(math.inf, lambda a: 2.0 + abs(a - 0.6), lambda a: 0.01, seeds=(0,))
    bad = _summary(math.inf, lambda a: 2.0 + a, lambda a: 0.01, seeds=(1,))
    got = _by_claim(claim_rows({"sorting": StudyTables(summary=pd.concat([good, bad]))},
                               None, None))
    row = got[("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")]
    assert row.n_seeds == 2 and not row.holds


def test_a_seed_without_wall_arrivals_does_not_hold_and_does_not_crash():
    summary = _summary(math.inf, lambda a: 2.0 + abs(a - 0.6), lambda a: 0.01, seeds=(0,))
    summary["frac_wall"] = 0.0
    summary["T_w_mean"] = math.nan
    got = _by_claim(claim_rows({"sorting": StudyTables(summary=summary)}, None, None))
    row = got[("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")]
    assert not row.holds and math.isnan(row.value)
