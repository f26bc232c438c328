"""sabp.workflow_grid: expansion of the studies into jobs, dedupe, paths, key parsing."""

import math
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.figures import load_registry
from sabp.params import PhysicsParams, TrainingParams
from sabp.run import training_seed_sequence
from tests.conftest import effective_config

REPO = Path(__file__).resolve().parents[1]


def load(name):
    return sabp_config.coerce_numbers(yaml.safe_load((REPO / "config" / name).read_text()))


def test_coerce_numbers_reads_scientific_notation():
    cfg = {"a": "1e2", "b": ["1e-4", "inf", "pi", 5], "c": {"d": "2.5E+3"}, "e": "auto"}
    assert sabp_config.coerce_numbers(cfg) == {"a": 100.0, "b": [1e-4, "inf", "pi", 5],
                                      "c": {"d": 2500.0}, "e": "auto"}


def test_keys_are_canonical_and_shared_jobs_dedupe():
    cfg = {"studies": {
        "sorting": {"omega": [1.0], "pe_train": ["inf"], "pe_sim": ["inf", 100],
                    "a_p": [0.30000000000000004, 1], "seeds": [0]},
        "static": {"omega": [0, 1], "pe_train": [float("inf")], "pe_sim": ["inf"],
                   "a_p": [0.3, 1.0], "seeds": [0]},
    }}
    keys = wg.rollout_keys(cfg)
    paths = [wg.rollout_file(k) for k in keys]
    assert len(paths) == len(set(paths)) == 6  # (w=1, inf, inf) radii shared by both studies
    assert "results/rollouts/omega=1/pe_train=inf/seed=0/pe_sim=100/a_p=0.3/rollout.parquet" \
        in paths
    assert [r.path for r in wg.run_keys(cfg)] == ["omega=0/pe_train=inf/seed=0",
                                                  "omega=1/pe_train=inf/seed=0"]
    assert len(wg.rollout_keys(cfg, "sorting")) == 4


def test_dense_subgrid_shares_omega_pe_sim_and_seeds():
    spec = {"omega": [1], "pe_train": ["inf", 100], "pe_sim": [100], "a_p": [1, 2],
            "seeds": [0, 1], "dense": {"pe_train": ["inf", 500], "a_p": [1]}}
    keys = wg.study_rollouts("noisy_training", spec)
    pairs = {(k.group.run.pe_train, k.a_p, k.group.run.seed) for k in keys}
    assert pairs == {(p, a, s) for p in (math.inf, 100.0) for a in (1.0, 2.0) for s in (0, 1)} \
        | {(500.0, 1.0, s) for s in (0, 1)}


def test_stokes_rollouts_have_their_own_root_but_not_without_noise():
    spec = {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf", 10], "a_p": [1], "seeds": [0]}
    keys = wg.study_rollouts("stokes_sorting", spec)  # noise_scaling defaults to stokes
    files = sorted(wg.rollout_file(k) for k in keys)
    assert files == [
        "results/rollouts/omega=1/pe_train=inf/seed=0/pe_sim=inf/a_p=1/rollout.parquet",
        "results/rollouts_stokes/omega=1/pe_train=inf/seed=0/pe_sim=10/a_p=1/rollout.parquet",
    ]
    # the training run is the same as the fixed-scaling one
    assert {k.group.run for k in keys} == {wg.RunKey(1.0, math.inf, 0)}


def test_path_builders_and_key_parsing_round_trip():
    run = wg.RunKey(0.25, 1e4, 2)
    group = wg.GroupKey(run, 100.0, "stokes")
    assert wg.train_file(run, "policy.npz") == \
        "results/train/omega=0.25/pe_train=10000/seed=2/policy.npz"
    assert wg.paths_file(run) == "results/paths/omega=0.25/pe_train=10000/seed=2/paths.parquet"
    assert wg.astar_file(run.astar) == "results/astar/omega=0.25/path.parquet"
    key = wg.RolloutKey(group, 0.6)
    cols = wg.key_columns("/tmp/x/" + wg.rollout_file(key))
    assert cols == {"noise_scaling": "stokes", "omega": 0.25, "pe_train": 1e4, "seed": 2,
                    "pe_sim": 100.0, "a_p": 0.6}
    assert wg.group_from_dir(wg.group_dir(group)) == group
    assert wg.RunKey(0.5, math.inf, 0).omega_rad == math.pi / 2


def test_paper_config_grid():
    cfg = load("config.yaml")
    # every study but learners (config/learners.yaml: too long for the default budget)
    assert set(cfg["studies"]) == set(wg.STUDIES) - {"learners", "stokes_noisy_training"}
    assert len(cfg["studies"]["sorting"]["a_p"]) == 50
    assert cfg["studies"]["sorting"]["a_p"][-1] == 5.0
    runs = wg.run_keys(cfg)
    assert len(runs) == 39
    assert len(wg.rollout_keys(cfg)) == 1962
    assert {r.omega for r in runs} == {0.0, 0.25, 0.5, 1.0, 2.0, 4.0}
    # every study's rows are a subset of the whole job set; shared jobs appear once
    total = sum(len(wg.rollout_keys(cfg, s)) for s in cfg["studies"])
    assert total > len(wg.rollout_keys(cfg))


def test_learner_budget_config_is_the_acceptance_run_at_each_budget():
    # config/learner-budget.yaml: config/learner.yaml's trainings times the episodes axis
    budget, acceptance = load("learner-budget.yaml"), load("learner.yaml")
    runs = wg.run_keys(budget)
    episodes = {dict(r.axes)["episodes"] for r in runs}
    assert episodes == {1000, 2500, 5000, 7500, 10000}
    base = {(r.omega, r.pe_train, r.seed) for r in wg.run_keys(acceptance)}
    for n in episodes:
        assert {(r.omega, r.pe_train, r.seed) for r in runs
                if dict(r.axes)["episodes"] == n} == base
    assert len(runs) == len(base) * len(episodes)


def test_radii_of_group_is_the_union_over_studies():
    cfg = {"studies": {
        "trajectories": {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1],
                         "seeds": [0]},
        "omega_scan": {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [2, 3],
                       "seeds": [0]},
    }}
    group = wg.GroupKey(wg.RunKey(1.0, math.inf, 0), math.inf)
    assert wg.radii_of_group(cfg, group) == [1.0, 2.0, 3.0]
    assert [k.a_p for k in wg.rollout_keys(cfg, "trajectories")] == [1.0]


