"""The team's view in Gymnasium: one agent decides for whichever boat an event strikes."""

from __future__ import annotations

import gymnasium
from gymnasium import spaces

from ..model.scenario import Scenario
from ..simulation.external import Stepper, as_action, check_seed
from .views import ACTION_MASK, as_observation, check_render_mode, observation_space


class TeamEnv(gymnasium.Env):
    """The team's view: one agent decides for whichever boat an event strikes.

    Parameters
    ----------
    scenario : Scenario
        The model (a Schedule is refused).
    render_mode : {None, "ansi"}
        "ansi": `render()` returns the state as text.
    streams : {"train", "test"}
        `reset(seed=s)` starts seed s's training streams (the episodes `train` runs) or
        its test streams (those `evaluate` runs: the test set).
    noise, noise_scale
        `evaluate`'s noise on the generating lam and mu, drawn per episode as it does.
    observation : {"multidiscrete", "box"}
        The observation as `MultiDiscrete`, or the same values as a float32 `Box`.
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
        `[boat, event, status_0, tasks_0, ..., status_{n-1}, tasks_{n-1}, *features]` in
        `MultiDiscrete([n_boats + 1, n_events + 1] + [3, max_tasks + 1] * n_boats + ...)`:
        the deciding boat and its event type (n_boats and n_events once the episode is
        over), then every boat's status (0 autonomy, 1 waiting, 2 failed) and tasks
        left: the joint state a team learner (TL) sees.
    Action
        `Discrete(2)`: 0 join, 1 balk, for the deciding boat; any value the space
        `contains` (Python or numpy integers, 0-d integer arrays).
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

    Example
    -------
    >>> from balking import Scenario
    >>> team = TeamEnv(Scenario(), streams="test", features=("n_q",))
    >>> observation, info = team.reset(seed=0)
    >>> observation, reward, terminated, truncated, info = team.step(0)
    >>> info["outcome"]
    'join'
    """

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, scenario: Scenario = Scenario(), render_mode: str | None = None, *,
                 streams: str = "train", noise: float = 0.0, noise_scale: str = "half-width",
                 observation: str = "multidiscrete", features=()):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self._episode = Stepper(scenario, streams, noise, noise_scale, features)
        self._observation = observation
        self.observation_space = observation_space(self._episode.team_nvec(), observation)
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
        super().reset(seed=seed)
        if seed is None and self._episode.rngs is None:
            seed = int(self.np_random.integers(2**62))
        if not self._episode.start(seed):
            raise ValueError("scenario: this episode has no decision (no event struck a boat "
                             "before every boat finished its tasks), so TeamEnv has nothing "
                             "to step; raise lam or task_time, or use the AEC env, whose "
                             "agents end at once")
        view = as_observation(self._episode.team_view(), self._observation)
        return view, {"action_mask": ACTION_MASK.copy()}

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
        view = as_observation(episode.team_view(), self._observation)
        return view, reward, not more, False, info

    def render(self):
        """The state as text.

        Returns
        -------
        str or None
            The time, the decisions, each boat's status and tasks left, the operator's
            queue and the team reward, with `render_mode="ansi"`; else None.
        """
        return self._episode.text() if self.render_mode == "ansi" else None
