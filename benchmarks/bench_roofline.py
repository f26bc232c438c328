"""Roofline of the core kernels: this tree against earlier commits, side by side in one run.

For the act (``NumpyPolicy.act``, 1,000 rows, von Mises head of rank 2), a training decision
step and the integrator without and with noise (Pe = 100, per particle-substep), each
implementation runs in a fresh process (an earlier commit from a git worktree put first on
sys.path), alternately; each piece is timed ``--repeat`` times in short runs (about a
millisecond) and the shortest is kept: on a shared machine, the run that nothing interrupted.

The integrator on an episode's 10 particles is timed twice: called from Python as a
rollout calls it (the call's dispatch, about 4 us, and the draw included), and from a
compiled loop as the training episode calls it (the noise drawn beforehand, not timed).

The training decision step is measured on a training's own episode: the default learner
(w = pi) trains ``SPLIT_EPISODES`` episodes, at Pe = inf and at Pe = 1e3, and its last
episode (N = 10, about 360 rows: the full run's mean is 364) and that episode's update are
then timed per row, with the split of the update: output gradients, head (output layer)
backward, body (two tanh layers) backward, Adam with the clipping, GAE, and the rest (Python
and numpy in ``a2c_update``). For the earlier kernels (``_output_gradients``,
``_head_backward``, ``_body_backward`` and numpy's BLAS in ``_backpropagate``) the pieces
are their own calls; the fused update (one compiled call, ``_a2c_step``) is split by timing
its parts alone: the output gradients and the head's part as loops over the same
primitives, the body as the rest of ``_gradient``.

Printed: the work per row (multiply-adds of the network's layers, counted as 2 flops each;
tanh, exp and the draw are not counted), the CPU time per row of each tree, the ratios to
the first baseline, and the fraction of the core's float32 peak the layers' flops reach. The
peak is measured in the same child: numpy's single-threaded float32 matmul of 256 x 256
matrices (OpenBLAS's AVX2 kernel), so "fraction of peak" is relative to what BLAS reaches on
this core. Asserts nothing (shared machines are noisy: compare ratios).

    python benchmarks/bench_roofline.py [--baseline 8f49a4e [--baseline a8cc7c8]] [--repeat 300]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from worktrees import baseline_trees

SPLIT_EPISODES = 1000

_CHILD = r"""
import json, math, sys, tempfile, time
root, repeat, split_episodes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sys.path.insert(0, root)
import numpy as np
import sabp
assert sabp.__file__.startswith(root), sabp.__file__
from sabp.params import PhysicsParams, TrainingParams
from sabp.physics import Integrator
from sabp.policy import NumpyPolicy, n_features, state_features
from sabp import training as T

def best(f, reset=None):
    # the shortest of many short runs: a run the machine did not interrupt
    f()
    t_min = math.inf
    for _ in range(repeat):
        if reset is not None:
            reset()
        t = time.perf_counter()
        f()
        t_min = min(t_min, time.perf_counter() - t)
    return t_min

out = {}
a = np.ones((256, 256), np.float32)
b = np.ones((256, 256), np.float32)
out["peak_gflops"] = 2 * 256**3 / best(lambda: a @ b) / 1e9

physics = PhysicsParams()
angles = physics.action_angles()
tp = TrainingParams()
params = T.initial_parameters(n_features(tp.state_input), tp.hidden, angles.shape[0],
                              np.random.SeedSequence(0))
head = T.VonMisesHead(params, angles)
head.rescale(20.0)  # concentrated, as trained policies are
head.expand()
policy = NumpyPolicy(params.as_dict(), angles, tp.state_input, physics)
rng = np.random.default_rng(1)
n = 1000
feats = state_features(rng.uniform(-26, 26, n), rng.uniform(-26, 26, n), 3.7, physics,
                       tp.state_input, math.pi)
u = rng.random(n)
out["act_us"] = best(lambda: policy.act(feats, u)) / n * 1e6
out["act_greedy_us"] = best(lambda: policy.act(feats, None)) / n * 1e6

# --- a training decision step: a training's last episode and its update ---
PIECES = ("output gradients", "head backward", "body backward", "Adam + clipping", "GAE")
WRAPPED = ("_episode", "gae_advantages", "_output_gradients", "_head_backward",
           "_body_backward", "_backpropagate", "_adam_step", "_a2c_step")
calls = {}
def timed(name, f):
    def g(*a, **k):
        t = time.perf_counter()
        res = f(*a, **k)
        calls[name] = calls.get(name, 0.0) + time.perf_counter() - t
        return res
    return g

