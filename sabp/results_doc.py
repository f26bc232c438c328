"""The results document: rendered from the workflow's tables by a template, never typed.

``extract`` copies the small tables of a finished run (results/tables/*.csv) and a few
extracts of the study tables into one folder with a manifest (commit, date, CPU, the code
versions each table was made under, the jobs' time per study); ``render`` fills the template
(``sabp/templates/results.md.j2``, jinja2) from such a folder. The workflow's rule
``results_document`` does both (results/results.md and its HTML in the report); the copy in
docs/ is the render of the committed folder docs/results/, and a test renders it again.

A table the manifest lists under other code versions than today's (``sabp.versions``) is
marked stale where it is used; a table the run did not make renders as "not computed"; a
template expression that names a table or column the document does not know fails the
render with one line naming it (``RenderError``).
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pandas as pd

from sabp import versions
from sabp.workflow_grid.axes import AXES

TEMPLATE = Path(__file__).parent / "templates" / "results.md.j2"
MANIFEST = "manifest.json"
NOT_COMPUTED = "not computed"
# the tables a document can name: results/tables' own and the extracts (``extract``)
TABLES = ("claims.csv", "readings.csv", "readings_training.csv", "optimality.csv",
          "noise_optimum.csv", "claim6_dp.csv", "learners.csv", "phase_diagram.csv",
          "esm.csv", "metric_sensitivity.csv")
# the extract of the studies' ESM: one row per (study, reading keys, pe_train, pe_sim)
ESM_COLUMNS = ("study", "cell", "omega", "pe_train", "pe_sim", "noise_scaling", "esm_mean",
               "ci_low", "ci_high", "n_seeds")
# the paper's figures and the claims each one carries (sabp.claims' ids)
FIGURE_SECTIONS = (
    ("Fig. 3: shortest-time paths through the rotating barrier", "fig3_trajectories",
     ("1",)),
    ("Fig. 4: size-based sorting without noise", "fig4_sorting",
     ("2a", "2b", "2c", "3", "4a", "4b")),
    ("Fig. 5a: sorting under simulation noise", "fig5_esm", ("5a", "5b")),
    ("Fig. 5b-d: noisy training", "fig5_esm", ("6", "7a", "7b", "7c")),
    ("Fig. 6 and Appendix B: the static barrier", "fig6_static", ("8a", "8b", "8c")),
)
VERDICT_MARK = {"reproduced": "reproduced", "contradicted": "contradicted",
                "undecided": "undecided"}


class RenderError(ValueError):
    """A template names a table or column the document does not have (one line)."""


class Row(Mapping):
    """A table row; a column it lacks is a RenderError naming table and column."""

    def __init__(self, table: str, values: dict[str, Any]):
        self._table, self._values = table, values

    def __getitem__(self, key: str) -> Any:
        if key not in self._values:
            raise RenderError(f"{self._table} has no column {key!r}")
        return self._values[key]

    def __getattr__(self, key: str) -> Any:
        if key.startswith("_"):
            raise AttributeError(key)
        return self[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)


@dataclass
class Table:
    """One table of the document: its rows, or none where the run did not make it
    (``computed`` false); ``stale`` names the code versions it was made under where they
    are not today's."""

    name: str
    frame: pd.DataFrame | None
    stale: str | None = None

    @property
    def computed(self) -> bool:
        return self.frame is not None and not self.frame.empty

    def _check(self, columns: Iterable[str]) -> None:
        if self.frame is None:
            return
        missing = [c for c in columns if c not in self.frame.columns]
        if missing:
            raise RenderError(f"{self.name} has no column {missing[0]!r}")

    def rows(self, **where: Any) -> list[Row]:
        """The rows whose columns equal ``where`` (NaN matches None), in table order."""
        if self.frame is None:
            return []
        self._check(where)
        df = self.frame
        for column, value in where.items():
            if value is None:
                df = df[df[column].isna()]
            else:
                df = df[df[column].astype(object) == value]
        return [Row(self.name, _clean(r)) for r in df.to_dict("records")]

    def row(self, **where: Any) -> Row | None:
        rows = self.rows(**where)
        return rows[0] if rows else None

    def means(self, columns: Iterable[str], by: Iterable[str], **where: Any) -> list[Row]:
        """Per distinct ``by`` among ``rows(**where)``: the mean of each of ``columns`` with
        its t interval over the rows (``<column>``, ``<column>_low``, ``<column>_high``) and
        the number of rows ``n``."""
        from sabp.stats import SEED_LEVEL, mean_interval

        columns, by = list(columns), list(by)
        self._check([*columns, *by])
        groups: dict[tuple, list[Row]] = {}
        for r in self.rows(**where):
            groups.setdefault(tuple(r[b] for b in by), []).append(r)
        out = []
        for key, rows in groups.items():
            values: dict[str, Any] = dict(zip(by, key, strict=True))
            for c in columns:
                mean, low, high, n = mean_interval(
                    [float(r[c]) for r in rows if r[c] is not None], SEED_LEVEL)
                values.update({c: mean, f"{c}_low": low, f"{c}_high": high})
            values["n"] = len(rows)
            out.append(Row(self.name, _clean(values)))
        return out

    def unique(self, column: str, **where: Any) -> list[Any]:
        """The column's distinct values (in order of appearance) among ``rows(**where)``."""
        self._check([column])
        seen: list[Any] = []
        for r in self.rows(**where):
            if r[column] not in seen:
                seen.append(r[column])
        return seen


