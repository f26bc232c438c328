"""Snakemake script of rule train_sb3: one stable-baselines3 run (sabp.sb3.train_sb3)."""
from pathlib import Path

from sabp.params import PhysicsParams, SB3Params, TrainingParams
from sabp.sb3 import decision_steps_of, train_sb3
from sabp.workflow_grid import run_from_wildcards, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0], "a")

run = run_from_wildcards(snakemake.wildcards)
physics = PhysicsParams.from_dict(snakemake.params.physics)
training = TrainingParams.from_dict(snakemake.params.training)
sb3 = SB3Params.from_dict(snakemake.params.sb3)
# equal environment steps: ours' count where no budget of its own is set
budget = sb3.total_timesteps or decision_steps_of(snakemake.input.ours_log[0])
print(f"{run.algorithm}: {budget} decision steps")
train_sb3(run.algorithm, physics, training, sb3, run.omega_rad, run.pe_train, run.seed,
          Path(snakemake.output.pt).parent, budget,
          provenance={"stage": "train", "code_version": snakemake.params.code_version,
                      "keys": dict(snakemake.wildcards.items())},
          axes=dict(run.axes))
