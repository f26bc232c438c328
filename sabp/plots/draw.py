"""The functions that draw each figure of the registry (``sabp.figures``, workflow/figures.yaml)
from its plot rule's input files: ``(inputs, params, settings, out_stem, outputs)``, the rule's
named inputs (lists of paths), its params, the plot settings (``plot_settings``: Pe values
parsed), the stem of the PNG/PDF files and the rule's named outputs (for an entry's extra
``tables``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from sabp import plots
from sabp.claims import ClaimSettings, read_claim_inputs
from sabp.io import atomic_write_text, read_parquet, read_provenance
from sabp.params import PhysicsParams, parse_pe
from sabp.readings import default_cell, reading_rows, reading_trainings
from sabp.study_tables import (
    closest_approach,
    final_success,
    learner_progress,
    learners_table,
    phase_diagram_table,
)
from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.paths import astar_from_path, key_columns
from sabp.workflow_grid.tables import read_with_keys


def plot_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The rule's plot settings with their Pe values parsed ("inf" -> inf)."""
    out = dict(settings)
    for k in ("pe_train", "pe_sim_noisy"):
        if k in out:
            out[k] = parse_pe(out[k])
    for k in ("fig5_pe_sim", "fig5_pe_train"):
        if k in out:
            out[k] = [parse_pe(v) for v in out[k]]
    return out


def read_tables(paths):
    """Study tables (already tidy), concatenated without the rows two studies share."""
    frames = [read_parquet(p) for p in paths]
    return pd.concat(frames, ignore_index=True).drop_duplicates(ignore_index=True)


def _physics(params):
    return PhysicsParams.from_dict(params.physics)


def fig3_trajectories(inp, params, settings, out_stem, outputs):
    astar_paths = read_with_keys(inp.astar)
    astar_times = pd.DataFrame([{"omega": key_columns(p)["omega"],
                                 "T_astar": float(read_provenance(p)["T_astar"])}
                                for p in inp.astar])
    # T_DRL beside T_A*: the greedy path's time to the target disc (as in optimality.csv),
    # file by file (runs of different cells have different keys)
    learned = pd.concat([read_with_keys([p]).assign(
        T_target=read_provenance(p)["greedy"]["T_target"]) for p in inp.paths],
        ignore_index=True) if inp.paths else read_with_keys([])
    plots.plot_trajectories(learned, astar_paths, astar_times, _physics(params), out_stem,
                            settings)


def fig4_sorting(inp, params, settings, out_stem, outputs):
    m = params.metrics  # the histograms of Fig. 4b/e use the metrics' bins and range
    settings.update(bins=int(m["bins"]), t_max=float(m["t_max"]),
                    # a rule of the metrics (auto, earliest): the figure's own reference
                    t_min=None if isinstance(m["t_min"], str) else float(m["t_min"]))
    plots.plot_fig4(default_cell(read_tables(inp.summary)), default_cell(read_tables(inp.rsm)),
                    default_cell(read_with_keys(inp.rollouts)), out_stem, settings)


def fig5_esm(inp, params, settings, out_stem, outputs):
    plots.plot_fig5(default_cell(read_tables(inp.esm)), default_cell(read_tables(inp.summary)),
                    out_stem, settings)


def fig6_static(inp, params, settings, out_stem, outputs):
    plots.plot_fig6(default_cell(read_with_keys(inp.paths)),
                    default_cell(read_tables(inp.summary)), default_cell(read_tables(inp.esm)),
                    _physics(params), out_stem, settings)


def training_curves(inp, params, settings, out_stem, outputs):
    plots.plot_training_curves(read_with_keys(inp.logs), out_stem, settings)


def optimality(inp, params, settings, out_stem, outputs):
    plots.plot_optimality(pd.read_csv(inp.table), out_stem, settings)


def esm_vs_omega(inp, params, settings, out_stem, outputs):
    plots.plot_esm_vs_omega(read_tables(inp.esm), out_stem, settings)


