"""The workflow's figures: the registry (``workflow/figures.yaml``) and the functions that
draw each figure from its rule's input files (docs/workflow.md, "Figures").

A registry entry names the figure, its plot rule, its report title and caption, the studies
it needs, its inputs (kinds the workflow resolves to files: ``INPUT_KINDS``), the extra
params it gets (``PARAM_KINDS``) and its draw function (``module:function``). A draw
function takes ``(inputs, params, settings, out_stem, outputs)``: the rule's named inputs
(lists of paths), its params, the plot settings (Pe values parsed), the stem of the PNG/PDF
files and the rule's named outputs (for an entry's extra ``tables``). This module imports
only the standard library and PyYAML at load time: the Snakefile reads the registry.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sabp.workflow_grid.axes import AXES
from sabp.workflow_grid.paths import astar_from_path, key_columns
from sabp.workflow_grid.tables import read_with_keys

INPUT_KINDS = {  # kind -> number of arguments (None: one or more)
    "paths": 1, "astar": 1, "tables": None, "rollouts": 2, "train_logs": 0,
    "study_train_logs": 1, "optimality": 0, "noise_optimum": 0, "noise_optimum_paths": 0,
    "claim6_dp": 0,
}
PARAM_KINDS = ("physics", "training", "metrics", "claims")


class RegistryError(ValueError):
    """A figure entry the workflow cannot build a rule from (names the entry and key)."""


@dataclass(frozen=True)
class Figure:
    name: str  # results/figures/<name>.{png,pdf}
    rule: str
    title: str  # the report's subcategory
    caption: str | None  # a file under workflow/report/
    studies: tuple[str, ...]  # drawn when the config has every one of them
    inputs: dict[str, tuple[Any, ...]]  # input name -> (kind, *args)
    draw: str  # module:function
    params: tuple[str, ...] = ()
    tables: dict[str, str] = field(default_factory=dict)  # output name -> file in results/tables
    table_caption: str | None = None
    needs_noise_free_runs: bool = False
    needs_cells: bool = False  # drawn only where the claim studies hold several axis cells
    needs_noise_optimum: bool = False  # drawn only with noise optima (the noise_optimum key)
    needs_claim6: bool = False  # drawn only with noise_optimum.claim6
    mem_mb: int = 2000

    def draw_function(self) -> Callable[..., Any]:
        module, _, function = self.draw.partition(":")
        return getattr(importlib.import_module(module), function)


_KEYS = {"rule", "title", "caption", "studies", "inputs", "draw", "params", "tables",
         "table_caption", "needs_noise_free_runs", "needs_cells", "needs_noise_optimum",
         "needs_claim6", "mem_mb"}


def load_registry(path: str | Path) -> dict[str, Figure]:
    """The figures of a registry file, checked: raises RegistryError naming the entry and
    the key of anything the workflow could not build a rule from (captions are files of
    ``report/`` beside the registry)."""
    import yaml

    entries = yaml.safe_load(Path(path).read_text()) or {}
    report_dir = Path(path).parent / "report"
    figures: dict[str, Figure] = {}
    rules: set[str] = set()
    for name, entry in entries.items():
        where = f"{path}: {name}"
        if not isinstance(entry, Mapping):
            raise RegistryError(f"{where}: expected a mapping")
        unknown = sorted(set(entry) - _KEYS)
        missing = sorted({"rule", "title", "studies", "inputs", "draw"} - set(entry))
        if unknown or missing:
            raise RegistryError(f"{where}: unknown keys {unknown}, missing keys {missing}")
        for input_name, spec in entry["inputs"].items():
            kind, *args = spec if isinstance(spec, list) else [spec]
            n_args = INPUT_KINDS.get(kind, -1)
            if n_args == -1 or (n_args is None and not args) or (
                    n_args is not None and len(args) != n_args):
                raise RegistryError(f"{where}: inputs.{input_name}: {spec!r} is not one of "
                                    f"the input kinds {sorted(INPUT_KINDS)} with its arguments")
        bad = sorted(set(entry.get("params") or ()) - set(PARAM_KINDS))
        if bad:
            raise RegistryError(f"{where}: params {bad} are not among {list(PARAM_KINDS)}")
        if ":" not in str(entry["draw"]):
            raise RegistryError(f"{where}: draw {entry['draw']!r} is not module:function")
        for key in ("caption", "table_caption"):
            if entry.get(key) and not (report_dir / entry[key]).is_file():
                raise RegistryError(f"{where}: {key} {entry[key]!r} is not a file of "
                                    f"{report_dir}")
        if entry["rule"] in rules:
            raise RegistryError(f"{where}: rule {entry['rule']!r} is another figure's")
        rules.add(entry["rule"])
        figures[name] = Figure(
            name=name, rule=entry["rule"], title=entry["title"], caption=entry.get("caption"),
            studies=tuple(entry["studies"]),
            inputs={k: tuple(v if isinstance(v, list) else [v])
                    for k, v in entry["inputs"].items()},
            draw=entry["draw"], params=tuple(entry.get("params") or ()),
            tables=dict(entry.get("tables") or {}), table_caption=entry.get("table_caption"),
            needs_noise_free_runs=bool(entry.get("needs_noise_free_runs", False)),
            needs_cells=bool(entry.get("needs_cells", False)),
            needs_noise_optimum=bool(entry.get("needs_noise_optimum", False)),
            needs_claim6=bool(entry.get("needs_claim6", False)),
            mem_mb=int(entry.get("mem_mb", 2000)))
    return figures


def figure_of_rule(figures: Mapping[str, Figure], rule: str) -> Figure:
    for figure in figures.values():
        if figure.rule == rule:
            return figure
    raise RegistryError(f"no figure of rule {rule!r} in the registry")


def plot_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The rule's plot settings with their Pe values parsed ("inf" -> inf)."""
    from sabp.params import parse_pe

    out = dict(settings)
    for k in ("pe_train", "pe_sim_noisy"):
        if k in out:
            out[k] = parse_pe(out[k])
    for k in ("fig5_pe_sim", "fig5_pe_train"):
        if k in out:
            out[k] = [parse_pe(v) for v in out[k]]
    return out


