"""The Snakemake workflow: job sets of dry runs, incremental reruns, bad input, an end-to-end
tiny run, the report and `snakemake --lint`.

Every test runs on a copy of the workflow (Snakefile, workflow/, config/, profiles/) in a
temporary directory, so the repository's results/ is never touched. The incremental tests
copy the finished tiny run (outputs and .snakemake metadata, mtimes kept) and assert the
exact set of jobs a dry run schedules after one change of the config or the code.
"""

from __future__ import annotations

import copy
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from sabp.figures import load_registry
from sabp.policy import NumpyPolicy
from tests.conftest import copy_workflow, effective_config

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TINY = yaml.safe_load((REPO / "config" / "tiny.yaml").read_text())
REGISTRY = load_registry(REPO / "workflow" / "figures.yaml")


pytestmark = [pytest.mark.workflow,
              pytest.mark.skipif(not Path(SNAKEMAKE).exists(), reason="snakemake not installed")]


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------
def write_config(workdir: Path, cfg: dict, name: str = "test.yaml") -> str:
    path = workdir / "config" / name
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return f"config/{name}"


def snakemake(workdir: Path, *args: str, check: bool = True,
              env: dict | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONHASHSEED": "0", **(env or {})}
    proc = subprocess.run([SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True,
                          env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


_RULE = re.compile(r"^(?:local)?rule (\w+):\s*$")


def parse_jobs(text: str) -> set[str]:
    """Jobs of a dry run as 'rule[wildcards]' strings (the target rule `all` left out)."""
    jobs: list[list] = []
    for line in text.splitlines():
        m = _RULE.match(line)
        if m:
            jobs.append([m.group(1), ""])
        elif jobs and line.strip().startswith("wildcards:"):
            jobs[-1][1] = line.split("wildcards:", 1)[1].strip()
    return {f"{r}[{w}]" for r, w in jobs if r != "all"}


def planned(workdir: Path, configfile: str | None, *extra: str,
            env: dict | None = None) -> set[str]:
    args = ["-n", "--cores", "2", *extra]
    if configfile:
        args += ["--configfile", configfile]
    proc = snakemake(workdir, *args, env=env)
    return parse_jobs(proc.stdout + proc.stderr)


def rule_of(job: str) -> str:
    """A job's rule; the rollout rules (one per set of radii) count as `rollout`."""
    r = job.split("[", 1)[0]
    return "rollout" if r.startswith("rollout_") else r


def rules_of(jobs: set[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for j in jobs:
        r = rule_of(j)
        out[r] = out.get(r, 0) + 1
    return out


def run(omega, pe_train, seed=0):
    return f"omega={omega}, pe_train={pe_train}, seed={seed}"


def rollout(omega, pe_train, pe_sim, radii, seed=0, root="rollouts"):
    """The rollout job of one (run, pe_sim): all its radii."""
    return (f"{wg.rollout_rule_name(radii)}[group={root}/omega={omega}/pe_train={pe_train}/"
            f"seed={seed}/pe_sim={pe_sim}]")


def aggregate(*studies):
    jobs = {f"aggregate[study={s}]" for s in studies}
    return jobs | ({"claims[]"} if set(wg.CLAIM_STUDIES) & set(studies) else set())


def plots(*names):
    # a figure redrawn renders the results document again (it lists the figures)
    return {f"plot_{n}[]" for n in names} | {"results_document[]"}


# --------------------------------------------------------------------------------------------
# The tiny run, shared by the end-to-end and the incremental tests
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    work = copy_workflow(tmp_path_factory.mktemp("tiny") / "wf")
    snakemake(work, "--cores", "2", "--configfile", "config/tiny.yaml")
    return work


@pytest.fixture
def tiny_copy(tiny_run, tmp_path) -> Path:
    dst = tmp_path / "wf"
    shutil.copytree(tiny_run, dst, symlinks=True)
    return dst


def tiny_with(change) -> dict:
    cfg = copy.deepcopy(TINY)
    change(cfg)
    return cfg


# --------------------------------------------------------------------------------------------
# Static checks
# --------------------------------------------------------------------------------------------
def test_lint_is_clean(tmp_path):
    work = copy_workflow(tmp_path / "wf")
    proc = snakemake(work, "--lint")
    text = proc.stdout + proc.stderr
    assert "Lints for" not in text, text
    assert "in a good condition" in text


def test_paper_config_job_counts(tmp_path):
    """The default config (the paper) dry-runs to the jobs of its expansion
    (sabp.workflow_grid: 39 runs and 1962 radius files, tests/test_workflow_grid.py)."""
    work = copy_workflow(tmp_path / "wf")
    counts = rules_of(planned(work, None))
    config = effective_config("config.yaml")
    runs = len(wg.run_keys(config))
    assert counts == {
        # runs: omega in {0, 1/4, 1/2, 1, 2, 4} at Pe_train = inf, and 7 finite Pe_train at
        # omega = 1 (noisy training and its dense set), times 3 seeds
        "train": runs, "paths": runs,
        "astar": 6,  # every omega of a noise-free training (optimality.csv covers them all)
        # 50 radii x (sorting 3 Pe_sim + noisy 3 new Pe_train + static w=0 + scan 4 new w
        # + stokes 2 Pe_sim) x 3 seeds + dense 4 Pe_train x 3 seeds + trajectories w=1/2... -
        # one job per (run, Pe_sim) for all its radii
        "rollout": len(wg.radii_by_group(wg.rollout_keys(config))),
        "aggregate": 6, "optimality": 1, "claims": 1, "results_document": 1,
        **{f.rule: 1 for f in wg.drawn_figures(REGISTRY, config)},
    }
    assert not (work / "results").exists()


def test_shared_jobs_run_once_and_stokes_never_trains(tmp_path):
    work = copy_workflow(tmp_path / "wf")
    without = tiny_with(lambda c: c["studies"].pop("stokes_sorting"))
    jobs_without = planned(work, write_config(work, without, "a.yaml"))
    jobs_with = planned(work, write_config(work, TINY, "b.yaml"))
    train = {j for j in jobs_with if j.startswith("train[")}
    assert train == {j for j in jobs_without if j.startswith("train[")}
    assert train == {f"train[{run(1, 'inf')}]", f"train[{run(1, 100)}]",
                     f"train[{run(1, 1000)}]", f"train[{run(0, 'inf')}]"}
    added = jobs_with - jobs_without
    assert {rule_of(j) for j in added} == {"rollout", "aggregate",
                                           "plot_noise_scaling"}
    assert all("stokes" in j for j in added if not j.startswith("plot_"))
    # sorting, static, omega_scan and trajectories share omega=1, Pe=inf: one job, radii 1, 2
    assert sum("group=rollouts/omega=1/pe_train=inf/seed=0/pe_sim=inf]" in j
               for j in jobs_with) == 1
    assert rollout(1, "inf", "inf", (1, 2)) in jobs_with


def test_scientific_notation_is_a_number(tmp_path):
    work = copy_workflow(tmp_path / "wf")
    cfg = tiny_with(lambda c: c["studies"]["sorting"].update(pe_sim=["inf", "1e2"]))
    text = write_config(work, cfg)
    (work / text).write_text((work / text).read_text().replace("'1e2'", "1e2"))
    assert "- 1e2\n" in (work / text).read_text()  # unquoted: YAML 1.1 reads a string
    jobs = planned(work, text)
    assert rollout(1, "inf", 100, (1, 2)) in jobs


BAD = {
    "zero radius": (lambda c: c["studies"]["sorting"].update(a_p=[0.0, 1.0]), "a_p", "0.0"),
    "negative radius": (lambda c: c["studies"]["static"].update(a_p=[-1.5]), "a_p", "-1.5"),
    "Pe <= 0": (lambda c: c["studies"]["sorting"].update(pe_sim=[-10]), "pe_sim", "-10"),
    "empty grid list": (lambda c: c["studies"]["sorting"].update(seeds=[]), "seeds", "[]"),
    "unknown key": (lambda c: c["training"].update(epsiodes=5), "training", "epsiodes"),
    "misspelt study": (lambda c: c["studies"].update(sortnig=c["studies"]["sorting"]),
                       "studies", "sortnig"),
    "non-numeric omega": (lambda c: c["studies"]["trajectories"].update(omega=["pi"]),
                          "omega", "'pi'"),
    "trajectories < 1": (lambda c: c["rollout"].update(trajectories=0), "trajectories", "0"),
    "unknown learner": (lambda c: c["training"].update(algorithm="dqn"), "algorithm", "dqn"),
    "unknown learner of a study": (lambda c: c["studies"]["sorting"].update(
        algorithm=["a2c", "sb3_sac"]), "algorithm", "sb3_sac"),
    "SB3 setting": (lambda c: c["training"].update(sb3={"n_envs": 0}), "n_envs", "0"),
    "misspelt SB3 key": (lambda c: c["training"].update(sb3={"nsteps": 5}), "sb3", "nsteps"),
    "unknown axis": (lambda c: c["studies"]["static"].update(physics={"lambda_": [0.7]}),
                     "studies.static.physics.lambda_", "not a physics field"),
    "unknown noise reading": (lambda c: c["physics"].update(noise_reading="papr"),
                              "noise_reading", "papr"),
    "unknown noise reading of a cell": (
        lambda c: c["studies"]["sorting"].update(cells=[{}, {"noise_reading": "papr"}]),
        "studies.sorting at noise_reading = papr", "physics.noise_reading must be one of"),
    "noise reading without noise": (
        lambda c: c["studies"]["static"].update(cells=[{}, {"noise_reading": "paper"}]),
        "studies.static: noise_reading is set", "are all inf"),
    "interval level out of range": (lambda c: c.update(claims={"level": 1.5}), "level", "1.5"),
    "practical size out of range": (lambda c: c.update(claims={"esm": 0}), "esm", "0"),
    "unknown claim setting": (lambda c: c.update(claims={"levl": 0.9}), "claims", "levl"),
    "unknown bin rule": (lambda c: c["metrics"].update(t_min="smallest"), "t_min", "smallest"),
    "heading noise without noise": (
        lambda c: c["studies"]["static"].update(cells=[{}, {"heading_noise": "reset"}]),
        "studies.static: heading_noise is set", "are all inf"),
    "runtime override not positive": (
        lambda c: c.update(cluster={"runtime_minutes": {"train": -5}}), "runtime_minutes", "-5"),
    "memory override not a number": (
        lambda c: c.update(cluster={"mem_mb": {"rollout": "lots"}}), "mem_mb", "lots"),
    "override of an unknown kind of job": (
        lambda c: c.update(cluster={"runtime_minutes": {"trian": 5}}), "runtime_minutes",
        "trian"),
    "axis value the package rejects": (
        lambda c: c["studies"]["static"].update(physics={"sigma": [10.0, -1.0]}),
        "studies.static at sigma = -1.0", "physics.sigma must be > 0"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_config_stops_before_any_job(tmp_path, case):
    change, key, value = BAD[case]
    work = copy_workflow(tmp_path / "wf")
    proc = snakemake(work, "--cores", "1", "--configfile",
                     write_config(work, tiny_with(change)), check=False)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0
    # the schema's message, or check_config's (the rules across keys it cannot express)
    assert "Error validating config" in text or "Error in config" in text, text
    assert key in text and value in text, text
    assert not (work / "results").exists()
    assert not (work / "logs").exists()


def test_group_limit_below_one_jobs_need_stops_before_any_job(tmp_path):
    # the SLURM profile's bundling (groups: {run: run}), in a dry run without SLURM
    work = copy_workflow(tmp_path / "wf")
    cfg = tiny_with(lambda c: c.update(cluster={"group_limit_minutes": 2}))
    proc = snakemake(work, "-n", "--groups", "run=run", "--configfile",
                     write_config(work, cfg), check=False)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0, text[-3000:]
    assert "cluster.group_limit_minutes = 2 is below one job's need" in text, text[-3000:]
    assert not (work / "results").exists()


def test_cluster_bundles_each_run_and_sizes_jobs_from_their_work(tmp_path):
    # a dry run with the profile's groups: one group job per training run (its training,
    # paths and rollouts); a rollout job asks for its radii x trajectories at the measured
    # rate; under a limit that each job fits but no run's sum does, every job goes out alone
    from sabp import cost
    from sabp import workflow_grid as wg

    work = copy_workflow(tmp_path / "wf")
    cfg = tiny_with(lambda c: c["rollout"].update(trajectories=400000))
    proc = snakemake(work, "-n", "--groups", "run=run", "--configfile", write_config(work, cfg))
    text = proc.stdout + proc.stderr
    config = sabp_config.apply_seeds(sabp_config.coerce_numbers(copy.deepcopy(cfg)))
    runs = {k.group.run for s in config["studies"] for k in wg.rollout_keys(config, s)}
    groups = re.findall(r"Group job (run-\S+) \(jobs", text)
    assert sorted(groups) == sorted(f"run-{r.path.replace('/', '-')}" for r in runs), groups
    expected = cost.rollout(2, 400000).runtime_minutes()
    assert expected > cost.rollout(2, 20).runtime_minutes()  # the work shows in the request
    blocks = text.split("rule rollout_radii_1_to_2_by_1:")[1:]
    assert blocks
    for block in blocks:
        assert f"runtime={expected}," in block.split("resources:")[1].split("\n")[0], block
    largest = max(int(m) for m in re.findall(r"runtime=(\d+)", text))
    cfg["cluster"] = {"group_limit_minutes": largest}
    proc = snakemake(work, "-n", "--groups", "run=run", "--configfile",
                     write_config(work, cfg, "limit.yaml"))
    assert "Group job" not in proc.stdout + proc.stderr


# --------------------------------------------------------------------------------------------
# End to end
# --------------------------------------------------------------------------------------------
def test_tiny_end_to_end(tiny_run):
    work = tiny_run
    for name in [f.name for f in wg.drawn_figures(REGISTRY, effective_config("tiny.yaml"))]:
        for ext in ("png", "pdf"):
            f = work / "results" / "figures" / f"{name}.{ext}"
            assert f.is_file() and f.stat().st_size > 0, f
    keys = ["omega", "pe_train", "seed", "pe_sim", "a_p"]
    roll = pd.read_parquet(work / "results" / "rollouts")
    assert set(keys) <= set(roll.columns)
    assert {"traj", "T_w", "Y_w", "reached_wall", "reached_target", "outcome"} <= set(roll)
    assert len(roll) == 9 * TINY["rollout"]["trajectories"]  # 9 fixed-scaling radius jobs
    stokes = pd.read_parquet(work / "results" / "rollouts_stokes")
    assert len(stokes) == 2 * TINY["rollout"]["trajectories"]
    for kind, cols in {"summary": ["a_p", "T_w_mean", "Y_w_std", "frac_wall"],
                       "rsm": ["a_p", "a_p_other", "rsm"], "esm": ["a_p", "esm"]}.items():
        for study in TINY["studies"]:
            t = pd.read_parquet(work / "results" / "studies" / study / f"{kind}.parquet")
            assert set(cols) | set(keys) | {"noise_scaling"} <= set(t.columns), (study, kind)
            assert len(t) > 0
    esm = pd.read_parquet(work / "results" / "studies" / "sorting" / "esm.parquet")
    assert sorted(esm["pe_sim"].unique()) == [100.0, math.inf]
    assert esm["t_min"].nunique() == 1  # one seed: one comparison, one set of bin edges
    agg = pd.read_parquet(work / "results" / "studies" / "sorting" / "esm_over_seeds.parquet")
    assert {"esm", "esm_seed_std", "n_seeds"} <= set(agg.columns)
    opt = pd.read_csv(work / "results" / "tables" / "optimality.csv")
    assert list(opt.columns[:3]) == ["omega", "pe_train", "seed"]
    assert {"T_DRL", "T_astar", "ratio"} <= set(opt.columns)
    claims = pd.read_csv(work / "results" / "tables" / "claims.csv")
    assert {"claim", "statistic", "effect", "ci_low", "ci_high", "verdict"} <= set(
        claims.columns)
    assert claims["claim"].str[0].isin(list("12345678")).all() and len(claims) >= 8
    paths = pd.read_parquet(work / "results" / "paths")
    assert {"traj", "t", "x", "y", "theta", "kind", "omega", "seed"} <= set(paths.columns)
    for run_dir in (work / "results" / "train").glob("omega=*/pe_train=*/seed=*"):
        assert {"policy.pt", "policy.npz", "train_log.parquet"} <= {p.name for p in
                                                                     run_dir.iterdir()}
    # the results document: rendered from the run's tables, each claim's verdict in it
    document = (work / "results" / "results.md").read_text()
    assert document.startswith("# Results") and "## Provenance" in document
    for row in claims.itertuples():
        assert f"### Claim {row.id}: {row.claim}" in document
    assert (work / "results" / "document" / "claims.csv").read_text() == (
        work / "results" / "tables" / "claims.csv").read_text()
    assert "<table>" in (work / "results" / "results.html").read_text()
    # the report builds
    snakemake(work, "--configfile", "config/tiny.yaml", "--report", "report.html")
    assert (work / "report.html").stat().st_size > 10000


# --------------------------------------------------------------------------------------------
# Incremental: the exact set of jobs after one change
# --------------------------------------------------------------------------------------------
def test_the_cli_reproduces_a_workflow_rollout(tiny_run, tmp_path):
    """One job identity: `python -m sabp rollout` on a workflow policy, at its radius, Pe_sim
    and root seed, draws the workflow's random numbers: the same trajectories."""
    for rel, pe_sim, a_p in (("omega=1/pe_train=inf/seed=0", "100", "2"),
                             ("omega=1/pe_train=100/seed=0", "100", "1")):
        out = tmp_path / f"{pe_sim}-{a_p}.parquet"
        subprocess.run([sys.executable, "-m", "sabp", "rollout", "--policy",
                        str(tiny_run / "results" / "train" / rel / "policy.npz"),
                        "--a-p", a_p, "--pe-sim", pe_sim,
                        "--n", str(TINY["rollout"]["trajectories"]),
                        "--seed", str(TINY["rollout"]["root_seed"]), "--out", str(out)],
                       check=True, capture_output=True)
        ours = tiny_run / "results" / "rollouts" / rel / f"pe_sim={pe_sim}" / f"a_p={a_p}"
        pd.testing.assert_frame_equal(pd.read_parquet(out),
                                      pd.read_parquet(ours / "rollout.parquet"))


def test_nothing_to_do_after_a_run(tiny_copy):
    assert planned(tiny_copy, "config/tiny.yaml") == set()


def test_touching_scripts_reruns_nothing(tiny_copy):
    for p in (tiny_copy / "workflow" / "scripts").glob("*.py"):
        p.touch()
    assert planned(tiny_copy, "config/tiny.yaml") == set()


def test_adding_a_radius_runs_only_the_new_rollouts_and_what_depends(tiny_copy):
    cfg = tiny_with(lambda c: c["studies"]["sorting"]["a_p"].append(3.0))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    # the two (run, Pe_sim) groups of the study rerun (their jobs keep the existing files:
    # test_adding_a_radius_writes_only_the_new_files)
    assert jobs == ({rollout(1, "inf", "inf", (1, 2, 3)), rollout(1, "inf", 100, (1, 2, 3))}
                    # every study that reads the two changed (run, Pe_sim) metric tables
                    | aggregate("trajectories", "sorting", "noisy_training", "static",
                                "omega_scan")
                    | plots("fig4", "fig5", "fig6", "esm_vs_omega", "noise_scaling"))


def snapshot(workdir: Path) -> dict[str, tuple[int, str]]:
    """(inode, sha256) of every file under results/: every write is a rename onto the
    target (sabp.io.atomic_write), so a rewritten file has a new inode. (Not the mtime:
    Snakemake sets the mtimes of a job's outputs after the job.)"""
    import hashlib

    return {str(p.relative_to(workdir)): (p.stat().st_ino,
                                          hashlib.sha256(p.read_bytes()).hexdigest())
            for p in (workdir / "results").rglob("*") if p.is_file()}


def test_adding_a_radius_writes_only_the_new_files(tiny_copy):
    """Run it: the affected groups' jobs simulate the new radius only and leave every
    existing file of theirs as it was (not rewritten); nothing of training, paths or A* is
    written. With reuse off (SABP_ROLLOUT_REUSE=0) a group job rewrites all its radii, and
    the rewritten files are byte-identical (each radius is seeded from its own keys)."""
    before = snapshot(tiny_copy)
    cfg = tiny_with(lambda c: c["studies"]["sorting"]["a_p"].append(3.0))
    snakemake(tiny_copy, "--cores", "2", "--configfile", write_config(tiny_copy, cfg))
    after = snapshot(tiny_copy)
    groups = ["omega=1/pe_train=inf/seed=0/pe_sim=inf",
              "omega=1/pe_train=inf/seed=0/pe_sim=100"]
    assert set(after) - set(before) == {f"results/rollouts/{g}/a_p=3/rollout.parquet"
                                        for g in groups}
    written = {f for f in before if after[f] != before[f]}
    assert not [f for f in written if f.startswith("results/rollouts")]
    assert {f.split("/")[1] for f in written} == {"studies", "figures", "tables", "document",
                                                  "results.md", "results.html"}
    assert "results/figures/fig3_trajectories.png" not in written

    cfg["studies"]["sorting"]["a_p"].append(4.0)
    snakemake(tiny_copy, "--cores", "2", "--configfile", write_config(tiny_copy, cfg),
              env={"SABP_ROLLOUT_REUSE": "0"})
    again = snapshot(tiny_copy)
    rollouts = [f for f in after if f.startswith("results/rollouts")]
    rewritten = [f for f in rollouts if again[f][0] != after[f][0]]
    assert len(rewritten) == 2 * 3  # the two groups' radii 1, 2, 3 were simulated again
    assert all(again[f][1] == after[f][1] for f in rollouts)  # byte-identical


def test_adding_a_seed_trains_only_the_new_runs(tiny_copy):
    cfg = tiny_with(lambda c: c["studies"]["static"]["seeds"].append(1))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    new_runs = [(0, "inf"), (1, "inf")]
    assert jobs == ({f"train[{run(w, p, 1)}]" for w, p in new_runs}
                    | {f"paths[{run(w, p, 1)}]" for w, p in new_runs}
                    | {rollout(w, p, "inf", (1, 2), seed=1) for w, p in new_runs}
                    | aggregate("static") | plots("fig6", "training_curves")
                    # optimality.csv covers every noise-free training
                    | {"optimality[]", "plot_optimality[]", "claims[]"})


def test_a_seeds_list_replaces_every_studys_seeds(tiny_copy):
    """--config seeds=[...]: the grid of every study with those seeds; the runs of the
    seeds already done stay, so exactly the per-study edits' jobs are planned."""
    jobs = planned(tiny_copy, "config/tiny.yaml", "--config", "seeds=[0,1]")
    cfg = tiny_with(lambda c: [spec.update(seeds=[0, 1]) for spec in c["studies"].values()])
    assert jobs == planned(tiny_copy, write_config(tiny_copy, cfg))
    trained = {j for j in jobs if rule_of(j) == "train"}
    assert trained and all(j.endswith("seed=1]") for j in trained)
    bad = snakemake(tiny_copy, "-n", "--configfile", "config/tiny.yaml", "--config",
                    "seeds=[-1]", check=False)
    assert bad.returncode != 0 and "seeds must be a non-empty list" in bad.stdout + bad.stderr


def test_adding_an_omega(tiny_copy):
    cfg = tiny_with(lambda c: c["studies"]["omega_scan"]["omega"].append(0.5))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    assert jobs == ({f"train[{run(0.5, 'inf')}]", f"paths[{run(0.5, 'inf')}]"}
                    | {rollout(0.5, "inf", "inf", (1, 2))} | aggregate("omega_scan")
                    | plots("esm_vs_omega", "training_curves")
                    # a noise-free training: its A* search and the optimality table
                    | {"astar[astar=omega=0.5]", "optimality[]", "plot_optimality[]", "claims[]"})


def test_adding_a_stokes_pe_sim_runs_only_stokes_rollouts(tiny_copy):
    cfg = tiny_with(lambda c: c["studies"]["stokes_sorting"]["pe_sim"].append(10))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    assert jobs == ({rollout(1, "inf", 10, (1, 2), root="rollouts_stokes")}
                    | aggregate("stokes_sorting") | plots("noise_scaling"))


def test_rollout_setting_reruns_rollouts_never_training(tiny_copy):
    cfg = tiny_with(lambda c: c["rollout"].update(trajectories=30))
    counts = rules_of(planned(tiny_copy, write_config(tiny_copy, cfg)))
    assert counts == {"rollout": 6, "aggregate": 6, "claims": 1,
                      "plot_fig4": 1, "plot_fig5": 1, "plot_fig6": 1, "plot_esm_vs_omega": 1,
                      "plot_noise_scaling": 1, "results_document": 1}


def test_path_setting_reruns_paths_only(tiny_copy):
    cfg = tiny_with(lambda c: c["rollout"].update(n_paths=3))
    counts = rules_of(planned(tiny_copy, write_config(tiny_copy, cfg)))
    assert counts == {"paths": 4, "optimality": 1, "claims": 1, "plot_fig3": 1, "plot_fig6": 1,
                      "plot_optimality": 1, "results_document": 1}


def test_plot_setting_reruns_plots_only(tiny_copy):
    cfg = tiny_with(lambda c: c["plots"]["settings"].update(dpi=41))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    assert jobs == plots("fig3", "fig4", "fig5", "fig6", "training_curves", "optimality",
                         "esm_vs_omega", "noise_scaling")


def test_metric_setting_reruns_the_study_tables_and_what_follows(tiny_copy):
    cfg = tiny_with(lambda c: c["metrics"].update(bins=31))
    counts = rules_of(planned(tiny_copy, write_config(tiny_copy, cfg)))
    assert counts == {"aggregate": 6, "claims": 1, "plot_fig4": 1,
                      "plot_fig5": 1, "plot_fig6": 1, "plot_esm_vs_omega": 1,
                      "plot_noise_scaling": 1, "results_document": 1}


def test_readings_cells_run_only_their_jobs_and_decide_the_claims_per_reading(tiny_copy):
    """The readings study (config/readings.yaml) on the tiny grid: cells beside the default
    ({}) run only the new cells' jobs, the default's results stay; readings.csv decides the
    claims once per reading, and claims.csv keeps the default cell's values."""
    before = pd.read_csv(tiny_copy / "results" / "tables" / "claims.csv")

    def cells(c):
        c["studies"]["sorting"]["cells"] = [{}, {"noise_reading": "paper"}]
        c["studies"]["noisy_training"]["cells"] = [{}, {"noise_reading": "paper"}]
        c["studies"]["static"]["cells"] = [{}, {"barrier_strength": 0.0607}]

    cfg = tiny_with(cells)
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    trained = {j for j in jobs if j.startswith("train[")}
    assert trained and all("noise_reading=paper" in j or "barrier_strength=0.0607" in j
                           for j in trained), trained
    # no A* search for a noise reading (noise-free), one per new lambda and omega
    assert {j for j in jobs if j.startswith("astar[")} == {
        f"astar[astar=omega={w}/barrier_strength=0.0607]" for w in (0, 1)}
    assert "plot_readings[]" in jobs
    snakemake(tiny_copy, "--cores", "2", "--configfile", write_config(tiny_copy, cfg))
    table = pd.read_csv(tiny_copy / "results" / "tables" / "readings.csv")
    assert set(table["reading"]) == {"paper_rates, xy_phase_goal, lambda=0.607",
                                     "paper, xy_phase_goal, lambda=0.607",
                                     "paper_rates, xy_phase_goal, lambda=0.0607"}
    claims = table.groupby("reading")["id"].apply(set)
    assert {"6", "7a"} <= claims["paper, xy_phase_goal, lambda=0.607"]
    assert {"8b", "8c"} <= claims["paper_rates, xy_phase_goal, lambda=0.0607"]
    assert not {"6", "7a"} & claims["paper_rates, xy_phase_goal, lambda=0.0607"]
    assert table["verdict"].notna().all() and (table["n_seeds"] == 1).all()
    # the default reading's rows are claims.csv's, which the cells do not change
    after = pd.read_csv(tiny_copy / "results" / "tables" / "claims.csv")
    pd.testing.assert_frame_equal(before, after)
    default = table[table["reading"] == "paper_rates, xy_phase_goal, lambda=0.607"]
    assert sorted(default["id"]) == sorted(after.loc[after["n_seeds"] > 0, "id"])
    assert (tiny_copy / "results" / "figures" / "readings.png").stat().st_size > 0
    # every training with its reading and last-1,000-episode success; noise-free: its ratio
    runs = pd.read_csv(tiny_copy / "results" / "tables" / "readings_training.csv")
    assert len(runs) == len(list((tiny_copy / "results" / "train").rglob("policy.npz")))
    assert runs["success_last"].between(0, 1).all() and (runs["n_episodes"] == 20).all()
    free = runs[np.isinf(runs["pe_train"])]
    assert free["ratio"].notna().all() and runs.loc[~runs.index.isin(free.index),
                                                    "ratio"].isna().all()
    assert set(runs["noise_reading"]) == {"paper_rates", "paper"} and runs.columns.is_unique
    # a provenance records the reading
    policy = NumpyPolicy.load(tiny_copy / "results" / "train" / "omega=1" / "pe_train=100"
                              / "seed=0" / "noise_reading=paper" / "policy.npz")
    assert policy.physics.noise_reading == "paper"


def test_the_default_config_draws_no_readings(tiny_run):
    assert not (tiny_run / "results" / "tables" / "readings.csv").exists()
    assert not (tiny_run / "results" / "figures" / "readings.png").exists()


def test_adding_a_learner_runs_only_its_jobs_and_ours_keep_their_paths(tiny_copy):
    cfg = tiny_with(lambda c: c["studies"]["trajectories"].update(algorithm=["a2c", "sb3_ppo"]))
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    learner = "omega=1, pe_train=inf, seed=0, algorithm=sb3_ppo"
    assert f"train_learner[{learner}]" in jobs
    assert not any(j.startswith("train[") for j in jobs)  # ours: nothing retrains
    per_run = {j for j in jobs if j.split("[")[0] in ("paths", "rollout")}
    assert per_run and all("seed=0/algorithm=sb3_ppo" in j for j in per_run), per_run
    assert rules_of(jobs)["rollout"] == 1  # trajectories: one radius, one Pe_sim


def test_adding_a_barrier_strength_runs_exactly_its_new_jobs(tiny_copy):
    """A parameter axis (docs/workflow.md, "Parameter axes"): a study over lambda, run once;
    one more value trains, searches, simulates and measures only the new runs, and redoes
    the tables and figures that read them; nothing of the other studies reruns."""
    study = {"omega": [0, 1], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1.0, 2.0],
             "seeds": [0], "physics": {"barrier_strength": [0.5]}}
    cfg = tiny_with(lambda c: c["studies"].update(phase_diagram=study))
    snakemake(tiny_copy, "--cores", "2", "--configfile", write_config(tiny_copy, cfg))
    cfg["studies"]["phase_diagram"]["physics"]["barrier_strength"].append(0.8)
    jobs = planned(tiny_copy, write_config(tiny_copy, cfg))
    new = {w: f"omega={w}, pe_train=inf, seed=0/barrier_strength=0.8" for w in (0, 1)}
    assert jobs == ({f"{r}[{new[w]}]" for r in ("train", "paths") for w in (0, 1)}
                    | {f"astar[astar=omega={w}/barrier_strength=0.8]" for w in (0, 1)}
                    | {rollout(w, "inf", "inf", (1, 2), seed="0/barrier_strength=0.8")
                       for w in (0, 1)}
                    | {"aggregate[study=phase_diagram]", "optimality[]", "plot_optimality[]",
                       "claims[]", "plot_training_curves[]", "plot_phase_diagram[]",
                       "results_document[]"})
    # the run's physics: lambda through friction_ratio, recorded in its policy's metadata
    snakemake(tiny_copy, "--cores", "2", "--configfile", write_config(tiny_copy, cfg))
    run = tiny_copy / "results" / "train" / "omega=1" / "pe_train=inf" / "seed=0"
    policy = NumpyPolicy.load(run / "barrier_strength=0.8" / "policy.npz")
    assert policy.physics.barrier_strength == pytest.approx(0.8, rel=1e-12)
    table = pd.read_csv(tiny_copy / "results" / "tables" / "optimality.csv")
    assert sorted(table["barrier_strength"].dropna()) == [0.5, 0.5, 0.8, 0.8]
    esm = pd.read_parquet(tiny_copy / "results" / "studies" / "phase_diagram" / "esm.parquet")
    assert sorted(esm["barrier_strength"].unique()) == [0.5, 0.8]
    # the phase diagram: a row per (lambda, omega, seed), every A* search's route decided
    phase = pd.read_csv(tiny_copy / "results" / "tables" / "phase_diagram.csv")
    assert sorted(zip(phase["barrier_strength"], phase["omega"], strict=True)) == [
        (0.5, 0), (0.5, 1), (0.8, 0), (0.8, 1)]
    assert set(phase["route"]) <= {"through", "round"} and phase["T_astar"].gt(0).all()
    # a*_p is one of the radii, or NaN where no trajectory of the tiny policy reached the wall
    assert phase["a_star_p"].dropna().isin([1.0, 2.0]).all() and phase["a_star_p"].notna().any()
    assert (tiny_copy / "results" / "figures" / "phase_diagram.png").stat().st_size > 0


EXTRA_FIGURE = """
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from sabp.plots.draw import read_tables


def draw(inputs, params, settings, out_stem, outputs):
    esm = read_tables(inputs.esm)
    fig, ax = plt.subplots()
    ax.hist(esm["esm"].dropna(), bins=5)
    for ext in ("png", "pdf"):
        fig.savefig(f"{out_stem}.{ext}")
"""


def test_a_new_figure_is_a_function_and_a_registry_entry(tiny_copy):
    """Adding a figure touches one module (its draw function) and the registry: the workflow
    makes its rule, draws it after the tables it reads, and reruns nothing else but the
    results document (which lists the run's figures)."""
    (tiny_copy / "extra_figure.py").write_text(EXTRA_FIGURE)
    registry = tiny_copy / "workflow" / "figures.yaml"
    registry.write_text(registry.read_text() + (
        "esm_histogram:\n  rule: plot_esm_histogram\n  title: a histogram of the ESM\n"
        "  studies: [sorting]\n  inputs: {esm: [tables, esm, sorting]}\n"
        "  draw: extra_figure:draw\n"))
    env = {"PYTHONPATH": os.pathsep.join([str(tiny_copy), os.environ.get("PYTHONPATH", "")])}
    jobs = planned(tiny_copy, "config/tiny.yaml")
    assert jobs == {"plot_esm_histogram[]", "results_document[]"}
    snakemake(tiny_copy, "--cores", "1", "--configfile", "config/tiny.yaml", env=env)
    assert (tiny_copy / "results" / "figures" / "esm_histogram.png").stat().st_size > 0


def test_code_version_bump_reruns_its_stage(tiny_copy):
    # the versions live in the package: a copy of it first on the path
    shutil.copytree(REPO / "sabp", tiny_copy / "sabp",
                    ignore=shutil.ignore_patterns("__pycache__"))
    versions = tiny_copy / "sabp" / "versions.py"
    text = versions.read_text()
    version = re.search(r"\nMETRICS = (\d+)\n", text)
    assert version
    versions.write_text(text.replace(version.group(0),
                                     f"\nMETRICS = {int(version.group(1)) + 1}\n"))
    env = {"PYTHONPATH": os.pathsep.join([str(tiny_copy), os.environ.get("PYTHONPATH", "")])}
    counts = rules_of(planned(tiny_copy, "config/tiny.yaml", env=env))
    assert counts == {"aggregate": 6, "optimality": 1,
                      "claims": 1, "plot_fig4": 1, "plot_fig5": 1, "plot_fig6": 1,
                      "plot_optimality": 1, "plot_esm_vs_omega": 1, "plot_noise_scaling": 1,
                      "results_document": 1}


def test_training_setting_retrains(tiny_copy):
    cfg = tiny_with(lambda c: c["training"].update(episodes=21))
    counts = rules_of(planned(tiny_copy, write_config(tiny_copy, cfg)))
    assert counts["train"] == 4 and counts["rollout"] == 6 and "astar" not in counts


def test_reformatted_config_reruns_nothing(tiny_copy):
    """The same values written otherwise (keys sorted or reversed, block instead of flow
    style, anchors and aliases, or those expanded) compare equal: nothing to do."""
    def reverse_keys(obj):
        if isinstance(obj, dict):
            return {k: reverse_keys(obj[k]) for k in reversed(list(obj))}
        return obj

    shared = copy.deepcopy(TINY)
    radii = shared["studies"]["sorting"]["a_p"]
    shared["studies"]["static"]["a_p"] = shared["studies"]["omega_scan"]["a_p"] = radii
    anchored = yaml.safe_dump(shared, sort_keys=True, default_flow_style=False)
    assert "&id001" in anchored and "*id001" in anchored  # one list, aliased
    texts = {"anchored.yaml": anchored,
             "reversed.yaml": yaml.safe_dump(reverse_keys(TINY), sort_keys=False,
                                             default_flow_style=True)}
    for name, text in texts.items():
        (tiny_copy / "config" / name).write_text(text)
        assert planned(tiny_copy, f"config/{name}") == set(), name


def test_after_snakemake_is_killed_unlock_and_the_same_command_recover(tiny_copy):
    """SIGKILL the Snakemake process while a job runs: the job finishes on its own and leaves
    an output that Snakemake marked incomplete, and the folder stays locked. `--unlock`, then
    the same command, reruns that job (the profile's rerun-incomplete) and nothing else but the
    results document after it."""
    import signal
    import time

    cmd = [SNAKEMAKE, "--cores", "1", "--configfile", "config/tiny.yaml"]
    incomplete = tiny_copy / ".snakemake" / "incomplete"
    proc = subprocess.Popen([*cmd, "--forcerun", "plot_fig5"], cwd=tiny_copy,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not any(incomplete.glob("*")):
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)  # Snakemake only: its job goes on
    proc.wait()
    figures = [tiny_copy / "results" / "figures" / f"fig5_esm.{ext}" for ext in ("png", "pdf")]
    while time.time() < deadline and not all(f.exists() for f in figures):
        time.sleep(0.1)
    time.sleep(1.0)
    assert any(incomplete.glob("*")), "the job was not marked incomplete"
    locked = snakemake(tiny_copy, *cmd[1:], check=False)  # a dry run does not lock
    assert locked.returncode != 0 and "--unlock" in locked.stdout + locked.stderr
    snakemake(tiny_copy, "--unlock", "--configfile", "config/tiny.yaml")
    assert planned(tiny_copy, "config/tiny.yaml") == {"plot_fig5[]", "results_document[]"}
    snakemake(tiny_copy, *cmd[1:])
    assert planned(tiny_copy, "config/tiny.yaml") == set()


@pytest.mark.slow
def test_learners_end_to_end(tmp_path):
    """Every learner of config/tiny-learners.yaml trains, rolls out, is in the tables and the
    learners figure; ours keep their paths, the others' carry algorithm=<name>."""
    pytest.importorskip("stable_baselines3")
    from sabp.workflow_grid import read_with_keys

    work = copy_workflow(tmp_path / "wf")
    snakemake(work, "--cores", "2", "--configfile", "config/tiny-learners.yaml")
    run = work / "results" / "train" / "omega=1" / "pe_train=inf" / "seed=0"
    ours = pd.read_parquet(run / "train_log.parquet").decision_steps.sum()
    for alg in ("sb3_a2c", "sb3_ppo"):
        log = pd.read_parquet(run / f"algorithm={alg}" / "train_log.parquet")
        assert log.decision_steps.sum() == -(-ours // 4) * 4  # ours' steps, whole vector steps
    rollouts = read_with_keys(sorted(map(str, (work / "results" / "rollouts").rglob(
        "rollout.parquet"))))
    assert sorted(rollouts.algorithm.unique()) == ["a2c", "sb3_a2c", "sb3_ppo"]
    opt = pd.read_csv(work / "results" / "tables" / "optimality.csv")
    assert sorted(opt.algorithm) == ["a2c", "sb3_a2c", "sb3_ppo"]
    summary = pd.read_parquet(work / "results" / "studies" / "learners" / "summary.parquet")
    assert sorted(summary.algorithm) == ["a2c", "sb3_a2c", "sb3_ppo"]
    for ext in ("png", "pdf"):
        assert (work / "results" / "figures" / f"learners.{ext}").stat().st_size > 0
    # the progress rows (training.eval_every_steps) of every learner, in the learners table
    table = pd.read_csv(work / "results" / "tables" / "learners.csv")
    assert sorted(table.algorithm) == ["a2c", "sb3_a2c", "sb3_ppo"]
    assert (table.env_steps >= 200).all() and table.best_ratio.notna().all()
    snakemake(work, "--configfile", "config/tiny-learners.yaml", "--report", "report.html")
    assert (work / "report.html").stat().st_size > 10000


def test_a_noise_optimum_runs_the_dp_the_learners_at_its_pe_and_the_table(tiny_copy):
    """The noise_optimum key on a finished run plans the DP of each Pe, its rollouts, the
    noisy_training learners' rollouts at a Pe the study does not simulate (the training
    radius only), the table and the figure; nothing trains. Run, the table holds the DP's
    controllers and every learner beside them, each learner's row its rollout file's."""
    cfg = tiny_with(lambda c: c.update(noise_optimum={
        "pe": [1000, 100], "trajectories": 20, "spacing": 2.0, "psi_nodes": 3}))
    config = write_config(tiny_copy, cfg)
    cases = [f"omega=1/noise_reading=paper_rates/pe={pe}" for pe in (1000, 100)]
    runs = ("inf", 1000, 100)  # the noisy_training runs (the dense sub-grid's 1e3 too)
    assert planned(tiny_copy, config) == (
        {f"{r}[noise_optimum={c}]" for c in cases
         for r in ("noise_optimum", "noise_optimum_rollouts")}
        | {rollout(1, pt, 1000, (1,)) for pt in runs}
        | {"noise_optimum_table[]", "plot_noise_optimum[]", "results_document[]"})
    snakemake(tiny_copy, "--cores", "2", "--configfile", config)
    table = pd.read_csv(tiny_copy / "results" / "tables" / "noise_optimum.csv")
    assert list(table.columns[:3]) == ["omega", "noise_reading", "pe"]
    for pe in (1000.0, 100.0):
        rows = table[table["pe"] == pe]
        assert list(rows["controller"]) == ["observe_psi", "qmdp", "astar_replay",
                                            "learner", "learner", "learner"]
        assert list(rows["pe_train"].iloc[3:]) == [math.inf, 1000.0, 100.0]
        assert (rows["trajectories"] == 20).all()
        learner = rows.iloc[4]  # pe_train 1000 at this Pe: its rollout file's statistics
        own = pd.read_parquet(tiny_copy / "results" / "rollouts" / "omega=1" / "pe_train=1000"
                              / "seed=0" / f"pe_sim={pe:g}" / "a_p=1" / "rollout.parquet")
        # (a tiny training may never reach the wall: T_w is then NaN in both)
        assert learner["T_w_mean"] == pytest.approx(own["T_w"].mean(), nan_ok=True)
        assert learner["wall_rate"] == pytest.approx(own["reached_wall"].mean())
        assert learner["success_rate"] == pytest.approx(own["reached_target"].mean())
        assert np.isfinite(rows["dp_value"].iloc[:2]).all()
        assert rows["dp_value"].iloc[2:].isna().all()  # the A* path and the learners
    assert (tiny_copy / "results" / "figures" / "noise_optimum.png").stat().st_size > 1000
    assert planned(tiny_copy, config) == set()
