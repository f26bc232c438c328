# Grid expansion and path helpers shared by all rules (pure logic in sabp/workflow_grid/).
import dataclasses
import math
import os
import re
from pathlib import PurePosixPath

from snakemake.exceptions import WorkflowError

import sabp.workflow_grid as wg
from sabp import cost, versions
from sabp.figures import INPUT_KINDS, load_registry
from sabp.learners import LEARNERS, get_learner, split_training
from sabp.params import DEFAULT_ALGORITHM, PhysicsParams, TrainingParams, format_key


# The key folders that follow the seed in a run's path (sabp.workflow_grid.RunKey.path): the
# parameter axes of its study, then a learner other than ours. The `seed` wildcard carries
# them, so that one pattern serves every run.
KEY_FOLDER = wg.KEY_FOLDER
AXIS_FOLDER = wg.AXIS_FOLDER
# the learners of the train_learner rule: the registry's but ours (the train rule's)
OTHER_LEARNERS = "|".join(re.escape(n) for n, lr in LEARNERS.items() if not lr.is_default)
# --- the expanded grid, computed once ---------------------------------------------------------
# the paper's studies in their order, then the config's own
STUDY_NAMES = [s for s in wg.STUDIES if s in config["studies"]] + sorted(
    s for s in config["studies"] if s not in wg.STUDIES
)


wildcard_constraints:
    omega=r"[0-9][0-9.e+-]*",
    pe_train=r"inf|[0-9][0-9.e+-]*",
    pe_sim=r"inf|[0-9][0-9.e+-]*",
    seed=rf"[0-9]+({KEY_FOLDER})*",
    a_p=r"[0-9][0-9.e+-]*",
    rollouts=r"rollouts(_stokes)?",
    study="|".join(STUDY_NAMES),
    # an A* search: omega and the physics axes of its runs (sabp.workflow_grid.AStarKey)
    astar=rf"omega=[0-9][0-9.e+-]*({AXIS_FOLDER})*",


ROLLOUTS = wg.rollout_keys(config)
ROLLOUTS_OF_STUDY = {s: wg.rollout_keys(config, s) for s in STUDY_NAMES}
GROUP_RADII = wg.radii_by_group(ROLLOUTS)  # the radii each group simulates
GROUPS = sorted(GROUP_RADII)
# trajectories per radius of each group: rollout.trajectories, or a study's or cell's own
GROUP_TRAJECTORIES = wg.group_trajectories(config)
RUNS = sorted({g.run for g in GROUPS})
NOISE_FREE_RUNS = [r for r in RUNS if math.isinf(r.pe_train)]  # optimality.csv covers these

# --- settings, each rule gets only its own ---------------------------------------------------
# Training physics never carries a study's noise_scaling (it only changes rollouts). Keys in
# canonical (sorted) order: params compare by value, not by how the config was written.
PHYSICS = wg.canonical(config.get("physics") or {})
# training.algorithm and the learners' sections (training.sb3) are split off: our A2C's jobs
# get the settings they had, each other learner's jobs its section (LEARNER_SETTINGS[section])
_, _training, _sections = split_training(config.get("training"))
TRAINING = wg.canonical(_training)
LEARNER_SETTINGS = {name: wg.canonical(d) for name, d in _sections.items()}
ROLLOUT = wg.canonical(config["rollout"])
METRICS = wg.canonical(config["metrics"])
CLAIMS = wg.canonical(config.get("claims") or {})  # the claims' settings (sabp.claims)
ASTAR = wg.canonical(config["astar"])
PLOTS = wg.canonical(config["plots"]["settings"])
# Fail here, before any job, when the package rejects a setting the schema let through.
PhysicsParams.from_dict(PHYSICS)
TRAIN_A_P = TrainingParams.from_dict(TRAINING).a_p
for _learner in LEARNERS.values():
    _learner.parse_settings(LEARNER_SETTINGS)


def rollout_policy(radii):
    # the input of the rollout rules, per set of radii; the group's policy where the group
    # simulates that set, else a file that nothing makes (so the job is dropped, rollout.smk)
    def policy(wc):
        group = wg.group_from_dir(wc.group)
        if GROUP_RADII.get(group) != radii:
            return f"results/{wc.group}: simulated by the rollout rule of its own radii"
        return wg.train_file(group.run, "policy.npz")

    return policy


