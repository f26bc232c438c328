"""sabp.envs: the Gymnasium environments are the training MDP, to the bit."""

import math
import subprocess
import sys

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import AutoresetMode  # noqa: E402

from sabp.envs import ENV_ID, RotatingBarrierEnv, RotatingBarrierVectorEnv  # noqa: E402
from sabp.mdp import PENALTY_PER_DISTANCE, REWARD_TARGET, training_integrator  # noqa: E402
from sabp.params import PhysicsParams, TrainingParams  # noqa: E402
from sabp.physics import OUTSIDE_BOX, RUNNING, TARGET, TIME_LIMIT  # noqa: E402
from sabp.policy import WEIGHT_NAMES, NumpyPolicy, n_features, weight_shapes  # noqa: E402
from sabp.swarm import Swarm  # noqa: E402
from sabp.training import run_episode  # noqa: E402

# 20 decisions from the centre: time limits and resets come quickly
SHORT = PhysicsParams(t_max=1.0, start=(0.0, 0.0))


def random_policy(physics, state_input, seed, scale=1.0):
    """A float32 network with random weights (the policy dtype of training)."""
    rng = np.random.default_rng(seed)
    nf, h, na = n_features(state_input), 16, physics.action_angles().shape[0]
    shapes = weight_shapes(nf, (h, h), na)
    w = {k: (scale * rng.standard_normal(shapes[k])).astype(np.float32) for k in WEIGHT_NAMES}
    return NumpyPolicy(w, physics.action_angles(), state_input, physics)


def test_check_env_passes():
    for kwargs in ({}, {"pe_train": 100.0, "state_input": "xyt", "a_p": 0.6}):
        env = gym.make(ENV_ID, render_mode="rgb_array", **kwargs)  # a spec: renders checked
        check_env(env.unwrapped)
    assert env.observation_space.shape == (3,)  # xyt
    env = gym.make(ENV_ID)
    assert env.action_space == gym.spaces.Discrete(64)
    assert env.observation_space.shape == (6,)  # xy_phase_goal, the training default


@pytest.mark.parametrize("pe", [math.inf, 30.0])
@pytest.mark.parametrize("case", ["outside_box", "target", "time_limit"])
def test_fixed_actions_follow_the_swarm_integrator_to_the_bit(pe, case):
    """The reference is the step-by-step rollout code (Swarm + Integrator) that the compiled
    training episode is tested against; rewards are the documented ones."""
    physics, actions = {
        "outside_box": (PhysicsParams(), [32] * 3),  # west: S is 1 from the left wall
        # east without a barrier, to a disc wide enough for the noisy heading
        "target": (PhysicsParams(U0=0.0, target_radius_factor=10.0), [0] * 60),
        "time_limit": (SHORT, [16, 48] * 20),  # up, down, ...: stays near S
    }[case]
    env = RotatingBarrierEnv(physics, math.pi, pe)
    env.reset(seed=11)
    integ = training_integrator(physics, math.pi, pe, 1.0)
    swarm = Swarm(integ, 1)
    rng = np.random.default_rng(11)  # what reset(seed=11) makes
    angles = physics.action_angles()
    steps = 0
    for a in actions:
        _, event, x, y = swarm.step(angles[[a]], rng)
        _, reward, terminated, truncated, info = env.step(a)
        steps += 1
        assert (info["x"], info["y"]) == (x[0], y[0])
        assert info["outcome"] == event[0] and terminated == (event[0] != RUNNING)
        assert not truncated
        expected = -physics.decision_dt
        if event[0] == TARGET:
            expected += REWARD_TARGET
        elif event[0] in (OUTSIDE_BOX, TIME_LIMIT):
            expected -= PENALTY_PER_DISTANCE * math.hypot(x[0] - physics.goal[0],
                                                          y[0] - physics.goal[1])
        # the compiled rewards fuse the multiply-add of the penalty (as training's do: the
        # next test checks them bit for bit against the training episode), Python does not
        assert reward == pytest.approx(expected, rel=1e-15, abs=0)
        if terminated:
            break
    assert swarm.done and swarm.outcome[0] == {"outside_box": OUTSIDE_BOX, "target": TARGET,
                                               "time_limit": TIME_LIMIT}[case]
    assert info["time"] == swarm.end_time[0]
    if case == "time_limit":
        assert steps == physics.max_decisions


