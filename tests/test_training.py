import dataclasses
import hashlib
import math
import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from sabp.checkpoint import checkpoint_episode, list_checkpoints, load_checkpoint, save_checkpoint
from sabp.mdp import training_integrator
from sabp.params import PhysicsParams, TrainingParams
from sabp.policy import NumpyPolicy, n_features, state_features
from sabp.run import LogRow
from sabp.training import choose_pilot, greedy_return, train

FAST = TrainingParams(episodes=40, checkpoint_every=10, hidden=(16, 16), learning_rate=1e-3)


def _npz_arrays(path):
    with np.load(path) as d:
        return {k: d[k].copy() for k in d.files}


def _assert_same_training(a, b):
    """Two runs' policy.npz arrays and training logs are the same to the bit."""
    x, y = _npz_arrays(a.policy_npz), _npz_arrays(b.policy_npz)
    assert x.keys() == y.keys()
    for k in x:
        np.testing.assert_array_equal(x[k], y[k])
    pd.testing.assert_frame_equal(pd.read_parquet(a.train_log), pd.read_parquet(b.train_log))


def _file_hashes(directory):
    return {str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(directory.rglob("*")) if p.is_file()}


def test_training_is_deterministic_and_writes_outputs(tmp_path, physics):
    r1 = train(physics, FAST, math.pi, math.inf, 3, tmp_path / "a")
    r2 = train(physics, FAST, math.pi, math.inf, 3, tmp_path / "b")
    a, b = _npz_arrays(r1.policy_npz), _npz_arrays(r2.policy_npz)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    log = pd.read_parquet(r1.train_log)
    assert list(log["episode"]) == list(range(FAST.episodes))
    assert {"mean_return", "mean_arrival_time", "success_rate", "policy_loss", "value_loss",
            "entropy"} <= set(log.columns)
    pd.testing.assert_frame_equal(log, pd.read_parquet(r2.train_log))
    # byte for byte: every file of the two runs (policy.pt, policy.npz with its metadata,
    # the log, the checkpoints) has the same sha256
    assert _file_hashes(tmp_path / "a") == _file_hashes(tmp_path / "b")
    assert {"policy.pt", "policy.npz", "train_log.parquet"} <= set(_file_hashes(tmp_path / "a"))
    # another seed gives another run
    r3 = train(physics, FAST, math.pi, math.inf, 4, tmp_path / "c")
    assert not np.array_equal(_npz_arrays(r3.policy_npz)["body.0.weight"], a["body.0.weight"])


