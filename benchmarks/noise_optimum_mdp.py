"""The DP's controllers and the learners in the training MDP itself (docs/results.md, "The
noise-aware optimum").

The simulation stage ends a trajectory at the wall, so its success rate is "the target disc
touched before the wall". The DP and the learners optimise the training MDP, where the wall
does not end an episode (a particle past the wall may still turn back to G) and the bounds
sim(qmdp) <= best policy of (x, y, t) <= V(observe_psi) hold. This script simulates, at one
Pe, every case's DP controllers and the learners beside it (``sabp.workflow_grid.
noise_optimum_learners``) in the training MDP (``sabp.noise_optimum.simulate_training_mdp``)
from a finished run, and prints per controller the success rate (target reached before
T_max) and E[target time | success], beside the DP's own predictions of the two.

    python benchmarks/noise_optimum_mdp.py --config config/noise-optimum.yaml \\
        --results <workdir> [--pe 100] [--trajectories 2000] [--dp-trajectories 1000]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.noise_optimum import DPPolicy, NoiseOptimum, simulate_training_mdp
from sabp.physics import TARGET
from sabp.policy import NumpyPolicy
from sabp.seeding import rng_for


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--results", required=True, help="the workflow's working directory")
    ap.add_argument("--pe", type=float, default=100.0)
    ap.add_argument("--trajectories", type=int, default=2000, help="per learner")
    ap.add_argument("--dp-trajectories", type=int, default=1000, help="per DP controller")
    ap.add_argument("--out", default=None, help="also write the table here (CSV)")
    args = ap.parse_args()
    cfg = sabp_config.coerce_numbers(yaml.safe_load(Path(args.config).read_text()))
    root = Path(args.results)
    rows = []
    for case, learners in wg.noise_optimum_learners(cfg).items():
        if not math.isclose(case.pe, args.pe):
            continue
        sol = NoiseOptimum.load(root / wg.noise_optimum_dir(case) / "solution.npz")
        policies = [({"controller": c}, DPPolicy(sol, c), args.dp_trajectories)
                    for c in ("observe_psi", "qmdp")]
        for key in learners:
            run = key.group.run
            policy = NumpyPolicy.load(str(root / wg.train_file(run, "policy.npz")))
            policies.append(({"controller": "learner", "pe_train": run.pe_train,
                              "seed": run.seed}, policy, args.trajectories))
        for who, policy, n in policies:
            rng = rng_for("noise_optimum_mdp", 0, **case.keys, **who)
            outcome, end = simulate_training_mdp(policy, sol.physics, sol.omega, sol.a_p,
                                                 case.pe, n, rng)
            hit = outcome == TARGET
            c = who["controller"]
            rows.append({**case.keys, **who, "trajectories": n, "success": hit.mean(),
                         "target_time": end[hit].mean() if hit.any() else math.nan,
                         "dp_success": sol.predictions.get(f"{c}_success", math.nan),
                         "dp_time": sol.predictions.get(f"{c}_time", math.nan)})
            print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    if args.out:
        table.to_csv(args.out, index=False)
    with pd.option_context("display.width", 200):
        print(table.to_string(index=False))


if __name__ == "__main__":
    main()
