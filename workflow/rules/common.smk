# Grid expansion and path helpers shared by all rules (pure logic in sabp/workflow_grid.py).
import dataclasses
import math
import os
import re

import sabp.workflow_grid as wg
from sabp import versions
from sabp.figures import load_registry
from sabp.learners import LEARNERS, get_learner, split_training
from sabp.params import PhysicsParams, TrainingParams, format_key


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


def rollout_runtime(n_radii):
    # minutes, for a rollout job of n_radii radii: about 1 CPU s per 10,000 trajectories
    # measured, 6x margin, plus process start
    def runtime(wc):
        trajectories = GROUP_TRAJECTORIES[wg.group_from_dir(wc.group)]
        return int(math.ceil(5 + n_radii * trajectories * 1e-5))

    return runtime


def rollout_group(wc):
    # `--groups rollout=<name>` (the SLURM profile's `groups:`) groups every rollout rule: a
    # group given for a rule name applies to that rule only, and these rules are named per
    # radius set. Read when a job is made (the group settings are not set while parsing).
    return workflow.group_settings.overwrite_groups.get("rollout")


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


# the training rate the runtimes are sized from: 13,000 episodes (8,000 and a second pilot of
# 5,000) of the default learner at w = pi in 68 s on the shared 2-core AMD EPYC (commit
# c7557c7), early episodes being the long ones: about 190 episodes a second
TRAIN_EPISODES_PER_S = 190
TRAIN_SAFETY = 3


def train_runtime(wildcards, attempt):
    # minutes: the run's own episodes and those of its other pilots (its study's axes
    # applied) at the measured rate, times the safety factor and the attempt, plus start;
    # a run with a wall-clock budget at least that budget
    training = TrainingParams.from_dict(run_training(wildcards))
    episodes = training.episodes + (training.restarts - 1) * training.pilot_until
    seconds = TRAIN_SAFETY * episodes / TRAIN_EPISODES_PER_S
    if training.wall_budget_s is not None:
        seconds = max(seconds, 1.5 * training.wall_budget_s)
    return int(math.ceil(5 + attempt * seconds / 60))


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
    ours = dataclasses.replace(wg.run_from_wildcards(wc), algorithm=wg.DEFAULT_ALGORITHM)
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


def figure_inputs(figure):
    # the files of each input of a registry entry (sabp.figures.INPUT_KINDS)
    def files(kind, *args):
        if kind == "paths":
            return study_paths_files(args[0])
        if kind == "astar":
            return study_astar_files(args[0])
        if kind == "tables":
            return [t for study in args[1:] for t in study_tables(study, args[0])]
        if kind == "rollouts":  # the one selection there is: Fig. 4's histogram radii
            return study_rollout_files(args[0], a_p=hist_radii())
        if kind == "train_logs":
            return [wg.train_file(r, "train_log.parquet") for r in RUNS]
        if kind == "study_train_logs":
            return [wg.train_file(r, "train_log.parquet") for r in study_runs(args[0])]
        if kind == "optimality":
            return "results/tables/optimality.csv"
        if kind == "noise_optimum":
            return "results/tables/noise_optimum.csv"
        if kind == "noise_optimum_paths":
            return [f"{wg.noise_optimum_dir(k)}/paths.parquet" for k in NOISE_OPTIMA]
        if kind == "claim6_dp":
            return "results/tables/claim6_dp.csv"
        raise ValueError(f"figure {figure.name}: unknown input kind {kind!r}")

    return {name: files(*spec) for name, spec in figure.inputs.items()}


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
