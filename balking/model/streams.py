"""Random streams: the generators a seed drives.

Seed s drives `SeedSequence(s)`, spawned into a training and a test sequence; each of the
two is spawned into four generators: environment (every draw of the model, a fixed count
per episode, `balking.model.kernel.start`), overflow (the same draws for an episode's
decisions beyond its first `balking.model.kernel.PAGE`), agent (exploration, ties, a
random policy's draws) and noise (the test phase's noise on lam and mu). What each stream
draws, and what two runs on the same seed share (common random numbers): docs/model.md,
"Random streams and common random numbers".
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

PHASES = ("train", "test")


class Streams(NamedTuple):
    environment: np.random.Generator
    overflow: np.random.Generator
    agent: np.random.Generator
    noise: np.random.Generator


def streams(seed: int, phase: str) -> Streams:
    """The generators of `seed` in `phase` ("train" or "test")."""
    if phase not in PHASES:
        raise ValueError(f"phase must be one of {PHASES}, got {phase!r}")
    sequence = np.random.SeedSequence(seed).spawn(2)[PHASES.index(phase)]
    return Streams(*(np.random.default_rng(s) for s in sequence.spawn(4)))
