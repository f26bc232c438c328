"""Training speed: this tree against an earlier commit, measured side by side in one run.

For each case (w = pi and w = 0 noise-free, w = pi at Pe_train = 1e3) both implementations
train the same number of episodes with their default settings, alternately, each in a fresh
process (the earlier commit is checked out in a temporary git worktree and put first on
sys.path). Printed per implementation: episodes per CPU second, decision steps (rows of the
episode batches) per CPU second, and the projected CPU time of the paper's budget (20,000
episodes x 10 trajectories). The projection from the first episodes is an upper bound: early
episodes are the longest (an untrained policy runs to the time limit). ``--full`` also trains
the full budget with both implementations, one after the other, and prints the measured
times (the two learn different paths, so their decision steps differ too). Rates are per CPU
second of the child (JIT compilation excluded: a two-episode warm-up run first); compare
ratios, not absolutes.

    python benchmarks/bench_training.py [--baseline 925cc29] [--episodes 2000] [--full]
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
PAPER_EPISODES = 20000
CASES = (("w = pi, Pe = inf", 1.0, "inf"), ("w = 0, Pe = inf", 0.0, "inf"),
         ("w = pi, Pe = 1e3", 1.0, "1000"))

_CHILD = r"""
import json, math, sys, tempfile, time
root, omega_pi, pe, episodes = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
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
    training = TrainingParams(episodes=n, checkpoint_every=10**9)
    start = time.process_time()
    T.train(physics, training, omega_pi * math.pi, parse_pe(pe), 0, tempfile.mkdtemp())
    cpu = time.process_time() - start
print(json.dumps({"cpu": cpu, "rows": rows[0], "episodes": episodes}))
"""


def run_child(root: Path, omega_pi: float, pe: str, episodes: int) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", _CHILD, str(root), str(omega_pi), pe,
                          str(episodes)], check=True, capture_output=True, text=True, env=env,
                         cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def report(label: str, r: dict) -> str:
    eps_rate = r["episodes"] / r["cpu"]
    return (f"  {label:<10} {eps_rate:8.0f} episodes/CPU s  {r['rows'] / r['cpu']:10.3g} "
            f"decision steps/CPU s  projected {PAPER_EPISODES / eps_rate:7.0f} CPU s "
            f"({r['episodes']} episodes in {r['cpu']:.1f} s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default="d350597",
                        help="git revision of the implementation to compare with")
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--full", action="store_true",
                        help="also train the full paper budget per case, both trees")
    args = parser.parse_args()
    base = Path(tempfile.mkdtemp(prefix="sabp-baseline-")) / "tree"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(base),
                    args.baseline], check=True, capture_output=True)
    try:
        print(f"training speed, {args.episodes} episodes per case; 'before' = {args.baseline}, "
              f"'after' = this tree")
        per_step = {}  # CPU s per decision step, (implementation, case)
        for label, omega_pi, pe in CASES:
            before = run_child(base, omega_pi, pe, args.episodes)
            after = run_child(REPO, omega_pi, pe, args.episodes)
            per_step["before", label] = before["cpu"] / before["rows"]
            per_step["after", label] = after["cpu"] / after["rows"]
            print(label)
            print(report("before", before))
            print(report("after", after))
            speedup = (after["rows"] / after["cpu"]) / (before["rows"] / before["cpu"])
            print(f"  speed-up per decision step: {speedup:.2f}x")
            if args.full:
                for impl, root in (("before", base), ("after", REPO)):
                    full = run_child(root, omega_pi, pe, PAPER_EPISODES)
                    print(f"  {impl}, full budget: {full['cpu']:.1f} CPU s for "
                          f"{PAPER_EPISODES} episodes ({full['rows']} decision steps, "
                          f"{full['rows'] / full['cpu']:.3g} per CPU s)")
        noisy, free = CASES[2][0], CASES[0][0]
        for impl in ("before", "after"):
            print(f"{impl}: a noisy decision step ({noisy}) costs "
                  f"{per_step[impl, noisy] / per_step[impl, free]:.2f}x a noise-free one "
                  f"({free}; goal <= 2x)")
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(base)],
                       check=False, capture_output=True)
        shutil.rmtree(base.parent, ignore_errors=True)


if __name__ == "__main__":
    main()
