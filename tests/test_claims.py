import math

import numpy as np
import pandas as pd
import pytest

import sabp.workflow_grid as wg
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


# --- every claim, one by one: it holds on data shaped like the paper's, and fails on data
# that contradict it ------------------------------------------------------------------------
NOISY_PE = [math.inf, 1e4, 5000.0, 2000.0, 1e3, 500.0, 200.0, 1e2]


def _inputs(paper: bool):
    from sabp.claims import ClaimInputs

    def v_shape(a):
        return 2.0 + abs(a - 0.6) if paper else 2.0 + a

    sorting_summary = pd.concat([
        _summary(math.inf, v_shape, (lambda a: 0.01 * a) if paper else (lambda a: 0.01)),
        _summary(100.0, lambda a: v_shape(a) + (0.05 if paper else -0.05),
                 (lambda a: 0.1 * a) if paper else (lambda a: 0.001))])
    if not paper:
        sorting_summary["Y_w_mean"] = 3.0
    esm_by_pe_sim = {math.inf: 0.8, 100.0: 0.5, 10.0: 0.2} if paper else {
        math.inf: 0.2, 100.0: 0.5, 10.0: 0.8}
    sorting_esm = pd.concat([_esm(p, v) for p, v in esm_by_pe_sim.items()])
    sorting_rsm = pd.DataFrame([{"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf,
                                 "seed": s, "pe_sim": math.inf, "a_p": 2.0, "a_p_other": 3.0,
                                 "rsm": 0.3 if paper else 0.0} for s in (0, 1)])
    # noisy training: the lateral spread falls with 1/Pe_train and levels off below 500
    spread = dict(zip(NOISY_PE, [2.0, 1.5, 1.3, 1.1, 1.0, 0.9, 0.88, 0.87], strict=True))
    noisy_summary = pd.concat([
        _summary(100.0, lambda a, p=p: 2.0 + (10 / p if paper else -10 / p), lambda a: 0.1,
                 y_std=spread[p] if paper else 1.0 + 100 / p, pe_train=p)
        for p in NOISY_PE])
    ladder = [math.inf, 1e4, 1e3, 1e2]
    noisy_esm = pd.concat([_esm(100.0, 0.2 + 0.1 * i if paper else 0.5 - 0.1 * i, pe_train=p)
                           for i, p in enumerate(ladder)])
    static_summary = pd.concat([
        _summary(math.inf, (lambda a: 2.5 + 0.001 * a) if paper else v_shape, lambda a: 0.01,
                 omega=0.0),
        _summary(math.inf, lambda a: 2.0 + abs(a - 0.6), lambda a: 0.01, omega=1.0)])
    static_esm = pd.concat([_esm(math.inf, 0.05 if paper else 0.5, omega=0.0),
                            _esm(math.inf, 0.5, omega=1.0)])
    y = np.linspace(0.0, 12.0 if paper else 2.0, 5)
    paths = pd.DataFrame([{"omega": 0.0, "pe_train": math.inf, "seed": s, "kind": "greedy",
                           "x": float(i), "y": float(v)} for s in (0, 1)
                          for i, v in enumerate(y)])
    opt = pd.DataFrame({"omega": [0.5, 1, 2, 4], "pe_train": [math.inf] * 4, "seed": [0] * 4,
                        "ratio": [1.0, 1.01, 0.995, 1.019] if paper else [1.0, 1.05, 1.0, 1.0]})
    return ClaimInputs({"sorting": StudyTables(sorting_summary, sorting_esm, sorting_rsm),
                        "noisy_training": StudyTables(noisy_summary, noisy_esm),
                        "static": StudyTables(static_summary, static_esm)}, opt, paths)


def _claim_ids():
    from sabp.claims import CLAIMS

    return [c.id for c in CLAIMS]


@pytest.mark.parametrize("claim_id", _claim_ids())
def test_each_claim_holds_on_the_papers_shape_and_fails_against_it(claim_id):
    from sabp.claims import CLAIMS

    c = next(c for c in CLAIMS if c.id == claim_id)
    values, holds = c.check(_inputs(paper=True))
    assert values and all(holds), (c.claim, values)
    if c.criterion.startswith("paper:"):  # reported, not tested
        return
    values, holds = c.check(_inputs(paper=False))
    assert values and not all(holds), (c.claim, values)


def test_claim_ids_are_unique_and_every_claim_names_its_studies():
    from sabp.claims import CLAIMS

    ids = [c.id for c in CLAIMS]
    assert len(set(ids)) == len(ids)
    assert all(c.studies for c in CLAIMS)
    # the claims rule's inputs (workflow/rules/metrics.smk) are the studies the claims read
    assert {s for c in CLAIMS for s in c.studies} - {"optimality"} == set(wg.CLAIM_STUDIES)
    table = claim_rows(_inputs(paper=True).studies, _inputs(paper=True).optimality,
                       _inputs(paper=True).paths)
    assert table["id"].tolist() == ids


