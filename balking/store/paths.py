"""Where the package reads and writes: the repository root and the output folder."""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
"""The folder holding `balking/` (the repository root of a checkout)."""


def output_root() -> Path:
    """Where figures/ and data/ are written.

    Returns
    -------
    pathlib.Path
        `$BALKING_OUTPUT` when it is set, else `balking-output/` in the current folder.
    """
    folder = os.environ.get("BALKING_OUTPUT")
    return Path(folder) if folder else Path.cwd() / "balking-output"


__all__ = ["ROOT", "output_root"]
