"""sabp.sb3: stable-baselines3's A2C and PPO write our outputs, from our network."""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

import torch  # noqa: E402

from sabp.checkpoint import list_checkpoints  # noqa: E402
from sabp.learners import split_training  # noqa: E402
from sabp.params import PhysicsParams, SB3Params, TrainingParams  # noqa: E402
from sabp.policy import NumpyPolicy, n_features  # noqa: E402
from sabp.run import LOG_COLUMNS, training_seed_sequence  # noqa: E402
from sabp.sb3 import build_model, export_weights, sb3_settings, train_sb3  # noqa: E402
from sabp.training import initial_parameters, policy_head  # noqa: E402

PHYSICS = PhysicsParams(substeps=2, decision_dt=0.1, t_max=4.0)  # 40 decisions at most
TRAINING = TrainingParams(episodes=20, trajectories_per_episode=4, checkpoint_every=5,
                          keep_checkpoints=100, hidden=(16, 16))
SB3 = SB3Params(n_envs=4, n_steps=16, batch_size=32, n_epochs=2)
ALGORITHMS = ["sb3_a2c", "sb3_ppo"]


def _sb3_probabilities(model, obs: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        dist = model.policy.get_distribution(torch.as_tensor(obs))
    return dist.distribution.probs.numpy()


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_exported_policy_gives_sb3s_action_probabilities(tmp_path, algorithm):
    model = build_model(algorithm, PHYSICS, TRAINING, SB3, math.pi, math.inf, 3)
    # starts from our A2C's initial weights for the same keys
    seq = training_seed_sequence(math.pi, math.inf, 3).spawn(2)[0]
    ours = initial_parameters(n_features(TRAINING.state_input), TRAINING.hidden,
                              PHYSICS.n_actions, seq)
    policy_head(TRAINING, ours, PHYSICS.action_angles())  # ours' initial policy layer
    ours = ours.as_dict()
    for k, w in export_weights(model).items():
        np.testing.assert_array_equal(w, ours[k])
    model.learn(640)  # weights that SB3 has changed
    policy = NumpyPolicy(export_weights(model), PHYSICS.action_angles(), TRAINING.state_input,
                         PHYSICS)
    assert not np.array_equal(policy.w[0], ours["body.0.weight"])
    obs = np.random.default_rng(0).uniform(
        -1, 1, (200, n_features(TRAINING.state_input))).astype(np.float32)
    np.testing.assert_allclose(policy.probabilities(obs), _sb3_probabilities(model, obs),
                               rtol=2e-5, atol=1e-7)
    with torch.no_grad():
        values = model.policy.predict_values(torch.as_tensor(obs)).numpy()[:, 0]
    np.testing.assert_allclose(policy.value(obs), values, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_outputs_budget_and_bit_identical_resume(tmp_path, algorithm):
    budget = 2000
    full = train_sb3(algorithm, PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, tmp_path / "full",
                     budget)
    log = pd.read_parquet(full.train_log)
    assert tuple(log.columns) == LOG_COLUMNS
    assert log.decision_steps.sum() == budget  # a multiple of n_envs: exact
    assert log.episode.tolist() == list(range(len(log)))
    assert log.policy_loss.notna().sum() > len(log) // 2  # rows after the first update
    NumpyPolicy.load(full.policy_npz)
    assert (tmp_path / "full" / "sb3_model.zip").is_file()
    # a killed run: outputs gone, resumed from a checkpoint in the middle
    run = tmp_path / "run"
    train_sb3(algorithm, PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run, budget)
    checkpoints = list_checkpoints(run / "checkpoints")
    assert len(checkpoints) >= 3
    for ck in checkpoints[:len(checkpoints) // 2]:
        ck.unlink()
    for name in ("policy.pt", "policy.npz", "train_log.parquet", "sb3_model.zip"):
        (run / name).unlink()
    resumed = train_sb3(algorithm, PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run, budget)
    assert 0 < resumed.resumed_from < budget and resumed.episodes_run > 0
    a, b = NumpyPolicy.load(full.policy_npz), NumpyPolicy.load(resumed.policy_npz)
    for x, y in zip(a.w, b.w, strict=True):
        np.testing.assert_array_equal(x, y)
    pd.testing.assert_frame_equal(log, pd.read_parquet(resumed.train_log))
    # a finished run's checkpoint: the outputs again, without training
    again = train_sb3(algorithm, PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run, budget)
    assert again.episodes_run == 0
    pd.testing.assert_frame_equal(log, pd.read_parquet(again.train_log))


def test_a_new_code_version_retrains_an_sb3_run(tmp_path):
    # as ours (sabp.run.run_fingerprint): a bumped code version does not resume
    run, budget = tmp_path / "run", 500
    first = train_sb3(ALGORITHMS[0], PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run, budget,
                      provenance={"code_version": 1})
    assert first.episodes_run > 0
    same = train_sb3(ALGORITHMS[0], PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run, budget,
                     provenance={"code_version": 1})
    assert same.episodes_run == 0
    bumped = train_sb3(ALGORITHMS[0], PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, run,
                       budget, provenance={"code_version": 2})
    assert bumped.episodes_run == first.episodes_run and bumped.resumed_from is None


def test_settings_are_checked_by_name():
    assert split_training({"algorithm": "sb3_ppo", "sb3": {"n_envs": 2}, "gamma": 0.9}) == (
        "sb3_ppo", {"gamma": 0.9}, {"sb3": {"n_envs": 2}})
    assert split_training({}) == ("a2c", {}, {"sb3": {}})
    with pytest.raises(ValueError, match="training.algorithm"):
        split_training({"algorithm": "dqn"})
    for bad, key in (({"n_envs": 0}, "n_envs"), ({"learning_rate": -1.0}, "learning_rate"),
                     ({"gae_lambda": 2.0}, "gae_lambda"), ({"ent_coef": math.nan}, "ent_coef"),
                     ({"total_timesteps": 1.5}, "total_timesteps"), ({"nsteps": 5}, "nsteps")):
        with pytest.raises(ValueError, match=key):
            SB3Params.from_dict(bad)


def test_sabp_works_without_stable_baselines3():
    """Without the workflow extra: sabp, its registry and our A2C import; sabp.sb3 and an SB3
    learner's training fail with an ImportError that names the learner."""
    code = (
        "import sys; sys.modules['stable_baselines3'] = None; sys.modules['gymnasium'] = None\n"
        "import sabp, sabp.rollout, sabp.training, sabp.cli, sabp.learners, sabp.workflow_grid\n"
        "try:\n"
        "    import sabp.sb3\n"
        "except ImportError as err:\n"
        "    assert 'workflow' in str(err), err\n"
        "    print('no stable-baselines3: ok')\n"
        "learner = sabp.learners.get_learner('sb3_ppo')\n"
        "try:\n"
        "    learner.train(None, None, None, 1.0, 1.0, 0, '.', 10)\n"
        "except sabp.learners.LearnerImportError as err:\n"
        "    assert 'sb3_ppo' in str(err) and 'sabp.sb3' in str(err), err\n"
        "    print('train: ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["no", "stable-baselines3:", "ok", "train:", "ok"]


def test_settings_follow_the_constructor_of_the_class():
    """Keyword arguments are those the class takes: PPO's batch size is not passed to A2C,
    RMSprop is A2C's only, Adam's eps is ours (1e-8) unless A2C takes RMSprop."""
    a2c = sb3_settings("sb3_a2c", TRAINING, SB3)
    ppo = sb3_settings("sb3_ppo", TRAINING, SB3)
    assert "batch_size" not in a2c and a2c["use_rms_prop"] is False
    assert (ppo["batch_size"], ppo["n_epochs"], ppo["clip_range"]) == (32, 2, 0.2)
    assert "use_rms_prop" not in ppo
    for kwargs in (a2c, ppo):
        assert kwargs["policy_kwargs"]["optimizer_kwargs"] == {"eps": 1e-8}
        assert kwargs["n_steps"] == 16 and kwargs["ent_coef"] == TRAINING.entropy_weight
    rms = sb3_settings("sb3_a2c", TRAINING, SB3Params(use_rms_prop=True))
    assert rms["use_rms_prop"] is True and "optimizer_kwargs" not in rms["policy_kwargs"]
    with pytest.raises(ValueError, match="not a stable-baselines3 learner: 'a2c'"):
        sb3_settings("a2c", TRAINING, SB3)


def test_a_learner_by_import_path_trains_that_class(tmp_path, monkeypatch):
    """A registry line with another class path is another learner: here stable-baselines3's
    PPO under a new name, as sb3-contrib's TRPO would be (sb3_contrib:TRPO)."""
    import stable_baselines3

    from sabp import learners

    entry = dataclasses.replace(learners.get_learner("sb3_ppo"), name="sb3_ppo_too")
    monkeypatch.setitem(learners.LEARNERS, "sb3_ppo_too", entry)
    result = entry.train(PHYSICS, TRAINING, SB3, math.pi, math.inf, 1, tmp_path, 400)
    meta = NumpyPolicy.load(result.policy_npz).metadata
    assert meta["algorithm"] == "sb3_ppo_too" and meta["decision_steps"] == 400
    model = stable_baselines3.PPO.load(tmp_path / "sb3_model.zip")
    assert isinstance(model, stable_baselines3.PPO)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_progress_rows_and_the_wall_budget_as_ours(tmp_path, algorithm, capfd):
    """SB3's runs log progress rows as ours (sabp.run.Progress): the greedy time of the
    exported policy at every eval_every_steps, and a stop at the wall budget."""
    from sabp.training import greedy_target_time

    training = dataclasses.replace(TRAINING, eval_every_steps=400)
    r = train_sb3(algorithm, PHYSICS, training, SB3, math.pi, math.inf, 1, tmp_path / "a",
                  2000)
    log = pd.read_parquet(r.train_log)
    rows = log[log["wall_time_s"].notna()]
    assert len(rows) >= 4 and rows["greedy_target_time"].notna().all()
    assert (log["stop"] == "").all() and log.decision_steps.sum() == 2000
    final = greedy_target_time(NumpyPolicy.load(r.policy_npz), PHYSICS, math.pi, 1.0)
    assert np.isfinite(rows["greedy_target_time"]).any() or not np.isfinite(final)
    stopped = dataclasses.replace(training, wall_budget_s=1e-9)
    s = train_sb3(algorithm, PHYSICS, stopped, SB3, math.pi, math.inf, 1, tmp_path / "b",
                  2000)
    log = pd.read_parquet(s.train_log)
    assert log["stop"].iloc[-1] == "wall_budget" and (log["stop"].iloc[:-1] == "").all()
    assert log.decision_steps.sum() < 2000 and "(wall_budget)" in capfd.readouterr().err


def test_sb3_defaults_pass_only_what_is_set(tmp_path):
    """defaults = "sb3": the algorithm's own defaults (learning rate, RMSprop, n_steps, ...)
    but our network and discount, and what training.sb3 sets."""
    from sabp.sb3 import sb3_defaults_settings

    sb3 = SB3Params(defaults="sb3", n_envs=4)
    for name in ("sb3_a2c", "sb3_a2c_defaults"):
        kwargs = sb3_settings(name, TRAINING, sb3)
        assert kwargs == sb3_defaults_settings(name, TRAINING, sb3)
        assert {"learning_rate", "ent_coef", "use_rms_prop", "n_steps", "max_grad_norm"}.isdisjoint(
            kwargs)
        assert kwargs["gamma"] == TRAINING.gamma and kwargs["policy_kwargs"]["net_arch"] == {
            "pi": [], "vf": []}
    model = build_model("sb3_a2c_defaults", PHYSICS, TRAINING, SB3Params(n_envs=4), math.pi,
                        math.inf, 0)
    assert model.learning_rate == 7e-4 and model.n_steps == 5  # SB3's A2C defaults
    assert isinstance(model.policy.optimizer, torch.optim.RMSprop)
    ppo = build_model("sb3_ppo_defaults", PHYSICS, TRAINING,
                      SB3Params(n_envs=4, n_steps=64), math.pi, math.inf, 0)
    assert (ppo.learning_rate, ppo.n_steps, ppo.ent_coef, ppo.gae_lambda) == (3e-4, 64, 0.0, 0.95)
    # ours' settings are unchanged by the new field: the same fingerprint
    assert "defaults" not in SB3.to_dict()
    # the log's coefficients are the model's own (SB3's defaults: ent_coef 0, vf_coef 0.5)
    log = pd.read_parquet(train_sb3("sb3_a2c_defaults", PHYSICS, TRAINING, SB3Params(n_envs=4),
                                    math.pi, math.inf, 0, tmp_path / "d", 400).train_log)
    assert (log["entropy_weight"] == 0.0).all() and log["total_loss"].notna().any()
    updated = log.dropna(subset=["policy_loss"])
    np.testing.assert_allclose(updated["total_loss"],
                               updated["policy_loss"] + 0.5 * updated["value_loss"])
