"""Command line: ``python -m sabp train|rollout ...`` (usable without Snakemake).

omega is given in units of pi (``--omega 1`` means pi rad per time unit), as in the workflow
config; Peclet numbers are numbers or ``inf``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from sabp.params import PhysicsParams, TrainingParams, format_key, parse_pe


def _load_config(path: str | None) -> dict[str, Any]:
    if not path:
        return {}
    import yaml

    with open(path) as fh:
        return yaml.safe_load(fh) or {}


def _physics(cfg: dict[str, Any], overrides: list[str]) -> PhysicsParams:
    d = dict(cfg.get("physics") or {})
    d.update(_parse_overrides(overrides))
    return PhysicsParams.from_dict(d)


def _parse_overrides(items: list[str]) -> dict[str, Any]:
    import yaml

    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set expects key=value, got {item!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


def cmd_train(args: argparse.Namespace) -> int:
    from sabp.training import train

    cfg = _load_config(args.config)
    physics = _physics(cfg, args.set)
    tdict = dict(cfg.get("training") or {})
    if args.episodes is not None:
        tdict["episodes"] = args.episodes
    training = TrainingParams.from_dict(tdict)
    pe = parse_pe(args.pe_train)
    result = train(physics, training, args.omega * math.pi, pe, args.seed, args.outdir,
                   provenance={"command": "python -m sabp train", "omega_pi": args.omega},
                   progress_every=args.progress_every)
    print(f"wrote {result.policy_pt}, {result.policy_npz}, {result.train_log}")
    return 0


def cmd_rollout(args: argparse.Namespace) -> int:
    from sabp.io import write_parquet
    from sabp.policy import NumpyPolicy
    from sabp.rollout import simulate
    from sabp.seeding import rng_for

    policy = NumpyPolicy.load(args.policy)
    physics = policy.physics
    overrides = _parse_overrides(args.set)
    if overrides:
        physics = PhysicsParams.from_dict({**physics.to_dict(), **overrides})
    omega_pi = args.omega if args.omega is not None else policy.metadata["omega"] / math.pi
    pe = parse_pe(args.pe_sim)
    keys = {"omega": omega_pi, "pe_sim": pe, "a_p": args.a_p, "policy": Path(args.policy).name,
            "noise_scaling": physics.noise_scaling, "greedy": int(args.greedy)}
    rng = rng_for("rollout", args.seed, **keys)
    table, paths = simulate(policy, physics, omega_pi * math.pi, args.a_p, pe, args.n, rng,
                            greedy=args.greedy, n_paths=args.n_paths)
    meta = {"keys": {k: (format_key(v) if isinstance(v, float) else v) for k, v in keys.items()},
            "seed": args.seed, "physics": physics.to_dict(), "trajectories": args.n,
            "policy_metadata": policy.metadata}
    write_parquet(table, args.out, meta)
    if paths is not None and args.paths_out:
        write_parquet(paths, args.paths_out, meta)
    reached = table["reached_wall"]
    print(f"{args.out}: {len(table)} trajectories, {reached.mean():.3f} reached the wall, "
          f"<T_w> = {table['T_w'].mean():.4f}, <Y_w> = {table['Y_w'].mean():.4f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m sabp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("train", help="train one A2C policy (resumes from its checkpoints)")
    p.add_argument("--config", help="YAML file with 'physics' and 'training' sections")
    p.add_argument("--omega", type=float, required=True, help="barrier rotation, units of pi")
    p.add_argument("--pe-train", default="inf", help="training Peclet number or 'inf'")
    p.add_argument("--seed", type=int, default=0, help="seed index of the run")
    p.add_argument("--episodes", type=int, help="override training.episodes")
    p.add_argument("--outdir", required=True, help="directory for policy.pt, policy.npz, ...")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a physics parameter (repeatable)")
    p.add_argument("--progress-every", type=int, default=0, help="print progress every K")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("rollout", help="simulate a trained policy for one radius and Pe_sim")
    p.add_argument("--policy", required=True, help="policy.npz written by train")
    p.add_argument("--a-p", type=float, required=True, help="particle radius")
    p.add_argument("--pe-sim", default="inf", help="simulation Peclet number or 'inf'")
    p.add_argument("--n", type=int, default=10000, help="number of trajectories")
    p.add_argument("--seed", type=int, default=0, help="root seed")
    p.add_argument("--omega", type=float, help="units of pi (default: the training omega)")
    p.add_argument("--greedy", action="store_true", help="take the most probable angle")
    p.add_argument("--n-paths", type=int, default=0, help="keep the paths of the first k")
    p.add_argument("--out", required=True, help="rollout Parquet file")
    p.add_argument("--paths-out", help="paths Parquet file (with --n-paths)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a physics parameter, e.g. noise_scaling=stokes")
    p.set_defaults(func=cmd_rollout)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        print(f"sabp: error: {err}", file=sys.stderr)
        return 2