def test_read_with_keys_adds_path_keys_as_leading_columns(tmp_path):
    import pandas as pd

    files = []
    for seed in (0, 1):
        f = tmp_path / wg.paths_file(wg.RunKey(0.5, math.inf, seed))
        f.parent.mkdir(parents=True)
        pd.DataFrame({"t": [0.0, 0.1], "y": [float(seed), 2.0]}).to_parquet(f)
        files.append(str(f))
    df = wg.read_with_keys(files)
    assert list(df.columns) == ["omega", "pe_train", "seed", "t", "y"]
    assert df["seed"].tolist() == [0, 0, 1, 1]
    assert df["y"].tolist() == [0.0, 2.0, 1.0, 2.0]
    assert df["pe_train"].map(math.isinf).all() and (df["omega"] == 0.5).all()
    assert wg.read_with_keys([]).empty


def test_a_file_column_named_like_a_path_key_keeps_the_key(tmp_path):
    """A training log has an entropy_weight column (the schedule's value per episode); in a
    run whose entropy_weight is an axis the path's value is the key, the log's column is
    renamed, and final_success still finds one run per path."""
    import pandas as pd

    from sabp.run import LOG_COLUMNS
    from sabp.study_tables import final_success

    files = []
    for cell in ((), (("entropy_weight", 0.01),)):
        key = wg.RunKey(1.0, math.inf, 0, axes=cell)
        f = tmp_path / wg.train_dir(key) / "train_log.parquet"
        f.parent.mkdir(parents=True)
        log = pd.DataFrame({c: [0.0, 0.0] for c in LOG_COLUMNS})
        log["episode"] = [0, 1]
        log["success_rate"] = [0.0, 1.0]
        log["entropy_weight"] = [0.02, 0.01]
        log.to_parquet(f)
        files.append(str(f))
    df = wg.read_with_keys(files)
    assert df["logged_entropy_weight"].tolist() == [0.02, 0.01, 0.02, 0.01]
    assert df["entropy_weight"].iloc[2:].tolist() == [0.01, 0.01]
    assert df["entropy_weight"].iloc[:2].isna().all()  # the default cell has no such key
    runs = final_success(df, last=1)
    assert len(runs) == 2 and (runs["success_last"] == 1.0).all()


# --------------------------------------------------------------------------------------------
# check_config: NaN by key, the schema, and the rules across keys
# --------------------------------------------------------------------------------------------
def _schema_validate(cfg):
    sabp_config.validate_config(cfg, sabp_config.config_schema(REPO / "config" / "schema.yaml"))


def _tiny_with(**changes):
    cfg = load("tiny.yaml")
    for dotted, value in changes.items():
        *parents, last = dotted.split("__")
        d = cfg
        for k in parents:
            d = d.setdefault(k, {})
        d[last] = value
    return cfg


