"""Earlier commits checked out beside this tree, for the benchmarks that compare with them."""

from __future__ import annotations

import contextlib
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@contextlib.contextmanager
def baseline_trees(revisions: list[str]) -> Iterator[dict[str, Path]]:
    """{revision: a temporary detached git worktree of it, ..., "this tree": REPO}, the
    worktrees removed on leaving (their ``sabp`` is what a child process puts first on
    sys.path)."""
    tmp = Path(tempfile.mkdtemp(prefix="sabp-baseline-"))
    trees = {}
    try:
        for rev in revisions:
            trees[rev] = tmp / rev
            subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach",
                            str(trees[rev]), rev], check=True, capture_output=True)
        yield {**trees, "this tree": REPO}
    finally:
        for path in trees.values():
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                            str(path)], check=False, capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
