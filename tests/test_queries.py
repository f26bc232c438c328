"""The queries of docs/workflow.md, "Querying the rollouts", run as they are written there.

The code blocks are read from the document (so the document cannot drift from what is
tested) and run from a folder whose results/rollouts/ is written by the workflow's own
rollout code (`sabp.rollout.write_rollouts`, the paths of `sabp.workflow_grid`) for every
rollout of config/tiny.yaml, with a torch-free constant policy. The pyarrow query always
runs; DuckDB and polars are not dependencies of the project, so theirs run only where those
packages are installed (`pip install duckdb polars`).
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest
import yaml

import sabp.workflow_grid as wg
from sabp.params import PhysicsParams
from sabp.rollout import write_rollouts
from tests.conftest import REPO, constant_policy

DOC = REPO / "docs" / "workflow.md"
SECTION = "## Querying the rollouts"
TINY = yaml.safe_load((REPO / "config" / "tiny.yaml").read_text())
KEYS = ["omega", "pe_train", "seed", "pe_sim", "a_p"]
COLUMNS = [*KEYS, "n", "n_wall", "T_w_mean"]


def doc_blocks() -> dict[str, str]:
    """The section's code blocks by client, named by each block's first line (`# polars`)."""
    text = DOC.read_text()
    section = text[text.index(SECTION):]
    section = section[:section.index("\n## ", len(SECTION))]
    blocks = {}
    for code in re.findall(r"^```\w+\n(.*?)^```", section, re.S | re.M):
        first = code.split("\n", 1)[0]
        client = re.match(r"(?:--|#)\s*(\w+)", first)
        assert client, f"a query block of {DOC.name} names no client on its first line: {first}"
        blocks[client.group(1).lower()] = code
    assert set(blocks) == {"duckdb", "polars", "pyarrow"}, sorted(blocks)
    return blocks


@pytest.fixture(scope="module")
def rollouts(tmp_path_factory) -> tuple[Path, pd.DataFrame]:
    """A results/ folder with the rollouts of config/tiny.yaml, and the table the queries
    should give, computed file by file."""
    root = tmp_path_factory.mktemp("queries")
    physics = PhysicsParams.from_dict(TINY["physics"])
    policy = str(constant_policy(physics).save(root / "policy.npz"))
    keys = wg.rollout_keys(TINY)
    targets = [(str(root / wg.rollout_file(k)), k.keys) for k in keys]
    write_rollouts(policy, targets, physics, TINY["rollout"], code_version=0,
                   log=lambda _: None)
    rows = []
    for key, (path, _) in zip(keys, targets, strict=True):
        if key.group.noise_scaling != wg.FIXED:
            continue  # under results/rollouts_stokes: not part of results/rollouts
        t = pq.read_table(path).to_pandas()
        rows.append({**{k: key.keys[k] for k in KEYS}, "n": len(t),
                     "n_wall": int(t["reached_wall"].sum()), "T_w_mean": t["T_w"].mean()})
    expected = pd.DataFrame(rows).sort_values(KEYS, ignore_index=True)
    # a run of a study with a parameter axis beside them, one folder deeper: the five-key
    # glob leaves it out (DuckDB and polars would stop at the mix of depths)
    fixed = next(k for k in keys if k.group.noise_scaling == wg.FIXED)
    group = Path(root / wg.rollout_file(fixed)).parents[1]  # .../seed=0/pe_sim=...
    shutil.copytree(group, group.parent / "barrier_strength=0.7" / group.name)
    return root, expected


def check(table: pd.DataFrame, expected: pd.DataFrame) -> None:
    assert list(table.columns) == COLUMNS
    # the keys are numbers, not the paths' text: Pe = inf among them
    for k in KEYS:
        numeric = pd.api.types.is_integer_dtype if k == "seed" else pd.api.types.is_float_dtype
        assert numeric(table[k]), (k, table[k].dtype)
    assert math.inf in set(table["pe_sim"]) and math.inf in set(table["pe_train"])
    assert len(table) == len(expected)  # one row per rollout file of results/rollouts
    pd.testing.assert_frame_equal(table.reset_index(drop=True), expected, check_dtype=False)


def test_the_fixture_is_a_real_rollout_set(rollouts):
    """The comparison means something: several runs and Pe_sim, arrivals and misses."""
    _, expected = rollouts
    assert len(expected) == 9  # the fixed-scaling radius files of the tiny config
    assert (expected["n"] == TINY["rollout"]["trajectories"]).all()
    assert expected["pe_sim"].nunique() == 2 and expected["pe_train"].nunique() == 3
    assert expected["n_wall"].sum() > 0


def test_pyarrow_query(rollouts, monkeypatch):
    root, expected = rollouts
    monkeypatch.chdir(root)
    ns: dict = {}
    exec(doc_blocks()["pyarrow"], ns)
    check(ns["table"].to_pandas(), expected)


def test_pyarrow_reads_the_pe_keys_as_text(rollouts):
    """Why the queries cast: hive discovery types `inf` as text (the docs' claim)."""
    root, _ = rollouts
    schema = ds.dataset(root / "results" / "rollouts", format="parquet",
                        partitioning="hive").schema
    assert schema.field("pe_sim").type == pa.string()
    assert schema.field("pe_train").type == pa.string()


def test_duckdb_query(rollouts, monkeypatch):
    duckdb = pytest.importorskip("duckdb")
    root, expected = rollouts
    monkeypatch.chdir(root)
    check(duckdb.sql(doc_blocks()["duckdb"]).df(), expected)


def test_polars_query(rollouts, monkeypatch):
    pytest.importorskip("polars")
    root, expected = rollouts
    monkeypatch.chdir(root)
    ns: dict = {}
    exec(doc_blocks()["polars"], ns)
    check(ns["table"].to_pandas(), expected)
