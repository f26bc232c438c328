"""Snakemake script of rule noise_optimum: the DP of the noisy training MDP (sabp.noise_optimum)."""

from sabp.io import script_log
from sabp.noise_optimum import NoiseOptimumSettings, solve
from sabp.params import PhysicsParams
from sabp.workflow_grid import noise_optimum_from_wildcards

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

key = noise_optimum_from_wildcards(snakemake.wildcards)
physics = PhysicsParams.from_dict(snakemake.params.physics)
settings = NoiseOptimumSettings.from_dict(snakemake.params.settings)
sol = solve(physics, key.astar.omega_rad, key.pe, float(snakemake.params.a_p), settings,
            log=print)
sol.save(snakemake.output[0], {"stage": "noise_optimum", "keys": key.keys,
                               "code_version": snakemake.params.code_version})
print(f"{key.path}: {sol.info['backups']:.3g} backups in {sol.info['seconds_dp']:.1f} s "
      f"({sol.info['backups_per_second']:.3g}/s), fit {sol.info['seconds_fit']:.1f} s")
print("predictions from S:", sol.predictions)
