"""Snakemake script of rule train: one A2C run (sabp.training.train)."""
from pathlib import Path

from sabp.params import PhysicsParams, TrainingParams, parse_pe
from sabp.training import train
from sabp.workflow_grid import omega_rad, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0], "a")

wc = snakemake.wildcards
physics = PhysicsParams.from_dict(snakemake.params.physics)
training = TrainingParams.from_dict(snakemake.params.training)
train(physics, training, omega_rad(wc.omega), parse_pe(wc.pe_train), int(wc.seed),
      Path(snakemake.output.pt).parent,
      provenance={"stage": "train", "code_version": snakemake.params.code_version,
                  "keys": dict(wc.items())},
      progress_every=max(1, training.episodes // 20))
