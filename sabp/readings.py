"""The paper's claims under each reading of its text (docs/results.md, "Readings"; the
readings are the cells of the claim studies: the noise model, the heading noise, the learner's
state, the barrier strength lambda, and the friction law of the Stokes studies).

A claim is decided per cell (``reading_rows``) by the claims of ``sabp.claims``.
"""

from __future__ import annotations

import pandas as pd

from sabp.claims import (
    CLAIM_COLUMNS,
    FRICTION_LAW,
    ClaimSettings,
    StudyTables,
    axis_columns,
    claim_rows,
    has_rows,
    in_cell,
    table_cells,
)
from sabp.workflow_grid.axes import AXES, apply_axes

READINGS_COLUMNS = ("reading", "noise_reading", "state_input", "barrier_strength",
                    "friction_law", *CLAIM_COLUMNS)


def default_cell(df: pd.DataFrame | None) -> pd.DataFrame | None:
    """The rows of a table whose runs set no parameter axis (the config's own settings),
    without the axis columns: the paper's figures of a config with cells draw these."""
    axes = axis_columns([df])
    return in_cell(df, (), axes) if axes else df


def reading_of(cell: tuple, physics: dict, training: dict) -> dict:
    """The reading a cell stands for: its noise reading, state input and barrier strength
    lambda, resolved from the config's settings (``physics``, ``training``) and the cell's
    axes; ``reading`` is its label (other axes of the cell appended)."""
    from sabp.params import PhysicsParams, TrainingParams
    friction = dict(cell).get(FRICTION_LAW, "fixed")
    cell = tuple((n, v) for n, v in cell if n != FRICTION_LAW)
    p = PhysicsParams.from_dict(apply_axes(physics, cell, "physics"))
    t = TrainingParams.from_dict(apply_axes(training, cell, "training"))
    label = f"{p.noise_reading}, {t.state_input}, lambda={p.barrier_strength:.3g}"
    if friction != "fixed":
        label += f", {friction} friction"
    others = [f"{n}={AXES[n].text(v)}" for n, v in cell
              if n not in ("noise_reading", "state_input", "barrier_strength",
                           "friction_ratio")]
    return {"reading": ", ".join([label, *others]), "noise_reading": p.noise_reading,
            FRICTION_LAW: friction,
            "state_input": t.state_input, "barrier_strength": float(p.barrier_strength)}


def reading_rows(studies: dict[str, StudyTables], optimality: pd.DataFrame | None,
                 paths: pd.DataFrame | None, physics: dict, training: dict,
                 pe_sim_noisy: float = 100.0, settings: ClaimSettings | None = None
                 ) -> pd.DataFrame:
    """Every claim under every reading the tables hold: the tables split by the
    combinations of parameter axes of their runs (the study's ``cells``), each decided by
    ``claim_rows`` as a run of its own (its effect, interval and verdict); a row per
    (reading, claim) with data."""
    frames = [t for s in studies.values() for t in (s.summary, s.esm, s.rsm)]
    frames += [optimality, paths]
    axes = axis_columns(frames)
    rows = []
    for cell in table_cells(frames, axes):
        cut = {name: StudyTables(*(in_cell(t, cell, axes) for t in
                                   (tables.summary, tables.esm, tables.rsm)))
               for name, tables in studies.items()}
        claims = claim_rows(cut, in_cell(optimality, cell, axes), in_cell(paths, cell, axes),
                            pe_sim_noisy, settings)
        reading = reading_of(cell, physics, training)
        for row in claims[claims["n_seeds"] > 0].to_dict("records"):
            rows.append({**reading, **row})
    return pd.DataFrame(rows, columns=list(READINGS_COLUMNS))


def reading_trainings(success: pd.DataFrame, optimality: pd.DataFrame | None, physics: dict,
                      training: dict) -> pd.DataFrame:
    """A row per training run (``success``: ``sabp.study_tables.final_success``'s rows) with its
    reading (``reading_of``), its ``success_last`` and, for noise-free runs, the optimality
    table's ``ratio``, ``bar`` and ``converged``."""
    from sabp.params import DEFAULT_ALGORITHM
    if success.empty:
        return success
    axes = [c for c in success.columns if c in AXES]
    out = success.copy()
    if has_rows(optimality):
        keys = ["omega", "pe_train", "seed", *(a for a in axes if a in optimality.columns)]
        opt = optimality[[*keys, "ratio", "bar", "converged"]]
        if "algorithm" in out.columns and "algorithm" not in opt.columns:
            out = out[out["algorithm"].fillna(DEFAULT_ALGORITHM) == DEFAULT_ALGORITHM]
        out = out.merge(opt, on=keys, how="left")
    labels = []
    for row in out[axes].itertuples(index=False):
        cell = tuple((a, v) for a, v in zip(axes, row, strict=True) if not pd.isna(v))
        labels.append(reading_of(cell, physics, training))
    labels = pd.DataFrame(labels, index=out.index)
    # the reading's resolved values replace the axes of the same name (set only in cells)
    out = out.drop(columns=[c for c in labels.columns if c in out.columns])
    return pd.concat([labels, out], axis=1)
