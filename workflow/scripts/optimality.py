"""Snakemake script of rule optimality: greedy noise-free DRL time against A* per run."""

from sabp.io import atomic_write_text, read_provenance, script_log
from sabp.params import PhysicsParams
from sabp.study_tables import optimality_table
from sabp.workflow_grid import astar_from_path, key_columns, run_from_path

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

t_astar = {astar_from_path(p): float(read_provenance(p)["T_astar"])
           for p in snakemake.input.astar}
# each run against the search of its omega and physics
greedy = [{**key_columns(p), **prov["greedy"], "T_astar": t_astar[run_from_path(p).astar],
           "Delta_t": PhysicsParams.from_dict(prov["physics"]).decision_dt}
          for p in snakemake.input.paths for prov in [read_provenance(p)]]
tol = snakemake.params.tolerance
table = optimality_table(greedy, snakemake.params.goal, tol["rotating"], tol["static"])
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
missed = table[~table["converged"]]
for row in missed.itertuples():
    print(f"NOT CONVERGED: omega={row.omega} pi, seed={row.seed}: T_DRL / T_A* = "
          f"{row.ratio:.4f} > {row.bar:.2f}")
