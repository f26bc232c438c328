import functools
import math

import numpy as np
import pandas as pd
import pytest

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.claims import (
    CLAIMS,
    ClaimInputs,
    ClaimSettings,
    StudyTables,
    claim_rows,
    interval_verdict,
)
from sabp.readings import reading_rows

RADII = [0.2, 0.4, 0.5, 0.6, 0.8, 1.0, 2.0, 3.0]
SEEDS = (0, 1, 2)


def _summary(pe_sim, t_of_a, std_of_a, y_std=1.0, pe_train=math.inf, omega=1.0, seeds=SEEDS,
             tails=(0.0, 0.0), frac_wall=lambda a: 1.0):
    """Summary rows; ``tails``: the extra width of the right and left tails (q90 - q50 and
    q50 - q10 beyond 1.28 std each). A seed's values differ by a small jitter, so that the
    intervals over seeds are not of zero width."""
    rows = []
    for seed in seeds:
        jitter = 1e-3 * (seed - 1)
        for a in RADII:
            t, s = t_of_a(a) + jitter, std_of_a(a)
            rows.append({"noise_scaling": "fixed", "omega": omega, "pe_train": pe_train,
                         "seed": seed, "pe_sim": pe_sim, "a_p": a, "T_w_mean": t,
                         "T_w_std": s, "T_w_sem": 0.001, "Y_w_mean": 0.0,
                         "Y_w_std": y_std + jitter, "frac_wall": frac_wall(a),
                         "frac_target": 1.0, "T_w_q10": t - 1.28 * s - tails[1],
                         "T_w_q50": t, "T_w_q90": t + 1.28 * s + tails[0]})
    return pd.DataFrame(rows)


def _esm(pe_sim, value, pe_train=math.inf, omega=1.0, seeds=SEEDS):
    return pd.DataFrame([{"noise_scaling": "fixed", "omega": omega, "pe_train": pe_train,
                          "seed": s, "pe_sim": pe_sim, "a_p": a,
                          "esm": value + 1e-3 * (s - 1)}
                         for s in seeds for a in RADII])


def _row(table, claim_id):
    return table.set_index("id").loc[claim_id]


# --- the interval and the verdict ------------------------------------------------------------
@pytest.mark.parametrize("test, low, high, practical, verdict", [
    ("direction", 0.01, 0.2, 0.05, "reproduced"),  # excludes 0 in the paper's direction
    ("direction", -0.2, -0.01, 0.05, "contradicted"),  # excludes it the other way
    ("direction", -0.02, 0.03, 0.05, "contradicted"),  # bounded below the practical size
    ("direction", -0.02, 0.3, 0.05, "undecided"),  # contains 0, reaches a practical size
    ("direction", -0.02, 0.03, None, "undecided"),  # no practical size: contains 0
    ("equivalence", -0.05, 0.1, 0.15, "reproduced"),  # within the tolerance
    ("equivalence", 0.2, 0.4, 0.15, "contradicted"),  # wholly outside it
    ("equivalence", 0.1, 0.3, 0.15, "undecided"),  # across its edge
    ("direction", math.nan, math.nan, 0.05, "undecided"),  # no interval
])
def test_interval_verdict_has_three_outcomes(test, low, high, practical, verdict):
    assert interval_verdict(test, low, high, practical)[0] == verdict


def test_a_vote_over_seeds_is_not_the_verdict():
    """Claim 5b: 4 of 5 seeds show the fall, but the interval decides: the mean fall is
    clearly positive and above the practical size."""
    summary = _summary(math.inf, lambda a: 2.0, lambda a: 0.01, seeds=range(5))
    values = {math.inf: [0.7, 0.71, 0.69, 0.70, 0.70], 10.0: [0.6, 0.62, 0.59, 0.72, 0.6]}
    esm = pd.DataFrame([{"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf,
                         "seed": s, "pe_sim": p, "a_p": 1.0, "esm": v[s]}
                        for p, v in values.items() for s in range(5)])
    row = _row(claim_rows({"sorting": StudyTables(summary=summary, esm=esm)}, None, None),
               "5b")
    assert row["seeds_holding"] == 4 and row["n_seeds"] == 5
    assert row["ci_low"] > 0 and row["verdict"] == "reproduced"
    assert row["effect"] == pytest.approx(np.mean([0.1, 0.09, 0.1, -0.02, 0.1]))


