"""Snakemake script of rule optimality: greedy noise-free DRL time against A* per run."""
import math

import pandas as pd

from sabp.io import atomic_write_text, read_provenance
from sabp.workflow_grid import key_columns, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

t_astar = {key_columns(p)["omega"]: float(read_provenance(p)["T_astar"])
           for p in snakemake.input.astar}
goal = snakemake.params.goal
rows = []
for p in snakemake.input.paths:
    keys = key_columns(p)
    greedy = read_provenance(p)["greedy"]
    # like with like: A*'s goal (config astar.goal) is the target disc or the wall
    t_drl = greedy["T_target"] if goal == "target" else (
        greedy["T_w"] if greedy["reached_wall"] else math.inf)
    ta = t_astar[keys["omega"]]
    rows.append({"omega": keys["omega"], "pe_train": keys["pe_train"], "seed": keys["seed"],
                 "goal": goal, "T_DRL": t_drl, "reached_target": greedy["reached_target"],
                 "T_w": greedy["T_w"], "Y_w": greedy["Y_w"], "T_astar": ta,
                 "ratio": t_drl / ta if ta > 0 else math.nan})
table = pd.DataFrame(rows).sort_values(["omega", "pe_train", "seed"])
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
