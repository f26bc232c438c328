"""What a workflow job costs: CPU seconds from the work it does, at measured rates.

One home for the figures that size every rule's ``runtime`` and ``mem_mb`` (the SLURM
submission, workflow/rules/common.smk) and for ``sabp plan`` (the CPU-hours and wall time of
a config before anything runs). A job's estimate is the CPU time of its work at the mean
measured rate plus the process start; its requested runtime is that times the safety factor
and the attempt (a retried job asks for more), plus a fixed start allowance. docs/cluster.md.

The rates are CPU seconds (the `cpu_time` column of Snakemake's benchmark files,
logs/benchmarks/), measured at commit fc16135 on the shared 2-core AMD EPYC (Zen 3) with two
jobs at a time: 48 trainings and 63 rollout jobs of config/studies.yaml, 38 paths, 2 A*
searches, 5 figures and 5 tables of config/readings.yaml, 9 DP solves and claim-6 simulations
of config/noise-optimum.yaml. ``benchmarks/job_rates.py`` prints them again from any finished
run's benchmark files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# Python, numpy, numba, pandas and pyarrow imports and the first compiled call of a job
PROCESS_START_CPU_S = 2.0
# A2C training: 59 CPU s mean (25-107) for 30,000 episodes (two pilots of 5,000 and the
# continuation to 20,000); the noisy and the noise-free runs cost alike per episode
TRAIN_CPU_S_PER_EPISODE = 2.0e-3
# one trajectory of one radius: 1.2e-4 CPU s mean over 50-radius jobs (0.4-2.0e-4; noisy
# trajectories are a little longer)
ROLLOUT_CPU_S_PER_TRAJECTORY = 1.2e-4
PATHS_CPU_S = 3.0  # the noise-free greedy paths of one run (mean 2.6, max 10.6)
ASTAR_CPU_S = 10.0  # one A* search at the default resolution (9.4 mean, 14 max)
# the stochastic DP at the default resolution: about 300 CPU s at a finite Pe (250-320 s), 10 s
# without noise (no psi chain); it scales with the psi nodes, the lateral points and the (x, y)
# nodes (1 / spacing^2)
NOISE_OPTIMUM_CPU_S = 300.0
NOISE_OPTIMUM_NOISE_FREE_CPU_S = 10.0
DEFAULT_DP_SIZE = 11 * 3 / 0.5**2  # psi_nodes x lateral_points / spacing^2 of the default
# a DP controller's trajectory (QMDP's look-ahead at every decision): 26 CPU s per 1,000
# trajectories and radius (1,314 CPU s for 50 radii of 1,000 at Pe = 100)
DP_CONTROLLER_CPU_S_PER_TRAJECTORY = 2.6e-2
NOISE_OPTIMUM_CONTROLLERS = 4  # controllers simulated beside each optimum (noise_optimum.md)
# a study's tables from its rollout files: 9.4 CPU s mean for the readings' studies
AGGREGATE_CPU_S = 5.0
AGGREGATE_CPU_S_PER_FILE = 2.0e-3
TABLE_CPU_S = 3.0  # optimality, claims, the DP tables, the results document (1.9 mean)
FIGURE_CPU_S = 10.0  # one figure (5.9 mean, 10.3 max)
SENSITIVITY_CPU_S_PER_FILE = 1.0e-2  # the claims recomputed under each bin rule, per file

# Peak memory (max RSS) measured, in MB; requested: twice the peak, rounded up to 100 MB
TRAIN_PEAK_MB = 380
SB3_PEAK_MB = 800
ROLLOUT_PEAK_MB = 330
SMALL_JOB_PEAK_MB = 410  # paths, A*, tables
NOISE_OPTIMUM_PEAK_MB = 450
AGGREGATE_PEAK_MB = 300
AGGREGATE_MB_PER_FILE = 0.5  # the readings' aggregate: 811 MB

# requested runtime = START_MINUTES + attempt x SAFETY x estimate
SAFETY = 3.0
START_MINUTES = 2
# the kinds of job a runtime or memory override (config `cluster`) can name
JOB_KINDS = ("train", "train_learner", "rollout", "paths", "astar", "noise_optimum",
             "noise_optimum_rollouts", "noise_optimum_claim6_rollouts", "aggregate", "table",
             "metric_sensitivity", "figure")


@dataclass(frozen=True)
class JobCost:
    """One job's estimate: CPU seconds of its work and the memory it asks for."""

    cpu_s: float
    mem_mb: int

    def runtime_minutes(self, attempt: int = 1, safety: float = SAFETY) -> int:
        """The wall-clock limit to ask for: the estimate x safety x attempt, plus the start."""
        return int(math.ceil(START_MINUTES + attempt * safety * self.cpu_s / 60.0))


