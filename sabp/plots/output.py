"""Writing a drawn figure: ``<stem>.png`` and ``<stem>.pdf``, atomically, then closed."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt

from sabp.io import atomic_write
from sabp.plots.style import rc, with_defaults


def stem_of(out_stem: str | os.PathLike) -> Path:
    """The stem without a .png/.pdf suffix (other dots are kept)."""
    p = Path(out_stem)
    if p.suffix.lower() in (".png", ".pdf"):
        p = p.with_suffix("")
    return p


def save(fig: plt.Figure, out_stem: str | os.PathLike,
         settings: dict[str, Any] | None = None) -> list[Path]:
    """Write <stem>.png and <stem>.pdf (names keep any dots in the stem), close ``fig``."""
    s = with_defaults(settings)
    stem = stem_of(out_stem)
    paths = []
    with plt.rc_context(rc(s)):
        for ext, meta in (("png", {"Software": None}), ("pdf", {"CreationDate": None})):
            path = stem.parent / f"{stem.name}.{ext}"

            def _write(tmp: str, ext: str = ext, meta: dict = meta) -> None:
                fig.savefig(tmp, format=ext, dpi=s["dpi"], metadata=meta)

            paths.append(atomic_write(path, _write))
    plt.close(fig)
    return paths