def _clean(record: dict[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in record.items()}


class Tables(Mapping):
    """The document's tables by name: a name outside ``TABLES`` is a RenderError."""

    def __init__(self, tables: dict[str, Table]):
        self._tables = tables

    def __getitem__(self, name: str) -> Table:
        key = name if name.endswith(".csv") else f"{name}.csv"
        if key not in TABLES:
            raise RenderError(f"no table {name!r}; the document's tables: {list(TABLES)}")
        return self._tables[key]

    def __getattr__(self, name: str) -> Table:
        if name.startswith("_"):
            raise AttributeError(name)
        return self[name]

    def __iter__(self):
        return iter(self._tables)

    def __len__(self) -> int:
        return len(self._tables)


# --- formatting (the template's filters) -------------------------------------------------------
def num(value: Any, digits: int = 3) -> str:
    """A number with ``digits`` significant digits; "n/a" for a missing one."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a" if value is None or math.isnan(value) else str(value)
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}"


def interval(row: Mapping[str, Any]) -> str:
    """``effect [ci_low, ci_high]`` of a claims row, all at one number of decimals: two, or
    more where the interval is narrower (one significant digit of its width beyond)."""
    values = [row["effect"], row["ci_low"], row["ci_high"]]
    finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    decimals = 2
    if len(finite) == 3 and finite[2] > finite[1]:
        decimals = max(2, 1 - math.floor(math.log10(finite[2] - finite[1])))

    def text(v: Any) -> str:
        if v is None or not math.isfinite(float(v)):
            return "n/a"
        return f"{float(v):+.{decimals}f}"

    return f"{text(values[0])} [{text(values[1])}, {text(values[2])}]"


def fixed(value: Any, digits: int = 3) -> str:
    if value is None or not math.isfinite(float(value)):
        return "n/a"
    return f"{float(value):.{digits}f}"


# --- the scorecard -----------------------------------------------------------------------------
@dataclass
class Scorecard:
    readings: list[str]  # the columns, the default reading first
    claims: list[tuple[str, str]]  # (id, claim) rows
    cells: dict[tuple[str, str], Row] = field(default_factory=dict)  # (id, reading) -> row

    def cell(self, claim_id: str, reading: str) -> Row | None:
        return self.cells.get((claim_id, reading))


def scorecard(readings: Table, claims: Table) -> Scorecard:
    """Claim x reading: the readings table's rows (the default cell's reading first, the
    others in table order); without a readings table, the claims table as one column."""
    if readings.computed:
        rows = readings.rows()
        order = list(dict.fromkeys(r["reading"] for r in rows))
        default = _default_reading(readings, claims)
        if default in order:
            order.remove(default)
            order.insert(0, default)
    elif claims.computed:
        rows = [Row(claims.name, {**r, "reading": "default"}) for r in claims.rows()]
        order = ["default"]
    else:
        return Scorecard([], [])
    ids = list(dict.fromkeys((r["id"], r["claim"]) for r in (claims.rows() or rows)))
    card = Scorecard(order, ids)
    for r in rows:
        card.cells[(r["id"], r["reading"])] = r
    return card


def _default_reading(readings: Table, claims: Table) -> str | None:
    """The reading whose rows are the claims table's (the default cell's)."""
    if not claims.computed:
        return None
    first = claims.rows()[0]
    for r in readings.rows(id=first["id"]):
        if r["effect"] == first["effect"] and r["n_seeds"] == first["n_seeds"]:
            return r["reading"]
    return None


# --- the folder of tables ----------------------------------------------------------------------
def load(folder: str | Path) -> tuple[Tables, dict[str, Any]]:
    """The tables of a folder (``extract``'s) and its manifest; a table the manifest lists
    under other code versions than today's is marked stale."""
    folder = Path(folder)
    manifest_path = folder / MANIFEST
    if not manifest_path.is_file():
        raise RenderError(f"{manifest_path}: no manifest (make the folder with extract)")
    manifest = {"figures": [], "tables": {}, "job_seconds": {}, "studies": [],
                **json.loads(manifest_path.read_text())}
    made = manifest["tables"]
    tables = {}
    for name in TABLES:
        path = folder / name
        frame = pd.read_csv(path) if path.is_file() else None
        stale = None
        if frame is not None:
            now = versions.table_versions(name)
            then = made.get(name)
            if then is not None and then != now:
                diff = ", ".join(f"{k} {then.get(k)} (today {v})" for k, v in now.items()
                                 if then.get(k) != v)
                stale = f"stale: made under code versions {diff}"
        tables[name] = Table(name, frame, stale)
    return Tables(tables), manifest


def render(folder: str | Path, template: str | Path = TEMPLATE,
           figures: str = "figures") -> str:
    """The document rendered from ``folder`` (``figures``: the figures' folder as the
    document links it)."""
    import jinja2

    tables, manifest = load(folder)
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True,
                             loader=jinja2.FileSystemLoader(str(Path(template).parent)))
    env.filters.update(num=num, interval=interval, fixed=fixed)
    try:
        text = env.get_template(Path(template).name).render(
            t=tables, manifest=manifest, card=scorecard(tables["readings"], tables["claims"]),
            sections=FIGURE_SECTIONS, figures=figures, not_computed=NOT_COMPUTED,
            code_versions=versions.current())
    except jinja2.UndefinedError as err:
        raise RenderError(f"{Path(template).name}: {err.message}") from None
    return "\n".join(line.rstrip() for line in text.splitlines()) + "\n"


