"""``sabp plan``: what a config will run, before anything runs.

A Snakemake dry run of the config lists every job that is not yet done, each with its
``cpu_s`` resource: the CPU-time estimate of its work at the measured rates (sabp/cost.py,
the same figures that size the cluster's runtime requests). This module reads that listing
and sums it per rule: jobs, files written, CPU-hours, and the wall time on N cores. Work
already done is not in the listing, so the plan of a half-finished grid is what remains.
"""

from __future__ import annotations

import re
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

# Snakemake's own CPU per job (building the DAG, scheduling, checking outputs): 119 s for the
# 202 jobs of the paper grid (docs/experiments/speed-reproduction.md)
SNAKEMAKE_CPU_S_PER_JOB = 0.59

_RULE = re.compile(r"^\s*(?:local)?rule (\w+):\s*$")
_OUTPUT = re.compile(r"^\s*output: (.*)$")
_RESOURCES = re.compile(r"^\s*resources: (.*)$")
_CPU_S = re.compile(r"(?:^|, )cpu_s=(\d+)(?:,|$)")


@dataclass
class RulePlan:
    """The jobs of one rule in the plan."""

    jobs: int = 0
    files: int = 0
    cpu_s: float = 0.0
    longest_s: float = 0.0


@dataclass
class Plan:
    """Per rule, and in all: the jobs a dry run lists and their estimated CPU time."""

    rules: dict[str, RulePlan] = field(default_factory=dict)

    @property
    def jobs(self) -> int:
        return sum(r.jobs for r in self.rules.values())

    @property
    def files(self) -> int:
        return sum(r.files for r in self.rules.values())

    @property
    def cpu_s(self) -> float:
        """Core-seconds: the jobs' estimates plus Snakemake's own per job."""
        return sum(r.cpu_s for r in self.rules.values()) + SNAKEMAKE_CPU_S_PER_JOB * self.jobs

    def wall_s(self, cores: int) -> float:
        """Wall time on ``cores`` cores: the core-seconds shared out evenly, but never less
        than the longest job (which no core count shortens)."""
        if cores < 1:
            raise ValueError(f"cores must be >= 1, got {cores}")
        longest = max((r.longest_s for r in self.rules.values()), default=0.0)
        return max(self.cpu_s / cores, longest)


def parse_dry_run(text: str) -> Plan:
    """The plan of a ``snakemake -n`` listing: each job block's rule, outputs and cpu_s.

    A job without a ``cpu_s`` resource (the local rule ``all``) counts as a job without work.
    """
    plan = Plan()
    rule: str | None = None
    for line in text.splitlines():
        m = _RULE.match(line)
        if m:
            rule = m.group(1)
            plan.rules.setdefault(rule, RulePlan()).jobs += 1
            continue
        if rule is None:
            continue
        m = _OUTPUT.match(line)
        if m:
            plan.rules[rule].files += len([f for f in m.group(1).split(", ") if f])
            continue
        m = _RESOURCES.match(line)
        if m:
            c = _CPU_S.search(m.group(1))
            if c:
                seconds = float(c.group(1))
                entry = plan.rules[rule]
                entry.cpu_s += seconds
                entry.longest_s = max(entry.longest_s, seconds)
            rule = None  # the block's last line of interest
    plan.rules.pop("all", None)
    return plan


def dry_run(snakemake_args: Sequence[str], workdir: Path | None = None) -> str:
    """The listing of ``snakemake -n`` with the given arguments (config files, targets)."""
    cmd = [sys.executable, "-m", "snakemake", "-n", *snakemake_args]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-20:]
        raise RuntimeError("snakemake -n failed:\n" + "\n".join(tail))
    return proc.stdout + proc.stderr


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.2f}"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def format_plan(plan: Plan, cores: Sequence[int]) -> str:
    """The plan as a Markdown table per rule, then the totals and the wall time per core
    count."""
    lines = ["| rule | jobs | files | CPU-hours | longest job |", "|---|---|---|---|---|"]
    for name, r in sorted(plan.rules.items(), key=lambda item: -item[1].cpu_s):
        lines.append(f"| {name} | {r.jobs:,} | {r.files:,} | {_hours(r.cpu_s)} | "
                     f"{_duration(r.longest_s)} |")
    lines.append(f"| **total** (with Snakemake's own {SNAKEMAKE_CPU_S_PER_JOB} s a job) | "
                 f"**{plan.jobs:,}** | **{plan.files:,}** | **{_hours(plan.cpu_s)}** | |")
    lines.append("")
    for n in cores:
        lines.append(f"wall time on {n} core{'s' if n != 1 else ''}: "
                     f"{_duration(plan.wall_s(n))}")
    if not plan.jobs:
        lines.append("nothing to be done")
    return "\n".join(lines)
