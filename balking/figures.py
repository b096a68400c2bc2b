"""Saving the notebooks' figures and tables: fixed style, fixed bytes, no half-written files.

Figures go to `<out>/figures/<label>.png` and `.pdf`, their tables to `<out>/data/<label>.csv`,
where `<out>` is the repository root, or `$BALKING_OUTPUT` when set (the tests point it to a
temporary folder). Each file is written beside its target and renamed into place, so a
failed run leaves no partial file.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib as mpl
import matplotlib.pyplot as plt
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
"""The repository root (the folder holding `balking/`)."""

PALETTE = {"TL": "#0072B2", "IL-U": "#E69F00", "IL-O": "#009E73", "FIFO": "#D55E00",
           "SJF": "#CC79A7", "Naor": "#56B4E9", "always-balk": "#999999",
           "optimal": "#000000"}
"""Colour of each model (Okabe-Ito, colour-blind safe)."""

_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
             "svg": {"Date": None}}


def output_root() -> Path:
    """Where figures/ and data/ are written."""
    return Path(os.environ.get("BALKING_OUTPUT", ROOT))


def style() -> None:
    """The figures' common look: readable fonts, colour-blind-safe cycle, fixed hashes."""
    mpl.rcParams.update({
        "figure.figsize": (6.4, 4.0), "figure.dpi": 100, "savefig.dpi": 150,
        "font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 9,
        "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
        "axes.spines.right": False, "svg.hashsalt": "balking",
        "axes.prop_cycle": mpl.cycler(color=list(PALETTE.values())),
    })


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def save(fig, label: str, data: pd.DataFrame | None = None) -> list[Path]:
    """Save `fig` as figures/<label>.png and .pdf, and `data` as data/<label>.csv."""
    root = output_root()
    paths = []
    for ext in ("png", "pdf"):
        path = root / "figures" / f"{label}.{ext}"
        _atomic(path, lambda p, ext=ext: fig.savefig(p, format=ext, bbox_inches="tight",
                                                      metadata=_METADATA[ext]))
        paths.append(path)
    if data is not None:
        paths.append(save_table(data, label))
    plt.close(fig)
    return paths


def save_table(data: pd.DataFrame, label: str) -> Path:
    """Save `data` as data/<label>.csv (floats to 6 significant digits)."""
    path = output_root() / "data" / f"{label}.csv"
    _atomic(path, lambda p: data.to_csv(p, index=False, float_format="%.6g"))
    return path
