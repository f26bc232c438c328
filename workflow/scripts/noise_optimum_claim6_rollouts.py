"""Snakemake script of rule noise_optimum_claim6_rollouts: one DP controller (solved at the
training radius) simulated by the simulation stage (sabp.rollout.simulate) at Pe_sim over
every radius of the claim-6 comparison, one Parquet file per radius."""

import time

from sabp.io import script_log, write_parquet
from sabp.noise_optimum import DPPolicy, NoiseOptimum
from sabp.rollout import simulate
from sabp.seeding import rng_for
from sabp.workflow_grid import claim6_from_wildcards, keys_from_path

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

key = claim6_from_wildcards(snakemake.wildcards)
settings = snakemake.params.rollout
sol = NoiseOptimum.load(snakemake.input.solution)
# qmdp at Pe_design = inf is the noise-free DP's policy: it does not read psi (observe_psi
# would compensate a psi that its DP never modelled)
policy = DPPolicy(sol, key.controller)
for path in snakemake.output:
    a_p = float(keys_from_path(path)["a_p"])
    keys = {**key.keys, "a_p": a_p}
    start = time.perf_counter()
    rng = rng_for("noise_optimum_claim6", settings["root_seed"], **keys)
    table, _ = simulate(policy, sol.physics, sol.omega, a_p, key.pe_sim,
                        int(settings["trajectories"]), rng)
    write_parquet(table, path, {"stage": "noise_optimum_claim6_rollouts", "keys": keys,
                                "rollout": dict(settings), "predictions": sol.predictions,
                                "code_version": snakemake.params.code_version})
    print(f"a_p = {a_p:g}: wall {table['reached_wall'].mean():.3f}, target "
          f"{table['reached_target'].mean():.3f}, <T_w> {table['T_w'].mean():.4f} "
          f"({time.perf_counter() - start:.1f} s)")
