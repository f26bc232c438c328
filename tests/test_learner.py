"""The compiled learner against torch (forward, gradient, Adam) and the episode against Swarm."""

import dataclasses
import math

import numpy as np
import pytest
import torch

from sabp.barrier import BARRIER_SHAPES
from sabp.mdp import training_integrator
from sabp.params import PhysicsParams, TrainingParams
from sabp.physics import TARGET
from sabp.policy import (
    WEIGHT_NAMES,
    NumpyPolicy,
    low_rank_head,
    n_features,
    state_features,
)
from sabp.swarm import Swarm
from sabp.training import (
    Adam,
    VonMisesHead,
    a2c_update,
    adapt_entropy_weight,
    concentration_gain_at,
    entropy_weight_at,
    gae_advantages,
    initial_parameters,
    run_episode,
    schedule,
)
from tests.torch_reference import build_network, numpy_views


def _net_and_params(state_input="xyt", hidden=(16, 16), seed=0):
    n_in = n_features(state_input)
    params = initial_parameters(n_in, hidden, 64, np.random.SeedSequence(seed))
    rng = np.random.default_rng(seed)
    params.flat[:] += 0.3 * rng.standard_normal(params.flat.shape[0]).astype(np.float32)
    net = build_network(n_in, hidden, 64)
    net.load_state_dict({k: torch.from_numpy(v.copy()) for k, v in params.as_dict().items()})
    return net, params


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**40 + 7])
@pytest.mark.parametrize("n_in,hidden,n_actions", [(6, (64, 64), 64), (3, (16, 8), 2)])
def test_initial_parameters_are_torchs_bits(seed, n_in, hidden, n_actions):
    # the torch-free initialisation (sabp.training.torch_linear_init) against torch itself:
    # manual_seed with the seed sequence's word, then nn.Linear's reset_parameters
    seq = np.random.SeedSequence(seed)
    params = initial_parameters(n_in, hidden, n_actions, seq)
    torch.manual_seed(int(seq.generate_state(1, dtype=np.uint64)[0] >> 1))
    reference = numpy_views(build_network(n_in, hidden, n_actions))
    for name, values in params.as_dict().items():
        assert values.dtype == np.float32
        np.testing.assert_array_equal(values, reference[name], err_msg=name)


@pytest.mark.parametrize("state_input", ["xyt", "xy", "xyt_phase", "xy_phase_goal"])
def test_forward_matches_torch_to_float_rounding(physics, state_input):
    net, params = _net_and_params(state_input)
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), state_input, physics)
    rng = np.random.default_rng(1)
    feats = state_features(rng.uniform(-26, 26, 200), rng.uniform(-26, 26, 200), 3.7, physics,
                           state_input, math.pi)
    _, _, logits, values = policy.forward(feats)
    with torch.no_grad():
        t_logits, t_values = net(torch.from_numpy(feats))
    # float32 sums taken in another order, and tanh to within an ulp: a few float32 ulps
    np.testing.assert_allclose(logits, t_logits.numpy(), rtol=1e-5, atol=2e-6)
    np.testing.assert_allclose(values, t_values.numpy(), rtol=1e-5, atol=2e-6)
    np.testing.assert_allclose(policy.probabilities(feats), torch.softmax(t_logits, 1).numpy(),
                               rtol=1e-5, atol=1e-7)


def test_phase_features_carry_the_barrier_phase(physics):
    f = state_features(np.array([13.0]), np.array([-26.0]), 0.25, physics, "xyt_phase",
                       2 * math.pi)
    np.testing.assert_allclose(f[0], [0.5, -1.0, 2 * 0.25 / physics.t_max - 1, 0.0, 1.0],
                               atol=1e-7)


def test_goal_features_carry_the_direction_to_the_goal(physics):
    f = state_features(np.array([25.0, -25.0]), np.array([-3.0, 0.0]), 0.5, physics,
                       "xy_phase_goal", math.pi)
    np.testing.assert_allclose(f[:, 4:], [[0.0, 1.0], [1.0, 0.0]], atol=1e-7)
    np.testing.assert_allclose(f[0, :4], [25 / 26, -3 / 26, 0.0, 1.0], atol=1e-7)


