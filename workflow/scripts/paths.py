"""Snakemake script of rule paths: the greedy noise-free path of a trained run (kind "greedy",
traj 0) and n_paths sampled noise-free paths (kind "sample", traj 1..n_paths)."""
import math

import pandas as pd

from sabp.io import script_log, write_parquet
from sabp.params import PhysicsParams
from sabp.policy import NumpyPolicy
from sabp.rollout import simulate
from sabp.seeding import rng_for
from sabp.training import greedy_target_time
from sabp.workflow_grid import run_from_wildcards

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

run = run_from_wildcards(snakemake.wildcards)
settings = snakemake.params.paths
physics = PhysicsParams.from_dict(snakemake.params.physics)
keys = run.keys  # not the learner: the same numbers for each
policy = NumpyPolicy.load(snakemake.input.npz)
omega = run.omega_rad
a_p = float(settings["a_p"])

greedy_df, greedy_paths = simulate(policy, physics, omega, a_p, math.inf, 1,
                                   rng_for("paths", settings["root_seed"], **keys),
                                   greedy=True, n_paths=1)
parts = [greedy_paths.assign(kind="greedy")]
n = int(settings["n_paths"])
if n > 0:
    _, sample_paths = simulate(policy, physics, omega, a_p, math.inf, n,
                               rng_for("paths_sample", settings["root_seed"], **keys),
                               greedy=False, n_paths=n)
    parts.append(sample_paths.assign(traj=sample_paths["traj"] + 1, kind="sample"))
paths = pd.concat(parts, ignore_index=True)
row = greedy_df.iloc[0]
greedy = {"T_w": float(row["T_w"]), "Y_w": float(row["Y_w"]),
          "reached_wall": bool(row["reached_wall"]),
          "reached_target": bool(row["reached_target"]), "outcome": str(row["outcome"]),
          "T_end": float(row["T_end"]),
          # the training objective: time to the target disc (inf if the greedy path misses it)
          "T_target": greedy_target_time(policy, physics, omega, a_p)}
write_parquet(paths, snakemake.output[0], {
    "stage": "paths", "keys": keys, "paths": settings, "physics": physics.to_dict(),
    "greedy": greedy, "code_version": snakemake.params.code_version})
print("greedy:", greedy)