def _mem(peak_mb: float) -> int:
    return int(100 * math.ceil(2 * peak_mb / 100))


def train(episodes: int, restarts: int = 1, pilot_until: int = 0,
          wall_budget_s: float | None = None) -> JobCost:
    """A training of ours: its episodes and those of its other pilots; a wall-clock budget
    bounds it (the budget itself, not the episodes, is then the estimate's floor)."""
    work = episodes + max(restarts - 1, 0) * pilot_until
    cpu_s = PROCESS_START_CPU_S + TRAIN_CPU_S_PER_EPISODE * work
    if wall_budget_s is not None:
        cpu_s = max(cpu_s, wall_budget_s)
    return JobCost(cpu_s, _mem(TRAIN_PEAK_MB))


def train_learner(episodes: int, restarts: int = 1, pilot_until: int = 0,
                  wall_budget_s: float | None = None) -> JobCost:
    """Another learner (stable-baselines3) on the same budget as ours: twice our rate (its
    per-step network call is torch's), at least its wall-clock budget."""
    ours = train(episodes, restarts, pilot_until)
    cpu_s = 2 * ours.cpu_s
    if wall_budget_s is not None:
        cpu_s = max(cpu_s, wall_budget_s)
    return JobCost(cpu_s, _mem(SB3_PEAK_MB))


def rollout(n_radii: int, trajectories: int) -> JobCost:
    """A rollout job: ``trajectories`` per radius for ``n_radii`` radii in one process."""
    cpu_s = PROCESS_START_CPU_S + ROLLOUT_CPU_S_PER_TRAJECTORY * n_radii * trajectories
    return JobCost(cpu_s, _mem(ROLLOUT_PEAK_MB))


def paths() -> JobCost:
    return JobCost(PROCESS_START_CPU_S + PATHS_CPU_S, _mem(SMALL_JOB_PEAK_MB))


def astar() -> JobCost:
    return JobCost(PROCESS_START_CPU_S + ASTAR_CPU_S, _mem(SMALL_JOB_PEAK_MB))


def noise_optimum(noisy: bool, psi_nodes: int = 11, lateral_points: int = 3,
                  spacing: float = 0.5) -> JobCost:
    """One DP solve: at a finite Pe in proportion to its grid (psi nodes x lateral points x
    (x, y) nodes) against the default's."""
    if not noisy:
        return JobCost(PROCESS_START_CPU_S + NOISE_OPTIMUM_NOISE_FREE_CPU_S / spacing**2 * 0.25,
                       _mem(NOISE_OPTIMUM_PEAK_MB))
    size = psi_nodes * lateral_points / spacing**2
    cpu_s = PROCESS_START_CPU_S + NOISE_OPTIMUM_CPU_S * size / DEFAULT_DP_SIZE
    return JobCost(cpu_s, _mem(NOISE_OPTIMUM_PEAK_MB * max(1.0, size / DEFAULT_DP_SIZE)))


def dp_controllers(n_radii: int, trajectories: int, controllers: int = 1) -> JobCost:
    """DP controllers simulated: ``trajectories`` per radius and controller."""
    work = n_radii * trajectories * controllers
    return JobCost(PROCESS_START_CPU_S + DP_CONTROLLER_CPU_S_PER_TRAJECTORY * work,
                   _mem(NOISE_OPTIMUM_PEAK_MB))


def aggregate(n_files: int) -> JobCost:
    """A study's tables from its ``n_files`` rollout files (all read into memory)."""
    cpu_s = PROCESS_START_CPU_S + AGGREGATE_CPU_S + AGGREGATE_CPU_S_PER_FILE * n_files
    return JobCost(cpu_s, _mem(AGGREGATE_PEAK_MB + AGGREGATE_MB_PER_FILE * n_files))


def table() -> JobCost:
    return JobCost(PROCESS_START_CPU_S + TABLE_CPU_S, _mem(SMALL_JOB_PEAK_MB))


def metric_sensitivity(n_files: int) -> JobCost:
    cpu_s = PROCESS_START_CPU_S + TABLE_CPU_S + SENSITIVITY_CPU_S_PER_FILE * n_files
    return JobCost(cpu_s, _mem(AGGREGATE_PEAK_MB + AGGREGATE_MB_PER_FILE * n_files))


def figure(mem_mb: int) -> JobCost:
    """One figure; its memory is the figure registry's (workflow/figures.yaml)."""
    return JobCost(PROCESS_START_CPU_S + FIGURE_CPU_S, int(mem_mb))