def markdown_to_html(text: str, title: str = "sabp results") -> str:
    import markdown

    body = markdown.markdown(text, extensions=["tables"])
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{title}</title>"
            "<style>body{font-family:sans-serif;max-width:72em;margin:auto}"
            "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}"
            f"</style></head><body>\n{body}\n</body></html>\n")


# --- extract: a finished run's tables into one folder ------------------------------------------
def esm_extract(esm: Mapping[str, pd.DataFrame], level: float = 0.95) -> pd.DataFrame:
    """Per study (``esm``: study -> its esm table, results/studies/<study>/esm.parquet), the
    mean ESM over radii of each seed's comparison, then its mean over seeds with a t
    interval at ``level``; ``cell`` names the comparison's parameter axes (empty: the
    config's own settings)."""
    from sabp.stats import mean_interval
    rows = []
    for study, table in esm.items():
        if table is None or table.empty:
            continue
        axes = sorted(c for c in table.columns if c in AXES)
        keys = [c for c in ("omega", "pe_train", "pe_sim", "noise_scaling", "algorithm")
                if c in table.columns]
        per_seed = (table.assign(**{a: table[a].astype(object).where(table[a].notna(), "")
                                    for a in axes + keys})
                    .groupby([*keys, *axes, "seed"], dropna=False)["esm"].mean().reset_index())
        for values, group in per_seed.groupby([*keys, *axes], dropna=False):
            values = dict(zip([*keys, *axes], values, strict=True))
            mean, low, high, n = mean_interval(group["esm"].tolist(), level)
            cell = ", ".join(f"{a}={values[a]}" for a in axes if values[a] != "")
            rows.append({"study": study, "cell": cell, "omega": values.get("omega"),
                         "pe_train": values.get("pe_train"), "pe_sim": values.get("pe_sim"),
                         "noise_scaling": values.get("noise_scaling", "") or "fixed",
                         "esm_mean": mean, "ci_low": low, "ci_high": high, "n_seeds": n})
    return pd.DataFrame(rows, columns=list(ESM_COLUMNS))