@pytest.mark.parametrize("changes,message", [
    ({"metrics__t_min": 5.0, "metrics__t_max": 4.0}, r"metrics.t_min \(5.0\) must be below"),
    ({"physics__decision_dt": 30.0}, r"physics.decision_dt \(30\) must be at most physics.t_max"),
    ({"plots__settings__hist_radii": [2.0, 7.5]},
     r"plots.settings.hist_radii \[7.5\] are not radii of the study sorting"),
    ({"training__a_p": math.nan}, r"training.a_p is NaN"),
    ({"studies__sorting__pe_sim": ["inf", math.nan]}, r"studies.sorting.pe_sim\[1\] is NaN"),
    # a rule of the solver's that its schema cannot express, without claim 6 too
    ({"noise_optimum__pe": [100], "noise_optimum__psi_nodes": 10},
     r"noise_optimum.psi_nodes must be odd"),
])
def test_check_config_names_the_key(changes, message):
    with pytest.raises(wg.ConfigError, match=message):
        sabp_config.check_config(_tiny_with(**changes), _schema_validate)


@pytest.mark.parametrize(("changes", "message"), [
    ({"training__restarts": 0}, "restarts"),
    ({"training__restarts": 2, "training__pilot_evaluations": 0}, "pilot_evaluations"),
    ({"training__restarts": 2, "training__pilot_episodes": 21},  # tiny: 20 episodes
     r"training.pilot_episodes must be an integer in \[1, training.episodes = 20\]"),
])
def test_bad_restart_settings_stop_the_config_before_any_job(changes, message):
    from snakemake.exceptions import WorkflowError

    with pytest.raises((wg.ConfigError, WorkflowError), match=message):
        sabp_config.check_config(_tiny_with(**changes), _schema_validate)


def test_hist_radii_default_is_checked_too():
    cfg = _tiny_with()
    del cfg["plots"]["settings"]["hist_radii"]  # the schema's default [2, 3]; tiny has 1, 2
    with pytest.raises(wg.ConfigError, match=r"hist_radii \[3.0\]"):
        sabp_config.check_config(cfg, _schema_validate)


@pytest.mark.parametrize("changes", [
    {"training__a_p": math.inf}, {"physics__U0": math.inf}, {"physics__wall_x": -math.inf},
    {"metrics__t_max": math.inf}, {"studies__sorting__a_p": [1.0, math.inf]},
    {"studies__sorting__omega": [math.inf]}, {"physics__start": [-math.inf, 0.0]},
    {"studies__sorting__pe_sim": [-math.inf]},
])
def test_schema_rejects_infinity_where_it_means_nothing(changes):
    (key,) = changes
    with pytest.raises(wg.ConfigError, match=re.escape(key.replace("__", ".")) + r".*: -?inf"):
        _schema_validate(_tiny_with(**changes))


@pytest.mark.parametrize("key", ["training__a_p", "physics__U0", "physics__alpha",
                                 "metrics__t_max", "studies__sorting__a_p"])
def test_schema_rejects_nan(key):
    """Without check_config's NaN pass, the schema alone stops NaN (it passes `minimum`)."""
    value = [math.nan] if key.startswith("studies") else math.nan
    with pytest.raises(wg.ConfigError, match=re.escape(key.replace("__", "."))):
        _schema_validate(_tiny_with(**{key: value}))


def test_schema_accepts_pe_infinity_as_number_and_text():
    _schema_validate(_tiny_with(studies__sorting__pe_sim=[math.inf, "inf", 100]))


def test_yaml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("metrics: {bins: 21}\nstudies:\n  sorting: {omega: [1, a_p: [1]}\n")
    with pytest.raises(wg.ConfigError, match=r"config.yaml, line 3, column \d+: YAML syntax"):
        sabp_config.check_yaml(str(path))


def test_a_learner_other_than_ours_is_a_path_key_after_the_seed():
    ours, ppo = wg.RunKey(1.0, math.inf, 2), wg.RunKey(1.0, math.inf, 2, "sb3_ppo")
    assert ours.path == "omega=1/pe_train=inf/seed=2"  # today's path
    assert ppo.path == "omega=1/pe_train=inf/seed=2/algorithm=sb3_ppo"
    key = wg.RolloutKey(wg.GroupKey(ppo, 100.0), 0.6)
    assert wg.key_columns(wg.rollout_file(key)) == {
        "omega": 1.0, "pe_train": math.inf, "seed": 2, "algorithm": "sb3_ppo", "pe_sim": 100.0,
        "a_p": 0.6, "noise_scaling": "fixed"}
    # the rules downstream of training see the learner in their seed wildcard
    wc = {"omega": "1", "pe_train": "inf", "seed": "2/algorithm=sb3_ppo", "pe_sim": "100"}
    assert wg.run_from_wildcards(wc) == ppo
    assert wg.group_from_dir(wg.group_dir(key.group)) == key.group  # the rollout rules' group
    assert wg.run_from_wildcards({**wc, "seed": "2"}) == ours
    # a study's learners, else training.algorithm
    spec = {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1], "seeds": [2]}
    cfg = {"training": {"algorithm": "sb3_a2c"}, "studies": {
        "learners": {**spec, "algorithm": ["a2c", "sb3_ppo"]}, "trajectories": spec}}
    assert {r.algorithm for r in wg.run_keys(cfg, "learners")} == {"a2c", "sb3_ppo"}
    assert {r.algorithm for r in wg.run_keys(cfg, "trajectories")} == {"sb3_a2c"}