def _episode_batch(physics, params, state_input="xyt", pe=math.inf):
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), state_input, physics)
    return run_episode(policy, training_integrator(physics, math.pi, pe, 1.0), 6,
                       np.random.default_rng(3))


@pytest.mark.parametrize("normalize", [False, True])
def test_gradient_matches_torch_autograd(physics, normalize):
    net, params = _net_and_params()
    ep = _episode_batch(physics, params)
    training = TrainingParams(entropy_weight=0.05, value_loss_weight=0.5, gae_lambda=0.9,
                              normalize_advantage=normalize, hidden=(16, 16))
    # the update's gradient (``grad``: unclipped, before Adam's step), then torch's autograd
    # on the same loss, with the update's advantages
    grad = params.like()
    losses = a2c_update(params, grad, Adam.zeros(params.flat.shape[0]), ep, training, 0,
                        entropy_weight=0.05)[:3]
    values = ep.values.astype(np.float64)
    adv = gae_advantages(ep.traj, ep.rewards * training.reward_scale, values, training.gamma,
                         training.gae_lambda, 6)
    target = adv + values
    adv_pi = (adv - adv.mean()) / (adv.std() + 1e-8) if normalize else adv

    logits, v = net(torch.from_numpy(ep.states))
    logp = torch.log_softmax(logits, 1)
    policy_loss = -(logp.gather(1, torch.from_numpy(ep.actions)[:, None])[:, 0]
                    * torch.from_numpy(adv_pi.astype(np.float32))).mean()
    value_loss = (torch.from_numpy(target.astype(np.float32)) - v).pow(2).mean()
    entropy = -(logp.exp() * logp).sum(1).mean()
    (policy_loss + 0.5 * value_loss - 0.05 * entropy).backward()
    np.testing.assert_allclose(losses, [policy_loss.item(), value_loss.item(), entropy.item()],
                               rtol=1e-5)
    torch_grads = dict(net.named_parameters())
    for name, g in zip(WEIGHT_NAMES, grad.views, strict=True):
        ref = torch_grads[name].grad.numpy()
        np.testing.assert_allclose(g, ref, rtol=1e-4, atol=1e-6 * np.abs(ref).max(),
                                   err_msg=name)


@pytest.mark.parametrize("gain", [1.0, 2.5])
def test_von_mises_head_gradient_matches_torch_autograd(physics, gain):
    """The head's logits are a cos theta_k + b sin theta_k of a two-output layer: the
    gradient of its trainable weights is autograd's through that layer, and the network's
    softmax layer it writes is B U; a gain rescales (a, b), so every logit."""
    _, params = _net_and_params(hidden=(16, 16))
    angles = physics.action_angles()
    head = VonMisesHead(params, angles)
    logits_before = params.views[4].copy()
    head.rescale(gain)
    head.expand()
    np.testing.assert_allclose(params.views[4], gain * logits_before, rtol=1e-6, atol=1e-7)
    u, c = head.trainable.views[4].copy(), head.trainable.views[5].copy()
    basis = np.stack([np.cos(angles), np.sin(angles)], 1)
    np.testing.assert_allclose(params.views[4], basis @ u, rtol=1e-6, atol=1e-7)
    ep = _episode_batch(physics, params)
    training = TrainingParams(entropy_weight=0.05, gae_lambda=0.9, hidden=(16, 16),
                              policy_head="von_mises", learning_rate=1e-3)
    values = ep.values.astype(np.float64)
    adv = gae_advantages(ep.traj, ep.rewards * training.reward_scale, values, training.gamma,
                         training.gae_lambda, 6)
    # the update: the gradient of U, c (head.grad, unclipped) and Adam's step on them
    a2c_update(params, params.like(), Adam.zeros(head.trainable.flat.shape[0]), ep, training,
               0, entropy_weight=0.05, head=head)
    ours = head.grad

    # reference: torch, the body and value head from the network, a Linear(h, 2) head, B fixed
    net = build_network(n_features("xyt"), (16, 16), 2)
    state = {k: torch.from_numpy(v.copy()) for k, v in params.as_dict().items()}
    state["policy_head.weight"], state["policy_head.bias"] = (torch.from_numpy(u),
                                                              torch.from_numpy(c))
    net.load_state_dict(state)
    ab, v = net(torch.from_numpy(ep.states))
    logp = torch.log_softmax(ab @ torch.from_numpy(basis.T.astype(np.float32)), 1)
    policy_loss = -(logp.gather(1, torch.from_numpy(ep.actions)[:, None])[:, 0]
                    * torch.from_numpy(adv.astype(np.float32))).mean()
    value_loss = (torch.from_numpy((adv + values).astype(np.float32)) - v).pow(2).mean()
    entropy = -(logp.exp() * logp).sum(1).mean()
    (policy_loss + 0.5 * value_loss - 0.05 * entropy).backward()
    torch_grads = dict(net.named_parameters())
    for name, g in zip(WEIGHT_NAMES, ours.views, strict=True):
        ref = torch_grads[name].grad.numpy()
        np.testing.assert_allclose(g, ref, rtol=1e-4, atol=1e-6 * np.abs(ref).max(),
                                   err_msg=name)
    # Adam moved U and c, and the network's layer follows as B U, B c
    assert not np.array_equal(head.trainable.views[4], u)
    np.testing.assert_array_equal(params.views[4], (basis @ u).astype(np.float32))  # until expand
    head.expand()
    np.testing.assert_allclose(params.views[4], basis @ head.trainable.views[4], rtol=1e-6,
                               atol=1e-7)
    np.testing.assert_allclose(params.views[5], basis @ head.trainable.views[5], rtol=1e-6,
                               atol=1e-7)


