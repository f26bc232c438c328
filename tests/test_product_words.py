"""The product's text speaks of the product, not of how it was developed.

README.md, CHANGELOG.md and the text files under config/, docs/, workflow/, sabp/ and
benchmarks/ must not name development sessions ("session 7") or tracker issues ("issue 23",
"issue #23"): a reader cannot look either up. Provenance is a commit and a machine. The test
lists every hit as file:line.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FILES = ["README.md", "CHANGELOG.md"]
FOLDERS = ["config", "docs", "workflow", "sabp", "benchmarks"]
SUFFIXES = {".md", ".py", ".yaml", ".smk", ".rst", ".j2", ".toml", ".cff"}
WORDS = [re.compile(r"\bsessions?\b", re.IGNORECASE),
         re.compile(r"\bissues? #?\d+\b", re.IGNORECASE)]


def product_files() -> list[Path]:
    files = [ROOT / name for name in FILES if (ROOT / name).is_file()]
    for folder in FOLDERS:
        files += sorted(p for p in (ROOT / folder).rglob("*")
                        if p.is_file() and p.suffix in SUFFIXES
                        and "__pycache__" not in p.parts)
    return files


def hits(path: Path) -> list[str]:
    found = []
    text = path.read_text(encoding="utf-8", errors="replace")
    for number, line in enumerate(text.splitlines(), start=1):
        for word in WORDS:
            for match in word.finditer(line):
                found.append(f"{path.relative_to(ROOT)}:{number}: {match.group(0)!r}")
    return found


def test_the_scan_sees_the_product():
    names = {p.relative_to(ROOT).as_posix() for p in product_files()}
    assert "README.md" in names
    assert "config/config.yaml" in names
    assert "sabp/cli.py" in names
    assert "workflow/envs/sabp.yaml" in names


def test_the_patterns():
    for text in ("Session 13", "sessions 5 and 6", "issue 23", "Issue #27", "issues 23"):
        assert any(w.search(text) for w in WORDS), text
    for text in ("possession", "issued 3", "an issue of 2 kinds", "tissue 4"):
        assert not any(w.search(text) for w in WORDS), text


def test_no_development_history_words():
    found = [hit for path in product_files() for hit in hits(path)]
    assert not found, (f"{len(found)} development-history words (name the commit and the "
                       "machine instead):\n" + "\n".join(found))