def test_groups_by_radii_and_rollout_rule_names():
    cfg = load("tiny.yaml")
    keys = wg.rollout_keys(cfg)
    by_radii = wg.groups_by_radii(keys)
    assert {r: len(g) for r, g in by_radii.items()} == {(1.0,): 1, (1.0, 2.0): 5}
    assert sum(len(r) * len(g) for r, g in by_radii.items()) == len(keys)
    # the name depends on the radii only (canonical values, any order)
    assert wg.rollout_rule_name([2, 1.0]) == wg.rollout_rule_name((1.0, 2.0000000000000004))
    assert wg.rollout_rule_name([1.0]) != wg.rollout_rule_name([1.0, 2.0])
    assert wg.rollout_rule_name([1.0]) == "rollout_radius_1"
    assert wg.rollout_rule_name([0.1 * i for i in range(1, 51)]) == "rollout_radii_0p1_to_5_by_0p1"
    odd = [0.2, 0.4, 1.0, 2.5]
    assert re.fullmatch(r"rollout_4_radii_0p2_to_2p5_[0-9a-f]{4}", wg.rollout_rule_name(odd))
    assert wg.rollout_rule_name(odd) != wg.rollout_rule_name([0.2, 0.5, 1.0, 2.5])
    for k in keys:
        assert wg.group_from_dir(wg.group_dir(k.group)) == k.group
        assert re.fullmatch(wg.GROUP_DIR_REGEX, wg.group_dir(k.group))
        assert wg.rollout_file(k).startswith(f"results/{wg.group_dir(k.group)}/a_p=")
    stokes = [k.group for k in keys if k.group.noise_scaling == "stokes"][0]
    assert wg.group_dir(stokes) == "rollouts_stokes/omega=1/pe_train=inf/seed=0/pe_sim=100"


# --- parameter axes ---------------------------------------------------------------------------
AXIS_STUDY = {"omega": [0, 1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1.0],
              "seeds": [0], "physics": {"barrier_strength": [0.7, 0.5]},
              "training": {"entropy_weight": [1e-3]}}


def test_a_physics_axis_is_a_path_key_after_the_seed_and_the_runs_physics():
    keys = wg.study_rollouts("phase", AXIS_STUDY)
    runs = sorted({k.group.run for k in keys})
    assert [r.path for r in runs] == [
        f"omega={w}/pe_train=inf/seed=0/barrier_strength={lam}/entropy_weight=0.001"
        for w in (0, 1) for lam in (0.5, 0.7)]
    run = runs[-1]
    assert run.axes == (("barrier_strength", 0.7), ("entropy_weight", 0.001))
    physics = PhysicsParams.from_dict(run.physics({"sigma": 10.0}))
    assert physics.barrier_strength == pytest.approx(0.7, rel=1e-12)
    assert physics.sigma == 10.0
    assert TrainingParams.from_dict(run.training({})).entropy_weight == 1e-3
    # the A* search: omega and the physics axes only
    assert run.astar == wg.AStarKey(1.0, (("barrier_strength", 0.7),))
    assert wg.astar_file(run.astar) == "results/astar/omega=1/barrier_strength=0.7/path.parquet"
    assert wg.astar_from_wildcards({"astar": "omega=1/barrier_strength=0.7"}) == run.astar
    # one identity: wildcards, paths and table columns give the same key back
    wc = {"omega": "1", "pe_train": "inf", "seed": "0/barrier_strength=0.7/entropy_weight=0.001"}
    assert wg.run_from_wildcards(wc) == run
    rollout = next(k for k in keys if k.group.run == run)
    assert wg.run_from_path(wg.rollout_file(rollout)) == run
    assert wg.group_from_dir(wg.group_dir(rollout.group)) == rollout.group
    assert wg.rollout_from_path(wg.rollout_file(rollout)) == rollout
    assert rollout.keys == wg.key_columns(wg.rollout_file(rollout))  # the file's seed keys
    meta = {"omega": math.pi, "pe_train": "inf", "seed": 0,
            "keys": {"seed": "0/barrier_strength=0.7/entropy_weight=0.001"}}
    assert wg.run_from_metadata(meta) == run
    # the rules' wildcard patterns take the key folders (workflow/rules/common.smk)
    suffix = run.path.split("/seed=0", 1)[1]
    assert re.fullmatch(f"({wg.AXIS_FOLDER})*", suffix)
    assert re.fullmatch(f"({wg.KEY_FOLDER})*", suffix + "/algorithm=sb3_ppo")
    assert not re.fullmatch(f"({wg.AXIS_FOLDER})*", suffix + "/algorithm=sb3_ppo")
    assert wg.key_columns(wg.rollout_file(rollout)) == {
        "noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf, "seed": 0,
        "barrier_strength": 0.7, "entropy_weight": 0.001, "pe_sim": math.inf, "a_p": 1.0}
    assert run.keys == {"omega": 1.0, "pe_train": math.inf, "seed": 0,
                        "barrier_strength": 0.7, "entropy_weight": 0.001}


