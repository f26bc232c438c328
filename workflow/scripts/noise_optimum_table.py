"""Snakemake script of rule noise_optimum_table: results/tables/noise_optimum.csv, the DP
controllers' rows and, beside them, the learners' (sabp.noise_optimum.rollout_summary)."""

from sabp.io import atomic_write_text, read_parquet, read_provenance, script_log
from sabp.noise_optimum import rollout_summary
from sabp.workflow_grid import noise_optimum_learners, rollout_file

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

optima = []
for path in snakemake.input.optima:
    meta = read_provenance(path)
    optima.append((meta["keys"], meta["predictions"], read_parquet(path)))
# the learners of each case, as the rule's inputs were made (sabp.workflow_grid)
learners = []
inputs = set(snakemake.input.learners)
for case, rollouts in noise_optimum_learners(snakemake.config).items():
    for key in rollouts:
        path = rollout_file(key)
        if path not in inputs:
            raise ValueError(f"{path}: a learner of {case.path} that is not an input of the rule")
        run = key.group.run
        # the run's axes that are not the case's (e.g. state_input)
        own = {n: v for n, v in run.axes
               if n != "noise_reading" and n not in dict(case.astar.axes)}
        learners.append((case.keys, {"algorithm": run.algorithm, "pe_train": run.pe_train,
                                     "seed": run.seed, **own}, read_parquet(path)))
table = rollout_summary(optima, learners)
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
