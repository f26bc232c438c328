"""The whole workflow on an empty results/: wall, CPU, Snakemake's own CPU, jobs, rule shares.

Runs ``snakemake --cores N`` on a copy of a checkout's workflow (``--tree``, default this
one; its ``sabp`` package is put first on PYTHONPATH, so another worktree's code runs as it
is) in a temporary directory, with

* ``--config scaled`` (default): a scaled copy of the paper grid (config/config.yaml of the
  tree): every study, the first ``--seeds`` seeds, every ``--radius-step``-th radius (10 of
  50 by default), 10,000 trajectories per radius as in the paper, but trainings of only
  ``--episodes`` episodes and a coarse A* (spacing 1), so that what is measured is the
  simulation, metrics and figure stages and the workflow engine, not the learner;
  ``--trajectories`` (default 10,000) scales the simulation work per radius;
* ``--config paper``: the default config, the full reproduction (hours);
* ``--config FILE``: any config file.

Printed: wall time; CPU of Snakemake's own process and of its children (the jobs), from
/proc/<pid>/stat of the Snakemake process read before it is reaped; the job count per rule
(``snakemake -n``); each rule's share of the jobs' CPU and wall from the ``benchmark:`` TSVs.
Asserts nothing: the machine may be shared; compare runs made side by side.

    python benchmarks/bench_workflow.py                         # this checkout, scaled grid
    python benchmarks/bench_workflow.py --tree /path/to/other   # another checkout
    python benchmarks/bench_workflow.py --scheduler greedy      # extra Snakemake arguments
    python benchmarks/bench_workflow.py --config paper          # the full reproduction
    python benchmarks/bench_workflow.py --episodes 20000 --keep A   # trained policies ...
    python benchmarks/bench_workflow.py --reuse-training A --tree T # ... then simulate only
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
WORKFLOW = ["Snakefile", "workflow", "config", "profiles"]
TICKS = os.sysconf("SC_CLK_TCK")


def scaled_config(
    tree: Path, seeds: int, radius_step: int, episodes: int, trajectories: int
) -> dict:
    cfg = yaml.safe_load((tree / "config" / "config.yaml").read_text())
    cfg["training"]["episodes"] = episodes
    cfg["rollout"]["trajectories"] = trajectories
    cfg["astar"]["resolution"] = {"spacing": 1.0, "steps_per_edge": 1}
    for spec in cfg["studies"].values():
        spec["seeds"] = spec["seeds"][:seeds]
        if len(spec["a_p"]) > 1:
            spec["a_p"] = spec["a_p"][radius_step - 1 :: radius_step]
    return cfg


def copy_tree(tree: Path, dst: Path) -> None:
    dst.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW:
        src = tree / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dst / name)


def job_counts(work: Path, args: list[str], env: dict) -> dict[str, int]:
    """Jobs per rule of a dry run (the rollout rules of a radius set counted as one)."""
    proc = subprocess.run(
        [SNAKEMAKE, "-n", *args], cwd=work, capture_output=True, text=True, env=env, check=True
    )
    text = proc.stdout + proc.stderr
    table = text[text.index("Job stats:") :]
    table = table[: table.index("\ntotal")]  # the first table (a dry run prints two)
    counts: dict[str, int] = {}
    for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M):
        rule, n = m.group(1), int(m.group(2))
        if rule in ("all", "total"):
            continue
        rule = "rollout" if rule.startswith("rollout") else rule
        counts[rule] = counts.get(rule, 0) + n
    return counts


def run_measured(cmd: list[str], cwd: Path, env: dict, log: Path) -> dict[str, float]:
    """Run cmd; its wall time, its own CPU and its children's (waited-for) CPU."""
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=fh, stderr=subprocess.STDOUT)
        os.waitid(os.P_PID, proc.pid, os.WEXITED | os.WNOWAIT)  # a zombie: /proc still there
        wall = time.perf_counter() - t0
        fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        utime, stime, cutime, cstime = (int(fields[i]) / TICKS for i in (11, 12, 13, 14))
        rc = proc.wait()
    if rc != 0:
        raise SystemExit(f"snakemake failed (rc {rc}); see {log}")
    return {"wall": wall, "own": utime + stime, "children": cutime + cstime}


def rule_of_benchmark(rel: str) -> str:
    """The rule a benchmark file belongs to, from its path under logs/benchmarks/."""
    parts = rel.split("/")
    top = parts[0]
    if top.startswith("rollouts"):
        return "rollout"
    if top.startswith("metrics"):
        return parts[1]
    if top == "studies":
        return "aggregate"
    if top == "tables":
        return Path(parts[1]).stem
    if top == "figures":
        return "plot_*"
    return top  # train, paths, astar