# --- every claim: reproduced on data shaped like the paper's, not on data against it -------
NOISY_PE = [math.inf, 1e4, 5000.0, 2000.0, 1e3, 500.0, 200.0, 1e2]


def _v_shape(a):
    return 2.0 + abs(a - 0.6)


def _inputs(paper: bool) -> ClaimInputs:
    def shape(a):
        return _v_shape(a) if paper else 2.0 + a

    sorting_summary = pd.concat([
        _summary(math.inf, shape, (lambda a: 0.01 * a) if paper else (lambda a: 0.01)),
        # noise: a tail to the right (paper), or a symmetric broadening
        _summary(100.0, lambda a: shape(a) + 0.05, lambda a: 0.1 * a,
                 tails=(0.2, 0.0) if paper else (0.0, 0.0))])
    if not paper:
        sorting_summary["Y_w_mean"] = 3.0
    esm_by_pe_sim = {math.inf: 0.8, 100.0: 0.5, 10.0: 0.2} if paper else {
        math.inf: 0.2, 100.0: 0.5, 10.0: 0.8}
    sorting_esm = pd.concat([_esm(p, v) for p, v in esm_by_pe_sim.items()])
    sorting_rsm = pd.DataFrame([{"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf,
                                 "seed": s, "pe_sim": math.inf, "a_p": 2.0, "a_p_other": 3.0,
                                 "rsm": (0.5 if paper else 0.03) + 0.01 * s} for s in SEEDS])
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
        _summary(math.inf, (lambda a: 2.5 + 0.001 * a) if paper else _v_shape, lambda a: 0.01,
                 omega=0.0),
        _summary(math.inf, _v_shape, lambda a: 0.01, omega=1.0)])
    static_esm = pd.concat([_esm(math.inf, 0.05 if paper else 0.5, omega=0.0),
                            _esm(math.inf, 0.5, omega=1.0)])
    y = np.linspace(0.0, 12.0 if paper else 2.0, 5)
    paths = pd.DataFrame([{"omega": 0.0, "pe_train": math.inf, "seed": s, "kind": "greedy",
                           "x": float(i), "y": float(v) + 0.1 * s} for s in SEEDS
                          for i, v in enumerate(y)])
    opt = pd.DataFrame({"omega": [0.5, 1, 2, 4], "pe_train": [math.inf] * 4, "seed": [0] * 4,
                        "ratio": [1.0, 1.01, 0.995, 1.005] if paper else [1.03, 1.05, 1.04,
                                                                           1.06]})
    return ClaimInputs({"sorting": StudyTables(sorting_summary, sorting_esm, sorting_rsm),
                        "noisy_training": StudyTables(noisy_summary, noisy_esm),
                        "static": StudyTables(static_summary, static_esm)}, opt, paths)


@functools.cache
def _table(paper: bool) -> pd.DataFrame:
    inputs = _inputs(paper)
    return claim_rows(inputs.studies, inputs.optimality, inputs.paths)


@pytest.mark.parametrize("claim_id", [c.id for c in CLAIMS])
def test_each_claim_is_reproduced_on_the_papers_shape_and_not_against_it(claim_id):
    c = next(c for c in CLAIMS if c.id == claim_id)
    if claim_id == "2b":  # a value: 1.98 within 1 % (the shapes above are not the paper's)
        return
    paper = _row(_table(paper=True), claim_id)
    assert paper["verdict"] == "reproduced", (c.claim, paper["per_seed"], paper["reason"])
    against = _row(_table(paper=False), claim_id)
    assert against["verdict"] == "contradicted", (c.claim, against["per_seed"],
                                                  against["reason"])


def test_the_fastest_time_is_an_equivalence_with_the_papers_value():
    summary = _summary(math.inf, lambda a: 1.98 + 0.5 * abs(a - 0.6), lambda a: 0.01)
    row = _row(claim_rows({"sorting": StudyTables(summary=summary)}, None, None), "2b")
    assert row["test"] == "equivalence" and row["verdict"] == "reproduced"
    summary["T_w_mean"] -= 0.2  # 1.78: the rotating barrier speeds the particle up
    row = _row(claim_rows({"sorting": StudyTables(summary=summary)}, None, None), "2b")
    assert row["verdict"] == "contradicted"


