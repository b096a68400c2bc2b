"""The boats in PettingZoo's parallel API.

The model has one decision at a time, the deciding boat's; the parallel view makes every
boat observe and act at each decision, and only the deciding boat's action counts. Each
boat's info says whether it is deciding (`deciding`) and gives its `action_mask`: both
actions for the deciding boat, only 0 for the others (whose action is ignored). Every
boat stays alive until the episode's end, so the vector-env conversions that need a fixed
set of agents (SuperSuit's `pettingzoo_env_to_vec_env_v1`) apply.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..model.checks import check_choice
from ..model.scenario import Scenario
from ..simulation.external import Stepper, as_action
from .render import RENDER_FPS, RENDER_MODES
from .views import (ACTION_MASK, ACTION_MASKS, IGNORED_MASK, Boats, Observer,
                    check_render_mode, masked_space)

REWARDS = ("own", "team")
"""Who gets a decision's reward: the deciding boat only, or every boat (a shared team
reward, as cooperative multi-agent learners take it)."""


class parallel_env(Boats, ParallelEnv):
    """The boats acting together at each decision, the deciding boat's action counting.

    Parameters
    ----------
    scenario, render_mode, streams, noise, noise_scale, observation, action_mask
        As `balking.env.raw_env`.
    reward : {"own", "team"}
        The decision's reward to the deciding boat only (0 to the others), or to every
        boat.

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario.
    ValueError
        If `render_mode`, `streams`, `noise`, `noise_scale`, `observation`,
        `action_mask` or `reward` is not allowed.

    Notes
    -----
    Observations, state, seeding
        As `balking.env.raw_env`: each boat's `[event, tasks left, N_q]`, the event
        being n_events for every boat but the deciding one; `state()` the joint state.
    Actions
        A dict of `Discrete(2)` actions; the deciding boat's must be in it, the others
        are checked and ignored.
    Decisions only
        4 samples in 5 of a learner that shares its parameters over the boats of this
        API (SuperSuit's vector conversion: one sub-environment per boat) are ignored
        actions; `balking.env.DecidingBoatEnv` gives only the decisions that count.
    Infos
        Each boat's `deciding` (bool) and `action_mask`; the boat that just decided also
        gets `event`, `n_q` and `outcome`; at the episode's end every boat's info holds
        the episode's metrics (`balking.METRICS`) and its generating `lam` and `mu`,
        and every boat is terminated.

    Examples
    --------
    >>> from balking import Scenario
    >>> boats = parallel_env(Scenario(), streams="test")
    >>> observations, infos = boats.reset(seed=0)
    >>> sum(info["deciding"] for info in infos.values())
    1
    """

    metadata = {"name": "balking_parallel_v0", "render_modes": list(RENDER_MODES),
                "render_fps": RENDER_FPS}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None, *,
                 streams: str = "train", noise: float = 0.0, noise_scale: str = "half-width",
                 observation: str = "unit", action_mask: str = "info",
                 reward: str = "own"):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self._reward = check_choice("reward", reward, REWARDS)
        self._episode = Stepper(scenario, streams, noise, noise_scale, ("n_q", "decision"))
        self.possible_agents = [f"boat_{b}" for b in range(scenario.n_boats)]
        self.agents = []
        self._observe = Observer(self._episode.boat_nvec(), observation)
        self._observe_team = Observer(self._episode.team_nvec(), observation)
        self._masked = check_choice("action_mask", action_mask, ACTION_MASKS) != "info"
        space = (masked_space(self._observe.space) if self._masked
                 else self._observe.space)
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}
        self.state_space = self._observe_team.space
        self._known = frozenset(self.possible_agents)
        n = scenario.n_boats
        # the action masks when boat b decides: _masks[b], one row per boat
        self._masks = np.repeat(IGNORED_MASK[None, None], n, axis=0).repeat(n, axis=1)
        self._masks[np.arange(n), np.arange(n)] = ACTION_MASK
        self._masks.setflags(write=False)

    def state(self):
        """The team's joint state, for centralised critics.

        Returns
        -------
        numpy.ndarray
            `TeamEnv`'s observation with features n_q and decision, in `state_space`.
        """
        return self._observe_team(self._episode.team_view())

    def _observations(self) -> dict:
        views = self._observe(self._episode.boat_views())
        if not self._masked:
            return dict(zip(self.possible_agents, views))
        masks = self._masks[self._episode.boat]
        return {a: {"observation": view, "action_mask": mask.copy()}
                for a, view, mask in zip(self.possible_agents, views, masks)}

    def _infos(self) -> dict:
        deciding = self._episode.boat
        masks = self._masks[deciding]
        return {a: {"deciding": b == deciding, "action_mask": mask}
                for b, a, mask in zip(range(len(masks)), self.possible_agents, masks)}

    def reset(self, seed=None, options=None):
        """Begin an episode.

        Parameters
        ----------
        seed : int or None
            Start the streams of this seed; None: the next episode of the streams in use
            (fresh entropy's if no seed was ever given).
        options : dict or None
            Ignored (PettingZoo's API).

        Returns
        -------
        observations : dict
            Each boat's observation.
        infos : dict
            Each boat's `deciding` and `action_mask` (the episode's metrics instead if it
            has no decision).

        Raises
        ------
        ValueError
            If `seed` is neither None nor an integer >= 0.
        """
        more = self._episode.start(seed)
        self.agents = self.possible_agents[:]
        observations = self._observations()
        if more:
            return observations, self._infos()
        metrics = self._episode.summary()
        self.agents = []
        return observations, {a: dict(metrics) for a in self.possible_agents}

    def step(self, actions):
        """Every boat's action; only the deciding boat's counts.

        Parameters
        ----------
        actions : dict
            Boat -> action (0 join, 1 balk); it must hold the deciding boat's.

        Returns
        -------
        observations, rewards, terminations, truncations, infos : dict
            Each boat's, as PettingZoo's parallel API has them.

        Raises
        ------
        RuntimeError
            If the episode has ended (call `reset` first).
        TypeError
            If `actions` is not a dict.
        ValueError
            If `actions` names a boat that is not an agent, lacks the deciding boat's
            action, or holds an action that is not 0 or 1.
        """
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict of each boat's action, got "
                            f"{type(actions).__name__}")
        if not self._known.issuperset(actions):
            raise ValueError(f"actions name boats that are not agents: "
                             f"{sorted(set(actions) - self._known)}")
        for action in actions.values():
            if action.__class__ is not int or not 0 <= action <= 1:
                as_action(action)
        agent = self.agents[self._episode.boat]
        if agent not in actions:
            raise ValueError(f"actions must hold the deciding boat's ({agent}) action, got "
                             f"actions for {sorted(actions)}")
        reward, more, decided = self._episode.decide(as_action(actions[agent]))
        rewards = dict.fromkeys(self.agents, reward if self._reward == "team" else 0.0)
        rewards[agent] = reward
        observations = self._observations()
        if more:
            infos = self._infos()
        else:
            metrics = self._episode.summary()
            infos = {a: dict(metrics) for a in self.agents}
        infos[agent].update(decided)
        terminations = dict.fromkeys(self.agents, not more)
        truncations = dict.fromkeys(self.agents, False)
        if not more:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos
