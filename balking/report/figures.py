"""The notebooks' figures: their style, seaborn plots of per-seed frames, and saving them
and their tables with fixed bytes and no half-written files.

`bars` and `mean_line` draw a mean over the rows of a tidy frame (one row per seed) with
error bars or a band of +-1 standard error of the mean (seaborn's `errorbar="se"`: no
bootstrap, so no randomness in the bytes).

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
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

try:
    import matplotlib as mpl
    import matplotlib.pyplot as plt
    import seaborn as sns
except ImportError as missing:
    raise ImportError(f"balking.report.figures draws with matplotlib and seaborn, the "
                      f"'figures' extra ({missing}): pip install \"balking[figures]\"",
                      name=missing.name) from missing

from ..agents import registry
from ..store.paths import output_root

OPTIMUM_COLOUR = "#000000"
"""The colour of the exact optimum ("optimal"), drawn beside the models."""


def palette() -> dict[str, str]:
    """The colour of each model and of the optimum, as the figures draw them now.

    Returns
    -------
    dict of str to str
        Each registered model's colour (`balking.agents.registry.colours`; the built-in
        ones Okabe-Ito, colour-blind safe), in the order they were registered, then
        "optimal": `OPTIMUM_COLOUR`.
    """
    return registry.colours() | {"optimal": OPTIMUM_COLOUR}


class _Palette(Mapping):
    """`palette()` as a read-only mapping read afresh at every access."""

    def __getitem__(self, name: str) -> str:
        return palette()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(palette())

    def __len__(self) -> int:
        return len(palette())

    def __repr__(self) -> str:
        return f"PALETTE({palette()!r})"


PALETTE = _Palette()
"""Colour of each model by name, and of the optimum: `palette()` as a mapping, so that a
model registered after this module was imported has its colour too."""

_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
             "svg": {"Date": None}}



def style() -> None:
    """The figures' common look: readable fonts, colour-blind-safe cycle, fixed hashes."""
    mpl.rcParams.update({
        "figure.figsize": (6.4, 4.0), "figure.dpi": 100, "savefig.dpi": 150,
        "font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 9,
        "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
        "axes.spines.right": False, "svg.hashsalt": "balking",
        "axes.prop_cycle": mpl.cycler(color=list(palette().values())),
    })


def bars(ax, data: pd.DataFrame, y: str, order, *, x: str = "model", apart=(),
         apart_label: str = "beyond the paper") -> None:
    """Bars of the mean of `y` per value of `x` over the rows of `data`, +-1 SEM.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    data : pandas.DataFrame
        One row per observation (a seed), with the columns `x` and `y`.
    y : str
        The column averaged.
    order : iterable
        The values of `x` drawn, left to right; rows with other values are left out.
        Their colours are those of `PALETTE`.
    x : str, default "model"
        The column of the bars' names.
    apart : collection, default ()
        Values of `x` drawn hatched, after a gap and a dotted line.
    apart_label : str, default "beyond the paper"
        The text above the bars `apart`.
    """
    order = list(order)
    positions = np.arange(len(order)) + 0.6 * np.cumsum([v in apart for v in order])
    shown = data[data[x].isin(order)]
    drawn = len(ax.containers)
    sns.barplot(data=shown.assign(position=shown[x].map(dict(zip(order, positions)))),
                x="position", y=y, hue=x, hue_order=order, native_scale=True, dodge=False,
                palette=palette(), saturation=1, errorbar="se", capsize=0.25, edgecolor="black",
                linewidth=0.6, err_kws={"color": "black", "linewidth": 1.2}, legend=False,
                ax=ax)
    for name, container in zip(order, ax.containers[drawn:]):
        for patch in container:
            patch.set_hatch("//" if name in apart else None)
    ax.set_xticks(positions, order)
    ax.set_xlabel("")
    extra = [at for v, at in zip(order, positions) if v in apart]
    if extra:
        ax.axvline(min(extra) - 0.8, color="grey", linestyle=":", linewidth=1)
        ax.text(np.mean(extra), 1.0, apart_label, ha="center", va="bottom",
                transform=ax.get_xaxis_transform(), fontsize=9, color="dimgrey")


def mean_line(ax, data: pd.DataFrame, x: str, y: str, colour, label: str, *,
              error_bars: bool = False, **style) -> None:
    """The mean of `y` over the rows of `data` at each `x`, with a band of +-1 SEM.

    Drawn as ``seaborn.lineplot(errorbar="se")`` draws it, from one pandas aggregation
    rather than seaborn's one per `x` (which takes seconds for a learning curve's
    thousands of episodes). Labels the axes (unless labelled) and draws the legend.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    data : pandas.DataFrame
        One row per observation, with the columns `x` and `y`.
    x, y : str
        The columns of the horizontal axis and of the value averaged.
    colour : color
        The line's colour (unless `style` gives one).
    label : str
        The line's legend entry.
    error_bars : bool, default False
        Error bars at each `x` instead of a band.
    **style
        Keywords of ``Axes.plot`` for the line.
    """
    stats = data.groupby(x)[y].agg(["mean", "sem"])
    at, mean, sem = stats.index.to_numpy(), stats["mean"].to_numpy(), stats["sem"].to_numpy()
    (line,) = ax.plot(at, mean, **{"color": colour, "label": label, "markeredgewidth": 0.75,
                                   "markeredgecolor": "w", **style})
    if error_bars:
        ax.errorbar(at, mean, yerr=sem, linestyle="", color=line.get_color(), capsize=3)
    else:
        ax.fill_between(at, mean - sem, mean + sem, color=line.get_color(), alpha=0.25,
                        linewidth=0)
    ax.set_xlabel(ax.get_xlabel() or x)
    ax.set_ylabel(ax.get_ylabel() or y)
    ax.legend()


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
    them, or (on an error) none; then close `fig`.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    label : str
        The files' name, without extension.
    data : pandas.DataFrame, optional
        The figure's table (floats to 6 significant digits).

    Returns
    -------
    list of pathlib.Path
        The files written, under `balking.store.paths.output_root`.
    """
    root = output_root()
    files = [(root / "figures" / f"{label}.{ext}", _figure_writer(fig, ext))
             for ext in ("png", "pdf")]
    if data is not None:
        files.append((root / "data" / f"{label}.csv", _table_writer(data)))
    _atomic(files)
    plt.close(fig)
    return [path for path, _ in files]


def save_table(data: pd.DataFrame, label: str) -> Path:
    """Save `data` as data/<label>.csv (floats to 6 significant digits), atomically.

    Parameters
    ----------
    data : pandas.DataFrame
        The table.
    label : str
        The file's name, without extension.

    Returns
    -------
    pathlib.Path
        The file written, under `balking.store.paths.output_root`.
    """
    path = output_root() / "data" / f"{label}.csv"
    _atomic([(path, _table_writer(data))])
    return path