def test_every_claim_row_carries_its_interval_and_the_papers_words():
    table = _table(paper=True)
    assert table["id"].tolist() == [c.id for c in CLAIMS]
    assert (table["ci_low"] <= table["effect"]).all() and (
        table["effect"] <= table["ci_high"]).all()
    assert table["quote"].str.len().gt(20).all() and table["line"].gt(0).all()
    assert set(table["verdict"]) <= {"reproduced", "contradicted", "undecided"}


def test_claim_ids_are_unique_and_every_claim_names_its_studies():
    ids = [c.id for c in CLAIMS]
    assert len(set(ids)) == len(ids)
    assert all(c.studies for c in CLAIMS)
    # the claims rule's inputs (workflow/rules/metrics.smk) are the studies the claims read
    assert {s for c in CLAIMS for s in c.studies} - {"optimality"} == set(wg.CLAIM_STUDIES)


def test_the_paper_line_of_each_claim_holds_its_words():
    """Each claim quotes the paper: the quote's first words are on the line it names."""
    from pathlib import Path

    tex = Path(__file__).resolve().parents[2] / "shared" / "paper" / "rotating-barrier-paper.tex"
    if not tex.exists():
        pytest.skip("the paper's source is not beside this checkout")
    lines = tex.read_text().splitlines()
    for c in CLAIMS:
        words = c.quote.split()[:3]
        text = lines[c.line - 1]
        assert all(w.strip(",.") in text for w in words if w.isalpha()), (c.id, words)


# --- the fairer statistics, each on a table where it must hold and one where it must fail ---
def test_5a_tells_a_right_tail_from_a_symmetric_broadening():
    free = _summary(math.inf, _v_shape, lambda a: 0.01)

    def verdict(tails, std=lambda a: 0.1):
        noisy = _summary(100.0, _v_shape, std, tails=tails)
        return _row(claim_rows({"sorting": StudyTables(summary=pd.concat([free, noisy]))},
                               None, None), "5a")

    assert verdict((0.2, 0.0))["verdict"] == "reproduced"
    symmetric = verdict((0.0, 0.0))  # wider, but as much to the left as to the right
    assert symmetric["verdict"] == "contradicted"
    assert abs(symmetric["effect"]) < 1e-9


def test_5a_counts_only_radii_that_arrive_in_both():
    free = _summary(math.inf, _v_shape, lambda a: 0.01,
                    frac_wall=lambda a: 0.0 if a < 0.5 else 1.0)
    free.loc[free["frac_wall"] == 0, ["T_w_q10", "T_w_q50", "T_w_q90"]] = math.nan
    noisy = _summary(100.0, _v_shape, lambda a: 0.1, tails=(0.2, 0.0))
    row = _row(claim_rows({"sorting": StudyTables(summary=pd.concat([free, noisy]))},
                          None, None), "5a")
    assert row["verdict"] == "reproduced" and row["effect"] == pytest.approx(0.2, abs=1e-3)


def test_2a_needs_both_branches_and_2c_places_the_minimum():
    def rows(shape, frac_wall=lambda a: 1.0):
        s = _summary(math.inf, shape, lambda a: 0.01, frac_wall=frac_wall)
        t = claim_rows({"sorting": StudyTables(summary=s)}, None, None)
        return _row(t, "2a"), _row(t, "2c")

    branches, location = rows(_v_shape)
    assert branches["verdict"] == "reproduced" and location["verdict"] == "reproduced"
    branches, location = rows(lambda a: 2.0 + a)  # ascending only: no descending branch
    assert branches["verdict"] == "contradicted" and location["verdict"] == "contradicted"
    branches, location = rows(lambda a: 2.0 + abs(a - 1.0))  # both branches, minimum at 1
    assert branches["verdict"] == "reproduced" and location["verdict"] == "contradicted"
    # the small radii that barely arrive do not make a descending branch
    branches, _ = rows(lambda a: 2.0 + a - (3.0 if a < 0.5 else 0.0),
                       frac_wall=lambda a: 0.1 if a < 0.5 else 1.0)
    assert branches["verdict"] == "contradicted"