def best_calls(f, reset=None):
    # (time, the wrapped calls' times) of the shortest run
    f()
    top = (math.inf, {})
    for _ in range(repeat):
        if reset is not None:
            reset()
        calls.clear()
        t = time.perf_counter()
        f()
        t = time.perf_counter() - t
        if t < top[0]:
            top = (t, dict(calls))
    return top

def last_episode_of_training(pe):
    # the arguments of the last run_episode and a2c_update of a short training
    got = {}
    real_run, real_update = T.run_episode, T.a2c_update
    def run(*a, **k):
        got["run"] = (a, k)
        return real_run(*a, **k)
    def update(*a, **k):
        got["update"] = a
        return real_update(*a, **k)
    T.run_episode, T.a2c_update = run, update
    try:
        T.train(physics, TrainingParams(episodes=split_episodes, checkpoint_every=10**9),
                math.pi, pe, 0, tempfile.mkdtemp())
    finally:
        T.run_episode, T.a2c_update = real_run, real_update
    return got

fused = hasattr(T, "_a2c_step")
if fused:  # the fused update's parts, alone, on the same primitives
    import numba as nb
    from sabp.fastmath import NETWORK_FLAGS
    BLOCK = T.BACKWARD_ROWS

    @nb.njit(**NETWORK_FLAGS)
    def output_part(logits, weights, actions, adv, basis_t, d_p, scale):
        s = 0.0
        for i in range(logits.shape[0]):
            lp, h = T._policy_output_gradient(logits[i], weights[i], actions[i], adv[i], 1.0,
                                              1e-3, scale, basis_t, d_p[i % BLOCK])
            s += lp + h
        return s

    @nb.njit(**NETWORK_FLAGS)
    def head_part(h2, d_p, wp, gp):
        d_h2 = np.empty((BLOCK, h2.shape[1]), h2.dtype)
        for i in range(0, h2.shape[0] - BLOCK + 1, BLOCK):
            T._through_layer(d_p, wp, d_h2)
            T._outer_block(d_p, h2[i:i + BLOCK], gp)
        return d_h2

# compile every kernel before the wrapping: a compiled caller (the fused _a2c_step calls
# gae_advantages and _adam_step) resolves its callees when it compiles, and a wrapper is no
# numba function (a tree without a numba cache would fail to compile)
T.train(physics, TrainingParams(episodes=2, checkpoint_every=10**9), math.pi, 1e3, 0,
        tempfile.mkdtemp())
originals = {k: getattr(T, k) for k in WRAPPED if hasattr(T, k)}
for k, f in originals.items():
    setattr(T, k, timed(k, f))
for label, pe in (("free", math.inf), ("noisy", 1e3)):
    got = last_episode_of_training(pe)
    (params_t, grad_t, adam_t, ep, training, episode, weight, head_t) = got["update"]
    (policy_t, integ, n_traj, _), _ = got["run"]
    rows = ep.actions.shape[0]
    buffers = T.EpisodeBuffers(policy_t, physics, n_traj, head_t)
    t_ep, c_ep = best_calls(lambda: T.run_episode(policy_t, integ, n_traj,
                                                  np.random.default_rng(11), head=head_t,
                                                  buffers=buffers))
    ep_rows = T.run_episode(policy_t, integ, n_traj, np.random.default_rng(11), head=head_t,
                            buffers=buffers).actions.shape[0]
    saved = (head_t.trainable.flat.copy(), adam_t.m.copy(), adam_t.v.copy(), adam_t.step)
    def reset():
        head_t.trainable.flat[:] = saved[0]
        adam_t.m[:] = saved[1]
        adam_t.v[:] = saved[2]
        adam_t.step = saved[3]
    t_up, c_up = best_calls(lambda: T.a2c_update(params_t, grad_t, adam_t, ep, training,
                                                 episode, weight, head_t), reset)
    values = ep.values.astype(np.float64)
    adv = originals["gae_advantages"](ep.traj, ep.rewards * training.reward_scale, values,
                                      training.gamma, training.gae_lambda, n_traj)
    if fused:
        tr, g = head_t.trainable, head_t.grad
        d_p = np.ones((BLOCK, 2), np.float32)
        scale = np.float32(1.0 / rows)
        t_grad = best(lambda: T._gradient(
            ep.states, ep.hidden1, ep.hidden2, ep.logits, ep.weights, ep.values, ep.actions,
            adv, adv + values, 1.0, 0.5, weight, head_t.basis_t, tr.flat, g.flat), reset)
        t_out = best(lambda: output_part(ep.logits, ep.weights, ep.actions, adv,
                                         head_t.basis_t, d_p, scale))
        gp = g.views[4].copy()
        t_head = best(lambda: head_part(ep.hidden2, d_p, tr.views[4], gp))
        pieces = {"output gradients": t_out, "head backward": t_head,
                  "body backward": t_grad - t_out - t_head,
                  "Adam + clipping": best(lambda: originals["_adam_step"](
                      tr.flat, g.flat, adam_t.m, adam_t.v, 100, 1e-3, 0.9, 0.999, 1e-8, 1.0),
                      reset),
                  "GAE": best(lambda: originals["gae_advantages"](
                      ep.traj, ep.rewards * training.reward_scale, values, training.gamma,
                      training.gae_lambda, n_traj))}
    else:
        pieces = {"output gradients": c_up["_output_gradients"],
                  "head backward": c_up["_head_backward"],
                  "body backward": c_up["_backpropagate"] - c_up["_head_backward"],
                  "Adam + clipping": c_up["_adam_step"], "GAE": c_up["gae_advantages"]}
    split = {"rows": int(rows), "episode_rows": int(ep_rows),
             "episode": t_ep / ep_rows * 1e6, "episode kernel": c_ep["_episode"] / ep_rows * 1e6,
             "update": t_up / rows * 1e6,
             **{k: v / rows * 1e6 for k, v in pieces.items()}}
    split["rest of the update"] = split["update"] - sum(split[k] for k in PIECES)
    out["split_" + label] = split
