"""Command line: ``python -m sabp train|rollout ...`` (usable without Snakemake).

omega is given in units of pi (``--omega 1`` means pi rad per time unit), as in the workflow
config; Peclet numbers are numbers or ``inf``.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

from sabp.learners import LearnerImportError, get_learner, split_training
from sabp.params import (
    PhysicsParams,
    TrainingParams,
    format_key,
    omega_key,
    omega_rad,
    parse_pe,
)


class UsageError(Exception):
    """A user's mistake: printed as one line (option, what is wrong, what is expected)."""


class _Parser(argparse.ArgumentParser):
    """argparse, but an error is one line (no usage block) and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# --- option types: argparse names the option in the message ----------------------------------
def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def _finite(text: str) -> float:
    value = _number(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _positive(text: str) -> float:
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _pe(text: str) -> float:
    try:
        return parse_pe(text, "the Peclet number")
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _integer(minimum: int):
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {text!r}")
        return value

    convert.__name__ = f"integer >= {minimum}"
    return convert


def _load_config(path: str | None) -> dict[str, Any]:
    if not path:
        return {}
    import yaml

    expected = "expected a YAML file with 'physics' and 'training' sections"
    try:
        with open(path) as fh:
            cfg = yaml.safe_load(fh) or {}
    except OSError as err:
        raise UsageError(f"--config {path}: {err.strerror}; {expected}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark else ""
        raise UsageError(f"--config {path}:{where} YAML syntax error; {expected}") from None
    if not isinstance(cfg, dict):
        raise UsageError(f"--config {path}: not a mapping; {expected}")
    return cfg


def _output_file(path: str, option: str) -> None:
    """Fail before any work when ``path`` cannot be written (atomic_write makes parents)."""
    target = Path(path)
    if target.is_dir():
        raise UsageError(f"{option} {path}: is a directory; expected a file path")
    _writable_dir(target.parent, option, path)


def _writable_dir(directory: Path, option: str, shown: str) -> None:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(f"{option} {shown}: cannot create directory {directory} "
                         f"({err.strerror}); expected a path in a writable directory") from None
    try:  # as root, os.access says yes to almost anything: try it
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as err:
        raise UsageError(f"{option} {shown}: cannot write in {directory} ({err.strerror}); "
                         "expected a path in a writable directory") from None


def _load_policy(path: str):
    from sabp.policy import NumpyPolicy, PolicyFileError

    try:
        return NumpyPolicy.load(path)
    except PolicyFileError as err:
        raise UsageError(f"--policy {err}; expected a policy.npz written by "
                         "'python -m sabp train'") from None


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
    cfg = _load_config(args.config)
    physics = _physics(cfg, args.set)
    _writable_dir(Path(args.outdir), "--outdir", args.outdir)
    algorithm, tdict, sections = split_training(cfg.get("training"))
    if args.episodes is not None:
        tdict["episodes"] = args.episodes
    training = TrainingParams.from_dict(tdict)
    learner = get_learner(algorithm)  # sabp.learners: training.algorithm's entry
    settings = learner.parse_settings(sections)
    budget = learner.budget(settings)  # here no run of ours to take it from
    provenance = {"command": "python -m sabp train", "omega_pi": args.omega}
    result = learner.train(physics, training, settings, omega_rad(args.omega), args.pe_train,
                           args.seed, args.outdir, budget, provenance=provenance,
                           progress_every=args.progress_every)
    print(f"wrote {result.policy_pt}, {result.policy_npz}, {result.train_log}")
    return 0


def cmd_rollout(args: argparse.Namespace) -> int:
    import sabp.workflow_grid as wg
    from sabp.io import write_parquet
    from sabp.rollout import simulate
    from sabp.seeding import rng_for

    _output_file(args.out, "--out")
    if args.paths_out:
        _output_file(args.paths_out, "--paths-out")
    policy = _load_policy(args.policy)
    physics = policy.physics
    overrides = _parse_overrides(args.set)
    if overrides:
        physics = PhysicsParams.from_dict({**physics.to_dict(), **overrides})
    pe = args.pe_sim
    # the workflow's keys (sabp.workflow_grid.RolloutKey): a workflow policy, simulated at its
    # omega with the same radius, Pe_sim, noise scaling and root seed, gives the workflow's
    # rollout file's trajectories
    scaling = wg.effective_noise_scaling(physics.noise_scaling, pe)
    meta = policy.metadata
    if all(k in meta for k in ("omega", "pe_train", "seed")):  # written by sabp train
        run = wg.run_from_metadata(meta)
        keys = wg.RolloutKey(wg.GroupKey(run, pe, scaling), args.a_p).keys
        omega_pi = run.omega
    elif "omega" in meta or args.omega is not None:  # another policy: its file names it
        omega_pi = args.omega if args.omega is not None else omega_key(meta["omega"])
        keys = {"omega": omega_pi, "pe_sim": pe, "a_p": args.a_p, "noise_scaling": scaling,
                "policy": Path(args.policy).name}
    else:
        raise ValueError(f"{args.policy}: no omega in its metadata; give --omega")
    if args.omega is not None and format_key(args.omega) != format_key(omega_pi):
        omega_pi = args.omega  # another omega than the training's: a key of its own
        keys["omega_sim"] = omega_pi
    if args.greedy:
        keys["greedy"] = 1
    rng = rng_for("rollout", args.seed, **keys)
    table, paths = simulate(policy, physics, omega_rad(omega_pi), args.a_p, pe, args.n, rng,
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


def cmd_plan(args: argparse.Namespace) -> int:
    import shlex

    from sabp.plan import dry_run, format_plan, parse_dry_run

    # the further arguments first: a target after --configfile would be read as a config file
    snakemake_args = [*shlex.split(args.snakemake_args),
                      *(["--configfile", *args.configfile] if args.configfile else [])]
    try:
        listing = dry_run(snakemake_args)
    except RuntimeError as err:
        raise UsageError(str(err)) from None
    print(format_plan(parse_dry_run(listing), args.cores))
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    import yaml

    from sabp.config import SCHEMA_FILE, config_schema

    class Dumper(yaml.SafeDumper):
        """Mappings as blocks, lists of plain values in a line ([a, b]), as the file writes
        them."""

    def represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
        flow = not any(isinstance(v, (list, dict)) for v in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    Dumper.add_representer(list, represent_list)
    try:
        schema = config_schema()
    except OSError as err:
        raise UsageError(f"{SCHEMA_FILE}: {err.strerror}; the schema is read from a checkout "
                         "of the repository (config/schema.yaml beside the package)") from None
    print(yaml.dump(schema, Dumper=Dumper, sort_keys=False, width=100), end="")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m sabp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("train", help="train one policy with the config's training.algorithm "
                       "(default: our A2C; resumes from its checkpoints)")
    p.add_argument("--config", help="YAML file with 'physics' and 'training' sections")
    p.add_argument("--omega", type=_finite, required=True, help="barrier rotation, units of pi")
    p.add_argument("--pe-train", type=_pe, default="inf",
                   help="training Peclet number or 'inf'")
    p.add_argument("--seed", type=_integer(0), default=0, help="seed index of the run")
    p.add_argument("--episodes", type=_integer(1), help="override training.episodes")
    p.add_argument("--outdir", required=True, help="directory for policy.pt, policy.npz, ...")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a physics parameter (repeatable)")
    p.add_argument("--progress-every", type=_integer(0), default=0,
                   help="print progress every K")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("rollout", help="simulate a trained policy for one radius and Pe_sim")
    p.add_argument("--policy", required=True, help="policy.npz written by train")
    p.add_argument("--a-p", type=_positive, required=True, help="particle radius")
    p.add_argument("--pe-sim", type=_pe, default="inf",
                   help="simulation Peclet number or 'inf'")
    p.add_argument("--n", type=_integer(1), default=10000, help="number of trajectories")
    p.add_argument("--seed", type=_integer(0), default=0, help="root seed")
    p.add_argument("--omega", type=_finite, help="units of pi (default: the training omega)")
    p.add_argument("--greedy", action="store_true", help="take the most probable angle")
    p.add_argument("--n-paths", type=_integer(0), default=0,
                   help="keep the paths of the first k")
    p.add_argument("--out", required=True, help="rollout Parquet file")
    p.add_argument("--paths-out", help="paths Parquet file (with --n-paths)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a physics parameter, e.g. noise_scaling=stokes")
    p.set_defaults(func=cmd_rollout)

    p = sub.add_parser("plan", help="what a config will run: jobs, files, CPU-hours and wall "
                       "time per rule, from a Snakemake dry run (run in the repository)")
    p.add_argument("--configfile", nargs="+", default=[], metavar="FILE",
                   help="config files, as for snakemake (default: the paper grid)")
    p.add_argument("--cores", type=_integer(1), nargs="+", default=[2],
                   help="core counts to give the wall time for (default: 2)")
    p.add_argument("--snakemake-args", default="", metavar="ARGS",
                   help="further snakemake arguments, one string (e.g. \"--config seeds=[0]\")")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("schema", help="print the config's JSON schema as YAML: config/schema.yaml "
                       "with the physics and training parameters, generated from sabp.params")
    p.set_defaults(func=cmd_schema)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (UsageError, ValueError, LearnerImportError) as err:
        print(f"python -m sabp {args.command}: error: {err}", file=sys.stderr)
        return 2
