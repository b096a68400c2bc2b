"""The simulator as environments for reinforcement-learning libraries (the `env` extra).

`env` and `raw_env` are PettingZoo's agent-environment cycle over the boats; `TeamEnv`
is Gymnasium's single-agent view of the team (`balking.env.environments`).
"""

from .environments import STATUS_NAMES, TeamEnv, env, raw_env

__all__ = ["STATUS_NAMES", "TeamEnv", "env", "raw_env"]