def run_physics(wc):
    # the run's physics: the config's, with its study's physics axes
    return wg.run_from_wildcards(wc).physics(PHYSICS)


def run_training(wc):
    return wg.run_from_wildcards(wc).training(TRAINING)


def astar_physics(wc):
    return wg.astar_from_wildcards(wc).physics(PHYSICS)


def noise_optimum_physics(wc):
    # the noise-aware optimum's physics: its A* search's, with its noise reading
    return wg.noise_optimum_from_wildcards(wc).physics(PHYSICS)


def noise_optimum_astar(wc):
    return wg.astar_file(wg.noise_optimum_from_wildcards(wc).astar)


def rollout_physics(wc):
    return wg.group_from_dir(wc.group).physics(PHYSICS)


def rollout_settings(wc):
    group = wg.group_from_dir(wc.group)
    return {"trajectories": GROUP_TRAJECTORIES[group], "root_seed": ROLLOUT["root_seed"]}


def run_of(wc):
    return wg.run_from_wildcards(wc)


def study_rollout_files(study, a_p=None, pe_sim=None):
    keys = ROLLOUTS_OF_STUDY.get(study, [])
    if a_p is not None:
        keys = [k for k in keys if k.a_p in a_p]
    if pe_sim is not None:
        keys = [k for k in keys if k.group.pe_sim in pe_sim]
    return wg.unique(wg.rollout_file(k) for k in keys)


def study_runs(study):
    return sorted({k.group.run for k in ROLLOUTS_OF_STUDY.get(study, [])})


def study_paths_files(study):
    return [wg.paths_file(r) for r in study_runs(study)]


def study_astar_files(study):
    return wg.unique(wg.astar_file(r.astar) for r in study_runs(study))


def study_tables(study, *kinds):
    if study not in ROLLOUTS_OF_STUDY:
        return []
    return [wg.study_file(study, kind) for kind in kinds]


# --- resources from the work each job does (sabp.cost: the measured rates) -------------------
# runtime: the estimate x cluster.safety x attempt plus the start (a retried job asks for
# more); mem_mb: twice the measured peak; cpu_s: the estimate itself (read by `sabp plan` from
# a dry run; no scheduler uses it). cluster.runtime_minutes / cluster.mem_mb override a kind.
CLUSTER = config.get("cluster") or {}


def job_resources(kind, estimate):
    """The resources of a rule whose job costs estimate(wildcards, input) (a sabp.cost.JobCost)."""
    safety = CLUSTER.get("safety", cost.SAFETY)
    runtime_override = (CLUSTER.get("runtime_minutes") or {}).get(kind)
    mem_override = (CLUSTER.get("mem_mb") or {}).get(kind)

    def runtime(wildcards, input, attempt):
        if runtime_override is not None:
            return int(math.ceil(attempt * runtime_override))
        return estimate(wildcards, input).runtime_minutes(attempt, safety)

    def mem_mb(wildcards, input):
        if mem_override is not None:
            return int(math.ceil(mem_override))
        return estimate(wildcards, input).mem_mb

    def cpu_s(wildcards, input):
        return int(math.ceil(estimate(wildcards, input).cpu_s))

    return {"runtime": runtime, "mem_mb": mem_mb, "cpu_s": cpu_s}


def training_cost(training, algorithm=None):
    # a run's training: its own episodes and its other pilots' (its study's axes applied)
    of = cost.train if algorithm in (None, DEFAULT_ALGORITHM) else cost.train_learner
    return of(training.episodes, training.restarts, training.pilot_until,
              training.wall_budget_s)


def train_cost(wildcards, input):
    run = wg.run_from_wildcards(wildcards)
    return training_cost(TrainingParams.from_dict(run_training(wildcards)), run.algorithm)


def rollout_cost(n_radii):
    def estimate(wildcards, input):
        return cost.rollout(n_radii, GROUP_TRAJECTORIES[wg.group_from_dir(wildcards.group)])

    return estimate


def noise_optimum_cost(wildcards, input):
    # one DP solve, at the resolution of the config's noise_optimum section
    key = wg.noise_optimum_from_wildcards(wildcards)
    settings = {k: NOISE_OPTIMUM_SETTINGS[k] for k in ("psi_nodes", "lateral_points", "spacing")
                if k in NOISE_OPTIMUM_SETTINGS}
    return cost.noise_optimum(not math.isinf(key.pe), **settings)


