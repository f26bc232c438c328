"""The workflow's figures: the registry (``workflow/figures.yaml``; the functions that draw
each figure from its rule's input files are ``sabp.plots.draw``'s; docs/workflow.md, "Figures").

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
