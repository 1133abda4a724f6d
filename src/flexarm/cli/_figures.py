"""Saving figures: the CLI picks the file backend (Agg) and writes each PNG; the library only draws.

The backend is chosen here, before anything imports ``matplotlib.pyplot`` (the library never does;
``MPLBACKEND`` set by the user wins).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["use_file_backend", "save_png", "DPI"]

#: Resolution of the PNGs the commands write [dots per inch].
DPI = 110


def use_file_backend() -> None:
    """Draw without a display: the Agg backend, unless ``MPLBACKEND`` names another."""
    import matplotlib

    if not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")


def save_png(fig, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` to the PNG ``path`` and release it."""
    use_file_backend()
    path = Path(path)
    fig.savefig(path, format="png", dpi=dpi)
    fig.clf()
    return path
