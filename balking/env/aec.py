"""The boats as agents of PettingZoo's agent-environment cycle: one boat acts at a time,
the one an event struck, as in the model."""

from __future__ import annotations

from gymnasium import spaces
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from ..model.checks import check_choice
from ..model.scenario import Scenario
from ..simulation.external import Stepper, as_action
from .render import RENDER_FPS, RENDER_MODES
from .views import (ACTION_MASK, ACTION_MASKS, IGNORED_MASK, Boats, Observer,
                    check_render_mode, masked_space)


class raw_env(Boats, AECEnv):
    """The boats as agents of PettingZoo's agent-environment cycle.

    Parameters
    ----------
    scenario : Scenario
        The model (a Schedule is refused).
    render_mode : {None, "ansi", "human", "rgb_array"}
        "ansi": `render()` returns the state as text; "human" prints it at each step;
        "rgb_array": `render()` returns a picture of the boats, the queue and the
        operator(s) (`balking.env.render.frame`).
    streams : {"train", "test"}
        `reset(seed=s)` starts seed s's training streams (the episodes `train` runs) or
        its test streams (those `evaluate` runs: the test set).
    noise, noise_scale
        `evaluate`'s noise on the generating lam and mu, drawn per episode as it does.
    observation : {"unit", "multidiscrete", "box"}
        The observations' form (`balking.env.views.OBSERVATIONS`): each entry divided by
        its largest value in a float32 `Box` of [0, 1] (the default: what SuperSuit's
        wrappers and neural networks take), the integers in a `MultiDiscrete`, or the
        integers as float32 in a `Box` of one bound.
    action_mask : {"info", "observation"}
        Where the action masks are: in the infos only, or also in each observation, as
        PettingZoo's maskable environments give them (a dict of `observation` and
        `action_mask`, `balking.env.views.masked_space`).

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario.
    ValueError
        If `render_mode`, `streams`, `noise`, `noise_scale`, `observation` or
        `action_mask` is not allowed.

    Notes
    -----
    Agents
        `boat_0` ... `boat_{n-1}`; `agent_selection` is the boat the current event
        struck. At the episode's end every boat is terminated.
    Actions
        `Discrete(2)`: 0 join the operator's queue, 1 balk; any value the space
        `contains` (Python or numpy integers, 0-d integer arrays) but a bool.
    Observations
        Each boat's `[event, tasks left, N_q]`, entries of `n_events + 1`,
        `max_tasks + 1` and `capacity + 1` values (the `MultiDiscrete`'s nvec; scaled to
        [0, 1] by default, `observation`): the type of the event striking it now (n_events
        if none: a boat that is not deciding), its tasks left, and the queue size N_q it
        sees (as `Scenario.nq_counts` says). What an IL-O learner observes; IL-U ignores
        the last entry.
    State
        `state()`: the team's joint state (as `TeamEnv` with features n_q and
        decision), in `state_space`, for centralised critics.
    Rewards
        The decision's reward (`Scenario.reward_join`, `reward_fail`, R_T) goes to the
        acting boat, 0 to the others; a boat collects it at its next turn (`last()`).
    Infos
        Each boat's holds what its latest decision was: `event`, `n_q` (what it saw) and
        `outcome` ("join", "balk" or "fail"), which it meets at its next turn (`last()`)
        with the decision's reward; the boat now deciding's also holds `action_mask` (all
        ones: both actions are always allowed). At the episode's end every boat's info
        holds the episode's
        metrics (`balking.METRICS`) and its generating `lam` and `mu`.
    Seeding
        `reset(seed=s)` starts the streams of seed s; each further `reset()` is the next
        episode of the same streams.
    """

    metadata = {"name": "balking_v0", "render_modes": list(RENDER_MODES),
                "render_fps": RENDER_FPS, "is_parallelizable": False}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None, *,
                 streams: str = "train", noise: float = 0.0, noise_scale: str = "half-width",
                 observation: str = "unit", action_mask: str = "info"):
        super().__init__()
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self._episode = Stepper(scenario, streams, noise, noise_scale, ("n_q", "decision"))
        self.possible_agents = [f"boat_{b}" for b in range(scenario.n_boats)]
        self._index = {a: b for b, a in enumerate(self.possible_agents)}
        self._observe = Observer(self._episode.boat_nvec(), observation)
        self._observe_team = Observer(self._episode.team_nvec(), observation)
        self._masked = check_choice("action_mask", action_mask, ACTION_MASKS) != "info"
        space = (masked_space(self._observe.space) if self._masked
                 else self._observe.space)
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}
        self.state_space = self._observe_team.space

    def observe(self, agent):
        """What a boat observes now.

        Parameters
        ----------
        agent : str
            The boat, "boat_0" ... "boat_{n-1}".

        Returns
        -------
        numpy.ndarray or dict
            `[event, tasks left, N_q]` (event n_events if the boat is not deciding), in
            the form of `observation`; with `action_mask="observation"`, a dict of it
            (`observation`) and the boat's `action_mask` (both actions for the boat
            selected, only 0 for the others).
        """
        view = self._observe(self._episode.boat_view(self._index[agent]))
        if not self._masked:
            return view
        deciding = agent == self.agent_selection and not self._episode.over
        return {"observation": view,
                "action_mask": (ACTION_MASK if deciding else IGNORED_MASK).copy()}

    def state(self):
        """The team's joint state, for centralised critics.

        Returns
        -------
        numpy.ndarray
            `TeamEnv`'s observation with features n_q and decision, in `state_space`.
        """
        return self._observe_team(self._episode.team_view())

    def reset(self, seed=None, options=None):
        """Begin an episode; its first deciding boat is `agent_selection`.

        Parameters
        ----------
        seed : int or None
            Start the streams of this seed; None: the next episode of the streams in use
            (fresh entropy's if no seed was ever given).
        options : dict or None
            Ignored (PettingZoo's API).

        Raises
        ------
        ValueError
            If `seed` is neither None nor an integer >= 0.
        """
        more = self._episode.start(seed)
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: not more for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self.agent_selection = self.agents[self._episode.boat]
        self._rewarded = self.agent_selection
        if more:
            self.infos[self.agent_selection]["action_mask"] = ACTION_MASK
        else:
            metrics = self._episode.summary()
            self.infos = {a: dict(metrics) for a in self.agents}

    def step(self, action):
        """The selected boat's action; the turn passes to the boat the next event strikes.

        Parameters
        ----------
        action : int
            0 join, 1 balk (anything `Discrete(2)` contains); None for a terminated boat,
            which leaves the cycle.

        Raises
        ------
        RuntimeError
            If the episode has ended (call `reset` first).
        ValueError
            If `action` is not 0 or 1.
        """
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        reward, more, decided = self._episode.decide(as_action(action))
        # The rewards dicts in place: only the acting boat's entries change (its
        # cumulative reward was collected at this turn and is now this decision's).
        rewards = self.rewards
        rewards[self._rewarded] = 0.0
        rewards[agent] = reward
        self._rewarded = agent
        self._cumulative_rewards[agent] = reward
        if more:
            infos = self.infos
            infos[agent] = decided  # in place of its action mask, until it decides again
            self.agent_selection = selected = self.agents[self._episode.boat]
            infos[selected]["action_mask"] = ACTION_MASK  # its own dict, made at its turn
        else:
            metrics = self._episode.summary()
            self.terminations = {a: True for a in self.agents}
            self.infos = {a: dict(metrics) for a in self.agents}
            self.infos[agent].update(decided)
        if self.render_mode == "human":
            self.render()


def env(scenario: Scenario = Scenario(), render_mode: str | None = None, **options):
    """`raw_env` in PettingZoo's usual wrappers (out-of-bounds actions, call order).

    Parameters
    ----------
    scenario : Scenario
        The model (a Schedule is refused).
    render_mode : {None, "ansi", "human", "rgb_array"}
        As `raw_env`.
    **options
        `raw_env`'s keyword arguments: `streams`, `noise`, `noise_scale`, `observation`.

    Returns
    -------
    pettingzoo.utils.wrappers.OrderEnforcingWrapper
        The wrapped `raw_env`.

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario, or `options` names an argument `raw_env` does
        not take.
    ValueError
        If an argument is not allowed (as `raw_env`).

    Examples
    --------
    >>> from balking import Scenario
    >>> boats = env(Scenario(), streams="test")
    >>> boats.reset(seed=0)
    >>> boats.agent_selection in boats.possible_agents
    True
    """
    wrapped = raw_env(scenario, render_mode, **options)
    wrapped = wrappers.AssertOutOfBoundsWrapper(wrapped)
    return wrappers.OrderEnforcingWrapper(wrapped)