def test_the_lorentzian_barrier_reaches_the_env_to_the_bit():
    """The env's compiled step takes the barrier's shape with the integrator's constants:
    heading east through the barrier, it follows Swarm with the Lorentzian bit for bit, and
    not the Gaussian's path."""
    tracks = {}
    for shape in ("lorentzian", "gaussian"):
        physics = PhysicsParams(barrier_shape=shape)
        env = RotatingBarrierEnv(physics, math.pi, math.inf)
        env.reset(seed=3)
        swarm = Swarm(training_integrator(physics, math.pi, math.inf, 1.0), 1)
        rng = np.random.default_rng(3)
        track = []
        for _ in range(30):
            _, event, x, y = swarm.step(physics.action_angles()[[0]], rng)
            _, _, terminated, _, info = env.step(0)
            assert (info["x"], info["y"]) == (x[0], y[0])
            track.append((x[0], y[0]))
            if terminated:
                break
        tracks[shape] = np.array(track)
    n = min(len(t) for t in tracks.values())
    assert not np.array_equal(tracks["lorentzian"][:n], tracks["gaussian"][:n])


def _policy_rollout(env, policy, obs):
    """One episode from ``obs`` with the policy's actions drawn from the env's own generator
    before each step, as the training episode draws them from its stream before the noise."""
    states, actions, rewards = [], [], []
    while True:
        states.append(obs)
        a = policy.act(obs[None], env.np_random.random(1))[0]
        obs, r, terminated, _, info = env.step(a)
        actions.append(a)
        rewards.append(r)
        if terminated:
            return np.array(states), np.array(actions), np.array(rewards), info


@pytest.mark.parametrize("pe", [math.inf, 30.0])
@pytest.mark.parametrize("state_input", ["xy_phase", "xyt", "xy_phase_goal"])
@pytest.mark.parametrize("physics", [PhysicsParams(), PhysicsParams(U0=0.0), SHORT,
                                     PhysicsParams(heading_noise="reset", start=(0.0, 0.0))],
                         ids=["default", "no_barrier", "short", "reset_noise"])
def test_policy_rollouts_are_the_compiled_training_episode(pe, state_input, physics):
    """run_episode(n = 1) and the env driven by the same policy and generator: same states,
    actions, rewards, outcome and end time, episode after episode (one stream for all)."""
    policy = random_policy(physics, state_input, seed=3, scale=0.3)
    integ = training_integrator(physics, math.pi, pe, 1.0)
    ref_rng = np.random.default_rng(5)
    env = RotatingBarrierEnv(physics, math.pi, pe, state_input=state_input)
    seen = set()
    for episode in range(6):
        ep = run_episode(policy, integ, 1, ref_rng)
        obs, _ = env.reset(seed=5 if episode == 0 else None)
        states, actions, rewards, info = _policy_rollout(env, policy, obs)
        np.testing.assert_array_equal(states, ep.states)
        np.testing.assert_array_equal(actions, ep.actions)
        np.testing.assert_array_equal(rewards, ep.rewards)
        assert info["outcome"] == ep.outcome[0] and info["time"] == ep.end_time[0]
        seen.add(int(ep.outcome[0]))
    assert env.np_random.bit_generator.state == ref_rng.bit_generator.state
    if physics is SHORT:
        assert TIME_LIMIT in seen  # the penalty at the time limit is covered


def test_seeded_with_a_training_runs_stream_it_replays_its_first_episode(tmp_path, physics):
    """reset(seed=SeedSequence) takes sabp's seeding: the episode stream of a training run."""
    pytest.importorskip("torch")
    import pandas as pd

    from sabp.run import training_seed_sequence
    from sabp.training import initial_parameters, policy_head, train

    training = TrainingParams(episodes=1, trajectories_per_episode=1, hidden=(16, 16))
    log = pd.read_parquet(train(physics, training, math.pi, 30.0, 2, tmp_path).train_log)
    torch_seq, episode_seq = training_seed_sequence(math.pi, 30.0, 2).spawn(2)
    params = initial_parameters(n_features(training.state_input), training.hidden, 64,
                                torch_seq)
    policy_head(training, params, physics.action_angles())  # the head writes its layer
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), training.state_input,
                         physics)
    env = RotatingBarrierEnv(physics, math.pi, 30.0)
    obs, _ = env.reset(seed=episode_seq)
    _, actions, rewards, _ = _policy_rollout(env, policy, obs)
    assert rewards.sum() == log["mean_return"].iloc[0]
    assert actions.shape[0] == log["decision_steps"].iloc[0]


def _assert_same(a, b, where="info"):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, tuple) or (isinstance(a, np.ndarray) and a.dtype == object):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (u, v) in enumerate(zip(a, b, strict=True)):
            _assert_same(u, v, f"{where}[{i}]")
    elif a is None:
        assert b is None, where
    else:
        np.testing.assert_array_equal(a, b, err_msg=where)
        assert np.asarray(a).dtype == np.asarray(b).dtype, where


