"""The results document: the committed copy is its render, the template holds no result,
missing tables and stale ones are said, bad names fail in one line (sabp.results_doc)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pandas as pd
import pytest

from sabp import results_doc, versions
from sabp.claims import CLAIM_COLUMNS
from sabp.readings import READINGS_COLUMNS

REPO = Path(__file__).resolve().parents[1]
DOCS_TABLES = REPO / "docs" / "results"
DOCS_FIGURES = "../results/figures"  # docs/results.md links the workflow's figures


def test_the_committed_document_is_the_render_of_its_tables():
    rendered = results_doc.render(DOCS_TABLES, figures=DOCS_FIGURES)
    committed = (REPO / "docs" / "results.md").read_text()
    assert rendered == committed, (
        "docs/results.md is not the render of docs/results/: run python -m sabp.results_doc "
        "docs/results docs/results.md")


# labels and references the template may hold: figure and claim labels, paper lines, code
# spans (commands, file names) and images (figure files)
_LABELS = [r"`[^`]*`", r"!\[[^\]]*\]\([^)]*\)", r"Fig\. ?\d+[a-f]?(-[a-f])?", r"l\. ?\d+",
           r"[Cc]laims? \d+[a-c]?", r"Appendix [A-Z]",
           r"decisions? \d+(, \d+)*( and \d+)?"]  # docs/physics.md's numbered decisions


def template_literals(text: str) -> list[str]:
    """The digits of a template outside its expressions, comments and allowed labels."""
    text = re.sub(r"\{#.*?#\}", "", text, flags=re.S)
    text = re.sub(r"\{\{.*?\}\}|\{%.*?%\}", "", text, flags=re.S)
    for pattern in _LABELS:
        text = re.sub(pattern, "", text)
    return re.findall(r"[^\n]*\d[^\n]*", text)


def test_the_template_holds_no_literal_result():
    assert template_literals(results_doc.TEMPLATE.read_text()) == []
    # the check itself: a typed number is found, a label is not
    assert template_literals("mean ESM 0.42 at Fig. 5b, l. 254\n") == ["mean ESM 0.42 at , "]
    assert template_literals("{{ x | fixed(3) }} (claim 6, Fig. 4)") == []


def claims_frame(effect: float = 0.1) -> pd.DataFrame:
    row = {c: None for c in CLAIM_COLUMNS}
    row.update(id="5b", claim="5 Fig.5a mean ESM falls", statistic="fall", test="direction",
               effect=effect, ci_low=effect / 2, ci_high=effect * 2, level=0.95,
               practical=0.05, verdict="reproduced", reason="interval above 0", n_seeds=5,
               seeds_holding=5, per_seed="0.1; 0.1", spread=0.01, quote="the ESM falls",
               line=254)
    return pd.DataFrame([row])


def folder(tmp_path: Path, **tables: pd.DataFrame) -> Path:
    out = tmp_path / "tables"
    out.mkdir()
    made = {}
    for name, frame in tables.items():
        frame.to_csv(out / f"{name}.csv", index=False)
        made[f"{name}.csv"] = versions.table_versions(f"{name}.csv")
    manifest = {"commit": "abc1234", "date": "2026-01-01", "cpu": "test CPU",
                "code_versions": versions.current(), "tables": made, "job_seconds": {},
                "figures": []}
    (out / "manifest.json").write_text(json.dumps(manifest))
    return out


def test_a_missing_table_renders_as_not_computed(tmp_path):
    text = results_doc.render(folder(tmp_path, claims=claims_frame(0.123)))
    assert "**reproduced**, effect +0.12 [+0.06, +0.25]" in text
    for section in ("The learner against A*", "The phase diagram", "The noise-aware optimum",
                    "Claim 6 against the DP's controllers"):
        part = text.split(section, 1)[1].split("###", 1)[0]
        assert results_doc.NOT_COMPUTED in part and not re.search(r"\d\.\d", part)
    assert "### Claim 2a\n\nnot computed" in text  # a claim the table lacks


def test_a_stale_table_is_marked(tmp_path):
    tables = folder(tmp_path, claims=claims_frame())
    manifest = json.loads((tables / "manifest.json").read_text())
    manifest["tables"]["claims.csv"]["CLAIMS"] = versions.CLAIMS - 1
    (tables / "manifest.json").write_text(json.dumps(manifest))
    text = results_doc.render(tables)
    assert (f"claims.csv stale: made under code versions CLAIMS {versions.CLAIMS - 1} "
            f"(today {versions.CLAIMS})") in text


def test_a_template_naming_a_missing_table_or_column_fails_in_one_line(tmp_path):
    tables = folder(tmp_path, claims=claims_frame())
    for body, message in (("{{ t.nosuch.rows() }}", "no table 'nosuch'"),
                          ("{{ t.claims.rows()[0].nosuch }}", "claims.csv has no column 'nosuch'"),
                          ("{{ t.claims.rows(nosuch=1) }}", "claims.csv has no column 'nosuch'"),
                          ("{{ nosuch }}", "'nosuch' is undefined")):
        template = tmp_path / "bad.md.j2"
        template.write_text(body)
        with pytest.raises(results_doc.RenderError, match=re.escape(message)) as err:
            results_doc.render(tables, template=template)
        assert "\n" not in str(err.value)


def test_the_scorecard_puts_the_default_reading_first(tmp_path):
    claims = claims_frame(0.2)
    readings = pd.concat([claims.assign(reading="paper, x", effect=-0.3, verdict="contradicted"),
                          claims.assign(reading="paper_rates, x")])
    readings = readings.reindex(columns=list(READINGS_COLUMNS))
    text = results_doc.render(folder(tmp_path, claims=claims, readings=readings))
    card = text.split("## Scorecard", 1)[1].split("\n## ", 1)[0]
    assert "| 5 Fig.5a mean ESM falls | reproduced +0.20 [+0.10, +0.40] | contradicted" in card
    assert "| R0 | paper_rates, x | 1 | 0 | 0 |" in card


def test_the_esm_extract_averages_radii_then_seeds():
    esm = pd.DataFrame({"omega": 1.0, "pe_train": float("inf"), "pe_sim": 100.0,
                        "seed": [0, 0, 1, 1], "a_p": [1.0, 2.0, 1.0, 2.0],
                        "esm": [0.1, 0.3, 0.3, 0.5]})
    table = results_doc.esm_extract({"sorting": esm})
    row = table.iloc[0]
    assert (row["study"], row["n_seeds"]) == ("sorting", 2)
    assert row["esm_mean"] == pytest.approx(0.3) and row["ci_low"] < 0.3 < row["ci_high"]


def test_extract_then_render_from_a_run(tmp_path):
    """The rule's two steps on a run's files: tables copied, manifest written, rendered."""
    tables = tmp_path / "run"
    tables.mkdir()
    claims_frame().to_csv(tables / "claims.csv", index=False)
    esm = tmp_path / "esm.parquet"
    pd.DataFrame({"omega": 1.0, "pe_train": float("inf"), "pe_sim": 100.0, "seed": [0, 1],
                  "a_p": 1.0, "esm": [0.2, 0.4]}).to_parquet(esm)
    out = tmp_path / "document"
    results_doc.extract([tables / "claims.csv"], {"sorting": str(esm)}, out, {"sorting": []},
                        basedir=REPO, figures=["fig5_esm"])
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["tables"]["claims.csv"] == versions.table_versions("claims.csv")
    assert sorted(p.name for p in out.glob("*.csv")) == ["claims.csv", "esm.csv"]
    results_doc.write_document(out, tmp_path / "results.md", tmp_path / "results.html")
    text = (tmp_path / "results.md").read_text()
    assert "![fig5_esm](figures/fig5_esm.png)" in text and "| sorting | 1 | inf | 100 |" in text
    assert "<table>" in (tmp_path / "results.html").read_text()
    with pytest.raises(results_doc.RenderError, match="not a table of the document"):
        other = tmp_path / "other.csv"
        shutil.copy(tables / "claims.csv", other)
        results_doc.extract([other], {}, tmp_path / "x", {}, basedir=REPO)
