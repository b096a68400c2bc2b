"""The simulator as environments for reinforcement-learning libraries (the `env` extra).

- `env(scenario)` (the bare class: `raw_env`): PettingZoo's agent-environment cycle over
  the boats, one boat acting at a time, the one an event struck (`balking.env.aec`);
- `parallel_env(scenario)`: PettingZoo's parallel API, every boat observing and acting
  at each decision, only the deciding boat's action counting (`balking.env.parallel`);
- `TeamEnv(scenario)`: Gymnasium's single-agent view of the team, also made by
  `gymnasium.make("balking/Team-v0")` and the other ids of `balking.env.registration`;
- `DecidingBoatEnv(scenario)` (`balking/DecidingBoat-v0`): the deciding boat's own view,
  one step per decision that counts, for a policy shared by the boats.

Observations are each entry scaled to [0, 1] by default (`balking.env.views`); pictures
of the state come from `render_mode="rgb_array"` (`balking.env.render`).

All step the compiled model (`balking.simulation.external.Stepper`). Streams: `reset(seed=s)`
starts seed s's training streams by default (`streams="train"`, the episodes `train` runs
on seed s); `streams="test"` gives the episodes `evaluate` runs, the test set, which a
learner should not be trained on. `noise` and `noise_scale` are `evaluate`'s.
"""

try:
    import gymnasium  # noqa: F401
    import pettingzoo  # noqa: F401
except ImportError as error:
    raise ImportError(f"balking.env needs the `env` extra (gymnasium, pettingzoo), and "
                      f"{error.name or 'one of them'} is missing: "
                      f'pip install "balking[env]"') from error

from ..simulation.external import STATUS_NAMES
from .aec import env, raw_env
from .parallel import parallel_env
from .registration import IDS, register
from .team import DecidingBoatEnv, TeamEnv

register()

__all__ = ["IDS", "STATUS_NAMES", "DecidingBoatEnv", "TeamEnv", "env", "parallel_env", "raw_env", "register"]