def test_4b_needs_an_overlap_above_the_stated_fraction():
    def verdict(rsm, overlap=0.2):
        r = pd.DataFrame([{"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf,
                           "seed": s, "pe_sim": math.inf, "a_p": 2.0, "a_p_other": 3.0,
                           "rsm": rsm + 0.01 * s} for s in SEEDS])
        return _row(claim_rows({"sorting": StudyTables(rsm=r)}, None, None,
                               settings=ClaimSettings(overlap=overlap)), "4b")["verdict"]

    assert verdict(0.5) == "reproduced"
    assert verdict(0.03) == "contradicted"  # one shared bin is not an overlap
    assert verdict(0.03, overlap=0.01) == "reproduced"


def test_8b_reads_the_radii_at_the_wall_only():
    def static(t_static, frac_wall):
        return pd.concat([_summary(math.inf, t_static, lambda a: 0.01, omega=0.0,
                                   frac_wall=frac_wall),
                          _summary(math.inf, _v_shape, lambda a: 0.01, omega=1.0)])

    plateau = static(lambda a: 2.5 + (30.0 if a < 0.5 else 0.001 * a),
                     lambda a: 0.05 if a < 0.5 else 1.0)
    row = _row(claim_rows({"static": StudyTables(summary=plateau)}, None, None), "8b")
    assert row["verdict"] == "reproduced"  # the slow radii with a few arrivals do not count
    every = static(lambda a: 2.5 + (30.0 if a < 0.5 else 0.001 * a), lambda a: 1.0)
    row = _row(claim_rows({"static": StudyTables(summary=every)}, None, None), "8b")
    assert row["verdict"] == "contradicted"


def test_a_seed_without_wall_arrivals_has_no_value_and_does_not_crash():
    summary = _summary(math.inf, _v_shape, lambda a: 0.01, seeds=(0,))
    summary["frac_wall"] = 0.0
    summary["T_w_mean"] = math.nan
    row = _row(claim_rows({"sorting": StudyTables(summary=summary)}, None, None), "2a")
    assert row["verdict"] == "undecided" and math.isnan(row["effect"])


def test_claim_1_counts_runs_and_names_each():
    opt = pd.DataFrame({"omega": [1.0, 1.0], "pe_train": [math.inf] * 2, "seed": [0, 1],
                        "ratio": [1.004, 1.05]})
    row = _row(claim_rows({}, opt, None), "1")
    assert row["seeds_holding"] == 1 and row["n_seeds"] == 2
    assert row["per_seed"] == "0.016; -0.03"
    assert row["verdict"] == "undecided"


# --- settings ---------------------------------------------------------------------------------
@pytest.mark.parametrize("key, value", [("level", 1.0), ("level", 0.3), ("esm", 0.0),
                                        ("overlap", 1.5), ("min_wall_fraction", 0.0),
                                        ("correlation", -0.1)])
def test_a_claim_setting_out_of_range_is_rejected_naming_it(key, value):
    with pytest.raises(ValueError, match=f"claims.{key}"):
        ClaimSettings.from_dict({key: value})
    with pytest.raises(ValueError, match="unknown"):
        ClaimSettings.from_dict({"levle": 0.9})


def test_the_config_check_rejects_a_bad_claim_setting_before_any_job():
    config = {"physics": {}, "studies": {}, "claims": {"level": 1.2}}
    with pytest.raises(wg.ConfigError, match="claims.level"):
        sabp_config.check_config(config)


def test_the_schema_and_the_claim_settings_agree():
    """Every ClaimSettings field is in the schema's claims section with the same default."""
    from dataclasses import fields

    section = sabp_config.config_schema()["properties"]["claims"]["properties"]
    assert set(section) == {f.name for f in fields(ClaimSettings)}
    for f in fields(ClaimSettings):
        assert section[f.name]["default"] == f.default, f.name


