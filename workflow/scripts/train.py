"""Snakemake script of rule train: one A2C run (sabp.training.train)."""
from pathlib import Path

from sabp.params import PhysicsParams, TrainingParams
from sabp.training import train
from sabp.workflow_grid import run_from_wildcards, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0], "a")

run = run_from_wildcards(snakemake.wildcards)
physics = PhysicsParams.from_dict(snakemake.params.physics)
training = TrainingParams.from_dict(snakemake.params.training)
train(physics, training, run.omega_rad, run.pe_train, run.seed,
      Path(snakemake.output.pt).parent,
      provenance={"stage": "train", "code_version": snakemake.params.code_version,
                  "keys": dict(snakemake.wildcards.items())},
      progress_every=max(1, training.episodes // 20), axes=dict(run.axes))