def test_concentration_gain_is_geometric_to_its_final_value():
    training = TrainingParams(episodes=100, anneal_episodes=50, policy_head="von_mises",
                              concentration_gain_final=100.0)
    assert concentration_gain_at(training, 0) == 1.0
    assert concentration_gain_at(training, 25) == pytest.approx(10.0)
    assert concentration_gain_at(training, 50) == concentration_gain_at(training, 99) == 100.0


def test_low_rank_episode_forward_matches_the_policy_files_forward(physics):
    """Training episodes compute the von Mises head's logits from its two outputs; the
    policy file holds the product layer that rollouts use: the same logits to rounding."""
    _, params = _net_and_params("xy_phase_goal", hidden=(16, 16))
    head = VonMisesHead(params, physics.action_angles())
    head.rescale(7.0)
    head.expand()
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), "xy_phase_goal", physics)
    integrator = training_integrator(physics, math.pi, math.inf, 1.0)
    ep = run_episode(policy, integrator, 4, np.random.default_rng(0), head=head)
    _, _, logits, values = policy.forward(ep.states)
    np.testing.assert_allclose(ep.logits, logits, rtol=1e-5, atol=1e-5)
    np.testing.assert_array_equal(ep.values, values)  # the body and critic are shared code
    # the greedy path: the same headings from either forward pass
    low_rank = run_episode(policy, integrator, 1, np.random.default_rng(0), greedy=True,
                           head=head)
    full = run_episode(policy, integrator, 1, np.random.default_rng(0), greedy=True)
    np.testing.assert_array_equal(low_rank.actions, full.actions)


