"""Speed of the noise-aware optimum (sabp.noise_optimum.solve) at the issue's sizes.

One case: w = pi, Pe = 100 under the rescaled reading, a_p = 1, spacing 0.5 (105^2 nodes),
40 phase nodes, 11 psi nodes, 64 actions, T_max = 20 (400 decisions). Prints the backups per
second and the projected time per case. One core:

    NUMBA_NUM_THREADS=1 python benchmarks/bench_noise_optimum.py [--decisions N]
        [--pe PE] [--reading rescaled|paper|paper_rates] [--spacing H] [--psi-nodes N]
        [--stored-decisions K] [--no-fit-error]

``--decisions`` runs only the last N decisions (t_max = N Delta t) and projects the full 400
from the measured rate; by default the whole case runs. ``--reading``, ``--spacing`` and
``--psi-nodes`` change the case (the convergence checks of docs/noise_optimum.md: the
predictions it prints at spacing 0.5 and 0.25, 11 and 21 psi nodes).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

from sabp.noise_optimum import NoiseOptimumSettings, fit_error, solve
from sabp.params import PhysicsParams


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--decisions", type=int, default=None)
    ap.add_argument("--pe", type=float, default=100.0)
    ap.add_argument("--reading", default="rescaled", help="physics.noise_reading")
    ap.add_argument("--spacing", type=float, default=0.5)
    ap.add_argument("--psi-nodes", type=int, default=11)
    ap.add_argument("--stored-decisions", type=int, default=200,
                    help="decisions of V kept (the predictions need none: 1 saves memory)")
    ap.add_argument("--no-fit-error", action="store_true",
                    help="skip the Fourier model's check against the integrator")
    args = ap.parse_args()
    full = PhysicsParams(noise_reading=args.reading)
    physics = full if args.decisions is None else dataclasses.replace(
        full, t_max=args.decisions * full.decision_dt)
    settings = NoiseOptimumSettings(spacing=args.spacing, psi_nodes=args.psi_nodes,
                                    stored_decisions=args.stored_decisions)
    sol = solve(physics, math.pi, args.pe, 1.0, settings)
    info = sol.info
    per_decision = info["seconds_dp"] / info["decisions"]
    projected = info["seconds_fit"] + per_decision * full.max_decisions
    print(f"grid {info['grid_nodes']}^2 nodes (h = {info['grid_spacing']:g}), "
          f"{info['phase_nodes']} phase nodes (exact: {info['phase_exact']}), "
          f"{sol.chain.nodes.shape[0]} psi nodes, {full.action_angles().shape[0]} actions, "
          f"{info['decisions']} decisions run")
    print(f"backups: {info['backups']:.3e} in {info['seconds_dp']:.1f} s: "
          f"{info['backups_per_second']:.3e} backups/s "
          f"({1e9 / info['backups_per_second']:.1f} ns a backup)")
    print(f"transition fit: {info['seconds_fit']:.1f} s")
    print(f"projected time per case ({full.max_decisions} decisions): {projected:.0f} s "
          f"({projected / 60:.1f} min; target <= 10 min)")
    print(f"noise reading {args.reading}, Pe {args.pe:g}: psi's stationary std "
          f"{sol.chain.stationary_std:.3g} rad")
    print("predictions from S:", {k: round(v, 5) for k, v in sol.predictions.items()})
    if args.no_fit_error:
        return
    t0 = time.perf_counter()
    err = fit_error(physics, math.pi, 1.0, settings)
    print(f"Fourier model vs integrator end points: {err} ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
