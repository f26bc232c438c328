"""Speed of the core: integrator, one training, one radius of the simulation stage.

Prints figures; asserts nothing (the machines are shared and noisy: compare the ratios
measured side by side in one run). Rates are per CPU second of this process (or of the child
process, for the rollout), which a busy machine disturbs far less than wall time; the wall
time is printed beside. Targets (the core's speed targets): integrator >= 1e8 particle-substeps/s
on one core for 10,000 particles inside the barrier; one training of 20,000 episodes x 10
trajectories in <= 5 minutes on one core; one radius (10,000 trajectories) in <= 2 s with
process start.

    python benchmarks/bench_core.py [--train-episodes 2000] [--full-training]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as sabp/__init__.py does, before numpy

import numpy as np  # noqa: E402

from sabp.params import PhysicsParams, TrainingParams  # noqa: E402
from sabp.physics import Integrator  # noqa: E402


def numpy_reference_step(p: PhysicsParams, omega: float, a_p: float, x, y, theta, t0: float):
    """Plain numpy Euler over the substeps of one decision (the reference, no events)."""
    dt = p.substep_dt
    kappa = p.drift_coefficient / a_p
    ex, ey = p.v0 * np.cos(theta), p.v0 * np.sin(theta)
    for s in range(p.substeps):
        t = t0 + s * dt
        dx = x - p.r_orbit * math.cos(omega * t)
        dy = y - p.r_orbit * math.sin(omega * t)
        r2 = dx * dx + dy * dy
        f = np.where(r2 <= p.cutoff_radius**2,
                     kappa / p.sigma**2 * np.exp(-r2 / (2 * p.sigma**2)), 0.0)
        x = x + dt * (ex + f * dx)
        y = y + dt * (ey + f * dy)
    return x, y


def bench_integrator(n: int = 10000, decisions: int = 40) -> None:
    # a slow particle (v0 = 0.5) stays inside the barrier for the whole measurement
    p = PhysicsParams(v0=0.5)
    rng = np.random.default_rng(0)
    x0 = rng.uniform(-5, 5, n)
    y0 = rng.uniform(-5, 5, n)
    theta = rng.uniform(0, 2 * np.pi, n)
    work = n * p.substeps * decisions

    for pe, label in ((math.inf, "noise-free"), (100.0, "Pe = 100")):
        integ = Integrator(p, math.pi, 1.0, pe, stop_at_wall=True, stop_at_target=False)
        x, y, psi = x0.copy(), y0.copy(), np.zeros(n)
        act = np.ones(n, bool)
        scratch = (np.zeros(n, np.int8), np.zeros(n), np.zeros(n), np.zeros(n, bool))
        integ.advance(x, y, psi, theta, act, 0.0, integ.draw_normals(rng, n), *scratch)  # JIT
        best = math.inf
        for _ in range(3):
            x, y = x0.copy(), y0.copy()
            start = time.process_time()
            for k in range(decisions):
                integ.advance(x, y, psi, theta, act, k * p.decision_dt,
                              integ.draw_normals(rng, n), *scratch)
            best = min(best, time.process_time() - start)
        print(f"integrator numba ({label}): {work / best:.3g} particle-substeps/s "
              f"({n} particles x {p.substeps} substeps x {decisions} decisions)")
        if pe == math.inf:
            fast = work / best
    best = math.inf
    for _ in range(3):
        x, y = x0.copy(), y0.copy()
        start = time.process_time()
        for k in range(decisions):
            x, y = numpy_reference_step(p, math.pi, 1.0, x, y, theta, k * p.decision_dt)
        best = min(best, time.process_time() - start)
    ref = work / best
    print(f"integrator numpy reference (noise-free): {ref:.3g} particle-substeps/s")
    print(f"integrator speed-up over numpy: {fast / ref:.1f}x; target 1e8/s: "
          f"{'met' if fast >= 1e8 else 'NOT met'} ({fast / 1e8:.2f} of target)")


def bench_training(episodes: int) -> Path:
    from sabp.training import train

    outdir = Path(tempfile.mkdtemp(prefix="sabp-bench-train-"))
    physics = PhysicsParams()
    training = TrainingParams(episodes=episodes, checkpoint_every=max(1, episodes // 4))
    start, start_cpu = time.perf_counter(), time.process_time()
    train(physics, training, math.pi, math.inf, 0, outdir)
    elapsed = time.perf_counter() - start
    rate = episodes / (time.process_time() - start_cpu)
    projected = TrainingParams().episodes / rate
    print(f"training (omega = pi, Pe = inf, N = {training.trajectories_per_episode}): "
          f"{rate:.0f} episodes per CPU second over {episodes} episodes (wall {elapsed:.0f} s); "
          f"projected "
          f"{TrainingParams().episodes} episodes: {projected:.0f} s "
          f"(target 300 s: {'met' if projected <= 300 else 'NOT met'})")
    return outdir / "policy.npz"


def bench_rollout(policy: Path, n: int = 10000) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for a_p, pe in ((1.0, "inf"), (0.6, "100"), (3.0, "inf")):
            cmd = [sys.executable, "-m", "sabp", "rollout", "--policy", str(policy),
                   "--a-p", str(a_p), "--pe-sim", pe, "--n", str(n), "--out",
                   f"{tmp}/r.parquet"]
            subprocess.run(cmd, check=True, capture_output=True)  # warm the numba cache
            before = os.times()
            subprocess.run(cmd, check=True, capture_output=True)
            after = os.times()
            cpu = (after.children_user - before.children_user
                   + after.children_system - before.children_system)
            wall = after.elapsed - before.elapsed
            print(f"rollout a_p = {a_p}, Pe_sim = {pe}, {n} trajectories, process start "
                  f"included: {cpu:.2f} CPU s, {wall:.2f} s wall (target 2 s: "
                  f"{'met' if cpu <= 2 else 'NOT met'})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--train-episodes", type=int, default=2000)
    parser.add_argument("--full-training", action="store_true",
                        help="train the full 20,000 episodes (about 5 minutes)")
    args = parser.parse_args()
    bench_integrator()
    episodes = TrainingParams().episodes if args.full_training else args.train_episodes
    policy = bench_training(episodes)
    bench_rollout(policy)


if __name__ == "__main__":
    main()
