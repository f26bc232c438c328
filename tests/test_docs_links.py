"""A reader's walk has no dead link: every relative link of README.md, CHANGELOG.md,
config/README.md and docs/ (the records included) names a file of the repository, and every
#anchor a heading of that file; the version means something: the package's version is the
CHANGELOG's newest entry, which lists today's code versions (sabp/versions.py)."""

from __future__ import annotations

import re
import tomllib

import pytest

from sabp import versions
from tests.conftest import REPO

DOCS = [REPO / "README.md", REPO / "CHANGELOG.md", REPO / "config" / "README.md",
        *sorted((REPO / "docs").rglob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def anchors(path) -> set[str]:
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            text = line.lstrip("#").strip().lower()
            out.add(re.sub(r"[^\w\- ]", "", text).replace(" ", "-"))
    return out


def links(doc) -> list[str]:
    text = re.sub(r"```.*?```", "", doc.read_text(), flags=re.S)  # code is not a link
    return [m for m in LINK.findall(text) if not re.match(r"^[a-z]+:", m)]


@pytest.mark.parametrize("doc", DOCS, ids=[str(d.relative_to(REPO)) for d in DOCS])
def test_every_relative_link_resolves(doc):
    dead = []
    for link in links(doc):
        target, _, anchor = link.partition("#")
        path = (doc.parent / target).resolve() if target else doc
        if target.startswith("../results/") or target.startswith("figures/"):
            continue  # the workflow's outputs (results/figures), made by a run
        if not path.exists():
            dead.append(link)
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            dead.append(link)
    assert dead == [], f"{doc.relative_to(REPO)}: dead links {dead}"


def test_the_version_is_the_changelogs_newest_with_todays_code_versions():
    version = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    changelog = (REPO / "CHANGELOG.md").read_text()
    newest = re.search(r"^## \[(\d+\.\d+\.\d+)\].*?(?=^## \[|\Z)", changelog, re.S | re.M)
    assert newest and newest.group(1) == version
    listed = dict(re.findall(r"\b([A-Z_]+) (\d+)\b", newest.group(0).split("Code versions:")[1]
                             .split("(")[0]))
    assert {k: int(v) for k, v in listed.items()} == versions.current(), (
        "a code version changed: add a CHANGELOG entry and bump the package version")