for k, f in originals.items():
    setattr(T, k, f)

import numba as nb
from sabp.physics import advance_particles
IN_KERNEL_STEPS = 20

@nb.njit
def advance_loop(x, y, x0, y0, psi, th, act, cx, cy, before, keys, after, ev, et, ey, tt):
    for k in range(keys.shape[0]):
        x[:] = x0
        y[:] = y0
        advance_particles(x, y, psi, th, act, 0.0, cx, cy, *before, keys[k], *after, ev, et, ey, tt)

p = PhysicsParams(v0=0.5)  # slow: the particles stay inside the barrier
cases = []
for m, tag in ((2000, ""), (10, "10")):  # a rollout's batch, a training episode's
    cases += [(m, f"integrator{tag}_free", math.inf), (m, f"integrator{tag}_noisy", 100.0)]
for m, label, pe in cases:
    x0 = rng.uniform(-5, 5, m); y0 = rng.uniform(-5, 5, m); th = rng.uniform(0, 2 * np.pi, m)
    ig = Integrator(p, math.pi, 1.0, pe, stop_at_wall=True, stop_at_target=False)
    scratch = (np.zeros(m, np.int8), np.zeros(m), np.zeros(m), np.zeros(m, bool))
    act = np.ones(m, bool)
    r = np.random.default_rng(2)
    x, y, psi = x0.copy(), y0.copy(), np.zeros(m)
    def reset():
        x[:] = x0
        y[:] = y0
    out[label + "_ns"] = best(lambda: ig.advance(x, y, psi, th, act, 0.0, ig.draw_normals(r, m),
                                                 *scratch), reset) / (m * p.substeps) * 1e9
    if m < 100:
        # the same steps from a compiled loop, as the training episode calls advance_particles: a
        # Python call costs about 4 us (28 arguments), 8 ns per particle-substep of 10
        # particles; the noise of each step is drawn beforehand (not timed)
        keys = np.stack([ig.draw_normals(r, m) for _ in range(IN_KERNEL_STEPS)])
        cx, cy = ig.grid_centers[0][0], ig.grid_centers[1][0]
        out[label + "_kernel_ns"] = best(lambda: advance_loop(
            x, y, x0, y0, psi, th, act, cx, cy, ig.constants_before_normals, keys,
            ig.constants_after_normals, *scratch)) / (IN_KERNEL_STEPS * m * p.substeps) * 1e9
