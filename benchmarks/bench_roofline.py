"""Roofline of the core kernels: this tree against an earlier commit, side by side in one run.

For the act (``NumpyPolicy.act``, 10,000 rows, von Mises head of rank 2), the training
episode kernel (``run_episode``, N = 10, per decision row), the update (``a2c_update`` on
that episode, per row) and the integrator without and with noise (Pe = 100, per
particle-substep), each implementation runs in a fresh process (the earlier commit from a
git worktree put first on sys.path), alternately; each piece is timed ``--repeat`` times in
short runs (about a millisecond) and the shortest is kept: on a shared machine, the run that
nothing interrupted.
Printed: the work per row (multiply-adds of the network's layers, counted as 2 flops each;
tanh, exp and the draw are not counted), the CPU time per row before and after, their ratio,
and the fraction of the core's float32 peak the layers' flops reach. The peak is measured in
the same child: numpy's single-threaded float32 matmul of 256 x 256 matrices (OpenBLAS's
AVX2 kernel, about 3/4 of the FMA units' peak), so "fraction of peak" is relative to what
BLAS reaches on this core. Asserts nothing (shared machines are noisy: compare ratios).

    python benchmarks/bench_roofline.py [--baseline 182987d] [--repeat 7]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, math, sys, time
root, repeat = sys.argv[1], int(sys.argv[2])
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

# an untrained head (gain 1): episodes run long, as early in training
params0 = T.initial_parameters(n_features(tp.state_input), tp.hidden, angles.shape[0],
                               np.random.SeedSequence(0))
head0 = T.VonMisesHead(params0, angles)
policy0 = NumpyPolicy(params0.as_dict(), angles, tp.state_input, physics)
for label, pe in (("episode_free", math.inf), ("episode_noisy", 100.0)):
    integ = T.training_integrator(physics, math.pi, pe, 1.0)
    buffers = T.EpisodeBuffers(policy0, physics, 10, head0)
    ep = T.run_episode(policy0, integ, 10, np.random.default_rng(5), head=head0,
                       buffers=buffers)
    rows = ep.actions.shape[0]
    cpu = best(lambda: T.run_episode(policy0, integ, 10, np.random.default_rng(5),
                                     head=head0, buffers=buffers))
    out[label + "_us"] = cpu / rows * 1e6
    out[label + "_rows"] = int(rows)

integ = T.training_integrator(physics, math.pi, math.inf, 1.0)
ep = T.run_episode(policy0, integ, 10, np.random.default_rng(5), head=head0)
grad = params0.like(np.float64)
adam = T.Adam.zeros(head0.trainable.flat.shape[0])
saved = head0.trainable.flat.copy()
def reset():
    head0.trainable.flat[:] = saved
out["update_us"] = best(lambda: T.a2c_update(params0, grad, adam, ep, tp, 100, None, head0),
                        reset) / ep.actions.shape[0] * 1e6
out["update_rows"] = int(ep.actions.shape[0])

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
h1, h2 = tp.hidden
out["layer_flops"] = 2 * (n_features(tp.state_input) * h1 + h1 * h2 + 3 * h2)
out["backward_flops"] = 2 * (n_features(tp.state_input) * h1 + 2 * h1 * h2 + 2 * 3 * h2)
print(json.dumps(out))
"""


def run_child(root: Path, repeat: int) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "PYTHONPATH": str(root)}
    res = subprocess.run([sys.executable, "-c", _CHILD, str(root), str(repeat)], check=True,
                         capture_output=True, text=True, env=env, cwd=root)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default="182987d",
                        help="git revision of the implementation to compare with")
    parser.add_argument("--repeat", type=int, default=300,
                        help="short runs per piece (the shortest is kept)")
    parser.add_argument("--rounds", type=int, default=2,
                        help="alternating before/after child runs (best of them is kept)")
    args = parser.parse_args()
    base = Path(tempfile.mkdtemp(prefix="sabp-baseline-")) / "tree"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(base),
                    args.baseline], check=True, capture_output=True)
    try:
        results: dict[str, list[dict]] = {"before": [], "after": []}
        for _ in range(args.rounds):
            results["before"].append(run_child(base, args.repeat))
            results["after"].append(run_child(REPO, args.repeat))
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(base)],
                       check=False, capture_output=True)
        shutil.rmtree(base.parent, ignore_errors=True)
    best = {impl: {k: (max if k == "peak_gflops" else min)(r[k] for r in rs)
                   for k in rs[0]} for impl, rs in results.items()}
    b, a = best["before"], best["after"]
    peak = max(b["peak_gflops"], a["peak_gflops"])
    print(f"CPU: {cpu_name()}, one core; 'before' = {args.baseline}, 'after' = this tree; "
          f"shortest of {args.repeat} x {args.rounds} "
          f"short runs per piece (wall time of uninterrupted runs)")
    print(f"peak (numpy float32 matmul 256^3, one thread): {peak:.1f} GFLOP/s")
    rows = [
        ("act, sampled (per row)", "act_us", "us", b["layer_flops"]),
        ("act, greedy (per row)", "act_greedy_us", "us", b["layer_flops"]),
        (f"episode kernel, Pe = inf (per decision row, {a['episode_free_rows']} rows)",
         "episode_free_us", "us", b["layer_flops"]),
        (f"episode kernel, Pe = 100 (per decision row, {a['episode_noisy_rows']} rows)",
         "episode_noisy_us", "us", b["layer_flops"]),
        (f"update (per row, {a['update_rows']} rows)", "update_us", "us", b["backward_flops"]),
        ("integrator, 2000 particles, noise-free (per particle-substep)",
         "integrator_free_ns", "ns", None),
        ("integrator, 2000 particles, Pe = 100 (per particle-substep)",
         "integrator_noisy_ns", "ns", None),
        ("integrator, 10 particles (an episode's), noise-free (per particle-substep)",
         "integrator10_free_ns", "ns", None),
        ("integrator, 10 particles (an episode's), Pe = 100 (per particle-substep)",
         "integrator10_noisy_ns", "ns", None),
    ]
    print("| piece | work per row | before | after | after / before | peak fraction "
          "before / after |")
    print("|---|---|---|---|---|---|")
    for label, key, unit, flops in rows:
        if flops:
            scale = 1e-6
            frac = (f"{flops / (b[key] * scale) / 1e9 / peak:.2f} / "
                    f"{flops / (a[key] * scale) / 1e9 / peak:.2f}")
            work = f"{flops} flop"
        else:
            frac, work = "-", "1 particle-substep"
        print(f"| {label} | {work} | {b[key]:.3f} {unit} | {a[key]:.3f} {unit} | "
              f"{a[key] / b[key]:.2f} | {frac} |")
    for impl, r in (("before", b), ("after", a)):
        print(f"{impl}: noisy / noise-free integrator substep "
              f"{r['integrator_noisy_ns'] / r['integrator_free_ns']:.2f}x (target <= 1.5x; "
              f"10 particles: {r['integrator10_noisy_ns'] / r['integrator10_free_ns']:.2f}x); "
              f"training decision step (episode Pe = inf + update) "
              f"{r['episode_free_us'] + r['update_us']:.3f} us")
    print(f"training decision step after / before: "
          f"{(a['episode_free_us'] + a['update_us']) / (b['episode_free_us'] + b['update_us']):.2f}"
          f" (target <= 0.5); act after / before: {a['act_us'] / b['act_us']:.2f} "
          f"(target <= 0.33)")


if __name__ == "__main__":
    main()