def test_numpy_policy_matches_torch(tmp_path, physics):
    import torch

    r = train(physics, FAST, math.pi, 100.0, 0, tmp_path / "run")
    npol = NumpyPolicy.load(r.policy_npz)
    saved = torch.load(r.policy_pt, weights_only=False)
    from tests.torch_reference import build_network

    net = build_network(n_features(FAST.state_input), FAST.hidden, 64)
    net.load_state_dict(saved["state_dict"])
    rng = np.random.default_rng(0)
    feats = state_features(rng.uniform(-26, 26, 50), rng.uniform(-26, 26, 50), 3.0, physics,
                           FAST.state_input, math.pi)
    with torch.no_grad():
        logits, value = net(torch.from_numpy(feats))
    np.testing.assert_allclose(npol.probabilities(feats), torch.softmax(logits, 1).numpy(),
                               rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(npol.value(feats), value.numpy(), rtol=1e-5, atol=1e-6)
    assert saved["metadata"]["seed"] == 0 and saved["metadata"]["episodes"] == FAST.episodes


@pytest.mark.parametrize(("adaptive_entropy", "head"),
                         [(False, "softmax"), (True, "softmax"), (False, "von_mises")])
def test_resume_after_interruption_is_bit_identical(tmp_path, physics, adaptive_entropy, head):
    # adaptive: the entropy controller's weight is state that the checkpoint must carry;
    # von_mises: the checkpoint holds the head's trainable weights, not the network's, and
    # the gain on its schedule is set again on resume
    training = TrainingParams(**{**FAST.to_dict(), "hidden": FAST.hidden,
                                 "entropy_target": 2.0 if adaptive_entropy else None,
                                 "policy_head": head,
                                 "concentration_gain_final": 20.0 if head == "von_mises"
                                 else 1.0})
    full = train(physics, training, math.pi, 50.0, 1, tmp_path / "full")
    if adaptive_entropy:
        weights = pd.read_parquet(full.train_log).entropy_weight
        assert weights.nunique() > 1  # the controller moved it
    part_dir = tmp_path / "part"
    # run to episode 40, then "crash": drop the outputs and the newest checkpoints
    train(physics, training, math.pi, 50.0, 1, part_dir)
    for ck in list_checkpoints(part_dir / "checkpoints")[:2]:  # 40 and 30 gone: resume at 20
        ck.unlink()
    for name in ("policy.pt", "policy.npz", "train_log.parquet"):
        (part_dir / name).unlink()
    resumed = train(physics, training, math.pi, 50.0, 1, part_dir)
    assert resumed.resumed_from == 20 and resumed.episodes_run == 20
    _assert_same_training(full, resumed)


def test_checkpoint_with_the_log_as_rows_is_resumed_bit_identically(tmp_path, physics):
    # checkpoints hold the log pickled to bytes; one written before (the rows themselves,
    # torch-pickled) must still resume to the same bytes
    full = train(physics, FAST, math.pi, math.inf, 3, tmp_path / "full")
    run = tmp_path / "run"
    train(physics, FAST, math.pi, math.inf, 3, run)
    for ck in list_checkpoints(run / "checkpoints")[:2]:
        ck.unlink()
    older = list_checkpoints(run / "checkpoints")[0]  # episode 20
    state = load_checkpoint(older)
    assert isinstance(state["log"], bytes)
    state["log"] = [LogRow(*row) for row in pickle.loads(state["log"])]
    older.unlink()
    save_checkpoint(run / "checkpoints", state["episode"], state, keep=10)
    for name in ("policy.pt", "policy.npz", "train_log.parquet"):
        (run / name).unlink()
    resumed = train(physics, FAST, math.pi, math.inf, 3, run)
    assert resumed.resumed_from == 20
    _assert_same_training(full, resumed)


def test_a_new_code_version_retrains_where_the_old_one_finished(tmp_path, physics):
    # the workflow's code version (the provenance's) is part of the run's identity: a bump
    # retrains instead of "resuming" a finished run's last checkpoint at its end
    run = tmp_path / "run"
    first = train(physics, FAST, math.pi, math.inf, 4, run, provenance={"code_version": 1})
    assert first.episodes_run == FAST.episodes
    same = train(physics, FAST, math.pi, math.inf, 4, run, provenance={"code_version": 1})
    assert same.episodes_run == 0 and same.resumed_from == FAST.episodes
    bumped = train(physics, FAST, math.pi, math.inf, 4, run, provenance={"code_version": 2})
    assert bumped.episodes_run == FAST.episodes and bumped.resumed_from is None


def test_corrupt_checkpoint_is_reported_and_previous_used(tmp_path, physics, capfd):
    full = train(physics, FAST, math.pi, math.inf, 2, tmp_path / "full")
    run = tmp_path / "run"
    train(physics, FAST, math.pi, math.inf, 2, run)
    newest = list_checkpoints(run / "checkpoints")[0]  # episode 40
    data = newest.read_bytes()
    newest.write_bytes(data[: len(data) // 2])  # truncated
    capfd.readouterr()
    resumed = train(physics, FAST, math.pi, math.inf, 2, run)
    assert "checksum mismatch" in capfd.readouterr().err
    assert resumed.resumed_from == 30
    np.testing.assert_array_equal(_npz_arrays(full.policy_npz)["policy_head.weight"],
                                  _npz_arrays(resumed.policy_npz)["policy_head.weight"])


def test_checkpoints_of_another_configuration_are_not_resumed(tmp_path, physics):
    run = tmp_path / "run"
    train(physics, FAST, math.pi, math.inf, 0, run)
    other = TrainingParams(**{**FAST.to_dict(), "hidden": FAST.hidden, "learning_rate": 2e-3})
    res = train(physics, other, math.pi, math.inf, 0, run)
    assert res.resumed_from is None and res.episodes_run == other.episodes


@pytest.mark.slow
def test_sigkill_at_any_point_then_rerun_is_bit_identical(tmp_path):
    """Kill the CLI with SIGKILL mid-run (twice), rerun: identical to an uninterrupted run."""
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("training:\n  episodes: 1000\n  checkpoint_every: 10\n  hidden: [16, 16]\n"
                   "  learning_rate: 0.001\n")
    cmd = [sys.executable, "-m", "sabp", "train", "--config", str(cfg), "--omega", "1",
           "--pe-train", "inf", "--seed", "5"]
    subprocess.run(cmd + ["--outdir", str(tmp_path / "full")], check=True, capture_output=True)
    run = tmp_path / "killed"
    for _ in range(2):
        proc = subprocess.Popen(cmd + ["--outdir", str(run)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        deadline = time.time() + 120
        before = _newest_checkpoint(run)
        # wait for a checkpoint newer than the one resumed from (old ones are pruned, so
        # compare episodes, not counts), then kill between two checkpoints
        while time.time() < deadline and _newest_checkpoint(run) <= before:
            time.sleep(0.02)
        time.sleep(0.137)  # somewhere between two checkpoints, possibly inside a write
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert proc.returncode == -signal.SIGKILL, "the run ended before it was killed"
    assert not (run / "policy.npz").exists()
    subprocess.run(cmd + ["--outdir", str(run)], check=True, capture_output=True)
    a, b = _npz_arrays(tmp_path / "full" / "policy.npz"), _npz_arrays(run / "policy.npz")
    for k in a:
        if k != "metadata_json":
            np.testing.assert_array_equal(a[k], b[k])
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "full" / "train_log.parquet"),
                                  pd.read_parquet(run / "train_log.parquet"))


def _newest_checkpoint(run, folder="checkpoints") -> int:
    found = list_checkpoints(run / folder)
    return checkpoint_episode(found[0]) if found else 0


@pytest.mark.slow
def test_sigkill_in_a_pilot_and_in_the_continuation_then_rerun_is_bit_identical(tmp_path):
    """With restarts: SIGKILL the CLI in pilot 1, then in the continuation, rerun: the
    outputs are the bytes of an uninterrupted run's."""
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("training:\n  episodes: 600\n  checkpoint_every: 10\n  hidden: [16, 16]\n"
                   "  learning_rate: 0.001\n  restarts: 2\n  pilot_episodes: 300\n"
                   "  pilot_evaluations: 2\n")
    cmd = [sys.executable, "-m", "sabp", "train", "--config", str(cfg), "--omega", "1",
           "--pe-train", "100", "--seed", "5"]
    subprocess.run(cmd + ["--outdir", str(tmp_path / "full")], check=True, capture_output=True)
    run = tmp_path / "killed"
    # in pilot 1 (a checkpoint of its own written), then in the continuation (one past the
    # choice, at episode 300)
    for folder, after in (("checkpoints/pilot-1", 0), ("checkpoints", 300)):
        proc = subprocess.Popen(cmd + ["--outdir", str(run)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        deadline = time.time() + 300
        while time.time() < deadline and _newest_checkpoint(run, folder) <= after:
            time.sleep(0.02)
        time.sleep(0.137)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert proc.returncode == -signal.SIGKILL, "the run ended before it was killed"
    assert _newest_checkpoint(run) < 600 and not (run / "policy.npz").exists()
    subprocess.run(cmd + ["--outdir", str(run)], check=True, capture_output=True)
    for name in ("policy.npz", "train_log.parquet"):
        # the provenance names the command's own --outdir: compare what is not
        a, b = tmp_path / "full" / name, run / name
        if name.endswith(".npz"):
            x, y = _npz_arrays(a), _npz_arrays(b)
            for k in x:
                if k != "metadata_json":
                    np.testing.assert_array_equal(x[k], y[k])
        else:
            pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b))
    from sabp.io import read_provenance
    assert (read_provenance(tmp_path / "full" / "train_log.parquet")["pilots"]
            == read_provenance(run / "train_log.parquet")["pilots"])


@pytest.mark.slow
def test_short_training_without_barrier_learns_to_reach_target(tmp_path):
    # A larger target disc, a short time limit and a large step keep this training short.
    physics = PhysicsParams(U0=0.0, t_max=4.0, target_radius_factor=2.0)
    training = TrainingParams(episodes=700, learning_rate=1e-2, checkpoint_every=1000)
    r = train(physics, training, math.pi, math.inf, 0, tmp_path / "run")
    log = pd.read_parquet(r.train_log)
    assert log["success_rate"].iloc[:20].mean() < 0.5
    assert log["success_rate"].iloc[-100:].mean() > 0.9
    assert log["mean_arrival_time"].iloc[-100:].mean() < 1.5 * (50 - 2.0) / physics.v0


def test_outputs_are_written_atomically_with_normal_permissions(tmp_path):
    import stat

    from sabp.io import atomic_write_text

    out = atomic_write_text(tmp_path / "a" / "b.txt", "hello")
    assert out.read_text() == "hello"
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~_current_umask()
    assert [p.name for p in out.parent.iterdir()] == ["b.txt"]  # no temporary left behind


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_progress_rows_record_the_greedy_time_and_the_wall_time(tmp_path, physics):
    """training.eval_every_steps: every so many decision steps a row holds the greedy
    policy's time to the target (as the paths stage measures it) and the wall time; the
    other rows and runs without it hold NaN, so a run without it keeps its bytes."""
    from sabp.training import greedy_target_time

    every = 400
    r = train(physics, dataclasses.replace(FAST, eval_every_steps=every),
              math.pi, math.inf, 3, tmp_path / "eval")
    log = pd.read_parquet(r.train_log)
    rows = log[log["wall_time_s"].notna()]
    steps = log["decision_steps"].cumsum()
    # a row at the first episode whose cumulative steps reach each multiple of `every`
    expected = sorted({int(np.argmax(steps.to_numpy() >= k)) for k in
                       range(every, int(steps.iloc[-1]) + 1, every)})
    assert list(rows["episode"]) == expected and len(expected) >= 3
    assert rows["wall_time_s"].is_monotonic_increasing and (rows["wall_time_s"] > 0).all()
    assert rows["greedy_target_time"].notna().all() and (log["stop"] == "").all()
    assert log.loc[~log.index.isin(rows.index), "greedy_target_time"].isna().all()
    # the last progress row's greedy time is the final policy's if no update followed it
    if rows["episode"].iloc[-1] == FAST.episodes - 1:
        final = greedy_target_time(NumpyPolicy.load(r.policy_npz), physics, math.pi, 1.0)
        assert rows["greedy_target_time"].iloc[-1] == final
    plain = pd.read_parquet(train(physics, FAST, math.pi, math.inf, 3, tmp_path / "plain")
                            .train_log)
    assert plain["wall_time_s"].isna().all() and plain["greedy_target_time"].isna().all()
    pd.testing.assert_frame_equal(plain.drop(columns=["greedy_target_time", "wall_time_s"]),
                                  log.drop(columns=["greedy_target_time", "wall_time_s"]))


def test_a_run_stops_at_its_wall_budget_and_stays_stopped(tmp_path, physics, capfd):
    settings = dataclasses.replace(FAST, eval_every_steps=300, wall_budget_s=1e-9)
    r = train(physics, settings, math.pi, math.inf, 3, tmp_path / "run")
    log = pd.read_parquet(r.train_log)
    first = int(np.argmax(log["decision_steps"].cumsum().to_numpy() >= 300))
    assert len(log) == first + 1 < FAST.episodes  # stopped at its first progress row
    assert list(log["stop"]) == [""] * first + ["wall_budget"]
    assert "stopped after" in capfd.readouterr().err and NumpyPolicy.load(r.policy_npz)
    # rerun (a job restarted after its outputs were lost): it does not train on
    again = train(physics, settings, math.pi, math.inf, 3, tmp_path / "run")
    assert again.episodes_run == 0
    pd.testing.assert_frame_equal(pd.read_parquet(again.train_log), log)


def test_a_diverging_run_ends_with_a_row_saying_so(tmp_path, physics, monkeypatch, capfd):
    """Non-finite weights (a NaN gradient) end the run at its next progress row with
    stop = diverged: outputs and a clear log line, not an exception."""
    import sabp.training as T

    real = T.a2c_update

    def update_then_break(params, *args, **kwargs):
        out = real(params, *args, **kwargs)
        head = args[6]
        if args[4] == 5:  # episode 5: the live weights (the head's, with the default head)
            (head.trainable if head is not None else params).flat[0] = np.nan
        return out

    monkeypatch.setattr(T, "a2c_update", update_then_break)
    settings = dataclasses.replace(FAST, eval_every_steps=1)
    r = train(physics, settings, math.pi, math.inf, 3, tmp_path / "run")
    log = pd.read_parquet(r.train_log)
    assert len(log) == 6 and log["stop"].iloc[-1] == "diverged"
    assert "(diverged)" in capfd.readouterr().err


# --- restarts (training.restarts) ---------------------------------------------------------
RESTARTS = TrainingParams(episodes=40, checkpoint_every=10, hidden=(16, 16), learning_rate=1e-3,
                          restarts=2, pilot_episodes=20, pilot_evaluations=3)
OUTPUTS = ("policy.pt", "policy.npz", "train_log.parquet")


def _constant_heading_policy(physics, heading, hidden=(4, 4)):
    """A hand-made policy: zero weights but the policy bias, whose argmax is ``heading``."""
    from sabp.policy import WEIGHT_NAMES, weight_shapes

    angles = physics.action_angles()
    shapes = weight_shapes(n_features("xy_phase_goal"), hidden, angles.shape[0])
    weights = {k: np.zeros(shapes[k], np.float32) for k in WEIGHT_NAMES}
    weights["policy_head.bias"][heading] = 1.0
    return NumpyPolicy(weights, angles, "xy_phase_goal", physics)


def test_the_pilot_choice_picks_the_better_of_two_hand_made_policies():
    # without the barrier, heading 0 (east) goes straight from S to G; heading 16 (north)
    # leaves the box: scored in the training MDP, noise-free or with its noise, the first is
    # better in whichever place it stands
    physics = PhysicsParams(U0=0.0, noise_reading="rescaled")  # the noise of the 0.4 below
    seq = np.random.SeedSequence(7)
    for pe, east_success in ((math.inf, 1.0), (1000.0, 0.4)):
        integrator = training_integrator(physics, math.pi, pe, 1.0)
        east, north = (greedy_return(_constant_heading_policy(physics, h), integrator, 5, seq)
                       for h in (0, 16))
        assert east["success_rate"] == east_success and north["success_rate"] == 0.0
        assert east["return"] > north["return"]
        assert choose_pilot([{**east, "stop": ""}, {**north, "stop": ""}]) == 0
        assert choose_pilot([{**north, "stop": ""}, {**east, "stop": ""}]) == 1
    # ties: the lowest index; a pilot that stopped early: after every one that did not
    assert choose_pilot([{**east, "stop": ""}, {**east, "stop": ""}]) == 0
    assert choose_pilot([{**east, "stop": "diverged"}, {**north, "stop": ""}]) == 1
    assert choose_pilot([{"return": math.nan, "stop": ""}, {**north, "stop": ""}]) == 1


def test_the_choice_and_every_pilots_return_are_in_the_log(tmp_path, physics):
    result = train(physics, RESTARTS, math.pi, 50.0, 1, tmp_path / "run")
    pilots = result.pilots
    assert [p["pilot"] for p in pilots] == [0, 1] and all(p["episodes"] == 20 for p in pilots)
    chosen = [p for p in pilots if p["chosen"]]
    assert len(chosen) == 1
    assert chosen[0]["return"] == max(p["return"] for p in pilots)
    for output in OUTPUTS:
        assert read_provenance_any(tmp_path / "run" / output)["pilots"] == pilots
    log = pd.read_parquet(result.train_log)
    assert list(log["episode"]) == list(range(RESTARTS.episodes))  # the run's budget
    # the chosen pilot's rows, then its continuation
    pilot_state = load_checkpoint(list_checkpoints(
        tmp_path / "run" / "checkpoints" / f"pilot-{chosen[0]['pilot']}")[0])
    pilot_log = pd.DataFrame(pickle.loads(pilot_state["log"]), columns=log.columns)
    pd.testing.assert_frame_equal(pilot_log.astype(log.dtypes), log.iloc[:20])
    assert result.episodes_run == 2 * 20 + 20


def read_provenance_any(path):
    """The provenance record of a run's output file (parquet, npz or pt)."""
    import json

    from sabp.io import read_provenance

    if path.suffix == ".parquet":
        return read_provenance(path)
    if path.suffix == ".npz":
        return NumpyPolicy.load(path).metadata
    import torch

    return json.loads(json.dumps(torch.load(path, weights_only=False)["metadata"]))


def test_pilot_0_is_the_plain_run_and_pilot_k_the_same_at_every_k(tmp_path, physics):
    # a run that chooses pilot 0 is the plain run: pilot 0 has the plain run's seeds; and
    # pilot 1 of K = 2 is pilot 1 of K = 3, so a run of K pilots tells what fewer would do
    def replaced(**changes):
        return TrainingParams(**{**RESTARTS.to_dict(), "hidden": RESTARTS.hidden, **changes})

    runs = {k: tmp_path / f"K{k}" for k in (1, 2, 3)}
    for k, outdir in runs.items():
        train(physics, replaced(restarts=k), math.pi, 50.0, 1, outdir)

    def at_20(folder):
        return load_checkpoint(next(p for p in list_checkpoints(folder)
                                    if checkpoint_episode(p) == 20))

    for a, b in ((runs[1] / "checkpoints", runs[2] / "checkpoints" / "pilot-0"),
                 (runs[2] / "checkpoints" / "pilot-1", runs[3] / "checkpoints" / "pilot-1")):
        x, y = at_20(a), at_20(b)
        np.testing.assert_array_equal(x["params"], y["params"])
        assert x["log"] == y["log"] and x["numpy_rng"] == y["numpy_rng"]
    scores = [train(physics, replaced(restarts=k), math.pi, 50.0, 1, runs[k]).pilots
              for k in (2, 3)]
    assert scores[0] == [{**p, "chosen": p["pilot"] == choose_pilot(scores[0])}
                         for p in scores[1][:2]]


@pytest.mark.parametrize("interrupted", ["pilot", "choice", "continuation"])
def test_restarts_resume_bit_identically(tmp_path, physics, interrupted):
    """A run killed in a pilot (pilot 1 at episode 10), after the pilots but before the
    choice was written, or in the continuation (at episode 30) resumes to the bytes of an
    uninterrupted run."""
    full = train(physics, RESTARTS, math.pi, 50.0, 1, tmp_path / "full")
    run = tmp_path / "run"
    train(physics, RESTARTS, math.pi, 50.0, 1, run)
    ckdir = run / "checkpoints"
    for name in OUTPUTS:
        (run / name).unlink()
    main = list_checkpoints(ckdir)  # 40, 30, 20 (the choice)
    if interrupted == "continuation":
        main[0].unlink()
        expected_run, resumed_from = 10, 30
    else:
        for ck in main:
            ck.unlink()
        if interrupted == "pilot":
            list_checkpoints(ckdir / "pilot-1")[0].unlink()  # pilot 1's episode 20
        expected_run, resumed_from = 20 + (10 if interrupted == "pilot" else 0), None
    resumed = train(physics, RESTARTS, math.pi, 50.0, 1, run)
    assert resumed.episodes_run == expected_run and resumed.resumed_from == resumed_from
    assert resumed.pilots == full.pilots
    for name in OUTPUTS:
        assert (run / name).read_bytes() == (tmp_path / "full" / name).read_bytes()


def test_noise_free_training_does_not_see_the_noise_reading(tmp_path, physics):
    # the reading (decision 9) sets the noise's rates only: at Pe_train = inf the runs of
    # the readings' cells X and PX differ only by their seeds (noise_reading is an axis)
    runs = [train(dataclasses.replace(physics, noise_reading=reading), RESTARTS, math.pi,
                  math.inf, 2, tmp_path / reading) for reading in ("rescaled", "paper")]
    x, y = (_npz_arrays(r.policy_npz) for r in runs)
    for k in ("body.0.weight", "policy_head.weight", "value_head.bias"):
        np.testing.assert_array_equal(x[k], y[k])
    pd.testing.assert_frame_equal(pd.read_parquet(runs[0].train_log),
                                  pd.read_parquet(runs[1].train_log))
    assert runs[0].pilots == runs[1].pilots
