"""The arguments every run takes, and their checks: seeds, episodes, noise.

`train`, `evaluate` (`balking.simulation.runners`) and the step-by-step driver
(`balking.simulation.external`) check their arguments here, so that each refuses the same
inputs with the same message, before anything is allocated.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sized

from ..model import kernel
from ..model.checks import check_choice, check_memory, int_text, is_int, is_real

COUNTS = ("joins", "balks", "failures", "decisions", "max_in_system", "tasks_done")
"""The metrics that are counts: integer columns in a result table."""


NOISE_SCALES = ("half-width", "stdev")
"""What a noise level a means: the half-width of the uniform factor 1 + U(-a, a), or its
standard deviation (a half-width of a sqrt(3))."""


FRAME_BYTES = 8 * (5 + len(kernel.METRICS))
"""Bytes of one row of a runner's table."""


SEED_BYTES = 36
"""Bytes a seed takes in a list of seeds (a pointer and an int object): `seed_list` checks
the list's size against `MEMORY_LIMIT` before making it."""


def seed_list(seeds, episodes: int | None = None) -> list[int]:
    """The seeds of a run: 0 .. seeds - 1 for a count, else the given seeds.

    Parameters
    ----------
    seeds : int or iterable of int
        A count >= 1, or distinct non-negative integers.
    episodes : int, optional
        The run's episodes per seed: the size of its result table is then checked too
        (`check_size`), before the list of seeds is made.

    Returns
    -------
    list of int

    Raises
    ------
    ValueError
        If `seeds` is neither, or if the list (or the run's table) would need more memory
        than is allowed, with the memory it would need; nothing is allocated before.

    Examples
    --------
    >>> seed_list(3), seed_list([7, 2])
    ([0, 1, 2], [7, 2])
    >>> seed_list([1, 1])
    Traceback (most recent call last):
    ...
    ValueError: seeds must be a count >= 1 or distinct non-negative integers, got [1, 1]
    """
    count = seeds if is_int(seeds) else len(seeds) if isinstance(seeds, Sized) else None
    if count is not None and count >= 1:
        if episodes is not None:
            check_size(episodes, int(count))
        given = f"seeds = {int_text(seeds)}" if is_int(seeds) else "seeds"
        check_memory(int(count) * SEED_BYTES, f"{given} (a list of {int_text(count)} seeds)")
    if is_int(seeds):
        if seeds < 1:
            raise ValueError(f"seeds must be a count >= 1 or a list of seeds, got {seeds}")
        return list(range(int(seeds)))
    out = list(seeds) if isinstance(seeds, Iterable) and not isinstance(seeds, str) else []
    if (not out or not all(is_int(s) and s >= 0 for s in out)
            or len(set(out)) != len(out)):
        raise ValueError(f"seeds must be a count >= 1 or distinct non-negative integers, "
                         f"got {seeds!r}")
    if episodes is not None and count is None:
        check_size(episodes, len(out))
    return [int(s) for s in out]


def episode_count(episodes) -> int:
    """`episodes` as an int, checked.

    Parameters
    ----------
    episodes : int
        Episodes per seed, >= 1.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If `episodes` is not an integer >= 1.
    """
    if not is_int(episodes) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    return int(episodes)


def check_size(episodes: int, n_seeds: int) -> None:
    """Refuse a run whose result table would not fit in half the machine's memory.

    Parameters
    ----------
    episodes : int
        Episodes per seed.
    n_seeds : int
        Seeds of the run.

    Raises
    ------
    ValueError
        If `episodes` x `n_seeds` rows of `FRAME_BYTES` need more than half the memory,
        with the memory they would need.
    """
    need = episodes * n_seeds * FRAME_BYTES
    limit = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    if need > limit:
        raise ValueError(f"episodes x seeds = {episodes} x {n_seeds} rows need about "
                         f"{need / 2**30:.1f} GiB for the result table, more than half this "
                         f"machine's memory ({limit / 2**30:.1f} GiB): run fewer episodes "
                         f"or seeds per call")


def noise_half_width(noise, noise_scale: str = "half-width") -> float:
    """The half-width h of the factors 1 + U(-h, h) that noise level `noise` draws.

    Parameters
    ----------
    noise : float
        The noise level, >= 0; the rates must stay positive, so h < 1.
    noise_scale : {"half-width", "stdev"}
        What `noise` is: h itself, or the factor's standard deviation (h = noise sqrt(3)).

    Returns
    -------
    float
        h, 0.0 without noise.

    Raises
    ------
    ValueError
        If `noise_scale` is not one of `NOISE_SCALES` or `noise` is out of range.
    """
    check_choice("noise_scale", noise_scale, NOISE_SCALES)
    half_width = noise * (3 ** 0.5 if noise_scale == "stdev" else 1.0) if is_real(noise) else -1
    if not (is_real(noise) and noise >= 0 and half_width < 1.0):
        bound = "1" if noise_scale == "half-width" else "1/sqrt(3)"
        raise ValueError(f"noise must be in [0, {bound}) with noise_scale={noise_scale!r} "
                         f"(the rates must stay > 0), got {noise!r}")
    return float(half_width)


__all__ = ["COUNTS", "NOISE_SCALES", "FRAME_BYTES", "SEED_BYTES", "seed_list", "episode_count",
           "check_size", "noise_half_width"]
