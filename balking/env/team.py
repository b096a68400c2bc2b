"""The team's view in Gymnasium: one agent decides for whichever boat an event strikes."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from ..model.scenario import Scenario
from ..simulation.external import Stepper, as_action, check_seed
from .render import RENDER_FPS, RENDER_MODES, Rendered
from .views import ACTION_MASK, Observer, check_render_mode


class TeamEnv(Rendered, gymnasium.Env):
    """The team's view: one agent decides for whichever boat an event strikes.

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
        The observation's form, as `balking.env.raw_env`'s: each entry scaled to [0, 1]
        (the default), integers, or integers as float32.
    features : tuple of str
        Entries appended to the observation, in the order given: "n_q" (the N_q the
        deciding boat sees, which Naor's rule needs), "decision" (the decisions made so
        far), "busy" (the operators busy, with `Scenario.n_operators` of them).

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario.
    ValueError
        If `render_mode`, `streams`, `noise`, `noise_scale`, `observation` or
        `features` is not allowed.

    Notes
    -----
    Observation
        `[boat, event, status_0, tasks_0, ..., status_{n-1}, tasks_{n-1}, *features]`,
        entries of `[n_boats + 1, n_events + 1] + [3, max_tasks + 1] * n_boats + ...`
        values (the `MultiDiscrete`'s nvec; scaled to [0, 1] by default): the deciding boat and its event type (n_boats and n_events once the episode is
        over), then every boat's status (0 autonomy, 1 waiting, 2 failed) and tasks
        left: the joint state a team learner (TL) sees.
    Action
        `Discrete(2)`: 0 join, 1 balk, for the deciding boat; any value the space
        `contains` (Python or numpy integers, 0-d integer arrays) but a bool.
    Reward
        The decision's reward. `terminated` at the episode's end (within `episode_events`
        decisions: the episode ends by itself, so no time limit applies); never
        truncated.
    Info
        At reset and at each step `action_mask` (all ones: both actions are always
        allowed); at each step the decision's `boat`, `event`, `n_q` (what it saw) and
        `outcome` ("join", "balk" or "fail"); at the episode's end also its metrics
        (`balking.METRICS`) and its generating `lam` and `mu`.
    Seeding
        `reset(seed=s)` starts the streams of seed s; each further `reset()` is the next
        episode of the same streams.

    Examples
    --------
    >>> from balking import Scenario
    >>> team = TeamEnv(Scenario(), streams="test", features=("n_q",))
    >>> observation, info = team.reset(seed=0)
    >>> observation, reward, terminated, truncated, info = team.step(0)
    >>> info["outcome"]
    'join'
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": RENDER_FPS}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None, *,
                 streams: str = "train", noise: float = 0.0, noise_scale: str = "half-width",
                 observation: str = "unit", features=()):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self._episode = Stepper(scenario, streams, noise, noise_scale, features)
        self._observe = Observer(self._nvec(), observation)
        self.observation_space = self._observe.space
        self.action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        """Begin an episode.

        Parameters
        ----------
        seed : int or None
            Start the streams of this seed; None: the next episode of the streams in use
            (the first reset without a seed draws one from Gymnasium's `np_random`).
        options : dict or None
            Ignored (Gymnasium's API).

        Returns
        -------
        observation : numpy.ndarray
            The joint state (see the class's notes).
        info : dict
            `action_mask`.

        Raises
        ------
        ValueError
            If `seed` is neither None nor an integer >= 0, or the episode has no decision
            to step (no event struck a boat before every boat finished its tasks: a
            single-agent episode must begin with an observation to act on).
        """
        check_seed(seed)
        seed = None if seed is None else int(seed)  # Gymnasium takes Python integers only
        super().reset(seed=seed)
        if seed is None and self._episode.rngs is None:
            seed = int(self.np_random.integers(2**62))
        if not self._episode.start(seed):
            raise ValueError("scenario: this episode has no decision (no event struck a boat "
                             "before every boat finished its tasks), so TeamEnv has nothing "
                             "to step; raise lam or task_time, or use the AEC env, whose "
                             "agents end at once")
        return self._look(), {"action_mask": ACTION_MASK.copy()}

    def step(self, action):
        """The deciding boat's action.

        Parameters
        ----------
        action : int
            0 join, 1 balk (anything `Discrete(2)` contains).

        Returns
        -------
        observation : numpy.ndarray
            The joint state after the decision.
        reward : float
            The decision's reward.
        terminated : bool
            Whether the episode has ended.
        truncated : bool
            Always False.
        info : dict
            The decision (see the class's notes).

        Raises
        ------
        RuntimeError
            If the episode has ended (call `reset` first).
        ValueError
            If `action` is not 0 or 1.
        """
        episode = self._episode
        if episode.over:
            raise RuntimeError("step() after the episode ended: call reset() first")
        boat = episode.boat
        reward, more, info = episode.decide(as_action(action))
        info["boat"] = boat
        info["action_mask"] = ACTION_MASK.copy()
        if not more:
            info.update(episode.summary())
        if self.render_mode == "human":
            self.render()
        return self._look(), reward, not more, False, info

    def _nvec(self) -> list[int]:
        """The number of values of each entry of the observation (before its form)."""
        return self._episode.team_nvec()

    def _look(self) -> np.ndarray:
        """The observation now, in its form."""
        return self._observe(self._episode.team_view())


class DecidingBoatEnv(TeamEnv):
    """Every boat's decisions as one agent's steps: what a learner sharing its parameters
    over the boats sees, the deciding boat's own observation, one sample per decision.

    Parameters
    ----------
    scenario, render_mode, streams, noise, noise_scale, observation
        As `TeamEnv`.

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario.
    ValueError
        If an argument is not allowed (as `TeamEnv`).

    Notes
    -----
    Observation
        The deciding boat's `[event, tasks left, N_q]`, as each boat of
        `balking.env.raw_env` observes it at its turn (IL-O's state): a policy trained
        here acts for every boat with one set of parameters.
    Action, Reward, Info, Seeding
        As `TeamEnv`'s: every step is a decision that counts (the deciding boat's), and
        its reward is the decision's. The step's successor is the team's next decision,
        whichever boat makes it, so that a return sums the team's rewards from there:
        the cooperative reading of parameter sharing. (In the parallel API, 4 samples in
        5 of such a learner would be the other boats' ignored actions; PettingZoo's
        `aec_to_parallel` refuses the AEC env, whose next agent is drawn by the next
        event, not a fixed turn.)

    Examples
    --------
    >>> from balking import Scenario
    >>> shared = DecidingBoatEnv(Scenario(), observation="multidiscrete")
    >>> observation, info = shared.reset(seed=0)
    >>> int(observation[0]) < Scenario().n_events  # the deciding boat's event
    True
    """

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None, *,
                 streams: str = "train", noise: float = 0.0, noise_scale: str = "half-width",
                 observation: str = "unit"):
        super().__init__(scenario, render_mode, streams=streams, noise=noise,
                         noise_scale=noise_scale, observation=observation)

    def _nvec(self) -> list[int]:
        return self._episode.boat_nvec()

    def _look(self) -> np.ndarray:
        episode = self._episode
        view = episode.boat_view(episode.boat)
        if episode.over:  # no boat decides: the last one's view, with no event
            view[0] = episode.scenario.n_events
        return self._observe(view)
