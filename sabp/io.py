"""Atomic file writes and Parquet files with provenance metadata.

Every file is written to a temporary name in the target directory and renamed into place,
so a killed job never leaves a file that looks complete; the temporary files a killed write
leaves behind (``.<name>.XXXXXXXX.tmp``) are removed by the next write of the same target.
Parquet files carry a JSON provenance record under the schema metadata key ``sabp`` (see
``read_provenance``); ``read_parquet`` names an unreadable file and the fix in one line.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from sabp import __version__

PROVENANCE_KEY = b"sabp"


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temporary file onto ``path``.

    Temporaries of earlier writes of the same ``path`` (left by a killed process) are deleted
    first; those of other targets are never touched. One writer per target is assumed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    remove_stale_temporaries(path, keep=Path(tmp))
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are shared data
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def temporary_pattern(path: str | os.PathLike) -> re.Pattern[str]:
    """Names of the temporaries ``atomic_write`` makes for ``path``: ``.<name>.<8 chars>.tmp``
    (``tempfile.mkstemp``'s random part), so ``a.png``'s never match ``a.png.x``'s."""
    return re.compile(rf"^\.{re.escape(Path(path).name)}\.[a-z0-9_]{{8}}\.tmp$")


def remove_stale_temporaries(path: str | os.PathLike, keep: Path | None = None) -> list[Path]:
    """Delete the temporaries of ``path`` that a killed write left (all but ``keep``)."""
    path = Path(path)
    pattern = temporary_pattern(path)
    removed = []
    for p in path.parent.iterdir():
        if pattern.match(p.name) and (keep is None or p.name != keep.name):
            p.unlink(missing_ok=True)
            removed.append(p)
    if removed:
        print(f"sabp: removed {len(removed)} temporary file(s) of an interrupted write of "
              f"{path}", file=sys.stderr)
    return removed


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)

    return atomic_write(path, _write)


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_bytes(path, text.encode())


def provenance(**fields: Any) -> dict[str, Any]:
    """A provenance record: the given fields plus the package version."""
    return {"sabp_version": __version__, **fields}


def provenance_json(metadata: dict[str, Any] | None = None) -> bytes:
    """The provenance record ``write_parquet`` stores for ``metadata`` (canonical JSON)."""
    return json.dumps(provenance(**(metadata or {})), default=_json_default,
                      sort_keys=True).encode()


def write_parquet(df: pd.DataFrame, path: str | os.PathLike,
                  metadata: dict[str, Any] | None = None) -> Path:
    """Write ``df`` atomically, with ``metadata`` (JSON) under the schema key ``sabp``."""
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[PROVENANCE_KEY] = provenance_json(metadata)
    table = table.replace_schema_metadata(meta)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def write_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray],
              metadata: dict[str, Any]) -> Path:
    """Write ``arrays`` and ``metadata`` (canonical JSON, as the uint8 entry ``metadata_json``;
    numpy scalars as floats) to an ``.npz`` file atomically: the policies' and the noise
    optima's files."""
    entries = {**arrays, "metadata_json": np.frombuffer(
        json.dumps(metadata, sort_keys=True, default=float).encode(), dtype=np.uint8)}

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **entries)

    return atomic_write(path, write)


def is_current(path: str | os.PathLike, metadata: dict[str, Any],
               inputs: Iterable[str | os.PathLike] = ()) -> bool:
    """Whether ``path`` is the file ``write_parquet(..., path, metadata)`` would write now:
    a readable Parquet file whose provenance is ``metadata``'s record (the package version
    aside: the stages' code versions, in ``metadata``, say when results change), not older
    than any of ``inputs`` (Snakemake's own criteria: the same settings, the same input
    files, no input modified after it). A missing or unreadable file is not current."""
    try:
        stored = (pq.read_schema(path).metadata or {}).get(PROVENANCE_KEY)
        mtime = os.stat(path).st_mtime_ns
        record = json.loads(stored) if stored is not None else None
    except (OSError, pa.ArrowException, ValueError):
        return False
    if not isinstance(record, dict):
        return False
    record.pop("sabp_version", None)
    wanted = json.loads(provenance_json(metadata))
    wanted.pop("sabp_version", None)
    if record != wanted:
        return False
    return all(os.stat(p).st_mtime_ns <= mtime for p in inputs)


class CorruptFile(ValueError):
    """A result file that cannot be read; the message names it and the fix."""


def read_parquet(path: str | os.PathLike, **kwargs: Any) -> pd.DataFrame:
    """``pandas.read_parquet``, but an unreadable (truncated, corrupt) file raises
    ``CorruptFile`` with a one-line message: the file and the fix (delete it and rerun)."""
    try:
        return pd.read_parquet(path, **kwargs)
    except FileNotFoundError:
        raise
    except (pa.ArrowException, OSError) as err:
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise CorruptFile(f"corrupt result file {path} ({type(err).__name__}: {reason}); "
                          "delete it and rerun to recompute it") from None


def read_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """The provenance record of a Parquet file written by ``write_parquet``."""
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[PROVENANCE_KEY])


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "item"):
        return obj.item()
    if isinstance(obj, (set, tuple)):
        return list(obj)
    return str(obj)


def script_log(path: str, mode: str = "w") -> None:
    """Send a workflow script's stdout and stderr to its rule's log file; a ``CorruptFile``
    (an unreadable input) ends the script with its one-line message instead of a traceback."""
    sys.stdout = sys.stderr = open(path, mode, buffering=1)  # noqa: SIM115

    def hook(exc_type, exc, tb) -> None:
        if issubclass(exc_type, CorruptFile):
            print(f"sabp: error: {exc}", file=sys.stderr)
        else:
            sys.__excepthook__(exc_type, exc, tb)

    sys.excepthook = hook