def fixed_cost(job_cost):
    return lambda wildcards, input: job_cost


def files_cost(of, name):
    # a job whose cost grows with the number of files of its input `name`
    return lambda wildcards, input: of(len(input[name]))


# --- bundling on a cluster: one SLURM job per training run ---------------------------------
# The SLURM profile's `groups: {run: run}` (not a rule name, so Snakemake leaves it to this
# file) puts a run's training, paths and rollouts into one group job: one submission per run,
# and a failed training holds up only its own run's jobs. A run whose jobs together would ask
# for more than cluster.group_limit_minutes goes out job by job. docs/cluster.md, "Bundling".
GROUP_LIMIT_MINUTES = CLUSTER.get("group_limit_minutes", 120)


def _run_minutes():
    # per run: the minutes its group job would ask for (first attempt), and its largest job's
    by_run = {}
    safety = CLUSTER.get("safety", cost.SAFETY)

    def add(run, job_cost, kind):
        override = (CLUSTER.get("runtime_minutes") or {}).get(kind)
        minutes = (int(math.ceil(override)) if override is not None
                   else job_cost.runtime_minutes(1, safety))
        total, largest = by_run.get(run, (0, 0))
        by_run[run] = (total + minutes, max(largest, minutes))

    for run in RUNS:
        training = TrainingParams.from_dict(run.training(TRAINING))
        kind = "train" if run.algorithm == DEFAULT_ALGORITHM else "train_learner"
        add(run, training_cost(training, run.algorithm), kind)
        add(run, cost.paths(), "paths")
    for group, radii in GROUP_RADII.items():
        add(group.run, cost.rollout(len(radii), GROUP_TRAJECTORIES[group]), "rollout")
    largest = max(by_run.items(), key=lambda item: item[1][1], default=None)
    if largest is not None and largest[1][1] > GROUP_LIMIT_MINUTES:
        raise WorkflowError(
            f"Error in config: cluster.group_limit_minutes = {GROUP_LIMIT_MINUTES} is below "
            f"one job's need: run {largest[0].path} has a job asking {largest[1][1]} min; "
            f"raise the limit or set that kind's cluster.runtime_minutes"
        )
    return by_run


_RUN_MINUTES = {}  # filled at the first grouped job


def run_group(run):
    # the group of a run's jobs on a cluster (None: submitted one by one). Read when a job is
    # made: the group settings are not set yet while the Snakefile is parsed.
    name = workflow.group_settings.overwrite_groups.get("run")
    if name is None:
        return None
    if not _RUN_MINUTES:
        _RUN_MINUTES.update(_run_minutes())
    if _RUN_MINUTES.get(run, (0, 0))[0] > GROUP_LIMIT_MINUTES:
        return None
    return "-".join((name, *PurePosixPath(run.path).parts))


def run_group_of(wc):
    return run_group(wg.run_from_wildcards(wc))


def rollout_group(wc):
    return run_group(wg.group_from_dir(wc.group).run)


def learner_settings(wc):
    # the run's learner's section of `training` (training.sb3), {} for one without
    return LEARNER_SETTINGS.get(get_learner(wc.algorithm).section, {})


def learner_code_version(wc):
    # TRAIN_CODE_VERSION (train.smk) and the learner's own (sabp.learners.Learner.code_version)
    return (TRAIN_CODE_VERSION, get_learner(wc.algorithm).code_version)


def learner_budget_input(wc):
    # a run without a budget of its own takes our A2C's decision steps (same keys)
    learner = get_learner(wc.algorithm)
    if not learner.needs_ours_run(learner.parse_settings(LEARNER_SETTINGS)):
        return []
    ours = dataclasses.replace(wg.run_from_wildcards(wc), algorithm=DEFAULT_ALGORITHM)
    return [wg.train_file(ours, "train_log.parquet")]


def figure_outputs(figure):
    # the PNG and PDF in the report (with the entry's caption), and the entry's tables
    caption = {"caption": f"../report/{figure.caption}"} if figure.caption else {}
    out = {
        "png": report(f"results/figures/{figure.name}.png", category="Figures",
                      subcategory=figure.title, **caption),
        "pdf": report(f"results/figures/{figure.name}.pdf", category="Figures (PDF)",
                      subcategory=figure.title),
    }
    table_caption = ({"caption": f"../report/{figure.table_caption}"}
                     if figure.table_caption else {})
    for name, file in figure.tables.items():
        out[name] = report(f"results/tables/{file}", category="Tables", **table_caption)
    return out