def test_runs_without_axes_keep_their_paths_settings_and_seeds():
    run = wg.RunKey(1.0, math.inf, 3)
    assert run.path == "omega=1/pe_train=inf/seed=3"
    base = {"v0": 25.0, "U0": 1.0}
    assert run.physics(base) == base and run.training({"episodes": 5}) == {"episodes": 5}
    plain = training_seed_sequence(math.pi, math.inf, 3)
    assert training_seed_sequence(math.pi, math.inf, 3, {}).entropy == plain.entropy
    other = training_seed_sequence(math.pi, math.inf, 3, {"barrier_strength": 0.7})
    assert other.entropy != plain.entropy  # an axis is a key of the seed


@pytest.mark.parametrize("base", [{"cutoff_radius": 5.0},  # inside the peak-force radius
                                  {"barrier_shape": "lorentzian"},
                                  {"barrier_shape": "lorentzian", "cutoff_radius": 5.0}])
def test_a_barrier_strength_axis_holds_for_any_cutoff_and_shape(base):
    """lambda is the largest drift within the cutoff disc for the barrier's own shape: with
    R_c < sigma it used to be 0 (the drift taken at r = sigma, outside the disc), and the
    axis stopped with "physics.U0 = 0"."""
    (run,) = {k.group.run for k in wg.study_rollouts("phase", {**AXIS_STUDY, "omega": [1],
                                                                "training": {}})
              if dict(k.group.run.axes)["barrier_strength"] == 0.7}
    physics = PhysicsParams.from_dict(run.physics(base))
    assert physics.barrier_strength == pytest.approx(0.7, rel=1e-12)
    assert {k: getattr(physics, k) for k in base} == base
    with pytest.raises(wg.ConfigError, match=r"physics\.U0 = 0"):
        run.physics({**base, "U0": 0.0})


@pytest.mark.parametrize("change, message", [
    (lambda s: s["physics"].update(omega_typo=[1.0]), "studies.phase.physics.omega_typo"),
    (lambda s: s["physics"].update(a_p=[1.0]), "studies.phase.physics.a_p"),
    (lambda s: s["training"].update(sigma=[1.0]), "studies.phase.training.sigma"),
    (lambda s: s["physics"].update(friction_ratio=[0.1]), "barrier_strength and friction_ratio"),
    (lambda s: s["training"].update(episodes=[10.5]), "10.5 is not an integer"),
    (lambda s: s["training"].update(state_input=["a/b"]), "studies.phase.training.state_input"),
])
def test_a_study_axis_that_is_no_field_is_named(change, message):
    spec = {**AXIS_STUDY, "physics": dict(AXIS_STUDY["physics"]),
            "training": dict(AXIS_STUDY["training"])}
    change(spec)
    with pytest.raises(wg.ConfigError, match=re.escape(message)):
        wg.study_rollouts("phase", spec)


def test_optimality_table_has_a_column_per_axis():
    from sabp.study_tables import optimality_table

    greedy = [{"omega": 1.0, "pe_train": math.inf, "seed": 0, "barrier_strength": lam,
               "T_target": t, "T_w": t, "Y_w": 0.0, "reached_wall": True,
               "reached_target": True, "T_astar": 2.0, "Delta_t": 0.05}
              for lam, t in ((0.7, 2.1), (0.5, 2.02))]
    table = optimality_table(greedy, "target")
    assert list(table.columns[:4]) == ["omega", "pe_train", "seed", "barrier_strength"]
    assert table["barrier_strength"].tolist() == [0.5, 0.7]
    assert table["converged"].tolist() == [True, False]
    # 2.02 is the 41st decision, A*'s 2.0 (a whole number of decisions, up to rounding) the 40th
    assert table["extra_decisions"].tolist() == [1, 2]


