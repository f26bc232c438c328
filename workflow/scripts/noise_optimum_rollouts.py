"""Snakemake script of rule noise_optimum_rollouts: the DP controllers and the noise-free A*
path, each simulated by the simulation stage (sabp.rollout.simulate) under the noise."""

import math
import time

import pandas as pd

from sabp.io import read_parquet, script_log, write_parquet
from sabp.noise_optimum import CONTROLLERS, DPPolicy, HeadingSequencePolicy, NoiseOptimum
from sabp.rollout import PATH_COLUMNS, simulate
from sabp.seeding import rng_for
from sabp.workflow_grid import noise_optimum_from_wildcards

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
parts, path_parts = [], []
for name, policy in policies.items():
    # the seed's keys leave n_paths out: the trajectories do not depend on how many are kept
    rng = rng_for("noise_optimum", settings["root_seed"], controller=name, **key.keys)
    start = time.perf_counter()
    table, paths = simulate(policy, sol.physics, sol.omega, sol.a_p, key.pe,
                            int(settings["trajectories"]), rng,
                            n_paths=int(settings.get("n_paths", 0)))
    for frame in (table, paths):
        if frame is not None:
            frame.insert(0, "controller", pd.Series(name, index=frame.index, dtype="string"))
    parts.append(table)
    if paths is not None:
        path_parts.append(paths)
    print(f"{name}: reached target {table['reached_target'].mean():.4f}, <T_w> "
          f"{table['T_w'].mean():.4f}, std Y_w {table['Y_w'].std():.4f} "
          f"({time.perf_counter() - start:.1f} s)")
meta = {"keys": key.keys, "rollout": dict(settings), "predictions": sol.predictions,
        "code_version": snakemake.params.code_version}
write_parquet(pd.concat(parts, ignore_index=True), snakemake.output.rollouts,
              {"stage": "noise_optimum_rollouts", **meta})
paths = (pd.concat(path_parts, ignore_index=True) if path_parts
         else pd.DataFrame(columns=["controller", *PATH_COLUMNS]))
write_parquet(paths, snakemake.output.paths, {"stage": "noise_optimum_paths", **meta})
