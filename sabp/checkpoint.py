"""Checksummed, atomically written checkpoint files.

Format: the magic ``SABPCKP1``, the sha256 of the payload (32 bytes), then the payload (a
``torch.save`` of a dict). A truncated or corrupt file fails the checksum and is skipped in
favour of the previous one.
"""

from __future__ import annotations

import hashlib
import io
import os
import re
import sys
from pathlib import Path
from typing import Any

from sabp.io import atomic_write_bytes

MAGIC = b"SABPCKP1"
_NAME = re.compile(r"^ckpt-(\d{9})\.pt$")


class CorruptCheckpoint(Exception):
    pass


def checkpoint_path(directory: Path, episode: int) -> Path:
    return Path(directory) / f"ckpt-{episode:09d}.pt"


def save_checkpoint(directory: str | os.PathLike, episode: int, state: dict[str, Any],
                    keep: int) -> Path:
    import torch

    buf = io.BytesIO()
    torch.save(state, buf)
    payload = buf.getvalue()
    path = atomic_write_bytes(checkpoint_path(Path(directory), episode),
                              MAGIC + hashlib.sha256(payload).digest() + payload)
    for old in list_checkpoints(directory)[keep:]:
        old.unlink(missing_ok=True)
    return path


def load_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    import torch

    data = Path(path).read_bytes()
    if len(data) < 40 or data[:8] != MAGIC:
        raise CorruptCheckpoint(f"{path}: not a sabp checkpoint (bad header)")
    digest, payload = data[8:40], data[40:]
    if hashlib.sha256(payload).digest() != digest:
        raise CorruptCheckpoint(f"{path}: checksum mismatch (truncated or corrupt)")
    return torch.load(io.BytesIO(payload), weights_only=False)


def list_checkpoints(directory: str | os.PathLike) -> list[Path]:
    """Checkpoint files, newest (highest episode) first."""
    directory = Path(directory)
    if not directory.is_dir():
        return []
    found = [p for p in directory.iterdir() if _NAME.match(p.name)]
    return sorted(found, key=lambda p: p.name, reverse=True)


def load_newest_valid(directory: str | os.PathLike, fingerprint: str) -> dict[str, Any] | None:
    """The newest checkpoint that passes the checksum and belongs to this run, else None.

    Corrupt files and checkpoints of another configuration are reported on stderr and skipped.
    """
    for path in list_checkpoints(directory):
        try:
            state = load_checkpoint(path)
        except CorruptCheckpoint as err:
            print(f"sabp: skipping checkpoint: {err}", file=sys.stderr)
            continue
        if state.get("fingerprint") != fingerprint:
            print(f"sabp: skipping checkpoint {path}: made with another configuration",
                  file=sys.stderr)
            continue
        return state
    return None