def test_optimality_extra_decisions_tell_apart_paths_the_bar_cannot():
    """At w = pi (T_A* = 1.741, 35 decisions) the bar 1.02 T_A* = 1.776 lies inside the 36th
    decision: a path one decision late passes or misses it by where in that decision it
    arrives, which the per-decision reward does not see; ``extra_decisions`` counts it."""
    from sabp import study_tables
    from sabp.study_tables import optimality_table

    greedy = [{"omega": 1.0, "pe_train": math.inf, "seed": s, "T_target": t, "T_w": t,
               "Y_w": 0.0, "reached_wall": True, "reached_target": True, "T_astar": 1.741,
               "Delta_t": 0.05} for s, t in enumerate((1.745, 1.752, 1.776, 1.80))]
    table = optimality_table(greedy, "target")
    assert table["converged"].tolist() == [True, True, False, False]
    assert table["extra_decisions"].tolist() == [0, 1, 1, 1]
    # the run's Delta t is no axis column: the claims select a reading's rows by those
    assert list(table.columns) == list(study_tables.OPTIMALITY_COLUMNS)
    missed = optimality_table([{**greedy[0], "T_target": math.inf, "reached_target": False}],
                              "target")
    assert not missed["converged"][0] and pd.isna(missed["extra_decisions"][0])


def test_apply_seeds_sets_every_studys_seeds_and_names_a_bad_value():
    cfg = load("tiny.yaml")
    out = sabp_config.apply_seeds({**cfg, "seeds": [0, 3]})
    assert "seeds" not in out
    assert {name: spec["seeds"] for name, spec in out["studies"].items()} == {
        name: [0, 3] for name in cfg["studies"]}
    assert sabp_config.apply_seeds(cfg) == cfg
    seeded = sabp_config.apply_seeds({**cfg, "seeds": ["0", " 2"]})
    assert seeded["studies"]["static"]["seeds"] == [0, 2]
    for bad in ([], [1.5], "0", [True], [-2], ["-1"], ["x"]):
        with pytest.raises(wg.ConfigError, match="seeds must be"):
            sabp_config.apply_seeds({**cfg, "seeds": bad})


READINGS_STUDY = {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf", 100], "a_p": [1.0],
                  "seeds": [0], "cells": [{}, {"noise_reading": "paper"},
                                          {"noise_reading": "paper", "state_input": "xy_phase"},
                                          {"barrier_strength": 0.0607}]}


def test_cells_are_chosen_combinations_and_the_empty_cell_keeps_todays_paths():
    runs = sorted({k.group.run for k in wg.study_rollouts("sorting", READINGS_STUDY)})
    assert [r.path for r in runs] == [
        "omega=1/pe_train=inf/seed=0",
        "omega=1/pe_train=inf/seed=0/barrier_strength=0.0607",
        "omega=1/pe_train=inf/seed=0/noise_reading=paper",
        "omega=1/pe_train=inf/seed=0/noise_reading=paper/state_input=xy_phase"]
    # the reading of a cell is its run's physics; the empty cell's physics are the config's
    by_path = {r.path: r for r in runs}
    assert by_path["omega=1/pe_train=inf/seed=0"].physics({}) == {}
    assert by_path["omega=1/pe_train=inf/seed=0/noise_reading=paper"].physics({}) == {
        "noise_reading": "paper"}
    # cells times the product of the study's axis lists
    spec = {**READINGS_STUDY, "physics": {"sigma": [8.0, 10.0]}}
    assert len(wg.study_axes("sorting", spec)) == 8


def test_astar_does_not_take_the_noise_reading_as_a_key():
    run = wg.RunKey(1.0, math.inf, 0, axes=(("barrier_strength", 0.0607),
                                            ("noise_reading", "paper")))
    assert run.astar == wg.AStarKey(1.0, (("barrier_strength", 0.0607),))


@pytest.mark.parametrize("cells, message", [
    ([{"noise_reading": "papr"}], "physics.noise_reading must be one of"),
    ([{"lambda": 0.1}], "studies.sorting.cells[0].lambda: not a physics or training field"),
    ([{"sigma": 8.0}], "studies.sorting.cells[0].sigma: also a list of the study's physics"),
    ([{"barrier_strength": 0.1, "friction_ratio": 1.0}], "set the same quantity"),
    ([{}, {}], "two cells give the same runs"),
    ([["noise_reading", "paper"]], "studies.sorting.cells[0]: expected a mapping"),
])
def test_a_bad_cell_is_named(cells, message):
    spec = {**READINGS_STUDY, "cells": cells, "physics": {"sigma": [8.0]}}
    config = {"physics": {}, "training": {}, "studies": {"sorting": spec}}
    with pytest.raises(wg.ConfigError, match=re.escape(message)):
        sabp_config.check_config(config)


