"""Training speed: this tree against earlier commits, measured side by side in one run.

For each case (w = pi and w = 0 noise-free, w = pi at Pe_train = 1e3) every implementation
(this tree and each ``--baseline``) trains the same number of episodes with its default
settings, alternately, each in a fresh process (an earlier commit is checked out in a
temporary git worktree and put first on sys.path); with ``--rounds`` > 1 this is repeated
and each tree's fastest round is kept (a shared machine's other jobs only slow a run down).
Printed per implementation: episodes per CPU second, decision steps (rows of the
episode batches) per CPU second, and the projected CPU time of the paper's budget (20,000
episodes x 10 trajectories). The projection from the first episodes is an upper bound: early
episodes are the longest (an untrained policy runs to the time limit). ``--full`` also trains
the full budget with every implementation, one after the other, and prints the measured
times (they learn different paths, so their decision steps differ too). Rates are per CPU
second of the child (JIT compilation excluded: a two-episode warm-up run first); compare
ratios, not absolutes.

    python benchmarks/bench_training.py [--baseline 8f49a4e [--baseline a8cc7c8]]
        [--episodes 2000] [--rounds 1] [--full [--checkpoint-every 500]]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from worktrees import baseline_trees

PAPER_EPISODES = 20000
CASES = (("w = pi, Pe = inf", 1.0, "inf"), ("w = 0, Pe = inf", 0.0, "inf"),
         ("w = pi, Pe = 1e3", 1.0, "1000"))

_CHILD = r"""
import json, math, sys, tempfile, time
root, omega_pi, pe, episodes = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
checkpoint_every = int(sys.argv[5])
sys.path.insert(0, root)
import sabp.training as T
from sabp.params import PhysicsParams, TrainingParams, parse_pe
assert T.__file__.startswith(root), T.__file__
rows = [0]
run_episode = T.run_episode
def counted(*args, **kwargs):
    ep = run_episode(*args, **kwargs)
    rows[0] += len(ep.actions)
    return ep
T.run_episode = counted
physics = PhysicsParams()
for n in (2, episodes):  # the first run compiles (numba caches) and is not counted
    rows[0] = 0
    training = TrainingParams(episodes=n, checkpoint_every=checkpoint_every)
    start = time.process_time()
    T.train(physics, training, omega_pi * math.pi, parse_pe(pe), 0, tempfile.mkdtemp())
    cpu = time.process_time() - start
print(json.dumps({"cpu": cpu, "rows": rows[0], "episodes": episodes}))
"""


def run_child(root: Path, omega_pi: float, pe: str, episodes: int,
              checkpoint_every: int = 10**9) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", _CHILD, str(root), str(omega_pi), pe,
                          str(episodes), str(checkpoint_every)], check=True,
                         capture_output=True, text=True, env=env, cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def report(label: str, r: dict) -> str:
    eps_rate = r["episodes"] / r["cpu"]
    return (f"  {label:<10} {eps_rate:8.0f} episodes/CPU s  {r['rows'] / r['cpu']:10.3g} "
            f"decision steps/CPU s ({r['cpu'] / r['rows'] * 1e6:.2f} us each)  projected "
            f"{PAPER_EPISODES / eps_rate:7.0f} CPU s ({r['episodes']} episodes in "
            f"{r['cpu']:.1f} s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", action="append",
                        help="git revision of an implementation to compare with (repeatable; "
                             "default 8f49a4e)")
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=1,
                        help="runs per tree and case, alternating (the fastest is kept)")
    parser.add_argument("--checkpoint-every", type=int, default=10**9,
                        help="--full's checkpoint interval (default: one checkpoint, the last; "
                             "500 is the workflow's, training.checkpoint_every)")
    parser.add_argument("--full", action="store_true",
                        help="also train the full paper budget per case, every tree")
    args = parser.parse_args()
    baselines = args.baseline or ["8f49a4e"]
    first = baselines[0]
    with baseline_trees(baselines) as trees:
        print(f"training speed, {args.episodes} episodes per case, fastest of {args.rounds} "
              f"round(s); trees: {', '.join(trees)}")
        per_step = {}  # CPU s per decision step, (implementation, case)
        for label, omega_pi, pe in CASES:
            runs = {name: [] for name in trees}
            for _ in range(args.rounds):
                for name, root in trees.items():
                    runs[name].append(run_child(root, omega_pi, pe, args.episodes))
            print(label)
            for name in trees:
                fastest = min(runs[name], key=lambda r: r["cpu"] / r["rows"])
                per_step[name, label] = fastest["cpu"] / fastest["rows"]
                print(report(name, fastest))
            print(f"  a decision step, this tree / {first}: "
                  f"{per_step['this tree', label] / per_step[first, label]:.2f}"
                  + "".join(f", this tree / {rev}: "
                            f"{per_step['this tree', label] / per_step[rev, label]:.2f}"
                            for rev in baselines[1:]))
            if args.full:
                for name, root in trees.items():
                    full = run_child(root, omega_pi, pe, PAPER_EPISODES, args.checkpoint_every)
                    print(f"  {name}, full budget: {full['cpu']:.1f} CPU s for "
                          f"{PAPER_EPISODES} episodes ({full['rows']} decision steps, "
                          f"{full['rows'] / full['cpu']:.3g} per CPU s)")
        noisy, free = CASES[2][0], CASES[0][0]
        for name in trees:
            print(f"{name}: a noisy decision step ({noisy}) costs "
                  f"{per_step[name, noisy] / per_step[name, free]:.2f}x a noise-free one "
                  f"({free}; goal <= 2x)")


if __name__ == "__main__":
    main()
