"""The workflow on a real (local, single-node) SLURM through `--profile profiles/slurm`.

Skipped unless SABP_TEST_SLURM=1 (then tests/slurm/start-local-slurm.sh installs and starts
SLURM as needed) or the local SLURM written by that script is already up. .ci/run starts
SLURM and runs this file with the rest of the suite. The tests:

* the tiny config through sbatch (jobs and group jobs checked with sacct, or squeue when
  accounting is off) gives the same results as a local `snakemake --cores 2` run;
* a training job cancelled with scancel after its first checkpoints, then resubmitted with
  --rerun-incomplete, resumes from its checkpoint and ends bit-identical to an uninterrupted
  run; Snakemake leaves results/train/.../checkpoints/ (not an output) alone;
* a training that hits its SLURM time limit is retried with more time (the attempt) and ends
  bit-identical;
* the controlling Snakemake SIGKILLed while a training runs: its orphaned SLURM jobs are
  cancelled as docs/cluster.md says, the next run finishes the grid, nothing finished is redone;
* a training that fails does not hold up the tables and figures that do not read it
  (--keep-going, one group job per run).

Every Snakemake call runs under `timeout -s INT`, so a hung status query cannot hang CI.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from tests.conftest import copy_workflow

REPO = Path(__file__).resolve().parents[1]
START = REPO / "tests" / "slurm" / "start-local-slurm.sh"
SLURM_CONF = Path("/etc/slurm/slurm.conf")
MARKER = "# Written by sabp tests/slurm/start-local-slurm.sh"
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
TRAIN_DIR = "results/train/omega=1/pe_train=inf/seed=0"

pytestmark = [pytest.mark.slurm, pytest.mark.workflow, pytest.mark.slow]


def _local_slurm_up() -> bool:
    if not (shutil.which("sinfo") and SLURM_CONF.exists()):
        return False
    if MARKER not in SLURM_CONF.read_text():
        return False  # a real cluster's config: never submit test jobs there unasked
    try:
        return subprocess.run(["sinfo", "-h"], capture_output=True, timeout=10).returncode == 0
    except subprocess.TimeoutExpired:
        return False


def _wanted() -> bool:
    flag = os.environ.get("SABP_TEST_SLURM")
    if flag is not None:
        return flag == "1"
    return _local_slurm_up()


if not _wanted():
    pytest.skip("SLURM test: set SABP_TEST_SLURM=1 or start tests/slurm/start-local-slurm.sh",
                allow_module_level=True)


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------
def env() -> dict:
    return {**os.environ, "PATH": f"{BIN}:{os.environ.get('PATH', '/usr/bin:/bin')}",
            "PYTHONHASHSEED": "0", "SABP_SLURM_PARTITION": "debug"}


def write_config(workdir: Path, cfg: dict, name: str) -> str:
    path = workdir / "config" / name
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return f"config/{name}"


def tiny() -> dict:
    return yaml.safe_load((REPO / "config" / "tiny.yaml").read_text())


def slurm_args(status_command: str | None) -> list[str]:
    """The profile plus the test's overrides (quick status checks, short latency wait).

    status_command None keeps the profile's (squeue)."""
    args = ["--profile", "profiles/slurm", "--slurm-init-seconds-before-status-checks", "1",
            "--latency-wait", "5", "--slurm-keep-successful-logs", "--retries", "0"]
    if status_command:
        args += ["--slurm-status-command", status_command]
    return args


def snakemake_cmd(timeout_s: int, *args: str) -> list[str]:
    return ["timeout", "-s", "INT", "-k", "30", str(timeout_s), SNAKEMAKE, *args]


def run(workdir: Path, timeout_s: int, *args: str, check: bool = True):
    proc = subprocess.run(snakemake_cmd(timeout_s, *args), cwd=workdir, capture_output=True,
                          text=True, env=env())
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed (rc {proc.returncode}):\n"
                             f"{proc.stdout[-5000:]}\n{proc.stderr[-10000:]}")
    return proc


_SUBMITTED = re.compile(r"submitted with SLURM jobid (\d+)")


def submitted_ids(text: str) -> list[str]:
    return _SUBMITTED.findall(text)


