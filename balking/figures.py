"""Saving the notebooks' figures and tables: fixed style, fixed bytes, no half-written files.

Figures go to `<out>/figures/<label>.png` and `.pdf`, their tables to `<out>/data/<label>.csv`,
where `<out>` is `$BALKING_OUTPUT` when set, else `balking-output/` in the current folder.
Only `make figures` writes the repository's own `figures/` and `data/` (it points
`BALKING_OUTPUT` to a fresh folder and moves the files in once the notebook succeeded).
Each file is written to a uniquely named temporary file beside its target
(`.<name>.<random>.tmp`) and renamed into place, so a failed run leaves no partial file
and two processes saving the same label both succeed.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import matplotlib as mpl
import matplotlib.pyplot as plt
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
"""The folder holding `balking/` (the repository root of a checkout)."""

PALETTE = {"TL": "#0072B2", "IL-U": "#E69F00", "IL-O": "#009E73", "FIFO": "#D55E00",
           "SJF": "#CC79A7", "Naor": "#56B4E9", "always-balk": "#999999",
           "optimal": "#000000"}
"""Colour of each model (Okabe-Ito, colour-blind safe)."""

_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
             "svg": {"Date": None}}


def output_root() -> Path:
    """Where figures/ and data/ are written: `$BALKING_OUTPUT`, else ./balking-output."""
    folder = os.environ.get("BALKING_OUTPUT")
    return Path(folder) if folder else Path.cwd() / "balking-output"


def style() -> None:
    """The figures' common look: readable fonts, colour-blind-safe cycle, fixed hashes."""
    mpl.rcParams.update({
        "figure.figsize": (6.4, 4.0), "figure.dpi": 100, "savefig.dpi": 150,
        "font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 9,
        "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
        "axes.spines.right": False, "svg.hashsalt": "balking",
        "axes.prop_cycle": mpl.cycler(color=list(PALETTE.values())),
    })


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()
"""Mode of a saved file: what `open` would give (mkstemp's files are private)."""

Writer = Callable[[Path], None]


def _atomic(files: list[tuple[Path, Writer]]) -> None:
    """Write each (path, writer) pair to a temporary file beside `path`, then rename them
    all into place; on a failure of any writer, remove the temporary files and leave
    every target as it was."""
    temps = []
    try:
        for path, write in files:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            os.close(fd)
            temps.append(Path(name))
            os.chmod(name, _FILE_MODE)
            write(temps[-1])
        for path, _ in files:
            os.replace(temps.pop(0), path)
    finally:
        for tmp in temps:
            tmp.unlink(missing_ok=True)


def _figure_writer(fig, ext: str) -> Writer:
    return lambda path: fig.savefig(path, format=ext, bbox_inches="tight",
                                    metadata=_METADATA[ext])


def _table_writer(data: pd.DataFrame) -> Writer:
    return lambda path: data.to_csv(path, index=False, float_format="%.6g")


def save(fig, label: str, data: pd.DataFrame | None = None) -> list[Path]:
    """Save `fig` as figures/<label>.png and .pdf, and `data` as data/<label>.csv: all of
    them, or (on an error) none."""
    root = output_root()
    files = [(root / "figures" / f"{label}.{ext}", _figure_writer(fig, ext))
             for ext in ("png", "pdf")]
    if data is not None:
        files.append((root / "data" / f"{label}.csv", _table_writer(data)))
    _atomic(files)
    plt.close(fig)
    return [path for path, _ in files]


def save_table(data: pd.DataFrame, label: str) -> Path:
    """Save `data` as data/<label>.csv (floats to 6 significant digits)."""
    path = output_root() / "data" / f"{label}.csv"
    _atomic([(path, _table_writer(data))])
    return path