def test_a_verdict_that_differs_between_seeds_shows_each_seed():
    """Claim 1 per run: one run within 2 %, one outside; the row names both values."""
    opt = pd.DataFrame({"omega": [1.0, 1.0], "pe_train": [math.inf] * 2, "seed": [0, 1],
                        "ratio": [1.004, 1.05]})
    row = claim_rows({}, opt, None).set_index("id").loc["1"]
    assert not row["holds"] and row["seeds_holding"] == 1 and row["n_seeds"] == 2
    assert row["per_seed"] == "0.004; 0.05"


# --- the claims under each reading (sabp.claims.reading_rows) --------------------------------
def _v_shape(a):
    return 2.0 + abs(a - 0.6)


def test_readings_split_the_tables_by_cell_and_never_mix_their_seeds():
    """Two cells of one study (the default, and noise_reading = paper): the claim holds in
    one and not in the other; claims.csv (claim_rows) sees the default cell only."""
    default = _summary(math.inf, _v_shape, lambda a: 0.01 * a)
    paper = _summary(math.inf, lambda a: 2.0 + a, lambda a: 0.01).assign(
        noise_reading="paper")  # monotonic: no interior minimum
    summary = pd.concat([default, paper], ignore_index=True)
    studies = {"sorting": StudyTables(summary=summary)}
    from sabp.claims import reading_rows

    table = reading_rows(studies, None, None, physics={}, training={})
    minimum = table[table["id"] == "2a"].set_index("noise_reading")
    assert minimum.loc["rescaled", "verdict"] == "reproduced"
    assert minimum.loc["paper", "verdict"] == "not reproduced"
    assert (minimum["n_seeds"] == 2).all()  # each cell its own two seeds
    assert minimum.loc["paper", "reading"] == "paper, xy_phase_goal, lambda=0.607"
    assert set(table["state_input"]) == {"xy_phase_goal"}
    # claims.csv: the default cell's seeds only (a mix would fail the claim)
    row = _by_claim(claim_rows(studies, None, None))[
        ("2 Fig.4a interior minimum of <T_w>(a_p)", "a*_p")]
    assert row.holds and row.n_seeds == 2


def test_a_reading_is_resolved_from_the_config_and_the_cell():
    from sabp.claims import reading_of

    cell = (("barrier_strength", 0.0607), ("state_input", "xy_phase"))
    got = reading_of(cell, {"friction_ratio": 0.1}, {"episodes": 5})
    assert got["barrier_strength"] == pytest.approx(0.0607)
    assert got["state_input"] == "xy_phase" and got["noise_reading"] == "rescaled"
    assert reading_of((), {"noise_reading": "paper_rates"}, {})["noise_reading"] == "paper_rates"
    # an axis that is no reading is named in the label
    assert reading_of((("sigma", 8.0),), {}, {})["reading"].endswith("sigma=8")


def test_a_claim_that_holds_in_some_seeds_says_how_many():
    from sabp.claims import reading_rows

    good = _summary(math.inf, _v_shape, lambda a: 0.01, seeds=(0, 1))
    bad = _summary(math.inf, lambda a: 2.0 + a, lambda a: 0.01, seeds=(2,))
    cell = pd.concat([good, bad], ignore_index=True).assign(barrier_strength=0.0607)
    table = reading_rows({"sorting": StudyTables(summary=cell)}, None, None, {}, {})
    assert table.set_index("id").loc["2a", "verdict"] == "2 of 3"
    assert table.set_index("id").loc["2b", "verdict"] == "reported"


def test_reading_trainings_has_one_column_per_quantity():
    """An axis that is also a reading's quantity (noise_reading in a cell) appears once, with
    the resolved value (the default's where the cell does not set it)."""
    from sabp.claims import reading_trainings

    success = pd.DataFrame({"omega": 1.0, "pe_train": [math.inf, 100.0], "seed": 0,
                            "noise_reading": [None, "paper"], "entropy_weight": [None, 0.01],
                            "success_last": [1.0, 0.9], "n_episodes": 20})
    runs = reading_trainings(success, None, {}, {})
    assert runs.columns.is_unique
    assert runs["noise_reading"].tolist() == ["rescaled", "paper"]
    assert runs["reading"].tolist()[1] == "paper, xy_phase_goal, lambda=0.607, entropy_weight=0.01"
