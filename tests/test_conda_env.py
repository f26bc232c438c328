"""workflow/envs/sabp.yaml installs this repository with the `workflow` extra wherever the
conda folder is.

Snakemake copies the env file into its conda folder and conda hands the pip section to pip
as a requirements file written there, run from there; the line names the repository by
${SABP_REPOSITORY}, which pip expands and the Snakefile sets. The test parses the line as
pip does, from an unrelated folder (pip's own parser; skipped where pip's internals differ).
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
ENV_FILE = ROOT / "workflow" / "envs" / "sabp.yaml"


def pip_lines() -> list[str]:
    env = yaml.safe_load(ENV_FILE.read_text())
    sections = [d["pip"] for d in env["dependencies"] if isinstance(d, dict) and "pip" in d]
    assert len(sections) == 1
    return sections[0]


def test_the_env_file_names_the_repository_by_a_variable_the_snakefile_sets():
    (line,) = pip_lines()
    assert line == "-e ${SABP_REPOSITORY}[workflow]"
    assert "workflow" in tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    snakefile = (ROOT / "Snakefile").read_text()
    setting = "os.environ.update(SABP_REPOSITORY=os.path.abspath(workflow.basedir))"
    assert setting in snakefile.splitlines()


def test_pip_reads_the_line_as_the_repository_with_the_workflow_extra(tmp_path, monkeypatch):
    pytest.importorskip("pip")
    try:
        from pip._internal.network.session import PipSession
        from pip._internal.req.constructors import install_req_from_parsed_requirement
        from pip._internal.req.req_file import parse_requirements
    except ImportError:  # pip's internals moved
        pytest.skip("pip's requirements parser is not where this test looks")
    conda_folder = tmp_path / "elsewhere" / "conda"  # as a --conda-prefix far from the repo
    conda_folder.mkdir(parents=True)
    requirements = conda_folder / "condaenv.test.requirements.txt"
    requirements.write_text("\n".join(pip_lines()) + "\n")
    monkeypatch.chdir(conda_folder)
    monkeypatch.setenv("SABP_REPOSITORY", os.fspath(ROOT))
    (parsed,) = parse_requirements(os.fspath(requirements), session=PipSession())
    req = install_req_from_parsed_requirement(parsed)
    assert req.editable
    assert req.extras == {"workflow"}
    assert req.link.file_path == os.fspath(ROOT)