# --- the draw functions -----------------------------------------------------------------------
def read_tables(paths):
    """Study tables (already tidy), concatenated without the rows two studies share."""
    import pandas as pd

    from sabp.io import read_parquet

    frames = [read_parquet(p) for p in paths]
    return pd.concat(frames, ignore_index=True).drop_duplicates(ignore_index=True)


def _physics(params):
    from sabp.params import PhysicsParams

    return PhysicsParams.from_dict(params.physics)


def fig3_trajectories(inp, params, settings, out_stem, outputs):
    import pandas as pd

    from sabp import plots
    from sabp.io import read_provenance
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
    from sabp import plots
    from sabp.claims import default_cell  # a readings config: the paper's figure, its own cell
    m = params.metrics  # the histograms of Fig. 4b/e use the metrics' bins and range
    settings.update(bins=int(m["bins"]), t_max=float(m["t_max"]),
                    # a rule of the metrics (auto, earliest): the figure's own reference
                    t_min=None if isinstance(m["t_min"], str) else float(m["t_min"]))
    plots.plot_fig4(default_cell(read_tables(inp.summary)), default_cell(read_tables(inp.rsm)),
                    default_cell(read_with_keys(inp.rollouts)), out_stem, settings)


def fig5_esm(inp, params, settings, out_stem, outputs):
    from sabp import plots
    from sabp.claims import default_cell  # a readings config: the paper's figure, its own cell

    plots.plot_fig5(default_cell(read_tables(inp.esm)), default_cell(read_tables(inp.summary)),
                    out_stem, settings)


def fig6_static(inp, params, settings, out_stem, outputs):
    from sabp import plots
    from sabp.claims import default_cell  # a readings config: the paper's figure, its own cell
    plots.plot_fig6(default_cell(read_with_keys(inp.paths)),
                    default_cell(read_tables(inp.summary)), default_cell(read_tables(inp.esm)),
                    _physics(params), out_stem, settings)


def training_curves(inp, params, settings, out_stem, outputs):
    from sabp import plots
    plots.plot_training_curves(read_with_keys(inp.logs), out_stem, settings)


def optimality(inp, params, settings, out_stem, outputs):
    import pandas as pd

    from sabp import plots

    plots.plot_optimality(pd.read_csv(inp.table), out_stem, settings)


def esm_vs_omega(inp, params, settings, out_stem, outputs):
    from sabp import plots

    plots.plot_esm_vs_omega(read_tables(inp.esm), out_stem, settings)


def noise_scaling(inp, params, settings, out_stem, outputs):
    from sabp import plots

    keys = ["noise_scaling", "omega", "pe_train", "seed", "pe_sim", "a_p"]
    summary = read_tables(inp.summary)[[*keys, "T_w_mean", "Y_w_std"]]
    plots.plot_noise_scaling(read_tables(inp.esm).merge(summary, on=keys, how="outer"), out_stem,
                             settings)


def learners(inp, params, settings, out_stem, outputs):
    """The learners at a wall-clock budget: the figure from the runs' progress rows and
    results/tables/learners.csv (sabp.study_tables.learners_table)."""
    import pandas as pd

    from sabp import plots
    from sabp.io import atomic_write_text
    from sabp.params import parse_pe
    from sabp.study_tables import learner_progress, learners_table
    table = pd.read_csv(inp.table)
    table["pe_train"] = table["pe_train"].map(parse_pe)
    progress = learner_progress(read_with_keys(inp.logs), table)
    plots.plot_learners(progress, out_stem, settings)
    atomic_write_text(outputs.table, learners_table(progress).to_csv(index=False))


def phase_diagram(inp, params, settings, out_stem, outputs):
    import pandas as pd

    from sabp import plots
    from sabp.io import atomic_write_text, read_parquet, read_provenance
    from sabp.params import PhysicsParams
    from sabp.study_tables import closest_approach, phase_diagram_table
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
    from sabp import plots
    from sabp.claims import ClaimSettings, read_claim_inputs
    from sabp.io import atomic_write_text
    from sabp.readings import reading_rows, reading_trainings
    from sabp.study_tables import final_success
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
    import pandas as pd

    from sabp import plots
    from sabp.io import read_parquet, read_provenance

    # each paths file's case from its provenance (its keys: omega, axes, noise_reading, pe)
    frames = [read_parquet(p).assign(**read_provenance(p)["keys"]) for p in inp.paths]
    paths = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    plots.plot_noise_optimum(pd.read_csv(inp.table), paths, _physics(params), out_stem,
                             settings)


def claim6_dp(inp, params, settings, out_stem, outputs):
    """Claim 6 against the DP: the mean ESM against Pe_design / Pe_train per noise reading
    (results/tables/claim6_dp.csv)."""
    import pandas as pd

    from sabp import plots

    plots.plot_claim6_dp(pd.read_csv(inp.table), out_stem, settings)