def expected_submissions(dry_run_text: str) -> int:
    """SLURM jobs a dry run announces: group jobs plus ungrouped non-local jobs."""
    groups = len(re.findall(r"Group job \S+ \(jobs in lexicogr\. order\)", dry_run_text))
    single = [m for m in re.findall(r"^rule (\w+):\s*$", dry_run_text, re.M) if m != "all"]
    return groups + len(single)


def slurm_states(ids: list[str], accounting: bool) -> dict[str, str]:
    if accounting:
        deadline = time.time() + 60  # slurmctld hands job records to slurmdbd asynchronously
        while True:
            out = subprocess.run(["sacct", "-n", "-X", "-P", "-o", "JobID,State", "-j",
                                  ",".join(ids)], capture_output=True, text=True,
                                 check=True).stdout
            states = dict(line.split("|", 1) for line in out.splitlines() if "|" in line)
            if all(states.get(i) == "COMPLETED" for i in ids) or time.time() > deadline:
                return states
            time.sleep(1)
    # squeue keeps finished jobs for MinJobAge (300 s in the local slurm.conf)
    out = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%i|%T", "-j", ",".join(ids)],
                         capture_output=True, text=True, check=True).stdout
    return dict(line.split("|", 1) for line in out.splitlines() if "|" in line)


def assert_same_results(a: Path, b: Path, pattern: str = "results/**/*") -> int:
    """Every parquet/npz/csv file under a equals the one under b (data, not file bytes)."""
    files = sorted(p.relative_to(a) for p in a.glob(pattern)
                   if p.suffix in {".parquet", ".npz", ".csv"} and "checkpoints" not in p.parts)
    other = sorted(p.relative_to(b) for p in b.glob(pattern)
                   if p.suffix in {".parquet", ".npz", ".csv"} and "checkpoints" not in p.parts)
    assert files == other, set(files) ^ set(other)
    for rel in files:
        if rel.suffix == ".parquet":
            pd.testing.assert_frame_equal(pd.read_parquet(a / rel), pd.read_parquet(b / rel),
                                          check_exact=True, obj=str(rel))
        elif rel.suffix == ".npz":
            with np.load(a / rel) as x, np.load(b / rel) as y:
                assert sorted(x.files) == sorted(y.files), rel
                for k in x.files:
                    assert np.array_equal(x[k], y[k]), f"{rel}:{k} differs"
                    assert x[k].dtype == y[k].dtype, f"{rel}:{k} dtype"
        else:
            assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    return len(files)


def assert_same_torch(a: Path, b: Path) -> None:
    import torch

    def same(x, y, where):
        if isinstance(x, torch.Tensor):
            assert isinstance(y, torch.Tensor) and x.dtype == y.dtype and torch.equal(x, y), where
        elif isinstance(x, dict):
            assert isinstance(y, dict) and x.keys() == y.keys(), where
            for k in x:
                same(x[k], y[k], f"{where}.{k}")
        elif isinstance(x, list | tuple):
            assert len(x) == len(y), where
            for i, (u, v) in enumerate(zip(x, y, strict=True)):
                same(u, v, f"{where}[{i}]")
        elif isinstance(x, np.ndarray):
            assert np.array_equal(x, y), where
        else:
            assert x == y or (x != x and y != y), where  # NaN == NaN here

    same(torch.load(a, map_location="cpu", weights_only=False),
         torch.load(b, map_location="cpu", weights_only=False), a.name)