def job_seconds(benchmarks: Mapping[str, Iterable[str]]) -> dict[str, dict[str, float]]:
    """Per study, its jobs' wall seconds summed over the benchmark files that exist
    (Snakemake's ``benchmark:`` TSVs: column ``s``) and how many jobs that is."""
    out = {}
    for study, files in benchmarks.items():
        seconds, jobs, listed = 0.0, 0, 0
        for f in files:
            listed += 1
            if os.path.isfile(f):
                table = pd.read_csv(f, sep="\t")
                if not table.empty:
                    seconds += float(table["s"].iloc[-1])
                    jobs += 1
        out[study] = {"seconds": round(seconds, 1), "jobs": jobs, "listed": listed}
    return out


def provenance(basedir: str | Path) -> dict[str, str]:
    """The commit (with ``+dirty`` for local changes), the date and the CPU of a render."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", "-C", str(basedir), *args], capture_output=True,
                                  text=True, check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    if commit != "unknown" and git("status", "--porcelain", "--untracked-files=no"):
        commit += "+dirty"
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"commit": commit, "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "cpu": f"{cpu}, {os.cpu_count()} cores"}


def extract(tables: Iterable[str | Path], esm: Mapping[str, str], out: str | Path,
            benchmarks: Mapping[str, Iterable[str]], basedir: str | Path,
            figures: Iterable[str] = (), studies: Iterable[str] = ()) -> None:
    """Write ``out``: the ``tables`` (CSV files of results/tables named in ``TABLES``), the
    ESM extract of the studies' ``esm`` Parquet files, and the manifest (provenance, the
    code versions each table is made under today, the jobs' time per study, the names of
    the run's ``figures``, the names of its config's ``studies``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*.csv"):
        old.unlink()
    made = {}
    for path in map(Path, tables):
        if path.name not in TABLES:
            raise RenderError(f"{path}: not a table of the document ({list(TABLES)})")
        _write_atomic(out / path.name, path.read_text())
        made[path.name] = versions.table_versions(path.name)
    frames = {study: pd.read_parquet(p) for study, p in esm.items()}
    if frames:
        _write_atomic(out / "esm.csv", esm_extract(frames).to_csv(index=False))
        made["esm.csv"] = versions.table_versions("esm.csv")
    manifest = {**provenance(basedir), "code_versions": versions.current(), "tables": made,
                "job_seconds": job_seconds(benchmarks), "figures": sorted(figures),
                "studies": list(studies)}
    _write_atomic(out / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_document(folder: str | Path, markdown_out: str | Path, html_out: str | Path | None,
                   figures: str = "figures") -> None:
    text = render(folder, figures=figures)
    _write_atomic(Path(markdown_out), text)
    if html_out is not None:
        _write_atomic(Path(html_out), markdown_to_html(text))


def main(argv: list[str] | None = None) -> None:
    """``python -m sabp.results_doc FOLDER OUT.md [--figures PATH]``: render a folder of
    tables (``extract``'s: results/document/ of a run, or docs/results/)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m sabp.results_doc", description=main.__doc__)
    parser.add_argument("folder")
    parser.add_argument("out")
    parser.add_argument("--figures", default="../results/figures",
                        help="the figures' folder as the document links it")
    args = parser.parse_args(argv)
    write_document(args.folder, args.out, None, figures=args.figures)


if __name__ == "__main__":
    main()
