"""The Gymnasium ids of the team environment.

`import balking.env` registers them; `gymnasium.make("balking.env:balking/Team-v0")`
imports it first. Keyword arguments of `gymnasium.make` go to `TeamEnv` (a `scenario`,
`streams`, `noise`, ...). No time limit is set: an episode ends by itself within
`Scenario.episode_events` decisions, and a fixed limit would truncate the episodes of a
scenario with more.
"""

from __future__ import annotations

import gymnasium

ENTRY_POINT = "balking.env.team:TeamEnv"

IDS = {
    "balking/Team-v0": {},
    "balking/TeamFlat-v0": {"observation": "box", "features": ("n_q", "decision")},
}
"""Each id and its default `TeamEnv` arguments: the team learner's view as in the paper
(`MultiDiscrete`), and a flat float32 `Box` that also holds N_q and the decision's index
(what a neural-network policy takes as it is)."""


def register() -> None:
    """Register `IDS` with Gymnasium (those not registered yet)."""
    for env_id, kwargs in IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
