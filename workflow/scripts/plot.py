"""Snakemake script of the plot_* rules: read the tidy tables, call sabp.plots."""
from pathlib import Path

import pandas as pd

from sabp import plots
from sabp.io import atomic_write_text, read_parquet, read_provenance
from sabp.metrics import closest_approach, phase_diagram_table
from sabp.params import DEFAULT_ALGORITHM, PhysicsParams, parse_pe
from sabp.workflow_grid import AXES, astar_from_path, key_columns, read_with_keys, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

inp = snakemake.input
settings = dict(snakemake.params.settings)
for _k in ("pe_train", "pe_sim_noisy"):
    if _k in settings:
        settings[_k] = parse_pe(settings[_k])
for _k in ("fig5_pe_sim", "fig5_pe_train"):
    if _k in settings:
        settings[_k] = [parse_pe(v) for v in settings[_k]]
out_stem = str(Path(snakemake.output.png).with_suffix(""))


def tables(paths):
    """Study tables (already tidy), concatenated without the rows two studies share."""
    frames = [read_parquet(p) for p in paths]
    return pd.concat(frames, ignore_index=True).drop_duplicates(ignore_index=True)


def physics():
    return PhysicsParams.from_dict(snakemake.params.physics)


rule = snakemake.rule
if rule == "plot_fig3":
    astar_paths = read_with_keys(inp.astar)
    astar_times = pd.DataFrame([{"omega": key_columns(p)["omega"],
                                 "T_astar": float(read_provenance(p)["T_astar"])}
                                for p in inp.astar])
    learned = read_with_keys(inp.paths)
    # T_DRL beside T_A*: the greedy path's time to the target disc (as in optimality.csv)
    t_target = {tuple(key_columns(p).values()): read_provenance(p)["greedy"]["T_target"]
                for p in inp.paths}
    key_names = list(key_columns(inp.paths[0])) if inp.paths else []
    learned["T_target"] = [t_target[tuple(row)] for row in learned[key_names].itertuples(
        index=False)] if inp.paths else []
    plots.plot_trajectories(learned, astar_paths, astar_times, physics(), out_stem, settings)
elif rule == "plot_fig4":
    m = snakemake.params.metrics  # the histograms of Fig. 4b/e use the metrics' bins and range
    settings.update(bins=int(m["bins"]), t_max=float(m["t_max"]),
                    # a rule of the metrics (auto, earliest): the figure's own reference
                    t_min=None if isinstance(m["t_min"], str) else float(m["t_min"]))
    plots.plot_fig4(tables(inp.summary), tables(inp.rsm), read_with_keys(inp.rollouts), out_stem,
                    settings)
elif rule == "plot_fig5":
    plots.plot_fig5(tables(inp.esm), tables(inp.summary), out_stem, settings)
elif rule == "plot_fig6":
    plots.plot_fig6(read_with_keys(inp.paths), tables(inp.summary), tables(inp.esm), physics(),
                    out_stem, settings)
elif rule == "plot_training_curves":
    plots.plot_training_curves(read_with_keys(inp.logs), out_stem, settings)
elif rule == "plot_optimality":
    plots.plot_optimality(pd.read_csv(inp.table), out_stem, settings)
elif rule == "plot_esm_vs_omega":
    plots.plot_esm_vs_omega(tables(inp.esm), out_stem, settings)
elif rule == "plot_noise_scaling":
    keys = ["noise_scaling", "omega", "pe_train", "seed", "pe_sim", "a_p"]
    summary = tables(inp.summary)[[*keys, "T_w_mean", "Y_w_std"]]
    plots.plot_noise_scaling(tables(inp.esm).merge(summary, on=keys, how="outer"), out_stem,
                             settings)
elif rule == "plot_learners":
    keys = ["omega", "pe_train", "seed", "algorithm"]
    runs = pd.DataFrame([{**run, "wall_time_s": float(pd.read_csv(b, sep="\t")["s"].iloc[-1])}
                         for run, b in zip(snakemake.params.runs, inp.benchmarks, strict=True)],
                        columns=[*keys, "wall_time_s"])
    table = pd.read_csv(inp.table)
    if "algorithm" not in table:  # a config of our A2C only
        table["algorithm"] = DEFAULT_ALGORITHM
    table["pe_train"] = table["pe_train"].map(parse_pe)
    plots.plot_learners(runs.merge(table[[*keys, "ratio"]], on=keys, how="left"), out_stem,
                        settings)
elif rule == "plot_phase_diagram":
    summary, esm = tables(inp.summary), tables(inp.esm)
    axes = [c for c in summary.columns if c in AXES]
    if len(axes) != 1:
        raise ValueError(f"the phase_diagram study must vary one parameter axis, not {axes}")
    searches = []
    for p in inp.astar:  # each search: its time and how close its path comes to the peak
        prov, keys = read_provenance(p), astar_from_path(p)
        searched = PhysicsParams.from_dict(prov["physics"])
        searches.append({**key_columns(p), "T_astar": float(prov["T_astar"]),
                         "closest_approach": closest_approach(
                             read_parquet(p), searched.r_orbit, searched.sigma, keys.omega_rad)})
    table = phase_diagram_table(summary, esm, pd.DataFrame(searches), axes[0])
    reference = getattr(physics(), axes[0], None)  # the config's own value of the axis
    plots.plot_phase_diagram(table, axes[0], out_stem, settings,
                             reference=reference if isinstance(reference, float) else None)
    atomic_write_text(snakemake.output.table, table.to_csv(index=False))
else:
    raise ValueError(f"plot.py does not draw rule {rule!r}")
