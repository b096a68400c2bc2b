"""Random streams: the four generators a seed drives in each phase.

Seed s drives `SeedSequence(s)`, spawned into a training and a test sequence; each is
spawned into the environment, overflow, agent and noise generators (`Streams`). What each
draws, and what two runs on the same seed share (common random numbers), is in
docs/model.md, section "Random streams and common random numbers".
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

PHASES = ("train", "test")


class Streams(NamedTuple):
    """The generators of one seed in one phase.

    Parameters
    ----------
    environment : numpy.random.Generator
        Every draw of the model for an episode's first `balking.model.kernel.PAGE`
        decisions, a fixed count per episode.
    overflow : numpy.random.Generator
        The same draws for the decisions beyond them, a page at a time.
    agent : numpy.random.Generator
        A learner's exploration and ties, a random policy's draws.
    noise : numpy.random.Generator
        The test phase's noise on lam and mu, a pair of uniforms per episode.
    """

    environment: np.random.Generator
    overflow: np.random.Generator
    agent: np.random.Generator
    noise: np.random.Generator


def streams(seed: int, phase: str) -> Streams:
    """The generators of `seed` in `phase`.

    Parameters
    ----------
    seed : int
        The seed, >= 0.
    phase : str
        "train" or "test" (`PHASES`): the two phases' streams are independent.

    Returns
    -------
    Streams
        Four fresh generators; the same seed and phase give the same draws.

    Raises
    ------
    ValueError
        If `phase` is neither.

    Examples
    --------
    >>> a, b = streams(7, "test"), streams(7, "test")
    >>> a.environment.random() == b.environment.random()
    True
    >>> streams(7, "train").environment.random() == streams(7, "test").environment.random()
    False
    """
    if phase not in PHASES:
        raise ValueError(f"phase must be one of {PHASES}, got {phase!r}")
    sequence = np.random.SeedSequence(seed).spawn(2)[PHASES.index(phase)]
    return Streams(*(np.random.default_rng(s) for s in sequence.spawn(4)))
