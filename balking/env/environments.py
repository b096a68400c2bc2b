"""The simulator as environments: PettingZoo's agent-environment cycle and a Gymnasium
view of the team.

Both step the compiled dynamics of `balking.model.kernel` (`reset`, `step`) that `train` and
`evaluate` run, on the test-phase streams of a seed (`balking.model.streams`): episode e after
`reset(seed=s)` is episode e of `evaluate(scenario, policy, seeds=[s])`.

`env(scenario)` (the bare class: `raw_env`) is the multi-agent view, exactly the
model's: one boat acts at a time, the one an event struck. `TeamEnv(scenario)` is the
single-agent view of a team learner, who sees the joint state and decides for whichever
boat is struck. Requires the `env` extra (gymnasium, pettingzoo).
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from ..model import kernel
from ..model.kernel import environment
from ..model.scenario import Scenario
from ..model.streams import streams

STATUS_NAMES = ("A", "W", "F")


def check_seed(seed) -> None:
    if not (seed is None or isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)
            and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")


class _Episode:
    """One episode at a time of a scenario, on the test streams of a seed."""

    def __init__(self, scenario: Scenario):
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a Scenario (a Schedule changes the model "
                            f"between episodes, which these environments do not), got "
                            f"{type(scenario).__name__}")
        self.scenario = scenario
        self.model = environment(scenario)
        self.sim = kernel.new_sim(self.model)
        self.rngs = None
        self._tasks = np.zeros(scenario.n_boats, np.int64)

    def start(self, seed: int | None) -> bool:
        """Begin the next episode (the first of `seed`'s streams if given)."""
        check_seed(seed)
        if seed is not None or self.rngs is None:
            if seed is None:
                seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> 1)
            self.rngs = streams(int(seed), "test")
        return kernel.reset(*self.model, *self.sim, self.rngs.environment, 0, 1.0, 1.0)

    def act(self, action) -> tuple[float, bool]:
        """The deciding boat's action: the reward and whether another decision follows."""
        if not (isinstance(action, (int, np.integer)) and not isinstance(action, bool)
                and action in (0, 1)):
            raise ValueError(f"action must be 0 (join) or 1 (balk), got {action!r}")
        reward, more = kernel.step(*self.model, *self.sim, int(action))
        if more == kernel.NEW_PAGE:
            more = kernel.resume(*self.model, *self.sim, self.rngs.overflow)
        return float(reward), bool(more)

    @property
    def boat(self) -> int:
        return int(self.sim.ints[kernel.I_BOAT])

    @property
    def event(self) -> int:
        return int(self.sim.ints[kernel.I_EVENT])

    def tasks(self) -> np.ndarray:
        """Each boat's tasks left now."""
        model, sim = self.model, self.sim
        kernel.every_tasks_left(model.cfg, sim.boats, sim.clocks, sim.floats, self._tasks)
        return self._tasks

    def n_q(self) -> int:
        """The queue size a boat sees now (as `Scenario.nq_counts` says)."""
        i = self.sim.ints
        return int(i[kernel.I_QUEUED] + (i[kernel.I_BUSY] if self.scenario.nq_counts
                                          == "system" else 0))

    def metrics(self) -> dict[str, float]:
        out = np.empty(len(kernel.METRICS))
        sim = self.sim
        kernel.metrics(self.model.cfg, sim.boats, sim.clocks, sim.ints, sim.floats, out)
        return dict(zip(kernel.METRICS, out.tolist()))

    def text(self) -> str:
        """The state as text: time, decisions, each boat, the operator's queue."""
        boats, i, f = self.sim.boats, self.sim.ints, self.sim.floats
        cells = " ".join(f"{b}:{STATUS_NAMES[boats[b, kernel.STATUS]]}{tasks}"
                         for b, tasks in enumerate(self.tasks()))
        served = f"boat {i[kernel.I_S_BOAT]}" if i[kernel.I_BUSY] else "nobody"
        return (f"t = {f[kernel.F_T]:.2f}, decision {i[kernel.I_DECISIONS]} of "
                f"{self.scenario.episode_events}; boats (status, tasks left) {cells}; "
                f"operator serving {served}, {i[kernel.I_QUEUED]} waiting; "
                f"team reward {f[kernel.F_REWARD]:.3f}")