def _reference_draw(logits: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
    """Inverse-CDF draw from softmax(logits) in float64 numpy: the first j with cdf >= u."""
    weights = np.exp(logits - logits.max(axis=1, keepdims=True))
    cdf = np.cumsum(weights, axis=1)
    return (cdf < uniforms[:, None] * cdf[:, -1:]).sum(axis=1)


@pytest.mark.parametrize("head", ["von_mises", "softmax"])
def test_act_draws_from_the_files_softmax(physics, head):
    """Rollouts' actions: the von Mises head's files are evaluated in factored form (rank 2),
    a softmax layer as it is; either way the draw is softmax(logits of the file's layer)."""
    _, params = _net_and_params("xy_phase_goal", hidden=(16, 16))
    if head == "von_mises":
        vm = VonMisesHead(params, physics.action_angles())
        vm.rescale(40.0)  # concentrated, as trained policies are
        vm.expand()
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), "xy_phase_goal", physics)
    basis, head_w, head_b = low_rank_head(policy.w[4], policy.w[5])
    assert basis.shape == ((64, 2) if head == "von_mises" else (0, 0))
    if head == "von_mises":  # the factors give back the file's layer
        np.testing.assert_allclose(basis @ head_w, policy.w[4], rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(basis @ head_b, policy.w[5], rtol=1e-5, atol=1e-4)
    rng = np.random.default_rng(3)
    feats = state_features(rng.uniform(-26, 26, 4000), rng.uniform(-26, 26, 4000), 1.3,
                           physics, "xy_phase_goal", math.pi)
    logits = policy.logits(feats).astype(float)
    uniforms = rng.random(4000)
    sampled = policy.act(feats, uniforms)
    # equal but where u falls within rounding of a cdf step
    assert (sampled == _reference_draw(logits, uniforms)).mean() > 0.998
    greedy = policy.act(feats, None)
    assert (greedy == logits.argmax(axis=1)).mean() > 0.998
    np.testing.assert_array_equal(policy.act(feats, uniforms), sampled)  # deterministic
    with pytest.raises(ValueError, match="uniforms"):
        policy.act(feats, uniforms[:10])
    # a policy over live weights: act follows the layer when it changes under it
    policy.w[4][...] = np.flip(policy.w[4], axis=0)
    policy.w[5][...] = np.flip(policy.w[5], axis=0)
    moved = policy.logits(feats).astype(float)
    assert (policy.act(feats, None) == moved.argmax(axis=1)).mean() > 0.998


@pytest.mark.parametrize("clip", [0.0, 1.0])
def test_adam_matches_torch(clip):
    """Adam's step, and with ``clip`` torch's clip_grad_norm_ before it (gradients of norm
    about 7 and 0.35: clipped and not)."""
    rng = np.random.default_rng(0)
    p0 = rng.standard_normal(50).astype(np.float32)
    ours = p0.copy()
    adam = Adam.zeros(50)
    theirs = torch.nn.Parameter(torch.from_numpy(p0.copy()))
    opt = torch.optim.Adam([theirs], lr=3e-3)
    for step in range(30):
        g = (rng.standard_normal(50) * (0.05 if step % 3 == 0 else 1.0)).astype(np.float32)
        before = g.copy()
        adam.update(ours, g, 3e-3, clip)
        np.testing.assert_array_equal(g, before)  # the gradient itself is left unclipped
        theirs.grad = torch.from_numpy(g.copy())
        if clip > 0:
            torch.nn.utils.clip_grad_norm_([theirs], clip)
        opt.step()
    np.testing.assert_allclose(ours, theirs.detach().numpy(), rtol=1e-5, atol=1e-6)


def _monte_carlo_returns(traj, rewards, gamma):
    """Reference: G_t = r_t + gamma G_{t+1} per trajectory, rows in time order."""
    out, g = np.empty(len(rewards)), {}
    for i in range(len(rewards) - 1, -1, -1):
        g[traj[i]] = rewards[i] + gamma * g.get(traj[i], 0.0)
        out[i] = g[traj[i]]
    return out


def test_gae_with_lambda_one_is_the_monte_carlo_advantage():
    rng = np.random.default_rng(0)
    traj = np.array([0, 1, 2, 0, 1, 0, 0])
    rewards = rng.standard_normal(7)
    values = rng.standard_normal(7)
    adv = gae_advantages(traj, rewards, values, 0.9, 1.0, 3)
    np.testing.assert_allclose(adv, _monte_carlo_returns(traj, rewards, 0.9) - values,
                               atol=1e-12)
    # lambda = 0: the one-step TD error
    td = gae_advantages(traj, rewards, values, 0.9, 0.0, 3)
    assert td[0] == pytest.approx(rewards[0] + 0.9 * values[3] - values[0])
    assert td[6] == pytest.approx(rewards[6] - values[6])  # terminal row


def test_schedules_are_linear_then_constant():
    assert schedule(1.0, None, 500, 100) == 1.0
    assert schedule(1.0, 0.0, 0, 100) == 1.0
    assert schedule(1.0, 0.0, 50, 100) == pytest.approx(0.5)
    assert schedule(1.0, 0.0, 100, 100) == 0.0
    assert schedule(1.0, 0.0, 1000, 100) == 0.0
    # each schedule has its own end; the entropy's defaults to the learning rate's
    assert TrainingParams(episodes=100).entropy_anneal_until == 100
    assert TrainingParams(episodes=100, anneal_episodes=80).entropy_anneal_until == 80
    split = TrainingParams(episodes=100, anneal_episodes=80, entropy_anneal_episodes=40)
    assert (split.anneal_until, split.entropy_anneal_until) == (80, 40)


@pytest.mark.parametrize("shape", BARRIER_SHAPES)
@pytest.mark.parametrize("pe", [math.inf, 30.0])
def test_compiled_episode_equals_swarm_stepping(physics, pe, shape):
    """The training episode is the rollout machinery (Swarm + Integrator), step for step,
    with each barrier shape (which reaches the compiled episode: the states differ)."""
    _, params = _net_and_params()
    other = dataclasses.replace(physics, barrier_shape=shape)
    if shape != physics.barrier_shape:
        policy = NumpyPolicy(params.as_dict(), physics.action_angles(), "xyt", physics)
        ours = run_episode(policy, training_integrator(physics, math.pi, pe, 1.0), 5,
                           np.random.default_rng(7))
        theirs = run_episode(policy, training_integrator(other, math.pi, pe, 1.0), 5,
                             np.random.default_rng(7))
        assert ours.states.shape != theirs.states.shape or not np.array_equal(ours.states,
                                                                              theirs.states)
    physics = other
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), "xyt", physics)
    integ = training_integrator(physics, math.pi, pe, 1.0)
    ep = run_episode(policy, integ, 5, np.random.default_rng(7))

    rng = np.random.default_rng(7)
    swarm = Swarm(integ, 5)
    rows = []
    while not swarm.done:
        feats = state_features(swarm.x, swarm.y, swarm.t, physics, "xyt", math.pi)
        a = policy.act(feats, rng.random(swarm.n_running))
        rows.append((swarm.ids.copy(), feats, a))
        swarm.step(policy.angles[a], rng)
    np.testing.assert_array_equal(np.concatenate([r[0] for r in rows]), ep.traj)
    np.testing.assert_array_equal(np.concatenate([r[1] for r in rows]), ep.states)
    np.testing.assert_array_equal(np.concatenate([r[2] for r in rows]), ep.actions)
    np.testing.assert_array_equal(swarm.outcome, ep.outcome)
    np.testing.assert_array_equal(swarm.end_time, ep.end_time)


