"""The DP's predictions against its controllers simulated in the training MDP, one case
(docs/noise_optimum.md, "Prediction against simulation").

Solves one case (w = pi, a_p = 1 by default, the production sizes of
config/noise-optimum.yaml: the default ``NoiseOptimumSettings``), prints the DP's predictions
from S (success, E[target time | success]) of both controllers, then simulates each in the
training MDP (``simulate_training_mdp``: the wall does not end an episode) and prints the
simulated success and mean target time (with its standard error) beside them. One core:

    NUMBA_NUM_THREADS=1 python benchmarks/noise_optimum_check.py [--reading paper_rates]
        [--pe 100] [--trajectories 1000] [--setting key=value ...]

``--setting`` passes a ``NoiseOptimumSettings`` field (e.g. ``within_step=false``: the
model without psi's fluctuation inside a decision).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import yaml

from sabp.noise_optimum import (
    CONTROLLERS,
    DPPolicy,
    NoiseOptimumSettings,
    simulate_training_mdp,
    solve,
)
from sabp.params import PhysicsParams
from sabp.physics import TARGET


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reading", default="paper_rates", help="physics.noise_reading")
    ap.add_argument("--pe", type=float, default=100.0)
    ap.add_argument("--omega", type=float, default=math.pi, help="rad per time unit")
    ap.add_argument("--trajectories", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--setting", action="append", default=[],
                    help="a NoiseOptimumSettings field, key=value (YAML value)")
    args = ap.parse_args()
    physics = PhysicsParams(noise_reading=args.reading)
    settings = NoiseOptimumSettings.from_dict(
        {k: yaml.safe_load(v) for k, v in (s.split("=", 1) for s in args.setting)})
    t0 = time.perf_counter()
    sol = solve(physics, args.omega, args.pe, 1.0, settings)
    print(f"reading {args.reading}, Pe {args.pe:g}, settings {settings.to_dict()}")
    print(f"solve: {time.perf_counter() - t0:.1f} s (fit {sol.info['seconds_fit']:.1f} s, "
          f"DP {sol.info['seconds_dp']:.1f} s, {sol.info['backups_per_second']:.3g} "
          "backups/s)", flush=True)
    for c in CONTROLLERS:
        t0 = time.perf_counter()
        out, end = simulate_training_mdp(DPPolicy(sol, c), physics, args.omega, 1.0, args.pe,
                                         args.trajectories, np.random.default_rng(args.seed))
        hit = out == TARGET
        t_hit = end[hit]
        sem = t_hit.std(ddof=1) / math.sqrt(hit.sum()) if hit.sum() > 1 else math.nan
        print(f"{c}: DP success {sol.predictions[f'{c}_success']:.4f}, time "
              f"{sol.predictions[f'{c}_time']:.4f} (value {sol.predictions[f'{c}_value']:.4f})"
              f" | simulated ({args.trajectories}) success {hit.mean():.4f}, time "
              f"{t_hit.mean():.4f} +- {sem:.4f} (std {t_hit.std(ddof=1):.4f}) "
              f"[{time.perf_counter() - t0:.1f} s]", flush=True)


if __name__ == "__main__":
    main()