def test_a_noise_reading_in_a_study_without_noise_is_rejected():
    spec = {**READINGS_STUDY, "pe_sim": ["inf"]}
    with pytest.raises(wg.ConfigError, match=r"studies.static: noise_reading is set but "
                                             r"pe_train and pe_sim are all inf"):
        sabp_config.check_config({"physics": {}, "training": {}, "studies": {"static": spec}})
    # with noise in the dense grid only, the reading acts: accepted
    dense = {**spec, "dense": {"pe_train": [100], "a_p": [1.0]}}
    sabp_config.check_config({"physics": {}, "training": {}, "studies": {"static": dense}})


def test_a_cell_may_have_its_own_seeds_and_a_top_level_list_replaces_them():
    spec = {**READINGS_STUDY, "cells": [{}, {"noise_reading": "paper", "seeds": [0, 3, 4]}]}
    runs = {(r.seed, r.axes) for r in {k.group.run for k in wg.study_rollouts("sorting", spec)}}
    paper = (("noise_reading", "paper"),)
    assert runs == {(0, ()), (0, paper), (3, paper), (4, paper)}
    same = sabp_config.apply_seeds({"studies": {"sorting": spec}, "seeds": [1]})
    runs = {(r.seed, r.axes) for r in {k.group.run for k in
                                       wg.study_rollouts("sorting", same["studies"]["sorting"])}}
    assert runs == {(1, ()), (1, paper)}
    bad = {**spec, "cells": [{"noise_reading": "paper", "seeds": [-1]}]}
    with pytest.raises(wg.ConfigError, match=re.escape("studies.sorting.cells[0].seeds")):
        wg.study_rollouts("sorting", bad)


def test_the_learners_beside_each_noise_optimum():
    """Every noisy_training run of a case's A* search and reading, at the case's Pe, at the
    training radius; rollout_keys adds those the study does not simulate, and nothing
    without the noise_optimum key. Cells that change more than the noise reading (another
    barrier, another learner) get no optimum and are not its learners."""
    spec = {"omega": [1], "pe_train": ["inf", 100], "pe_sim": [100], "a_p": [1, 2],
            "seeds": [0, 1], "cells": [{}, {"noise_reading": "paper"},
                                       {"barrier_strength": 0.06},
                                       {"state_input": "xy_phase"}]}
    plain = {"studies": {"noisy_training": spec}}
    cfg = {**plain, "noise_optimum": {"pe": [1000, 100]}}
    learners = wg.noise_optimum_learners(cfg)
    assert sorted(k.path for k in learners) == [
        "omega=1/noise_reading=paper/pe=100", "omega=1/noise_reading=paper/pe=1000",
        "omega=1/noise_reading=paper_rates/pe=100", "omega=1/noise_reading=paper_rates/pe=1000"]
    for case, rollouts in learners.items():
        assert len(rollouts) == 4  # two pe_train, two seeds
        for r in rollouts:
            assert (r.group.pe_sim, r.a_p, r.group.run.astar) == (case.pe, 1.0, case.astar)
            assert "state_input" not in dict(r.group.run.axes)
            assert dict(r.group.run.axes).get("noise_reading", "paper_rates") == case.noise_reading
    paper = learners[wg.NoiseOptimumKey(wg.AStarKey(1.0), "paper", 1000.0)]
    assert wg.rollout_file(paper[0]) == ("results/rollouts/omega=1/pe_train=100/seed=0/"
                                         "noise_reading=paper/pe_sim=1000/a_p=1/rollout.parquet")
    # the study's own rollouts and, at Pe = 1000, one radius per run
    added = set(wg.rollout_keys(cfg)) - set(wg.rollout_keys(plain))
    assert len(added) == 2 * 4 and {(k.group.pe_sim, k.a_p) for k in added} == {(1000.0, 1.0)}
    assert wg.rollout_keys(cfg, "noisy_training") == wg.rollout_keys(plain, "noisy_training")
    assert wg.noise_optimum_learners(plain) == {}


