"""The measured rates of sabp/cost.py, again, from a finished run's benchmark files.

Reads a workflow folder's ``logs/benchmarks/`` (Snakemake's ``benchmark:`` TSVs: wall
seconds, peak RSS, CPU time per job) and its ``results/``, and prints per kind of job the CPU
time per unit of work (a training's episodes with its other pilots', a rollout job's
trajectories over its radii) or per job, mean, min and max, and the peak RSS. Compare the
means with sabp/cost.py's constants; the machine and the load of the run set them.

    python benchmarks/job_rates.py /path/to/a/finished/workflow/folder
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq


def _benchmarks(folder: Path, pattern: str) -> dict[Path, pd.Series]:
    return {p: pd.read_csv(p, sep="\t").iloc[-1] for p in sorted(folder.glob(pattern))}


def _row(kind: str, unit: str, per_unit: list[float], rss: list[float]) -> str:
    s = pd.Series(per_unit, dtype=float)
    return (f"| {kind} | {unit} | {len(s)} | {s.mean():.3g} | {s.min():.3g} | {s.max():.3g} | "
            f"{max(rss):.0f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", type=Path, help="a workflow folder with logs/ and results/")
    folder = ap.parse_args().folder
    bench = folder / "logs" / "benchmarks"
    print("| kind | CPU s per | jobs | mean | min | max | peak RSS MB |")
    print("|---|---|---|---|---|---|---|")

    per_episode, rss = [], []
    for path, b in _benchmarks(bench, "train/**/*.tsv").items():
        run = path.relative_to(bench / "train").with_suffix("")
        log = folder / "results" / "train" / run / "train_log.parquet"
        if not log.exists():
            continue
        meta = json.loads(pq.read_metadata(log).metadata[b"sabp"])
        pilots = meta.get("pilots") or []
        episodes = pq.read_metadata(log).num_rows + sum(
            p["episodes"] for p in pilots if not p.get("chosen"))
        per_episode.append(b.cpu_time / episodes)
        rss.append(b.max_rss)
    if per_episode:
        print(_row("train", "episode", per_episode, rss))

    per_trajectory, rss = [], []
    for path, b in _benchmarks(bench, "rollouts*/**/*.tsv").items():
        group = folder / "results" / path.relative_to(bench).with_suffix("")
        files = list(group.glob("a_p=*/rollout.parquet"))
        trajectories = sum(pq.read_metadata(f).num_rows for f in files)
        if trajectories:
            per_trajectory.append(b.cpu_time / trajectories)
            rss.append(b.max_rss)
    if per_trajectory:
        print(_row("rollout", "trajectory", per_trajectory, rss))

    for kind, pattern in (("paths", "paths/**/*.tsv"), ("astar", "astar/**/*.tsv"),
                          ("aggregate", "studies/*/aggregate.tsv"), ("table", "tables/*.tsv"),
                          ("figure", "figures/*.tsv"),
                          ("noise_optimum", "noise_optimum/**/pe=*.tsv")):
        jobs = _benchmarks(bench, pattern)
        if jobs:
            print(_row(kind, "job", [b.cpu_time for b in jobs.values()],
                       [b.max_rss for b in jobs.values()]))


if __name__ == "__main__":
    main()
