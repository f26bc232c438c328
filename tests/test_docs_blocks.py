"""The code blocks of the reference documents run as they are written there: every Python
block (each in a fresh namespace, from a folder without results where it needs none) and
every YAML block of docs/workflow.md's parameter axes as a study the workflow accepts. The
queries of docs/workflow.md run in tests/test_queries.py (they need rollout files); the
README's and config/README.md's commands in .ci/readme-commands.sh."""

from __future__ import annotations

import re

import pytest
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from tests.conftest import REPO

# blocks that read a run's files: tests/test_queries.py runs them on rollout files
NEEDS_RESULTS = ("# polars", "# pyarrow")


def blocks(language: str) -> list[tuple[str, str]]:
    """(document, code) of every ```language block of docs/*.md."""
    out = []
    for doc in sorted((REPO / "docs").glob("*.md")):
        for code in re.findall(rf"^```{language}\n(.*?)^```", doc.read_text(), re.S | re.M):
            out.append((doc.name, code))
    return out


PYTHON = [b for b in blocks("python") if not b[1].startswith(NEEDS_RESULTS)]


@pytest.mark.parametrize(("doc", "code"), PYTHON, ids=[f"{d}:{i}" for i, (d, _) in
                                                       enumerate(PYTHON)])
def test_a_python_block_runs(doc, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if "gymnasium" in code:
        pytest.importorskip("gymnasium")
    exec(compile(code, doc, "exec"), {"__name__": "__doc__"})


def test_the_python_blocks_are_found():
    assert {d for d, _ in PYTHON} >= {"astar.md", "envs.md"}


def test_a_yaml_study_block_is_a_study_the_workflow_accepts():
    studies = [yaml.safe_load(code)["studies"] for doc, code in blocks("yaml")
               if "studies:" in code]
    assert studies
    for spec in studies:
        config = {"physics": {}, "training": {}, "rollout": {"trajectories": 10},
                  "studies": sabp_config.coerce_numbers(spec)}
        sabp_config.check_config(config)
        assert wg.rollout_keys(config)


def shell_commands(path) -> list[str]:
    """The commands of a Markdown file's ```sh / ```bash blocks: comments cut, continued
    lines joined, `export` lines (settings of the reader's cluster) left out."""
    out = []
    text = path.read_text()
    for code in re.findall(r"^```(?:sh|bash)\n(.*?)^```", text, re.S | re.M):
        code = re.sub(r"\\\n\s*", "", code)
        for line in code.splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line and not line.startswith(("#", "export ")):
                out.append(line)
    return out


SHELL_DOCS = [REPO / "README.md", REPO / "docs" / "workflow.md", REPO / "docs" / "cluster.md"]


@pytest.mark.parametrize("path", SHELL_DOCS, ids=[p.name for p in SHELL_DOCS])
def test_every_shell_command_of_the_docs_is_run_by_the_readme_check(path):
    """.ci/readme-commands.sh (run by .ci/run) runs each command of these blocks, as written
    or as a dry run; .ci/run itself makes the tests' install and runs `pytest`; the results
    document's copy after a run (`cp`, `python -m sabp.results_doc`) is the render that
    tests/test_results_doc.py checks."""
    script = "".join(re.sub(r"\\\n\s*", "", (REPO / ".ci" / name).read_text())
                     for name in ("readme-commands.sh", "run"))
    commands = shell_commands(path)
    assert commands
    venv = "python3 -m venv .venv && . .venv/bin/activate && "
    missing = [c for c in commands if c != "pytest" and c not in script
               and c.removeprefix(venv) not in script
               and not c.startswith(("cp results/document", "python -m sabp.results_doc"))]
    assert missing == [], f"{path.name}: commands .ci/readme-commands.sh does not run"