def test_a2c_update_moves_the_critic_towards_its_targets(physics):
    """One small step on one batch lowers that batch's value loss (same targets)."""
    _, params = _net_and_params()
    ep = _episode_batch(physics, params)
    training = TrainingParams(learning_rate=1e-4, hidden=(16, 16))
    # lambda = 1: the critic's target is G_t
    target = _monte_carlo_returns(ep.traj, ep.rewards * training.reward_scale, training.gamma)
    before = a2c_update(params, params.like(), Adam.zeros(params.flat.shape[0]), ep, training,
                        0)
    policy = NumpyPolicy(params.as_dict(), physics.action_angles(), "xyt", physics)
    after = np.mean((target - policy.value(ep.states)) ** 2)
    assert before[1] == pytest.approx(np.mean((target - ep.values) ** 2), rel=1e-5)
    assert after < before[1]


def test_training_params_reject_settings_that_cannot_learn():
    for bad, key in (({"episodes": 0}, "episodes"), ({"entropy_weight": -1e-3}, "entropy_weight"),
                     ({"anneal_episodes": 0}, "anneal_episodes"),
                     ({"episodes": 100, "anneal_episodes": 200}, "anneal_episodes"),
                     ({"episodes": 100, "entropy_anneal_episodes": 101},
                      "entropy_anneal_episodes"),
                     ({"gae_lambda": 1.5}, "gae_lambda"),
                     ({"learning_rate_final": -1.0}, "learning_rate_final"),
                     ({"state_input": "xyz"}, "state_input"),
                     ({"policy_head": "gaussian"}, "policy_head"),
                     ({"policy_head": "softmax", "concentration_gain_final": 10.0},
                      "concentration_gain_final"),
                     ({"policy_head": "von_mises", "concentration_gain_final": 0.0},
                      "concentration_gain_final")):
        with pytest.raises(ValueError, match=f"training.{key}"):
            TrainingParams(**bad)


