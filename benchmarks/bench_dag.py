"""How long Snakemake takes to build the DAG, and how much memory, as the grid grows.

Dry runs (`snakemake -n --quiet rules`) of the paper grid (config/config.yaml) with more seeds
in every study (the top-level `seeds` key), from a folder without results: the workflow's own
cost per job, which every call pays (`-n` included) before anything runs. Prints per size the
jobs, trainings, wall seconds, peak RSS and both per 1,000 jobs.

    python benchmarks/bench_dag.py [--seeds 3 20 770] [--snakefile Snakefile]

770 seeds is about 10,000 trainings (13 runs per seed). Compare two commits side by side
from two worktrees in one sitting (the machine is shared): run this script of each.
"""

from __future__ import annotations

import argparse
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def dry_run(snakefile: Path, seeds: int, configfile: Path | None) -> tuple[float, float, dict]:
    """(wall seconds, peak RSS in MB of the child, job counts by rule) of one dry run."""
    with tempfile.TemporaryDirectory() as work:
        cmd = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "-d", work, "-n",
               "--quiet", "rules", "--config", f"seeds=[{','.join(map(str, range(seeds)))}]"]
        if configfile is not None:
            cmd += ["--configfile", str(configfile)]
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
        wall = time.perf_counter() - start
        rss = max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before) / 1024
    if proc.returncode != 0:
        raise SystemExit(f"snakemake failed at {seeds} seeds:\n{proc.stdout}\n{proc.stderr}")
    counts = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m:
            counts[m.group(1)] = int(m.group(2))
    return wall, rss, counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 20, 770])
    ap.add_argument("--snakefile", type=Path, default=REPO / "Snakefile")
    ap.add_argument("--configfile", type=Path, default=None,
                    help="a config to scale instead of the paper grid")
    args = ap.parse_args()
    print("| seeds | jobs | trainings | wall s | peak RSS MB | s per 1,000 jobs "
          "| MB per 1,000 jobs |")
    print("|---|---|---|---|---|---|---|")
    for seeds in args.seeds:
        wall, rss, counts = dry_run(args.snakefile.resolve(), seeds, args.configfile)
        jobs = counts.get("total", 0) - counts.get("all", 0)
        trainings = counts.get("train", 0) + counts.get("train_learner", 0)
        print(f"| {seeds} | {jobs:,} | {trainings:,} | {wall:.1f} | {rss:.0f} | "
              f"{1000 * wall / jobs:.2f} | {1000 * rss / jobs:.0f} |", flush=True)


if __name__ == "__main__":
    main()