def test_a_noisy_job_carries_its_noise_reading_and_a_noise_free_one_does_not():
    """The default reading is resolved into the settings of the noisy jobs only: a change of
    it reruns those, and the noise-free jobs keep their settings (and so their outputs)."""
    from sabp.params import DEFAULT_NOISE_READING

    free, noisy = wg.RunKey(1.0, math.inf, 0), wg.RunKey(1.0, 100.0, 0)
    assert free.physics({}) == {}
    assert noisy.physics({}) == {"noise_reading": DEFAULT_NOISE_READING}
    assert wg.GroupKey(free, math.inf).physics({}) == {"noise_scaling": "fixed"}
    assert wg.GroupKey(free, 100.0).physics({}) == {"noise_reading": DEFAULT_NOISE_READING,
                                                    "noise_scaling": "fixed"}
    # a reading set by the config or a cell is kept as set, noisy or not
    cell = wg.RunKey(1.0, math.inf, 0, axes=(("noise_reading", "paper"),))
    assert cell.physics({}) == {"noise_reading": "paper"}
    assert noisy.physics({"noise_reading": "rescaled"}) == {"noise_reading": "rescaled"}


def test_a_study_or_cell_sets_its_own_trajectories_and_a_shared_group_takes_the_most():
    """rollout.trajectories is the default; a study's ``trajectories`` replaces it, a cell's
    replaces the study's, and a group that two studies list gets the larger count."""
    spec = {**READINGS_STUDY, "trajectories": 300,
            "cells": [{"trajectories": 1000}, {"noise_reading": "paper"}]}
    counts = wg.study_rollout_counts("sorting", spec, default_trajectories=20)
    by_axes = {k.group.run.axes: n for k, n in counts.items()}
    assert by_axes == {(): 1000, (("noise_reading", "paper"),): 300}
    other = {"omega": [1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1.0],
             "seeds": [0]}
    config = {"rollout": {"trajectories": 20}, "studies": {"sorting": spec, "trajectories": other}}
    groups = wg.group_trajectories(config)
    shared = wg.GroupKey(wg.RunKey(1.0, math.inf, 0), math.inf)
    assert groups[shared] == 1000  # the sorting study's default cell, not the default 20
    alone = {"rollout": {"trajectories": 20}, "studies": {"trajectories": other}}
    assert wg.group_trajectories(alone) == {shared: 20}
    for bad in (0, 2.5, True):
        where = "studies.sorting.cells[0].trajectories"
        with pytest.raises(wg.ConfigError, match=re.escape(where)):
            wg.study_rollout_counts("sorting", {**spec, "cells": [{"trajectories": bad}]})


def test_a_dense_grid_per_cell():
    """``dense`` may be a list of grids; one that lists ``cells`` extends those cells' runs
    only; a cell it names must be one of the study's."""
    spec = {"omega": [1], "pe_train": ["inf", 100], "pe_sim": [100], "a_p": [1, 2],
            "seeds": [0], "cells": [{"trajectories": 50}, {"noise_reading": "paper"}],
            "dense": [{"pe_train": [500], "a_p": [1]},
                      {"pe_train": [200], "a_p": [1], "cells": [{"trajectories": 50}]}]}
    runs = {(r.pe_train, r.axes) for r in
            {k.group.run for k in wg.study_rollouts("noisy_training", spec)}}
    paper = (("noise_reading", "paper"),)
    assert runs == {(p, axes) for p in (math.inf, 100.0, 500.0) for axes in ((), paper)} | {
        (200.0, ())}
    bad = {**spec, "dense": [{"pe_train": [200], "cells": [{"noise_reading": "rescaled"}]}]}
    with pytest.raises(wg.ConfigError, match=re.escape("studies.noisy_training.dense[0].cells[0]")):
        wg.study_rollouts("noisy_training", bad)


def test_drawn_figures_are_those_the_configs_studies_and_sections_give():
    registry = load_registry(REPO / "workflow" / "figures.yaml")
    paper = effective_config("config.yaml")

    def drawn(config):
        return {f.name for f in wg.drawn_figures(registry, config)}

    assert drawn(paper) == {"fig3_trajectories", "fig4_sorting", "fig5_esm", "fig6_static",
                            "training_curves", "optimality", "esm_vs_omega", "noise_scaling"}
    # only noisy trainings: no optimality figure (it needs noise-free ones)
    noisy = {**paper, "studies": {"noisy_training": {
        **paper["studies"]["noisy_training"], "pe_train": [100]}}}
    noisy["studies"]["noisy_training"].pop("dense", None)
    assert drawn(noisy) == {"training_curves"}
    everything = effective_config("studies.yaml")
    assert {"readings", "noise_optimum", "claim6_dp", "learners", "phase_diagram"} <= drawn(
        everything)
    no_claim6 = {**everything, "noise_optimum": {
        k: v for k, v in everything["noise_optimum"].items() if k != "claim6"}}
    assert drawn(everything) - drawn(no_claim6) == {"claim6_dp"}
