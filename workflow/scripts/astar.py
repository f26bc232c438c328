"""Snakemake script of rule astar: the shortest-time path at one omega (sabp.astar)."""

from sabp.astar import AStarResolution, run_astar
from sabp.io import script_log
from sabp.params import PhysicsParams
from sabp.workflow_grid import astar_from_wildcards

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

settings = snakemake.params.astar
key = astar_from_wildcards(snakemake.wildcards)
physics = PhysicsParams.from_dict(snakemake.params.physics)
result = run_astar(physics, key.omega_rad,
                   AStarResolution.from_dict(settings.get("resolution")), snakemake.output[0],
                   a_p=float(settings["a_p"]), goal=settings.get("goal", "target"),
                   provenance={"stage": "astar", "astar": settings,
                               "code_version": snakemake.params.code_version},
                   n_threads=snakemake.threads)
print(f"T_astar = {result.time} ({result.wall_seconds:.1f} s, {result.sweeps} sweeps)")
