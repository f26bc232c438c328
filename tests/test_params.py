import math

import pytest

from sabp.params import PhysicsParams, TrainingParams, format_key, omega_key, omega_rad, parse_pe


def test_unknown_key_is_named():
    with pytest.raises(ValueError, match="unknown key.*'v_0'"):
        PhysicsParams.from_dict({"v_0": 3})


@pytest.mark.parametrize("key,value", [("v0", 0), ("sigma", -1), ("heading_noise", "sticky"),
                                        ("action_set", "quarter"), ("substeps", 0)])
def test_bad_physics_values_are_named(key, value):
    with pytest.raises(ValueError, match=f"physics.{key}"):
        PhysicsParams.from_dict({key: value})


def test_bad_training_value_is_named():
    with pytest.raises(ValueError, match="training.episodes"):
        TrainingParams.from_dict({"episodes": 0})


def test_action_sets():
    full = PhysicsParams().action_angles()
    assert full.shape == (64,) and full[0] == 0 and full[-1] < 2 * math.pi
    half = PhysicsParams(action_set="half_circle").action_angles()
    assert half.shape == (65,) and half[-1] == pytest.approx(math.pi)


def test_pe_parsing_and_keys():
    assert parse_pe("inf") == math.inf and parse_pe(1e2) == 100.0 and parse_pe("1e4") == 1e4
    with pytest.raises(ValueError):
        parse_pe(0)
    assert [format_key(v) for v in (1, 0.5, math.inf, 1e4, 0.1 * 3)] == [
        "1", "0.5", "inf", "10000", "0.3"]


def test_omega_is_converted_at_the_key_precision():
    """omega's key (units of pi) and its value (rad per time unit): one conversion, whose
    round trip gives the key itself, so seeds and paths keyed by omega_key(omega_rad(k)) are
    those of k."""
    from sabp.run import training_seed_sequence
    from sabp.seeding import seed_sequence

    for key in (0.0, 0.1, 0.25, 1.0, 1.5, 3.0, -0.5):
        assert omega_rad(key) == key * math.pi
        assert omega_key(omega_rad(key)) == key
    assert 0.1 * 3 != 0.3 and omega_key(0.1 * 3 * math.pi) == 0.3
    assert (training_seed_sequence(math.pi, math.inf, 3).entropy
            == seed_sequence("train", 3, omega=1, pe_train=math.inf).entropy)


def test_round_trip_dicts():
    p = PhysicsParams(v0=20.0, goal=(24.0, 1.0))
    assert PhysicsParams.from_dict(p.to_dict()) == p
    t = TrainingParams(hidden=(32, 16))
    assert TrainingParams.from_dict(t.to_dict()) == t


PHYSICS_NUMBERS = ["v0", "U0", "friction_ratio", "r_orbit", "cutoff_radius", "sigma", "alpha",
                   "wall_x", "box_half_width", "t_max", "decision_dt", "target_radius_factor"]
TRAINING_NUMBERS = ["gamma", "learning_rate", "policy_loss_weight", "value_loss_weight",
                    "entropy_weight", "reward_scale", "a_p", "grad_clip", "episodes"]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_nan_and_infinity_are_rejected_and_named(bad):
    """NaN passes every `<= 0` test; infinity means nothing in these parameters."""
    for key in PHYSICS_NUMBERS:
        with pytest.raises(ValueError, match=f"physics.{key} must be a finite number"):
            PhysicsParams.from_dict({key: bad})
    for key in ("start", "goal"):
        with pytest.raises(ValueError, match=f"physics.{key} must be 2 finite numbers"):
            PhysicsParams.from_dict({key: [0.0, bad]})
    for key in TRAINING_NUMBERS:
        with pytest.raises(ValueError, match=f"training.{key} must be a finite number"):
            TrainingParams.from_dict({key: bad})


def test_non_numbers_are_named():
    with pytest.raises(ValueError, match="physics.v0 must be a finite number, got 'abc'"):
        PhysicsParams.from_dict({"v0": "abc"})
    with pytest.raises(ValueError, match="training.hidden must be 2 finite integers"):
        TrainingParams.from_dict({"hidden": [64, "x"]})
    with pytest.raises(ValueError, match="training.episodes must be a whole number"):
        TrainingParams.from_dict({"episodes": 2.5})
    with pytest.raises(ValueError, match="training.normalize_advantage must be true or false"):
        TrainingParams.from_dict({"normalize_advantage": "yes"})


@pytest.mark.parametrize("value", [math.nan, "nan", "abc", "-inf", -1, None])
def test_bad_pe_names_the_key(value):
    with pytest.raises(ValueError, match=r"pe_sim must be a number > 0 or 'inf'"):
        parse_pe(value, "pe_sim")


def test_an_unknown_noise_reading_is_named():
    with pytest.raises(ValueError, match=r"physics.noise_reading must be one of .*'papr'"):
        PhysicsParams(noise_reading="papr")


@pytest.mark.parametrize(("settings", "message"), [
    ({"restarts": 0}, r"training.restarts must be a positive integer, got 0"),
    ({"restarts": 2, "episodes": 100, "pilot_episodes": 101},
     r"training.pilot_episodes must be an integer in \[1, training.episodes = 100\], got 101"),
    ({"restarts": 2, "pilot_episodes": 0}, r"training.pilot_episodes must be an integer in"),
    ({"restarts": 2, "pilot_evaluations": 0},
     r"training.pilot_evaluations must be a positive integer, got 0"),
    ({"restarts": 2, "wall_budget_s": 60.0}, r"training.wall_budget_s .* training.restarts"),
])
def test_bad_restart_settings_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        TrainingParams.from_dict(settings)


def test_restarts_left_at_their_defaults_leave_the_runs_identity():
    # K = 1 is the plain run: its settings (fingerprint, provenance) do not name restarts
    assert not {"restarts", "pilot_episodes", "pilot_evaluations"} & set(
        TrainingParams().to_dict())
    assert TrainingParams(restarts=2, episodes=10).pilot_until == 10
    assert TrainingParams(restarts=2, episodes=10, pilot_episodes=4).pilot_until == 4
