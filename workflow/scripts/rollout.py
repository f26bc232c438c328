"""Snakemake script of rule rollout: n trajectories of one radius (sabp.rollout.simulate)."""

from sabp.io import write_parquet
from sabp.params import PhysicsParams, parse_pe
from sabp.policy import NumpyPolicy
from sabp.rollout import simulate
from sabp.seeding import rng_for
from sabp.workflow_grid import noise_scaling_of_dir, omega_rad, run_from_wildcards, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

wc = snakemake.wildcards
settings = snakemake.params.rollout
physics = PhysicsParams.from_dict(snakemake.params.physics)
# the learner is not a key of the seed: every learner's run sees the same random numbers
keys = {"omega": float(wc.omega), "pe_train": parse_pe(wc.pe_train),
        "seed": run_from_wildcards(wc).seed, "pe_sim": parse_pe(wc.pe_sim), "a_p": float(wc.a_p),
        "noise_scaling": noise_scaling_of_dir(wc.rollouts)}
rng = rng_for("rollout", settings["root_seed"], **keys)
policy = NumpyPolicy.load(snakemake.input.npz)
df, _ = simulate(policy, physics, omega_rad(wc.omega), keys["a_p"], keys["pe_sim"],
                 settings["trajectories"], rng)
write_parquet(df, snakemake.output[0], {
    "stage": "rollout", "keys": keys, "rollout": settings, "physics": physics.to_dict(),
    "code_version": snakemake.params.code_version, "policy": snakemake.input.npz})
print(f"{len(df)} trajectories, {df['reached_wall'].mean():.3f} reached the wall")
