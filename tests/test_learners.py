"""sabp.learners: the registry of training.algorithm, and the CLI dispatching through it."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sabp import learners
from sabp.cli import main
from sabp.io import write_parquet
from sabp.learners import (
    LEARNERS,
    Learner,
    LearnerImportError,
    get_learner,
    import_object,
    split_training,
)
from sabp.params import DEFAULT_ALGORITHM, SB3Params, TrainingParams
from sabp.run import TrainResult
from tests.conftest import constant_policy


def test_the_registry_keeps_todays_names_and_classes():
    # the names are path keys (algorithm=<name>): renaming one would move its results
    assert tuple(LEARNERS)[:3] == ("a2c", "sb3_a2c", "sb3_ppo")
    assert [lr.name for lr in LEARNERS.values()] == list(LEARNERS)
    assert [lr.name for lr in LEARNERS.values() if lr.is_default] == [DEFAULT_ALGORITHM]
    ours = get_learner(DEFAULT_ALGORITHM)
    assert ours.settings is None and ours.algorithm_class is None and ours.budget_key is None
    for name, cls in (("sb3_a2c", "stable_baselines3:A2C"), ("sb3_ppo", "stable_baselines3:PPO")):
        lr = get_learner(name)
        assert (lr.algorithm_class, lr.section, lr.settings, lr.budget_key, lr.code_version) == (
            cls, "sb3", SB3Params, "total_timesteps", 1)
        # the same algorithm at SB3's defaults: a learner of its own, its preset over the
        # section (so that training.sb3 serves both)
        at_defaults = get_learner(f"{name}_defaults")
        assert at_defaults.algorithm_class == cls
        assert lr.parse_settings({"sb3": {"n_envs": 4}}).defaults == "ours"
        assert at_defaults.parse_settings({"sb3": {"n_envs": 4, "defaults": "ours"}}) == (
            SB3Params(n_envs=4, defaults="sb3"))
    # a section is a key of `training` beside TrainingParams' fields, never one of them
    fields = {f.name for f in dataclasses.fields(TrainingParams)}
    assert learners.settings_sections() == ("sb3",)
    assert not set(learners.settings_sections()) & (fields | {"algorithm"})


def test_an_unknown_learner_names_the_key_and_the_known_ones():
    for bad in ("dqn", "SB3_PPO", None, ["a2c"]):
        with pytest.raises(ValueError, match="training.algorithm") as err:
            get_learner(bad)
        assert all(name in str(err.value) for name in LEARNERS), err.value
        assert repr(bad) in str(err.value)
    with pytest.raises(ValueError, match=r"training.algorithm .*'dqn'"):
        split_training({"algorithm": "dqn"})


def test_import_paths_resolve_and_their_errors_name_the_setting():
    assert import_object("collections:OrderedDict", "x") is __import__("collections").OrderedDict
    assert import_object("os.path:join", "x") is __import__("os").path.join
    od = __import__("collections").OrderedDict
    assert import_object("collections:OrderedDict.fromkeys", "x") == od.fromkeys  # dotted
    with pytest.raises(LearnerImportError, match=r"the key: cannot import 'no_such_pkg_4e1.sub'"):
        import_object("no_such_pkg_4e1.sub:Algo", "the key")
    with pytest.raises(LearnerImportError, match=r"the key: 'collections' has no 'Nope'"):
        import_object("collections:Nope", "the key")
    for bad in ("collections.OrderedDict", ":OrderedDict", "collections:"):
        with pytest.raises(ValueError, match="not an import path 'module:name'"):
            import_object(bad, "the key")


def test_an_algorithm_class_is_resolved_by_its_import_path():
    # sb3-contrib is not a dependency: a learner of it is one registry line, and without the
    # package its error names the learner's key and the module
    trpo = Learner("sb3_trpo", "sabp.sb3:train_sb3", section="sb3", settings=SB3Params,
                   budget_key="total_timesteps", algorithm_class="no_sb3_contrib_here:TRPO")
    with pytest.raises(LearnerImportError, match="training.algorithm 'sb3_trpo'") as err:
        trpo.algorithm()
    assert "'no_sb3_contrib_here'" in str(err.value)
    with pytest.raises(ValueError, match="names no algorithm class"):
        get_learner("a2c").algorithm()
    sb3 = pytest.importorskip("stable_baselines3")
    assert get_learner("sb3_a2c").algorithm() is sb3.A2C
    assert get_learner("sb3_ppo").algorithm() is sb3.PPO


def test_an_entry_is_checked_when_made():
    with pytest.raises(ValueError, match="needs its dataclass"):
        Learner("x", "m:f", section="x")
    with pytest.raises(ValueError, match="budget_key 'steps' is no field"):
        Learner("x", "m:f", section="sb3", settings=SB3Params, budget_key="steps")


def test_the_budget_is_the_learners_own_or_ours_runs_steps(tmp_path):
    ppo = get_learner("sb3_ppo")
    own = SB3Params(total_timesteps=123)
    assert not ppo.needs_ours_run(own) and ppo.budget(own) == 123
    assert ppo.needs_ours_run(SB3Params())
    with pytest.raises(ValueError, match="training.sb3.total_timesteps must be set"):
        ppo.budget(SB3Params())
    log = write_parquet(pd.DataFrame({"decision_steps": [30, 12, 5]}), tmp_path / "log.parquet",
                        {})
    assert ppo.budget(SB3Params(), log) == 47
    ours = get_learner("a2c")
    assert ours.parse_settings({"sb3": {"n_envs": 2}}) is None
    assert not ours.needs_ours_run(None) and ours.budget(None, log) is None


# --- a learner registered by a test: the CLI trains it -----------------------------------------
@dataclass(frozen=True)
class FakeSettings:
    steps: int | None = None
    colour: str = "grey"

    @classmethod
    def from_dict(cls, d):
        return cls(**(d or {}))


@pytest.fixture
def fake(monkeypatch):
    """A learner "fake" with a section training.fake; its calls are recorded."""
    calls = []

    def train_fake(learner, physics, training, settings, omega, pe_train, seed, outdir,
                   budget=None, *, provenance=None, axes=None, progress_every=0):
        calls.append({"learner": learner.name, "settings": settings, "omega": omega,
                      "pe_train": pe_train, "seed": seed, "budget": budget,
                      "episodes": training.episodes, "provenance": provenance})
        out = Path(outdir)
        npz = constant_policy(physics).save(out / "policy.npz")
        log = write_parquet(pd.DataFrame({"episode": [0], "decision_steps": [budget]}),
                            out / "train_log.parquet", {})
        return TrainResult(out / "policy.pt", npz, log, episodes_run=1, resumed_from=None)

    entry = Learner("fake", train_fake, "a test's", section="fake", settings=FakeSettings,
                    budget_key="steps", code_version=1)
    monkeypatch.setitem(LEARNERS, "fake", entry)
    return calls


def _config(path: Path, training: dict) -> str:
    path.write_text(yaml.safe_dump({"physics": {"t_max": 4.0}, "training": training}))
    return str(path)


def test_the_cli_trains_a_registered_learner(tmp_path, fake, capsys):
    cfg = _config(tmp_path / "c.yaml", {"algorithm": "fake", "episodes": 3,
                                        "fake": {"steps": 7, "colour": "red"}})
    out = tmp_path / "run"
    assert main(["train", "--config", cfg, "--omega", "0.5", "--seed", "2", "--pe-train",
                 "100", "--outdir", str(out)]) == 0
    [call] = fake
    assert call["learner"] == "fake" and call["settings"] == FakeSettings(7, "red")
    assert (call["budget"], call["seed"], call["pe_train"], call["episodes"]) == (7, 2, 100.0, 3)
    assert call["omega"] == pytest.approx(0.5 * math.pi)
    assert call["provenance"]["command"] == "python -m sabp train"
    assert (out / "policy.npz").is_file() and (out / "train_log.parquet").is_file()
    assert "policy.npz" in capsys.readouterr().out
    # the section was split off: it is no TrainingParams field (which would reject it)
    assert split_training({"algorithm": "fake", "fake": {"steps": 1}})[2]["fake"] == {
        "steps": 1}


def test_the_cli_reports_a_learners_missing_budget_or_package(tmp_path, fake, monkeypatch,
                                                               capsys):
    cfg = _config(tmp_path / "c.yaml", {"algorithm": "fake"})
    argv = ["train", "--config", cfg, "--omega", "1", "--outdir", str(tmp_path / "run")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "training.fake.steps must be set" in err[0]
    assert not fake  # nothing trained
    monkeypatch.setitem(LEARNERS, "fake", dataclasses.replace(
        LEARNERS["fake"], trainer="no_such_learner_pkg:train", budget_key=None))
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "training.algorithm 'fake'" in err[0]
    assert "no_such_learner_pkg" in err[0]