def rule_shares(work: Path) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    root = work / "logs" / "benchmarks"
    for tsv in root.rglob("*.tsv"):
        with open(tsv) as fh:
            row = list(csv.DictReader(fh, delimiter="\t"))[-1]
        r = out.setdefault(
            rule_of_benchmark(str(tsv.relative_to(root))), {"jobs": 0, "wall": 0.0, "cpu": 0.0}
        )
        r["jobs"] += 1
        r["wall"] += float(row["s"])
        r["cpu"] += float(row["cpu_time"])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", type=Path, default=REPO, help="checkout whose workflow runs")
    ap.add_argument("--config", default="scaled", help="scaled (default), paper, or a file")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=1, help="scaled: seeds per study")
    ap.add_argument("--radius-step", type=int, default=5, help="scaled: every n-th radius")
    ap.add_argument("--episodes", type=int, default=100, help="scaled: training episodes")
    ap.add_argument(
        "--trajectories", type=int, default=10000, help="scaled: trajectories per radius"
    )
    ap.add_argument(
        "--no-warm-up",
        action="store_true",
        help="skip the untimed tiny run that fills the numba cache first",
    )
    ap.add_argument("--keep", type=Path, help="run here (kept) instead of a temporary dir")
    ap.add_argument(
        "--reuse-training",
        type=Path,
        metavar="DIR",
        help="start from the trainings and A* searches of an earlier --keep DIR (its "
        "results/train, results/astar and Snakemake's metadata), so that two trees' "
        "simulation, metrics and figure stages are compared on the same trained policies",
    )
    args, extra = ap.parse_known_args(argv)
    tree = args.tree.resolve()
    env = {
        **os.environ,
        "PYTHONHASHSEED": "0",
        "PYTHONPATH": os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]),
    }
    base = args.keep or Path(tempfile.mkdtemp(prefix="sabp-bench-"))
    base.mkdir(parents=True, exist_ok=True)
    if not args.no_warm_up:
        warm = base / "warm-up"
        copy_tree(tree, warm)
        subprocess.run(
            [SNAKEMAKE, "--cores", str(args.cores), "--configfile", "config/tiny.yaml", "--quiet"],
            cwd=warm,
            env=env,
            check=True,
            capture_output=True,
        )
    work = base / "run"
    copy_tree(tree, work)
    if args.reuse_training:
        for part in ("results/train", "results/astar", ".snakemake/metadata"):
            src = args.reuse_training / "run" / part
            if not src.is_dir():
                raise SystemExit(f"--reuse-training: {src} is not a directory")
            shutil.copytree(src, work / part)  # copy2: the mtimes stay, nothing looks stale
    sm_args = ["--cores", str(args.cores), *extra]
    if args.config == "scaled":
        cfg = scaled_config(tree, args.seeds, args.radius_step, args.episodes, args.trajectories)
        (work / "config" / "bench.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        sm_args += ["--configfile", "config/bench.yaml"]
    elif args.config != "paper":
        shutil.copy(args.config, work / "config" / "bench.yaml")
        sm_args += ["--configfile", "config/bench.yaml"]

    counts = job_counts(work, sm_args, env)
    m = run_measured([SNAKEMAKE, *sm_args], work, env, base / "snakemake.log")
    shares = rule_shares(work)
    jobs_cpu = sum(r["cpu"] for r in shares.values())
    print(
        f"tree {tree} ({_commit(tree)}), config {args.config}, cores {args.cores}, "
        f"extra args {extra or '-'}; in {base}"
    )
    print(
        f"jobs: {sum(counts.values())}  " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
    )
    print(
        f"wall {m['wall']:.1f} s; CPU: children {m['children']:.1f} s, Snakemake's own "
        f"{m['own']:.1f} s = {100 * m['own'] / m['children']:.1f} % of the children's "
        f"({100 * m['own'] / max(jobs_cpu, 1e-9):.1f} % of the jobs' benchmark CPU "
        f"{jobs_cpu:.1f} s)"
    )
    print(f"{'rule':<16}{'jobs':>6}{'CPU s':>9}{'CPU %':>7}{'CPU/job':>9}{'wall s':>9}")
    for rule, r in sorted(shares.items(), key=lambda kv: -kv[1]["cpu"]):
        print(
            f"{rule:<16}{r['jobs']:>6}{r['cpu']:>9.1f}{100 * r['cpu'] / jobs_cpu:>7.1f}"
            f"{r['cpu'] / r['jobs']:>9.2f}{r['wall']:>9.1f}"
        )
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


def _commit(tree: Path) -> str:
    proc = subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    dirty = subprocess.run(
        ["git", "-C", str(tree), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
    ).stdout.strip()
    return proc.stdout.strip() + ("+dirty" if dirty else "")


if __name__ == "__main__":
    sys.exit(main())