# The files of each input kind of the figure registry (sabp.figures.INPUT_KINDS declares the
# kinds and their arguments; every kind is resolved here, checked when the workflow is read).
FIGURE_INPUT_FILES = {
    "paths": lambda study: study_paths_files(study),
    "astar": lambda study: study_astar_files(study),
    "tables": lambda table, *studies: [t for s in studies for t in study_tables(s, table)],
    # the one selection there is, hist_radii: Fig. 4's histogram radii
    "rollouts": lambda study, selection: study_rollout_files(study, a_p=hist_radii()),
    "train_logs": lambda: [wg.train_file(r, "train_log.parquet") for r in RUNS],
    "study_train_logs": lambda study: [
        wg.train_file(r, "train_log.parquet") for r in study_runs(study)
    ],
    "optimality": lambda: "results/tables/optimality.csv",
    "noise_optimum": lambda: "results/tables/noise_optimum.csv",
    "noise_optimum_paths": lambda: [
        f"{wg.noise_optimum_dir(k)}/paths.parquet" for k in NOISE_OPTIMA
    ],
    "claim6_dp": lambda: "results/tables/claim6_dp.csv",
}
if set(FIGURE_INPUT_FILES) != set(INPUT_KINDS):
    raise WorkflowError(
        "the figure input kinds resolved in common.smk "
        f"{sorted(FIGURE_INPUT_FILES)} are not sabp.figures.INPUT_KINDS {sorted(INPUT_KINDS)}"
    )


def figure_inputs(figure):
    return {name: FIGURE_INPUT_FILES[kind](*args) for name, (kind, *args) in figure.inputs.items()}


def figure_params(figure):
    # the params an entry asks for, each as the rules had them
    known = {
        "physics": lambda: PHYSICS,
        "training": lambda: TRAINING,
        "metrics": lambda: {k: METRICS[k] for k in ("bins", "t_min", "t_max")},
        "claims": lambda: CLAIMS,
    }
    return {name: known[name]() for name in figure.params}


def results_tables():
    # the tables of results/tables that the config makes (read after every rule file)
    return (
        (["results/tables/claims.csv"] if CLAIM_STUDIES else [])
        + (["results/tables/optimality.csv"] if NOISE_FREE_RUNS else [])
        + [f"results/tables/{file}" for f in DRAWN for file in f.tables.values()]
        + (["results/tables/noise_optimum.csv"] if NOISE_OPTIMA else [])
        + (["results/tables/claim6_dp.csv"] if CLAIM6 else [])
        + (["results/tables/metric_sensitivity.csv"] if SENSITIVITY else [])
    )


def study_benchmarks():
    # per study, the benchmark files of its jobs (training, rollouts, paths, its tables)
    out = {}
    for study in STUDY_NAMES:
        runs = study_runs(study)
        groups = sorted({k.group for k in ROLLOUTS_OF_STUDY[study]})
        out[study] = (
            [f"logs/benchmarks/train/{r.path}.tsv" for r in runs]
            + [f"logs/benchmarks/paths/{r.path}.tsv" for r in runs]
            + [f"logs/benchmarks/{wg.group_dir(g)}.tsv" for g in groups]
            + [f"logs/benchmarks/studies/{study}/aggregate.tsv"]
        )
    if NOISE_OPTIMA:
        out["noise_optimum"] = [f"logs/benchmarks/noise_optimum/{k.path}.tsv"
                                for k in NOISE_OPTIMA]
    return out


def hist_radii():
    return [float(a) for a in PLOTS["hist_radii"]]


CONDA_ENV = "../envs/sabp.yaml"
# the stages' code versions (one home: sabp/versions.py)
TRAIN_CODE_VERSION = versions.TRAIN
ROLLOUT_CODE_VERSION = versions.ROLLOUT
PATHS_CODE_VERSION = versions.PATHS
ASTAR_CODE_VERSION = versions.ASTAR
NOISE_OPTIMUM_CODE_VERSION = versions.NOISE_OPTIMUM
METRICS_CODE_VERSION = versions.METRICS
CLAIMS_CODE_VERSION = versions.CLAIMS
PLOTS_CODE_VERSION = versions.PLOTS
