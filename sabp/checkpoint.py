"""Checksummed, atomically written checkpoint files.

Format: the magic ``SABPCKP1``, the sha256 of the payload (32 bytes), then the payload: a
pickle of a dict that holds the run's ``fingerprint`` (numpy arrays and plain values; SB3's
holds torch tensors, which unpickle with torch). A truncated or corrupt file fails the
checksum and is skipped in favour of the previous one. Payloads written by ``torch.save``
(a zip: checkpoints before 2026-12-18) are read with torch; writing needs no torch, so that
a training job of our learner never imports it (about 2.3 CPU s).

Names: ``ckpt-<episode, 9 digits>-<first 16 hex digits of the fingerprint>.pt``, so runs of
different configurations in one folder never overwrite or prune each other's checkpoints.
Files named ``ckpt-<episode>.pt`` (written before the fingerprint was in the name) are still
read; their owner is known only from their payload.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
import re
import sys
from pathlib import Path
from typing import Any

from sabp.io import atomic_write_bytes

MAGIC = b"SABPCKP1"
_ZIP_MAGIC = b"PK\x03\x04"  # a torch.save payload is a zip file
TAG_LENGTH = 16  # hex digits of the fingerprint in the file name
_NAME = re.compile(rf"^ckpt-(\d{{9}})(?:-([0-9a-f]{{{TAG_LENGTH}}}))?\.pt$")


class CorruptCheckpoint(Exception):
    pass


def checkpoint_path(directory: str | os.PathLike, episode: int, fingerprint: str) -> Path:
    return Path(directory) / f"ckpt-{episode:09d}-{fingerprint[:TAG_LENGTH]}.pt"


def checkpoint_episode(path: str | os.PathLike) -> int:
    """The episode a checkpoint file was written at (from its name)."""
    return int(_NAME.match(Path(path).name).group(1))


def _name_tag(path: Path) -> str | None:
    """The fingerprint prefix in a checkpoint's name (None for the old, untagged names)."""
    return _NAME.match(path.name).group(2)


def save_checkpoint(directory: str | os.PathLike, episode: int, state: dict[str, Any],
                    keep: int) -> Path:
    """Write ``state`` (with its ``fingerprint``) and prune this run's own older checkpoints
    to the newest ``keep``; checkpoints of other configurations are never deleted."""
    fingerprint = state["fingerprint"]
    payload = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
    path = atomic_write_bytes(checkpoint_path(directory, episode, fingerprint),
                              MAGIC + hashlib.sha256(payload).digest() + payload)
    for old in own_checkpoints(directory, fingerprint)[keep:]:
        old.unlink(missing_ok=True)
    return path


def load_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    data = Path(path).read_bytes()
    if len(data) < 40 or data[:8] != MAGIC:
        raise CorruptCheckpoint(f"{path}: not a sabp checkpoint (bad header)")
    digest, payload = data[8:40], data[40:]
    if hashlib.sha256(payload).digest() != digest:
        raise CorruptCheckpoint(f"{path}: checksum mismatch (truncated or corrupt)")
    if payload[:4] == _ZIP_MAGIC:  # torch.save's format (the earlier checkpoints)
        import torch

        return torch.load(io.BytesIO(payload), weights_only=False)
    return pickle.loads(payload)


def list_checkpoints(directory: str | os.PathLike) -> list[Path]:
    """Checkpoint files of every configuration, newest (highest episode) first."""
    directory = Path(directory)
    if not directory.is_dir():
        return []
    found = [p for p in directory.iterdir() if _NAME.match(p.name)]
    return sorted(found, key=lambda p: (checkpoint_episode(p), p.name), reverse=True)


def own_checkpoints(directory: str | os.PathLike, fingerprint: str) -> list[Path]:
    """The checkpoint files of the run with ``fingerprint``, newest first: those whose name
    carries its tag, and old untagged ones whose payload holds its fingerprint."""
    tag = fingerprint[:TAG_LENGTH]
    out = []
    for path in list_checkpoints(directory):
        name_tag = _name_tag(path)
        if name_tag == tag or (name_tag is None and _payload_fingerprint(path) == fingerprint):
            out.append(path)
    return out


def _payload_fingerprint(path: Path) -> str | None:
    try:
        return load_checkpoint(path).get("fingerprint")
    except (CorruptCheckpoint, OSError):
        return None


def load_newest_valid(directory: str | os.PathLike, fingerprint: str) -> dict[str, Any] | None:
    """The newest checkpoint that passes the checksum and belongs to this run, else None.

    Corrupt files are reported on stderr and skipped. Checkpoints of another configuration
    are reported on stderr and kept (never resumed, never pruned by this run).
    """
    tag = fingerprint[:TAG_LENGTH]
    candidates = []
    for path in list_checkpoints(directory):
        if _name_tag(path) in (tag, None):
            candidates.append(path)
        else:
            _report_foreign(path)
    for path in candidates:
        try:
            state = load_checkpoint(path)
        except CorruptCheckpoint as err:
            print(f"sabp: skipping checkpoint: {err}", file=sys.stderr)
            continue
        if state.get("fingerprint") != fingerprint:
            _report_foreign(path)
            continue
        return state
    return None


def _report_foreign(path: Path) -> None:
    print(f"sabp: skipping checkpoint {path}: made with another configuration (kept; "
          "delete it if that configuration is not needed any more)", file=sys.stderr)