@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_vector_env_is_the_sync_vector_of_single_envs(mode):
    """One kernel for N particles = gymnasium's SyncVectorEnv of N single envs (seeds s + i),
    observations, rewards, flags and infos, through many autoresets, in every mode."""
    kwargs = {"physics": SHORT, "omega": 2 * math.pi, "pe_train": 30.0}
    n = 5
    ours = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                        autoreset_mode=mode, **kwargs)
    ref = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync",
                       vector_kwargs={"autoreset_mode": mode}, **kwargs)
    assert isinstance(ours.unwrapped, RotatingBarrierVectorEnv)
    assert ours.metadata["autoreset_mode"] == ref.metadata["autoreset_mode"] == mode
    assert ours.observation_space == ref.observation_space
    assert ours.single_action_space == ref.single_action_space
    _assert_same(ours.reset(seed=9), ref.reset(seed=9), "reset")
    rng = np.random.default_rng(0)
    ends = 0
    for step in range(120):
        actions = rng.integers(0, 64, n)
        got, want = ours.step(actions), ref.step(actions)
        _assert_same(got, want, f"step {step}")
        done = got[2] | got[3]
        ends += int(done.sum())
        if mode == AutoresetMode.DISABLED and done.any():
            _assert_same(ours.reset(options={"reset_mask": done}),
                         ref.reset(options={"reset_mask": done}), f"reset at {step}")
    assert ends >= 10  # the autoreset paths were exercised


def test_vector_env_steps_particles_on_different_clocks_in_one_call():
    """After resets at different times the particles' clocks differ: each still gets its
    own barrier phase (a particle on its own is the reference)."""
    vec = RotatingBarrierVectorEnv(3, SHORT, math.pi, 30.0,
                                   autoreset_mode=AutoresetMode.DISABLED)
    vec.reset(seed=[4, 5, 6])
    vec.step(np.array([0, 0, 0]))
    vec.step(np.array([0, 0, 0]))
    vec.reset(seed=[None, 15, None], options={"reset_mask": np.array([False, True, False])})
    singles = [RotatingBarrierEnv(SHORT, math.pi, 30.0) for _ in range(3)]
    for env, s in zip(singles, (4, 15, 6), strict=True):
        env.reset(seed=s)
    for env in (singles[0], singles[2]):
        env.step(0)
        env.step(0)
    assert sorted(vec.batch.steps.tolist()) == [0, 2, 2]
    for _ in range(4):
        obs, rewards, *_ = vec.step(np.array([5, 60, 20]))
        for i, (env, a) in enumerate(zip(singles, (5, 60, 20), strict=True)):
            o, r, *_ = env.step(a)
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r


def test_invalid_use_is_refused():
    env = RotatingBarrierEnv(PhysicsParams(), math.pi)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(64)
    while not env.step(32)[2]:  # west: out of the box
        pass
    with pytest.raises(RuntimeError, match="ended"):
        env.step(0)
    vec = RotatingBarrierVectorEnv(2, autoreset_mode=AutoresetMode.DISABLED)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        vec.step(np.array([0, -1]))
    while not vec.step(np.array([32, 0]))[2][0]:
        pass
    with pytest.raises(RuntimeError, match="reset them"):
        vec.step(np.array([0, 0]))


def test_render_shows_the_barrier_target_and_particle():
    physics = PhysicsParams()
    env = RotatingBarrierEnv(physics, math.pi, render_mode="rgb_array", render_size=208)
    env.reset(seed=0)
    frame0 = env.render()
    assert frame0.shape == (208, 208, 3) and frame0.dtype == np.uint8
    for _ in range(10):
        env.step(0)
    frame = env.render()
    pix = 2 * physics.box_half_width / 208

    def at(x, y):
        return tuple(frame[int((physics.box_half_width - y) / pix),
                           int((x + physics.box_half_width) / pix)])

    assert at(env.batch.x[0], env.batch.y[0]) == (220, 30, 30)  # the particle
    assert at(*physics.goal) == (40, 160, 60)  # the target disc
    peak = physics.r_orbit * np.array([math.cos(math.pi * 0.5), math.sin(math.pi * 0.5)])
    assert np.sum(at(*(peak + [3.0, 0])), dtype=int) < np.sum(at(-20.0, -20.0), dtype=int)
    assert not np.array_equal(frame, frame0)  # the barrier turned and the particle moved
    assert RotatingBarrierEnv().render() is None  # no render mode: nothing


def test_sabp_works_without_gymnasium():
    """gymnasium only for sabp.envs: sabp, rollouts and the env's kernel import without it."""
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import sabp, sabp.rollout, sabp.training, sabp.cli, sabp.envs\n"
        "from sabp.envs.core import ParticleBatch\n"
        "from sabp.params import PhysicsParams\n"
        "ParticleBatch(PhysicsParams(), 3.14, float('inf'), 1.0, 'xy_phase', 2).reset()\n"
        "try:\n"
        "    sabp.envs.RotatingBarrierEnv\n"
        "except ImportError:\n"
        "    print('no gymnasium: ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "no gymnasium: ok"
