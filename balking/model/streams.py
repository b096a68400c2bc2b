"""Random streams: what a seed drives, and what two runs on the same seed share.

Seed s drives `SeedSequence(s)`, spawned into a training and a test sequence, so that a
test never replays a training episode; each of the two is spawned into four generators:

- environment: every draw of the model (event gaps, struck boat, event type, failure,
  service and repair lengths, task lengths), a fixed count per episode
  (`balking.model.kernel.start`), so episode e of a seed is the same whatever policy acts;
- overflow: the same draws for an episode's decisions beyond its first
  `balking.model.kernel.PAGE` (256), a page at a time;
- agent: the learner's exploration and ties, a random policy's draws;
- noise: the test phase's noise on lam and mu, one pair of uniforms per episode, scaled
  by the noise level.

So on the same seed every learner is trained on the same environment and every policy is
tested on the same one (common random numbers), at every noise level with the same
uniforms; only which boat an event strikes, and when, depends on the policy (the k-th
event strikes the boat at the same place of the list of those it can strike).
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
