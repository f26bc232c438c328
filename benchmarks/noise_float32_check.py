"""The float32 counter-based noise against the float64 normals it replaced: rollout statistics.

One trained policy is simulated at Pe_sim = 100 (w = pi, a_p = 1) by this tree (counter-based
float32 normals, float32 heading sin/cos) and by an earlier commit (numpy's float64
normals, float64 sin/cos), each in a fresh process, for ``--seeds`` root seeds of
``--n`` trajectories each. Printed per implementation: the fraction that reached the wall,
<T_w> and std Y_w over the trajectories that did, with their standard errors (std / sqrt(n)
for the mean, std / sqrt(2 (n - 1)) for the std), and the difference after - before in units
of the combined standard error. The streams differ (another generator), so the two agree
only statistically: |z| of order 1. Asserts nothing.

    python benchmarks/noise_float32_check.py [--policy policy.npz] [--baseline 182987d]
        [--n 20000] [--seeds 2] [--first-seed 0]

Without ``--policy``, a policy is trained first (w = pi, Pe = inf, 1,500 episodes).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, math, sys
root, policy_file, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
sys.path.insert(0, root)
import numpy as np
import sabp
assert sabp.__file__.startswith(root), sabp.__file__
from sabp.params import PhysicsParams
from sabp.policy import NumpyPolicy
from sabp.rollout import simulate
policy = NumpyPolicy.load(policy_file)
table, _ = simulate(policy, policy.physics, math.pi, 1.0, 100.0, n,
                    np.random.default_rng([seed, 23]))
hit = table[table["reached_wall"]]
print(json.dumps({"n": int(len(table)), "hits": int(len(hit)),
                  "T_mean": float(hit["T_w"].mean()), "T_std": float(hit["T_w"].std()),
                  "Y_std": float(hit["Y_w"].std())}))
"""


def run_child(root: Path, policy: Path, n: int, seed: int) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(root)}
    out = subprocess.run([sys.executable, "-c", _CHILD, str(root), str(policy), str(n),
                          str(seed)], check=True, capture_output=True, text=True, env=env,
                         cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def summary(runs: list[dict]) -> dict:
    """Pooled statistics of runs (equal sizes): means of the means, errors over all hits."""
    hits = sum(r["hits"] for r in runs)
    n = sum(r["n"] for r in runs)
    t_mean = sum(r["T_mean"] * r["hits"] for r in runs) / hits
    t_std = math.sqrt(sum(r["T_std"] ** 2 * r["hits"] for r in runs) / hits)
    y_std = math.sqrt(sum(r["Y_std"] ** 2 * r["hits"] for r in runs) / hits)
    return {"reach": hits / n, "reach_se": math.sqrt(hits / n * (1 - hits / n) / n),
            "T_mean": t_mean, "T_se": t_std / math.sqrt(hits),
            "Y_std": y_std, "Y_se": y_std / math.sqrt(2 * (hits - 1))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", type=Path)
    parser.add_argument("--baseline", default="182987d")
    parser.add_argument("--n", type=int, default=20000)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--first-seed", type=int, default=0)
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="sabp-noise-check-"))
    base = tmp / "tree"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(base),
                    args.baseline], check=True, capture_output=True)
    try:
        policy = args.policy
        if policy is None:
            from sabp.params import PhysicsParams, TrainingParams
            from sabp.training import train

            policy = train(PhysicsParams(), TrainingParams(episodes=1500, checkpoint_every=10**9),
                           math.pi, math.inf, 0, tmp / "train").policy_npz
        runs: dict[str, list[dict]] = {"before (float64 normals)": [],
                                       "after (float32 counter-based)": []}
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            runs["before (float64 normals)"].append(run_child(base, policy, args.n, seed))
            runs["after (float32 counter-based)"].append(run_child(REPO, policy, args.n, seed))
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(base)],
                       check=False, capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    stats = {k: summary(v) for k, v in runs.items()}
    print(f"policy {policy}, w = pi, a_p = 1, Pe_sim = 100, {args.seeds} x {args.n} "
          f"trajectories per implementation; 'before' = {args.baseline}")
    print("| implementation | reached the wall | <T_w> | std Y_w |")
    print("|---|---|---|---|")
    for k, s in stats.items():
        print(f"| {k} | {s['reach']:.4f} +- {s['reach_se']:.4f} | {s['T_mean']:.4f} +- "
              f"{s['T_se']:.4f} | {s['Y_std']:.4f} +- {s['Y_se']:.4f} |")
    b, a = stats.values()
    for key, se in (("reach", "reach_se"), ("T_mean", "T_se"), ("Y_std", "Y_se")):
        combined = math.hypot(a[se], b[se])
        z = (f"{(a[key] - b[key]) / combined:+.2f} combined standard errors" if combined > 0
             else "(no spread on either side)")
        print(f"{key}: after - before = {a[key] - b[key]:+.4f} = {z}")


if __name__ == "__main__":
    main()