class raw_env(AECEnv):
    """The boats as agents of PettingZoo's agent-environment cycle.

    Agents
        `boat_0` ... `boat_{n-1}`; `agent_selection` is the boat the current event
        struck. At the episode's end every boat is terminated.
    Actions
        `Discrete(2)`: 0 join the operator's queue, 1 balk.
    Observations
        Each boat's `MultiDiscrete([n_events + 1, max_tasks + 1, capacity + 1])`: the
        type of the event striking it now (n_events if none: a boat that is not
        deciding), its tasks left, and the queue size N_q it sees (the requests in the
        system, or queued only, as `Scenario.nq_counts` says). This is what an IL-O
        learner observes; IL-U ignores the last entry.
    Rewards
        The decision's reward (`Scenario.reward_join`, `reward_fail`, R_T) goes to the
        acting boat, 0 to the others; a boat collects it at its next turn (`last()`).
    Infos
        At the episode's end every boat's info holds the episode's metrics
        (`balking.METRICS`: team reward, idle time, joins, balks, failures, ...).
    Seeding
        `reset(seed=s)` starts the test-phase streams of seed s; each further `reset()`
        is the next episode of the same streams.
    """

    metadata = {"name": "balking_v0", "render_modes": ["ansi", "human"],
                "is_parallelizable": False}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None):
        super().__init__()
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self._episode = _Episode(scenario)
        self.possible_agents = [f"boat_{b}" for b in range(scenario.n_boats)]
        self._index = {a: b for b, a in enumerate(self.possible_agents)}
        space = spaces.MultiDiscrete([scenario.n_events + 1, max(scenario.tasks) + 1,
                                      scenario.capacity + 1])
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    def observe(self, agent):
        b = self._index[agent]
        episode = self._episode
        deciding = (b == episode.boat and not self.terminations.get(agent, True))
        event = episode.event if deciding else episode.scenario.n_events
        return np.array([event, episode.tasks()[b], episode.n_q()], dtype=np.int64)

    def reset(self, seed=None, options=None):
        more = self._episode.start(seed)
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: not more for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self.agent_selection = self.agents[self._episode.boat]

    def step(self, action):
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        self._cumulative_rewards[agent] = 0.0
        reward, more = self._episode.act(action)
        self.rewards = {a: 0.0 for a in self.agents}
        self.rewards[agent] = reward
        if more:
            self.agent_selection = self.agents[self._episode.boat]
        else:
            metrics = self._episode.metrics()
            self.terminations = {a: True for a in self.agents}
            self.infos = {a: dict(metrics) for a in self.agents}
        self._accumulate_rewards()
        if self.render_mode == "human":
            print(self.render())

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() was called without a render_mode")
            return None
        return self._episode.text()

    def close(self):
        pass


def env(scenario: Scenario = Scenario(), render_mode: str | None = None):
    """`raw_env` with PettingZoo's usual wrappers (out-of-bounds actions, call order)."""
    wrapped = raw_env(scenario, render_mode)
    wrapped = wrappers.AssertOutOfBoundsWrapper(wrapped)
    return wrappers.OrderEnforcingWrapper(wrapped)


class TeamEnv(gymnasium.Env):
    """The team's view: one agent decides for whichever boat an event strikes.

    Observation
        `MultiDiscrete([n_boats + 1, n_events + 1] + [3, max_tasks + 1] * n_boats)`: the
        deciding boat and its event type (n_boats and n_events once the episode is over),
        then every boat's status (0 autonomy, 1 waiting, 2 failed) and tasks left: the
        joint state a team learner (TL) sees.
    Action
        `Discrete(2)`: 0 join, 1 balk, for the deciding boat.
    Reward
        The decision's reward. `terminated` at the episode's end, whose `info` holds the
        episode's metrics (`balking.METRICS`); it is never truncated.
    Seeding
        As `raw_env`: `reset(seed=s)` starts the test-phase streams of seed s.
    """

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.render_mode = render_mode
        self._episode = _Episode(scenario)
        n, t1 = scenario.n_boats, max(scenario.tasks) + 1
        self.observation_space = spaces.MultiDiscrete([n + 1, scenario.n_events + 1]
                                                      + [3, t1] * n)
        self.action_space = spaces.Discrete(2)
        self._over = True

    def _observation(self) -> np.ndarray:
        episode = self._episode
        boats = episode.sim.boats
        head = ([episode.scenario.n_boats, episode.scenario.n_events] if self._over
                else [episode.boat, episode.event])
        cells = np.column_stack((boats[:, kernel.STATUS], episode.tasks())).ravel()
        return np.concatenate((np.array(head, dtype=np.int64), cells))

    def reset(self, *, seed=None, options=None):
        check_seed(seed)
        super().reset(seed=seed)
        if seed is None and self._episode.rngs is None:
            seed = int(self.np_random.integers(2**62))
        self._over = not self._episode.start(seed)
        return self._observation(), {}

    def step(self, action):
        if self._over:
            raise RuntimeError("step() after the episode ended: call reset() first")
        reward, more = self._episode.act(action)
        self._over = not more
        info = self._episode.metrics() if self._over else {}
        return self._observation(), reward, self._over, False, info

    def render(self):
        return self._episode.text() if self.render_mode == "ansi" else None