# --------------------------------------------------------------------------------------------
# Fixtures
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def slurm() -> dict:
    """Start (or re-check) the local SLURM; report whether sacct works."""
    proc = subprocess.run(["bash", str(START)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"start-local-slurm.sh failed:\n{proc.stdout}\n{proc.stderr}"
    sacct = subprocess.run(["sacct", "-n", "-X", "-S", "now-1hours"], capture_output=True,
                           text=True)
    accounting = sacct.returncode == 0 and "disabled" not in sacct.stdout + sacct.stderr
    # the plugin's default status path (sacct) where accounting runs, else squeue
    return {"accounting": accounting, "status_command": "sacct" if accounting else "squeue"}


# --------------------------------------------------------------------------------------------
# Tests
# --------------------------------------------------------------------------------------------
def test_tiny_through_slurm_equals_local(slurm, tmp_path):
    local = copy_workflow(tmp_path / "local")
    cluster = copy_workflow(tmp_path / "slurm")
    t0 = time.time()
    # the reference run, beside the cluster run
    local_proc = subprocess.Popen(snakemake_cmd(900, "--cores", "1", "--configfile",
                                                "config/tiny.yaml"),
                                  cwd=local, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, env=env())
    try:
        args = [*slurm_args(slurm["status_command"]), "--configfile", "config/tiny.yaml"]
        dry = run(cluster, 300, *args, "-n")
        expected = expected_submissions(dry.stdout + dry.stderr)
        proc = run(cluster, 1200, *args)
        log = proc.stdout + proc.stderr
    finally:
        local_out, _ = local_proc.communicate(timeout=1200)
    assert local_proc.returncode == 0, local_out[-10000:]
    print(f"tiny config through SLURM and locally: {time.time() - t0:.0f} s")

    # every job went through sbatch, bundled as the dry run said, and SLURM ran them all
    ids = submitted_ids(log)
    assert len(ids) == expected, (len(ids), expected, log[-5000:])
    assert "Group job" in dry.stdout + dry.stderr, "the profile's groups were not applied"
    states = slurm_states(ids, slurm["accounting"])
    assert all(states.get(i) == "COMPLETED" for i in ids), states
    logs = list((cluster / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert len(logs) == len(ids), sorted(map(str, logs))
    assert any(p.parts[-2].startswith("group_") or "group_" in str(p) for p in logs), logs

    # the same results as the local run
    n = assert_same_results(cluster, local)
    assert n > 20, n
    assert (cluster / "results" / "figures").is_dir()


def _slurm_jobs_of_run() -> list[tuple[str, str, str]]:
    out = subprocess.run(["squeue", "-h", "-o", "%i|%T|%k"], capture_output=True, text=True,
                         check=True).stdout
    return [tuple(line.split("|", 2)) for line in out.splitlines() if line.count("|") == 2]


def _runs_a_training(comment: str) -> bool:
    # the plugin's comment: rule_<rule>_wildcards_... for one job, rule_<group> for a group
    # job; a training run's group is run-<its keys> (profiles/slurm, workflow/rules/common.smk)
    return comment.startswith(("rule_train", "rule_run-"))


def _checkpoints(train_dir: Path) -> list[str]:
    d = train_dir / "checkpoints"
    return sorted(p.name for p in d.glob("ckpt-*.pt")) if d.is_dir() else []


def test_scancel_then_resume_is_bit_identical(slurm, tmp_path):
    cfg = tiny()
    # long enough to cancel it mid-run (about 40 s at ~80 episodes/s), checkpoints often
    cfg["training"].update(episodes=3000, checkpoint_every=50)
    cfg["studies"] = {"trajectories": cfg["studies"]["trajectories"]}
    target = f"{TRAIN_DIR}/policy.npz"

    reference = copy_workflow(tmp_path / "uninterrupted")
    cluster = copy_workflow(tmp_path / "cancelled")
    for d in (reference, cluster):
        name = write_config(d, cfg, "resume.yaml")
    t0 = time.time()
    ref_proc = subprocess.Popen(snakemake_cmd(900, "--cores", "1", target, "--configfile", name),
                                cwd=reference, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, env=env())

    # The profile's status command (squeue): with sacct, plugin 2.8.0 takes a cancelled job
    # ("CANCELLED by 0") for a running one and waits forever. The target goes before
    # --configfile, which takes several values.
    args = [*slurm_args(None), target, "--configfile", name]
    out_path = tmp_path / "first_run.log"
    with out_path.open("w") as out:
        first = subprocess.Popen(snakemake_cmd(600, *args), cwd=cluster, stdout=out,
                                 stderr=subprocess.STDOUT, text=True, env=env())
    train_dir = cluster / TRAIN_DIR
    job_id = None
    deadline = time.time() + 300
    try:
        while time.time() < deadline:
            assert first.poll() is None, "Snakemake ended before the cancel:\n" + \
                out_path.read_text()[-5000:]
            running = [j for j, state, comment in _slurm_jobs_of_run()
                       if state == "RUNNING" and _runs_a_training(comment)]
            ckpts = _checkpoints(train_dir)
            # the job is running and has written a checkpoint beyond the first one
            if running and len(ckpts) >= 2:
                job_id = running[0]
                break
            time.sleep(0.2)
        assert job_id is not None, "no running training job with checkpoints:\n" + \
            out_path.read_text()[-5000:]
        subprocess.run(["scancel", job_id], check=True)
        cancelled_at = _checkpoints(train_dir)
        rc = first.wait(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
    first_log = out_path.read_text()
    assert rc != 0, first_log[-5000:]
    assert f"SLURM jobid {job_id}" in first_log
    assert not (train_dir / "policy.npz").exists(), "the cancelled job left an output"
    # Snakemake's clean-up of the failed job's outputs left the checkpoints alone
    kept = _checkpoints(train_dir)
    assert kept, "checkpoints were removed"
    assert max(kept) >= max(cancelled_at), (cancelled_at, kept)
    if slurm["accounting"]:
        deadline = time.time() + 60
        state = ""
        while time.time() < deadline and not state.startswith("CANCELLED"):
            state = subprocess.run(["sacct", "-n", "-X", "-P", "-o", "State", "-j", job_id],
                                   capture_output=True, text=True).stdout.strip()
            time.sleep(0.5)
        assert state.startswith("CANCELLED"), state

    # resubmit: the training resumes from its last checkpoint
    second = run(cluster, 600, *args, "--rerun-incomplete")
    assert submitted_ids(second.stdout + second.stderr), "nothing was resubmitted"
    train_log = (cluster / "logs" / "train" / "omega=1" / "pe_train=inf" / "seed=0.log")
    resumed = re.findall(r"resuming .* from episode (\d+)", train_log.read_text())
    assert resumed, train_log.read_text()[-3000:]
    assert int(resumed[-1]) >= 50, resumed
    assert int(resumed[-1]) < cfg["training"]["episodes"], resumed

    ref_out, _ = ref_proc.communicate(timeout=900)
    assert ref_proc.returncode == 0, ref_out[-10000:]
    print(f"cancel + resume through SLURM: {time.time() - t0:.0f} s, "
          f"resumed from episode {resumed[-1]}")
    assert "resuming" not in (reference / "logs" / "train" / "omega=1" / "pe_train=inf" /
                              "seed=0.log").read_text()
    # bit-identical to the uninterrupted run
    assert assert_same_results(cluster, reference, f"{TRAIN_DIR}/*") == 2
    assert_same_torch(cluster / TRAIN_DIR / "policy.pt", reference / TRAIN_DIR / "policy.pt")


def episodes_lasting(seconds: float, cfg: dict, tmp_path: Path) -> int:
    """Episodes of ``cfg``'s training that last about ``seconds`` on this machine now, from
    the rate of short runs of the same settings (a fixed count ends within SLURM's shortest
    limit, 1 min, on a fast machine, and takes too long on a loaded one). The rate is that of
    the episodes between runs of 6,000 and 26,000 episodes: the process start and the
    kernels' loading (seconds) cancel, and so do the first episodes, whose untrained policy
    runs to the time limit (about 4 times a trained episode's cost). Few checkpoints: each
    holds the whole log."""
    config = tmp_path / "probe.yaml"
    training = {**cfg["training"], "checkpoint_every": 2000}
    config.write_text(yaml.safe_dump({"physics": cfg["physics"], "training": training}))
    elapsed = {}
    for probe in (6000, 26000):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "sabp", "train", "--config", str(config),
                        "--omega", "1", "--episodes", str(probe),
                        "--outdir", str(tmp_path / f"probe-{probe}")],
                       check=True, capture_output=True, env=env())
        elapsed[probe] = time.perf_counter() - start
    return int(20000 / max(elapsed[26000] - elapsed[6000], 1e-3) * seconds)


def test_time_limit_then_retry_with_more_time_is_bit_identical(slurm, tmp_path):
    # A training of about 2.5 min at this machine's measured rate asks for 1 min
    # (cluster.runtime_minutes.train, times the attempt): SLURM ends attempt 1 at its limit
    # (TIMEOUT), Snakemake resubmits it with 2 min (3, 4 at later attempts: 10 min in all),
    # and it resumes from its checkpoint. About 200 checkpoints: each holds the whole log,
    # so one every 50 of some 10^5 episodes would double the training's time.
    cfg = tiny()
    episodes = episodes_lasting(150, cfg, tmp_path)
    cfg["training"].update(episodes=episodes, checkpoint_every=max(50, episodes // 200))
    cfg["studies"] = {"trajectories": cfg["studies"]["trajectories"]}
    cfg["cluster"] = {"runtime_minutes": {"train": 1}}
    target = f"{TRAIN_DIR}/policy.npz"
    reference = copy_workflow(tmp_path / "uninterrupted")
    cluster = copy_workflow(tmp_path / "time_limit")
    for d in (reference, cluster):
        name = write_config(d, cfg, "limit.yaml")
    ref_proc = subprocess.Popen(snakemake_cmd(1200, "--cores", "1", target, "--configfile", name),
                                cwd=reference, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, env=env())
    t0 = time.time()
    proc = run(cluster, 1500, *slurm_args(None), "--retries", "3", target, "--configfile", name,
               check=False)
    log = proc.stdout + proc.stderr
    ids = submitted_ids(log)
    train_log = (cluster / "logs" / "train" / "omega=1" / "pe_train=inf" / "seed=0.log")
    if proc.returncode != 0:  # the attempts' own story: how far each got
        story = train_log.read_text() if train_log.exists() else "(no training log)"
        states = slurm_states(ids, accounting=slurm["accounting"]) if ids else {}
        raise AssertionError(f"{episodes} episodes, rc {proc.returncode}, states {states}:\n"
                             f"{story[-3000:]}\n{log[-3000:]}")
    assert len(ids) >= 2, ("the training was not resubmitted", log[-5000:])
    if slurm["accounting"]:
        states = slurm_states(ids[:1], accounting=True)
        assert states.get(ids[0]) == "TIMEOUT", states
    resumed = re.findall(r"resuming .* from episode (\d+)", train_log.read_text())
    assert resumed and 0 < int(resumed[-1]) < episodes, train_log.read_text()[-3000:]
    ref_out, _ = ref_proc.communicate(timeout=1200)
    assert ref_proc.returncode == 0, ref_out[-10000:]
    print(f"time limit + retry through SLURM: {time.time() - t0:.0f} s, {episodes} episodes, "
          f"resumed from episode {resumed[-1]}, {len(ids)} submissions")
    assert assert_same_results(cluster, reference, f"{TRAIN_DIR}/*") == 2
    assert_same_torch(cluster / TRAIN_DIR / "policy.pt", reference / TRAIN_DIR / "policy.pt")


def test_controller_killed_then_orphans_cancelled_and_rerun(slurm, tmp_path):
    # docs/cluster.md, "After a failure": the controller dies (SIGKILL) while a training job
    # runs; its orphaned jobs carry the run's ID as their SLURM job name, `scancel --name`
    # ends them; `--unlock`, then the same command finishes the grid.
    cfg = tiny()
    cfg["training"].update(episodes=3000, checkpoint_every=50)
    cfg["studies"] = {"trajectories": cfg["studies"]["trajectories"]}
    targets = [f"{TRAIN_DIR}/policy.npz", f"results/paths/{TRAIN_DIR[len('results/train/'):]}"
               "/paths.parquet"]
    reference = copy_workflow(tmp_path / "uninterrupted")
    cluster = copy_workflow(tmp_path / "killed")
    for d in (reference, cluster):
        name = write_config(d, cfg, "kill.yaml")
    ref_proc = subprocess.Popen(snakemake_cmd(900, "--cores", "1", *targets, "--configfile",
                                              name),
                                cwd=reference, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, env=env())
    args = [*slurm_args(None), *targets, "--configfile", name]
    out_path = tmp_path / "controller.log"
    with out_path.open("w") as out:  # snakemake itself, not under `timeout`: it gets the kill
        controller = subprocess.Popen([SNAKEMAKE, *args], cwd=cluster, stdout=out,
                                      stderr=subprocess.STDOUT, text=True, env=env())
    train_dir = cluster / TRAIN_DIR
    deadline = time.time() + 300
    try:
        running = []
        while time.time() < deadline and not running:
            assert controller.poll() is None, out_path.read_text()[-5000:]
            running = [j for j, state, comment in _slurm_jobs_of_run()
                       if state == "RUNNING" and _runs_a_training(comment)]
            if running and len(_checkpoints(train_dir)) < 2:
                running = []
            time.sleep(0.2)
        assert running, "no running training job:\n" + out_path.read_text()[-5000:]
        controller.kill()
        controller.wait(timeout=30)
    finally:
        if controller.poll() is None:
            controller.kill()
    first_log = out_path.read_text()
    run_id = re.search(r"SLURM run ID: (\S+)", first_log).group(1)
    # the orphan still runs without its controller
    assert any(j == running[0] for j, _, _ in _slurm_jobs_of_run()), "the job died too"
    subprocess.run(["scancel", "--name", run_id], check=True)
    deadline = time.time() + 120
    while time.time() < deadline and any(
            j == running[0] and s in ("RUNNING", "PENDING", "COMPLETING")
            for j, s, _ in _slurm_jobs_of_run()):
        time.sleep(0.5)
    run(cluster, 120, *args, "--unlock")
    second = run(cluster, 900, *args)
    log = second.stdout + second.stderr
    assert submitted_ids(log), "nothing was resubmitted"
    train_log = (cluster / "logs" / "train" / "omega=1" / "pe_train=inf" / "seed=0.log")
    resumed = re.findall(r"resuming .* from episode (\d+)", train_log.read_text())
    assert resumed and int(resumed[-1]) >= 50, train_log.read_text()[-3000:]
    ref_out, _ = ref_proc.communicate(timeout=900)
    assert ref_proc.returncode == 0, ref_out[-10000:]
    assert assert_same_results(cluster, reference) == 3  # policy.npz, train_log, paths
    # nothing is left to do, and nothing corrupt is taken for done
    again = run(cluster, 300, *args, "-n")
    assert "Nothing to be done" in again.stdout + again.stderr, again.stdout[-3000:]


def test_failed_training_does_not_hold_up_the_rest(slurm, tmp_path):
    # One training of the tiny config fails (its checkpoint folder is a file: it cannot write
    # its first checkpoint). With --keep-going (the profile's), every table and figure that
    # does not read that run is made; those that do are not.
    import sabp.config as sabp_config
    from sabp import workflow_grid as wg
    from sabp.figures import load_registry

    cfg = tiny()
    cluster = copy_workflow(tmp_path / "failing")
    failing = wg.RunKey(omega=1.0, pe_train=1000.0, seed=0)  # in noisy_training's dense ladder
    blocker = cluster / "results" / "train" / failing.path / "checkpoints"
    blocker.parent.mkdir(parents=True)
    blocker.write_text("not a folder")
    proc = run(cluster, 1500, *slurm_args(slurm["status_command"]), "--configfile",
               "config/tiny.yaml", check=False)
    log = proc.stdout + proc.stderr
    assert proc.returncode != 0, log[-5000:]
    assert not (cluster / "results" / "train" / failing.path / "policy.npz").exists()

    config = sabp_config.apply_seeds(sabp_config.coerce_numbers(dict(cfg)))
    made, held = [], []
    for study in config["studies"]:
        runs = {k.group.run for k in wg.rollout_keys(config, study)}
        summary = cluster / "results" / "studies" / study / "summary.parquet"
        (held if failing in runs else made).append(summary)
    registry = load_registry(REPO / "workflow" / "figures.yaml")
    for fig in registry.values():
        if not all(s in config["studies"] for s in fig.studies):
            continue
        reads_it = any(spec[0] in ("train_logs",) for spec in fig.inputs.values()) or any(
            failing in {k.group.run for k in wg.rollout_keys(config, s)} for s in fig.studies)
        png = cluster / "results" / "figures" / f"{fig.name}.png"
        (held if reads_it else made).append(png)
    made.append(cluster / "results" / "tables" / "optimality.csv")  # noise-free runs only
    assert held and len(made) > 5, (held, made)
    missing = [str(p.relative_to(cluster)) for p in made if not p.exists()]
    assert not missing, (missing, log[-5000:])
    present = [str(p.relative_to(cluster)) for p in held if p.exists()]
    assert not present, present
