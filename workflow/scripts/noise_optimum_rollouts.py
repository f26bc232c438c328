"""Snakemake script of rule noise_optimum_rollouts: the DP controllers and the noise-free A*
path, each simulated by the simulation stage (sabp.rollout.simulate) under the noise."""

import math

import pandas as pd

from sabp.io import read_parquet, write_parquet
from sabp.noise_optimum import CONTROLLERS, DPPolicy, HeadingSequencePolicy, NoiseOptimum
from sabp.rollout import simulate
from sabp.seeding import rng_for
from sabp.workflow_grid import noise_optimum_from_wildcards, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

key = noise_optimum_from_wildcards(snakemake.wildcards)
settings = snakemake.params.rollout
sol = NoiseOptimum.load(snakemake.input.solution)
astar = read_parquet(snakemake.input.astar)
policies = {c: DPPolicy(sol, c) for c in CONTROLLERS}
policies["astar_replay"] = HeadingSequencePolicy(astar["heading"].to_numpy()[:-1], sol.physics)
if math.isinf(key.pe):
    policies.pop("qmdp")  # without noise it is observe_psi
parts = []
for name, policy in policies.items():
    rng = rng_for("noise_optimum", settings["root_seed"], controller=name, **key.keys)
    table, _ = simulate(policy, sol.physics, sol.omega, sol.a_p, key.pe,
                        int(settings["trajectories"]), rng)
    table.insert(0, "controller", name)
    parts.append(table)
    print(f"{name}: reached target {table['reached_target'].mean():.4f}, <T_w> "
          f"{table['T_w'].mean():.4f}, std Y_w {table['Y_w'].std():.4f}")
out = pd.concat(parts, ignore_index=True)
out["controller"] = out["controller"].astype("string")
write_parquet(out, snakemake.output[0], {"stage": "noise_optimum_rollouts", "keys": key.keys,
                                         "rollout": dict(settings),
                                         "predictions": sol.predictions,
                                         "code_version": snakemake.params.code_version})
