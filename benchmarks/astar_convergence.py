"""Convergence study of the A* optimum T_A* in the graph's resolution (docs/astar.md).

For every omega, three refinements around the reference resolution (spacing 0.25, the
policy's 64 headings, the policy's Delta t = 0.05):
  spacing   1, 0.5, 0.25, 0.125 (64 headings, Delta t)
  headings  16, 32, 64, 128 (spacing 0.25, Delta t)
  time step 2 Delta t (steps_per_edge = 2), Delta t, Delta t / 2 (decision_dt = 0.025 with
            25 substeps: the same substep dt, a finer decision clock than the policy's)
and the change against the previous (coarser) row. Converged: |change| < 0.5 %.

    python benchmarks/astar_convergence.py            # the full study (a few minutes)
    python benchmarks/astar_convergence.py --quick    # coarse rows only
    python benchmarks/astar_convergence.py --csv out.csv
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

import pandas as pd

from sabp.astar import AStarResolution, astar_search
from sabp.params import PhysicsParams

TOL = 0.005


THREADS = 0  # all cores (set by --threads)


def _row(physics, omega_pi, study, label, res, goal="target"):
    r = astar_search(physics, omega_pi * math.pi, resolution=res, goal=goal, n_threads=THREADS)
    y = r.path["y"]
    return {
        "omega/pi": omega_pi,
        "study": study,
        "setting": label,
        "goal": goal,
        "spacing": res.spacing,
        "headings": res.n_headings or physics.n_actions,
        "edge_dt": res.steps_per_edge * physics.decision_dt,
        "T_astar": r.time,
        "y_min": y.min(),
        "y_max": y.max(),
        "expanded": r.expanded,
        "sweeps": r.sweeps,
        "seconds": r.wall_seconds,
    }


def study(omegas, quick: bool, goal: str) -> pd.DataFrame:
    p = PhysicsParams()
    spacings = [1.0, 0.5] if quick else [1.0, 0.5, 0.25, 0.125]
    headings = [16, 32, 64] if quick else [16, 32, 64, 128]
    ref = 0.5 if quick else 0.25
    rows = []
    for w in omegas:
        for h in spacings:
            rows.append(_row(p, w, "spacing", f"h={h:g}", AStarResolution(spacing=h), goal))
            _echo(rows[-1])
        for n in headings:
            rows.append(
                _row(p, w, "headings", f"n={n}", AStarResolution(spacing=ref, n_headings=n), goal)
            )
            _echo(rows[-1])
        rows.append(
            _row(p, w, "time step", "Dt*2", AStarResolution(spacing=ref, steps_per_edge=2), goal)
        )
        _echo(rows[-1])
        rows.append(_row(p, w, "time step", "Dt", AStarResolution(spacing=ref), goal))
        _echo(rows[-1])
        if not quick:
            fine = dataclasses.replace(p, decision_dt=p.decision_dt / 2, substeps=p.substeps // 2)
            row = _row(fine, w, "time step", "Dt/2", AStarResolution(spacing=ref), goal)
            row["edge_dt"] = fine.decision_dt
            rows.append(row)
            _echo(rows[-1])
    df = pd.DataFrame(rows)
    prev = df.groupby(["omega/pi", "study"])["T_astar"].shift(1)
    df["change_%"] = 100.0 * (df["T_astar"] - prev) / prev
    df["converged"] = df["change_%"].abs() < 100 * TOL
    return df


def _echo(row) -> None:
    print(
        f"  omega/pi={row['omega/pi']:g} {row['study']:9s} {row['setting']:7s} "
        f"T={row['T_astar']:.4f}  {row['seconds']:.1f}s",
        file=sys.stderr,
        flush=True,
    )


def markdown(df: pd.DataFrame) -> str:
    lines = [
        "| omega/pi | study | setting | T_A* | change % | y range | expanded | s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in df.to_dict("records"):
        ch = "" if pd.isna(r["change_%"]) else f"{r['change_%']:+.2f}"
        lines.append(
            f"| {r['omega/pi']:g} | {r['study']} | {r['setting']} | {r['T_astar']:.3f} | "
            f"{ch} | {r['y_min']:.1f} .. {r['y_max']:.1f} | {r['expanded']} | "
            f"{r['seconds']:.1f} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--omegas", type=float, nargs="*", default=[0, 0.5, 1, 2, 4], help="omega in units of pi"
    )
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--goal", choices=["target", "wall"], default="target")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--threads", type=int, default=0, help="0 = all cores")
    args = ap.parse_args(argv)
    global THREADS
    THREADS = args.threads
    t0 = time.perf_counter()
    df = study(args.omegas, args.quick, args.goal)
    print(markdown(df))
    print(f"\ntotal {time.perf_counter() - t0:.0f} s; converged rows: |change| < {100 * TOL}%")
    if args.csv:
        df.to_csv(args.csv, index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