def test_greedy_episode_reaches_target_without_barrier():
    from tests.conftest import constant_policy

    p = PhysicsParams(U0=0.0)
    ep = run_episode(constant_policy(p, 0), training_integrator(p, math.pi, math.inf, 1.0), 3,
                     np.random.default_rng(0), greedy=True)
    assert (ep.outcome == TARGET).all()
    assert ep.rewards[-1] == pytest.approx(100.0 - p.decision_dt)


def test_paper_preset_is_valid_and_differs_from_the_default():
    import yaml

    from tests.conftest import REPO

    paper = TrainingParams.from_dict(yaml.safe_load((REPO / "config" / "paper-a2c.yaml")
                                                    .read_text())["training"])
    assert paper.learning_rate_final is None and paper.entropy_weight_final is None
    assert paper.state_input == "xyt" and paper.learning_rate == 1e-3
    assert schedule(paper.learning_rate, paper.learning_rate_final, 19999, 20000) == 1e-3
    default = TrainingParams()
    assert default.state_input == "xy_phase_goal" and default.learning_rate_final == 0.0
    assert default.policy_head == "von_mises" and paper.policy_head == "softmax"
    assert paper.concentration_gain_final == 1.0


def test_entropy_schedule_ends_on_its_own_episode(physics):
    """At entropy_anneal_episodes the entropy term is gone while the learning rate, on its
    own longer schedule, still moves the weights."""
    _, params = _net_and_params()
    ep = _episode_batch(physics, params)
    training = TrainingParams(episodes=100, entropy_weight=0.05, entropy_weight_final=0.0,
                              entropy_anneal_episodes=40, learning_rate_final=0.0,
                              hidden=(16, 16))
    before = params.flat.copy()
    policy_loss, value_loss, _, total = a2c_update(params, params.like(),
                                                   Adam.zeros(params.flat.shape[0]), ep,
                                                   training, 40)
    assert total == pytest.approx(policy_loss + 0.5 * value_loss, rel=1e-12)
    assert not np.array_equal(params.flat, before)
    _, params = _net_and_params()
    _, _, entropy, total = a2c_update(params, params.like(), Adam.zeros(params.flat.shape[0]),
                                      ep, training, 20)  # halfway: weight 0.025
    assert total == pytest.approx(policy_loss + 0.5 * value_loss - 0.025 * entropy, rel=1e-6)


def test_entropy_controller_follows_its_target():
    training = TrainingParams(episodes=100, entropy_weight=1e-2, entropy_target=2.0,
                              entropy_target_final=0.0, entropy_anneal_episodes=50,
                              entropy_adapt_rate=0.1)
    # below the target the weight grows, above it shrinks; the target moves on its schedule
    assert adapt_entropy_weight(training, 0, 1e-2, 1.0) == pytest.approx(1e-2 * math.exp(0.1))
    assert adapt_entropy_weight(training, 0, 1e-2, 3.0) == pytest.approx(1e-2 * math.exp(-0.1))
    assert adapt_entropy_weight(training, 25, 1e-2, 1.0) == pytest.approx(1e-2)  # target 1
    assert adapt_entropy_weight(training, 80, 1e-2, 0.5) == pytest.approx(1e-2 * math.exp(-0.05))
    assert adapt_entropy_weight(training, 0, 1.0, 0.0) == 1.0  # bounded
    # the update uses the adapted weight, not the schedule
    assert entropy_weight_at(training, 10, 0.3) == 0.3
    scheduled = TrainingParams(episodes=100, entropy_weight=1e-2, entropy_weight_final=0.0)
    assert entropy_weight_at(scheduled, 50, 0.3) == pytest.approx(5e-3)
