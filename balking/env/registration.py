"""The Gymnasium ids of the team environment and of the deciding boat's.

`import balking.env` registers them; `gymnasium.make("balking.env:balking/Team-v0")`
imports it first. Keyword arguments of `gymnasium.make` go to the class (a `scenario`,
`streams`, `noise`, ...). No time limit is set: an episode ends by itself within
`Scenario.episode_events` decisions, and a fixed limit would truncate the episodes of a
scenario with more.
"""

from __future__ import annotations

import gymnasium

ENTRY_POINTS = {"balking/DecidingBoat-v0": "balking.env.team:DecidingBoatEnv"}
"""The class of each id that is not `TeamEnv`."""

ENTRY_POINT = "balking.env.team:TeamEnv"

IDS = {
    "balking/Team-v0": {},
    "balking/TeamFlat-v0": {"features": ("n_q", "decision")},
    "balking/DecidingBoat-v0": {},
}
"""Each id and its default arguments: the team learner's view as in the paper (each entry
scaled to [0, 1], the default observation), the same view with N_q and the decision's
index (what a neural-network policy for the team needs to know of the queue and the
clock), and the deciding boat's own view, one step per decision that counts
(`DecidingBoatEnv`: parameters shared over the boats)."""


def register() -> None:
    """Register `IDS` with Gymnasium (those not registered yet)."""
    for env_id, kwargs in IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=ENTRY_POINTS.get(env_id, ENTRY_POINT),
                               kwargs=dict(kwargs))
