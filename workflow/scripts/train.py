"""Snakemake script of rules train and train_learner: one run of the run's learner
(training.algorithm, its path's algorithm key), dispatched through sabp.learners."""
from pathlib import Path

from sabp.io import script_log
from sabp.learners import get_learner
from sabp.params import PhysicsParams, TrainingParams
from sabp.workflow_grid import run_from_wildcards

snakemake = globals()["snakemake"]
script_log(snakemake.log[0], "a")

run = run_from_wildcards(snakemake.wildcards)
learner = get_learner(run.algorithm)
physics = PhysicsParams.from_dict(snakemake.params.physics)
training = TrainingParams.from_dict(snakemake.params.training)
# rule train (ours) has no settings param: its settings are `training`'s
settings = learner.parse_settings({learner.section: snakemake.params.get("settings")})
# equal environment steps: ours' count where no budget of its own is set
ours_log = snakemake.input.get("ours_log")  # rule train_learner's, where it takes ours' steps
budget = learner.budget(settings, ours_log[0] if ours_log else None)
if budget is not None:
    print(f"{learner.name}: {budget} decision steps")
learner.train(physics, training, settings, run.omega_rad, run.pe_train, run.seed,
              Path(snakemake.output.pt).parent, budget,
              provenance={"stage": "train", "code_version": snakemake.params.code_version,
                          "keys": dict(snakemake.wildcards.items())},
              axes=dict(run.axes), progress_every=max(1, training.episodes // 20))