def noise_scaling(inp, params, settings, out_stem, outputs):
    keys = ["noise_scaling", "omega", "pe_train", "seed", "pe_sim", "a_p"]
    summary = read_tables(inp.summary)[[*keys, "T_w_mean", "Y_w_std"]]
    plots.plot_noise_scaling(read_tables(inp.esm).merge(summary, on=keys, how="outer"), out_stem,
                             settings)


def learners(inp, params, settings, out_stem, outputs):
    """The learners at a wall-clock budget: the figure from the runs' progress rows and
    results/tables/learners.csv (sabp.study_tables.learners_table)."""
    table = pd.read_csv(inp.table)
    table["pe_train"] = table["pe_train"].map(parse_pe)
    progress = learner_progress(read_with_keys(inp.logs), table)
    plots.plot_learners(progress, out_stem, settings)
    atomic_write_text(outputs.table, learners_table(progress).to_csv(index=False))


def phase_diagram(inp, params, settings, out_stem, outputs):
    summary, esm = read_tables(inp.summary), read_tables(inp.esm)
    axes = [c for c in summary.columns if c in AXES]
    if len(axes) != 1:
        raise ValueError(f"the phase_diagram study must vary one parameter axis, not {axes}")
    searches = []
    for p in inp.astar:  # each search: its time and how close its path comes to the peak
        prov = read_provenance(p)
        searched = PhysicsParams.from_dict(prov["physics"])
        searches.append({**key_columns(p), "T_astar": float(prov["T_astar"]),
                         "closest_approach": closest_approach(
                             read_parquet(p), searched, astar_from_path(p).omega_rad)})
    table = phase_diagram_table(summary, esm, pd.DataFrame(searches), axes[0])
    reference = getattr(_physics(params), axes[0], None)  # the config's own value of the axis
    plots.plot_phase_diagram(table, axes[0], out_stem, settings,
                             reference=reference if isinstance(reference, float) else None)
    atomic_write_text(outputs.table, table.to_csv(index=False))


def readings(inp, params, settings, out_stem, outputs):
    """The claims under each reading (a cell of the claim studies' axes): the heatmap and
    results/tables/readings.csv."""
    studies, optimality, paths = read_claim_inputs(
        [*inp.summary, *inp.esm, *inp.rsm], [inp.optimality] if inp.optimality else [],
        list(inp.paths))
    # Pe_sim = 100, the paper's noisy simulation, as the claims rule's
    table = reading_rows(studies, optimality, paths, params.physics, params.training,
                         settings=ClaimSettings.from_dict(params.claims))
    plots.plot_readings(table, out_stem, settings)
    atomic_write_text(outputs.table, table.to_csv(index=False))
    # every training of the claim studies: its reading, its success rate over the last
    # 1,000 episodes and, noise-free, its optimality ratio
    runs = reading_trainings(final_success(read_with_keys(inp.logs)), optimality,
                             params.physics, params.training)
    atomic_write_text(outputs.training, runs.to_csv(index=False))


def noise_optimum(inp, params, settings, out_stem, outputs):
    """The DP controllers' paths and their <T_w>, std Y_w against Pe beside the learners'
    (results/tables/noise_optimum.csv and the DP rollouts' paths files)."""
    # each paths file's case from its provenance (its keys: omega, axes, noise_reading, pe)
    frames = [read_parquet(p).assign(**read_provenance(p)["keys"]) for p in inp.paths]
    paths = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    plots.plot_noise_optimum(pd.read_csv(inp.table), paths, _physics(params), out_stem,
                             settings)


def claim6_dp(inp, params, settings, out_stem, outputs):
    """Claim 6 against the DP: the mean ESM against Pe_design / Pe_train per noise reading
    (results/tables/claim6_dp.csv)."""
    plots.plot_claim6_dp(pd.read_csv(inp.table), out_stem, settings)
