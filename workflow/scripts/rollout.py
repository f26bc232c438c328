"""Snakemake script of the rollout rules: every radius of one (run, pe_sim), one file each
(sabp.rollout.write_rollouts; the keys of a file come from its path)."""

from sabp.io import script_log
from sabp.params import PhysicsParams
from sabp.rollout import reuse_enabled, write_rollouts
from sabp.workflow_grid import rollout_from_path

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

# the learner is not a key of the seed (nor of the file's keys): every learner's run sees
# the same random numbers; the path keeps its algorithm= folder
targets = [(p, rollout_from_path(p).keys) for p in snakemake.output]
done = write_rollouts(snakemake.input.npz, targets,
                      PhysicsParams.from_dict(snakemake.params.physics),
                      snakemake.params.rollout, snakemake.params.code_version,
                      reuse=reuse_enabled())
kept = sum(v == "kept" for v in done.values())
print(f"{len(done) - kept} radii simulated, {kept} kept (up to date)")
