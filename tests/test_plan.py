"""The cost model (sabp/cost.py) and `sabp plan` (sabp/plan.py)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sabp import cost
from sabp.plan import SNAKEMAKE_CPU_S_PER_JOB, format_plan, parse_dry_run
from tests.conftest import copy_workflow

REPO = Path(__file__).resolve().parents[1]


def test_runtime_grows_with_the_work_the_safety_and_the_attempt():
    small, large = cost.rollout(50, 1000), cost.rollout(50, 100000)
    assert large.cpu_s > small.cpu_s
    assert large.runtime_minutes() > small.runtime_minutes()
    assert large.runtime_minutes(attempt=2) > large.runtime_minutes(attempt=1)
    assert large.runtime_minutes(safety=6) > large.runtime_minutes(safety=3)
    # start + attempt x safety x estimate, in whole minutes
    assert large.runtime_minutes(2, 3) == int(-(-(cost.START_MINUTES * 60 + 2 * 3 * large.cpu_s)
                                               // 60))


def test_a_training_costs_its_own_episodes_and_its_other_pilots():
    one = cost.train(20000)
    two = cost.train(20000, restarts=2, pilot_until=5000)
    assert two.cpu_s - one.cpu_s == pytest.approx(5000 * cost.TRAIN_CPU_S_PER_EPISODE)
    # a wall-clock budget is at least what the job takes
    assert cost.train(100, wall_budget_s=300).cpu_s == 300
    assert cost.train_learner(20000).cpu_s > one.cpu_s


def test_memory_and_dp_grow_with_their_work():
    assert cost.aggregate(10000).mem_mb > cost.aggregate(10).mem_mb
    assert cost.noise_optimum(True, spacing=0.25).cpu_s > cost.noise_optimum(True).cpu_s
    assert cost.noise_optimum(False).cpu_s < cost.noise_optimum(True).cpu_s


def test_the_schema_names_every_kind_of_job():
    schema = yaml.safe_load((REPO / "config" / "schema.yaml").read_text())
    cluster = schema["properties"]["cluster"]["properties"]
    for key in ("runtime_minutes", "mem_mb"):
        assert tuple(cluster[key]["properties"]) == cost.JOB_KINDS, key
    assert cluster["safety"]["default"] == cost.SAFETY


LISTING = """\
Building DAG of jobs...
[Tue Dec 22 08:13:26 2026] Group job run-omega=1-pe_train=inf-seed=0 (jobs in lexicogr. order):

    [Tue Dec 22 08:13:26 2026]
    rule paths:
        input: results/train/omega=1/pe_train=inf/seed=0/policy.npz
        output: results/paths/omega=1/pe_train=inf/seed=0/paths.parquet
        jobid: 2
        resources: tmpdir=/tmp, mem_mb=900, runtime=3, cpu_s=5

    [Tue Dec 22 08:13:26 2026]
    rule train:
        output: a/policy.pt, a/policy.npz, a/train_log.parquet
        jobid: 1
        resources: tmpdir=/tmp, mem_mb=800, runtime=6, cpu_s=62

[Tue Dec 22 08:13:26 2026]
rule train:
    output: b/policy.pt, b/policy.npz, b/train_log.parquet
    jobid: 3
    resources: tmpdir=/tmp, mem_mb=800, runtime=6, cpu_s=70

[Tue Dec 22 08:13:26 2026]
localrule all:
    input: a/policy.npz
    jobid: 0
    resources: tmpdir=/tmp
"""


def test_a_dry_run_listing_becomes_a_plan():
    plan = parse_dry_run(LISTING)
    assert set(plan.rules) == {"paths", "train"}  # `all` does no work
    assert plan.rules["train"].jobs == 2 and plan.rules["train"].files == 6
    assert plan.rules["train"].cpu_s == 132 and plan.rules["train"].longest_s == 70
    assert plan.jobs == 3 and plan.files == 7
    assert plan.cpu_s == pytest.approx(137 + 3 * SNAKEMAKE_CPU_S_PER_JOB)
    assert plan.wall_s(1) == pytest.approx(plan.cpu_s)
    assert plan.wall_s(64) == 70  # never below the longest job
    with pytest.raises(ValueError, match="cores"):
        plan.wall_s(0)
    text = format_plan(plan, [1, 2])
    assert "| train | 2 | 6 |" in text and "wall time on 2 cores" in text


@pytest.mark.workflow
def test_plan_counts_the_jobs_snakemake_would_run(tmp_path):
    # `python -m sabp plan` in a copy of the workflow: the same jobs per rule as Snakemake's
    # own job statistics of the same dry run
    work = copy_workflow(tmp_path / "wf")
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.run([sys.executable, "-m", "sabp", "plan", "--configfile",
                           "config/tiny.yaml", "--cores", "1", "4"], cwd=work,
                          capture_output=True, text=True, env=env, check=True)
    rows = dict(re.findall(r"^\| (\w+) \| (\d+) \|", proc.stdout, re.M))
    stats = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--quiet", "rules",
                            "--configfile", "config/tiny.yaml"], cwd=work,
                           capture_output=True, text=True, env=env, check=True).stdout
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", stats, re.M))
    counts.pop("all"), counts.pop("total")
    assert rows == counts
    assert "wall time on 4 cores" in proc.stdout
    assert not (work / "results").exists()