# --- the claims under each reading (sabp.readings.reading_rows) --------------------------------
def test_readings_split_the_tables_by_cell_and_never_mix_their_seeds():
    """Two cells of one study (the default, and noise_reading = paper): the claim holds in
    one and not in the other; claims.csv (claim_rows) sees the default cell only."""
    default = _summary(math.inf, _v_shape, lambda a: 0.01 * a)
    paper = _summary(math.inf, lambda a: 2.0 + a, lambda a: 0.01).assign(
        noise_reading="paper")  # monotonic: no interior minimum
    summary = pd.concat([default, paper], ignore_index=True)
    studies = {"sorting": StudyTables(summary=summary)}
    table = reading_rows(studies, None, None, physics={}, training={})
    minimum = table[table["id"] == "2a"].set_index("noise_reading")
    assert minimum.loc["paper_rates", "verdict"] == "reproduced"
    assert minimum.loc["paper", "verdict"] == "contradicted"
    assert (minimum["n_seeds"] == 3).all()  # each cell its own three seeds
    assert minimum.loc["paper", "reading"] == "paper, xy_phase_goal, lambda=0.607"
    assert set(table["state_input"]) == {"xy_phase_goal"}
    assert {"effect", "ci_low", "ci_high", "verdict"} <= set(table.columns)
    # claims.csv: the default cell's seeds only (a mix would fail the claim)
    row = _row(claim_rows(studies, None, None), "2a")
    assert row["verdict"] == "reproduced" and row["n_seeds"] == 3


def test_a_reading_is_resolved_from_the_config_and_the_cell():
    from sabp.readings import reading_of

    cell = (("barrier_strength", 0.0607), ("state_input", "xy_phase"))
    got = reading_of(cell, {"friction_ratio": 0.1}, {"episodes": 5})
    assert got["barrier_strength"] == pytest.approx(0.0607)
    assert got["state_input"] == "xy_phase" and got["noise_reading"] == "paper_rates"
    assert reading_of((), {"noise_reading": "rescaled"}, {})["noise_reading"] == "rescaled"
    # an axis that is no reading is named in the label
    assert reading_of((("sigma", 8.0),), {}, {})["reading"].endswith("sigma=8")


def test_reading_trainings_has_one_column_per_quantity():
    """An axis that is also a reading's quantity (noise_reading in a cell) appears once, with
    the resolved value (the default's where the cell does not set it)."""
    from sabp.readings import reading_trainings

    success = pd.DataFrame({"omega": 1.0, "pe_train": [math.inf, 100.0], "seed": 0,
                            "noise_reading": [None, "paper"], "entropy_weight": [None, 0.01],
                            "success_last": [1.0, 0.9], "n_episodes": 20})
    runs = reading_trainings(success, None, {}, {})
    assert runs.columns.is_unique
    assert runs["noise_reading"].tolist() == ["paper_rates", "paper"]
    assert runs["reading"].tolist()[1] == "paper, xy_phase_goal, lambda=0.607, entropy_weight=0.01"


def test_the_stokes_studies_are_readings_of_their_claim_studies(tmp_path):
    """stokes_sorting's tables are read as the sorting study's under the Stokes friction law:
    a reading of their own in readings.csv, never mixed into claims.csv."""
    from sabp.claims import read_claim_inputs
    from sabp.io import write_parquet

    fixed = pd.concat([_summary(math.inf, _v_shape, lambda a: 0.01),
                       _summary(100.0, _v_shape, lambda a: 0.1, tails=(0.2, 0.0))])
    stokes = pd.concat([_summary(math.inf, _v_shape, lambda a: 0.01),
                        _summary(100.0, _v_shape, lambda a: 0.1)])  # symmetric: no 5a
    files = []
    for study, table in (("sorting", fixed), ("stokes_sorting", stokes)):
        path = tmp_path / study / "summary.parquet"
        path.parent.mkdir()
        write_parquet(table, path, {})
        files.append(str(path))
    studies, _, _ = read_claim_inputs(files, [], [])
    assert set(studies) == {"sorting"}
    table = reading_rows(studies, None, None, {}, {}).set_index(["friction_law", "id"])
    assert table.loc[("fixed", "5a"), "verdict"] == "reproduced"
    assert table.loc[("stokes", "5a"), "verdict"] == "contradicted"
    assert table.loc[("stokes", "5a"), "reading"].endswith("stokes friction")
    assert _row(claim_rows(studies, None, None), "5a")["verdict"] == "reproduced"