h1, h2 = tp.hidden
out["layer_flops"] = 2 * (n_features(tp.state_input) * h1 + h1 * h2 + 3 * h2)
out["backward_flops"] = 2 * (n_features(tp.state_input) * h1 + 2 * h1 * h2 + 2 * 3 * h2)
print(json.dumps(out))
"""

SPLIT_ROWS = ("episode", "episode kernel", "update", "output gradients", "head backward",
              "body backward", "Adam + clipping", "GAE", "rest of the update")


def run_child(root: Path, repeat: int) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "PYTHONPATH": str(root)}
    res = subprocess.run([sys.executable, "-c", _CHILD, str(root), str(repeat),
                          str(SPLIT_EPISODES)], check=True, capture_output=True, text=True,
                         env=env, cwd=root)
    return json.loads(res.stdout.strip().splitlines()[-1])


def cpu_name() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return "unknown CPU"


def shortest(runs: list[dict]) -> dict:
    """Each number's best over the rounds (the peak's largest, every time's shortest)."""
    out = {}
    for k, v in runs[0].items():
        if isinstance(v, dict):
            out[k] = shortest([r[k] for r in runs])
        else:
            out[k] = (max if k == "peak_gflops" else min)(r[k] for r in runs)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", action="append",
                        help="git revision of an implementation to compare with (repeatable; "
                             "default 8f49a4e, main before the float32 kernels)")
    parser.add_argument("--repeat", type=int, default=300,
                        help="short runs per piece (the shortest is kept)")
    parser.add_argument("--rounds", type=int, default=2,
                        help="alternating child runs per tree (best of them is kept)")
    args = parser.parse_args()
    baselines = args.baseline or ["8f49a4e"]
    with baseline_trees(baselines) as trees:
        results: dict[str, list[dict]] = {name: [] for name in trees}
        for _ in range(args.rounds):
            for name, root in trees.items():
                results[name].append(run_child(root, args.repeat))
    best = {name: shortest(rs) for name, rs in results.items()}
    names = list(trees)
    this, first = best["this tree"], best[names[0]]
    peak = max(r["peak_gflops"] for r in best.values())
    print(f"CPU: {cpu_name()}, one core; trees: {', '.join(names)}; shortest of {args.repeat} "
          f"x {args.rounds} short runs per piece (wall time of uninterrupted runs)")
    print(f"peak (numpy float32 matmul 256^3, one thread): {peak:.1f} GFLOP/s")
    flops = {"act_us": first["layer_flops"], "act_greedy_us": first["layer_flops"]}
    rows = [("act, sampled (per row)", "act_us", "us"),
            ("act, greedy (per row)", "act_greedy_us", "us"),
            ("integrator, 2000 particles, noise-free (per particle-substep)",
             "integrator_free_ns", "ns"),
            ("integrator, 2000 particles, Pe = 100 (per particle-substep)",
             "integrator_noisy_ns", "ns"),
            ("integrator, 10 particles (an episode's), noise-free, called from Python "
             "(per particle-substep)", "integrator10_free_ns", "ns"),
            ("integrator, 10 particles, Pe = 100, called from Python (the draw included)",
             "integrator10_noisy_ns", "ns"),
            ("integrator, 10 particles, noise-free, from a compiled loop (as in an episode)",
             "integrator10_free_kernel_ns", "ns"),
            ("integrator, 10 particles, Pe = 100, from a compiled loop (the draw not timed)",
             "integrator10_noisy_kernel_ns", "ns")]
    print("| piece | " + " | ".join(names) + " | this / " + names[0] + " | peak fraction, "
          + " / ".join(names) + " |")
    print("|---|" + "---|" * (len(names) + 2))
    for label, key, unit in rows:
        frac = (" / ".join(f"{flops[key] / (best[n][key] * 1e3) / peak:.2f}" for n in names)
                if key in flops else "-")
        print(f"| {label} | " + " | ".join(f"{best[n][key]:.3f} {unit}" for n in names)
              + f" | {this[key] / first[key]:.2f} | {frac} |")
    for label, case in (("w = pi, Pe = inf", "split_free"), ("w = pi, Pe = 1e3", "split_noisy")):
        s = {n: best[n][case] for n in names}
        print(f"\ntraining decision step, {label}: the default learner's episode "
              f"{SPLIT_EPISODES} (" + ", ".join(f"{n}: {s[n]['rows']} rows" for n in names)
              + "), us per decision row")
        print("| piece | " + " | ".join(names) + " | this / " + names[0] + " |")
        print("|---|" + "---|" * (len(names) + 1))
        for key in SPLIT_ROWS:
            print(f"| {key} | " + " | ".join(f"{s[n][key]:.3f}" for n in names)
                  + f" | {s['this tree'][key] / s[names[0]][key]:.2f} |")
        step = {n: s[n]["episode"] + s[n]["update"] for n in names}
        print("| **decision step (episode + update)** | "
              + " | ".join(f"{step[n]:.3f}" for n in names)
              + f" | **{step['this tree'] / step[names[0]]:.2f}** |")
        print("update's flops (backward and head, " + f"{first['backward_flops']} per row) at "
              + ", ".join(f"{n}: {first['backward_flops'] / (s[n]['update'] * 1e3) / peak:.2f}"
                          for n in names) + " of the peak")
    for n in names:
        r = best[n]
        print(f"{n}: noisy / noise-free integrator substep "
              f"{r['integrator_noisy_ns'] / r['integrator_free_ns']:.2f}x (target <= 1.5x; "
              f"10 particles from a compiled loop: "
              f"{r['integrator10_noisy_kernel_ns'] / r['integrator10_free_kernel_ns']:.2f}x)")
    print(f"act, this / {names[0]}: {this['act_us'] / first['act_us']:.2f} (target <= 0.33); "
          f"a training decision step, this / {names[0]}: at most 0.5 is the target")


if __name__ == "__main__":
    main()
