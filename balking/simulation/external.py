"""Policies from outside: the compiled model stepped decision by decision.

`Stepper` runs one episode at a time of a scenario through `balking.model.kernel.reset` and
`step` (the dynamics `train` and `evaluate` run in their compiled loop), on the training or
the test streams of a seed (`balking.model.streams`), with `evaluate`'s noise on lam and
mu. It builds what a deciding boat observes (`boat_view`) and the team's joint state
(`team_view`); the environments of `balking.env` and `evaluate_external` are built on it.

`evaluate(scenario, policy)` with a plain callable (or an `ExternalPolicy`) calls
`evaluate_external`: episode e of seed s is the episode e that every fixed policy and
learner meets in `evaluate(scenario, ..., seeds=[s])` (the test streams, the same noise
draws), so that an outside policy is compared with ours on common random numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..agents.learners import STATUS_NAMES
from ..model import kernel
from ..model.checks import check_choice, is_int
from ..model.kernel import environment
from ..model.scenario import Scenario
from ..model.streams import PHASES, streams
from .arguments import COUNTS, episode_count, noise_half_width, seed_list


OUTCOMES = ("join", "balk", "fail")
"""What a decision led to: the boat joined, balked and carried on, or balked and failed."""

VIEWS = ("boat", "team")
"""What an external policy observes: the deciding boat's view or the team's joint state."""

TEAM_FEATURES = ("n_q", "decision", "busy")
"""Optional entries of the team's view: the N_q the deciding boat sees, the decision's
index in the episode, the operators busy."""

def as_action(action) -> int:
    """`action` as 0 (join) or 1 (balk): what Gymnasium's `Discrete(2).contains` accepts,
    bools apart.

    Parameters
    ----------
    action : int, numpy integer or 0-d integer array
        A Python integer, a numpy integer scalar or a 0-d array of integer dtype (what
        Stable-Baselines3's `predict` returns). A bool is refused, as it is as a seed:
        `True` would silently mean balk.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If `action` is anything else, or not 0 or 1.
    """
    if action.__class__ is int and 0 <= action <= 1:
        return action
    if (isinstance(action, (int, np.integer)) and not isinstance(action, bool)
            or isinstance(action, np.ndarray) and action.shape == ()
            and np.issubdtype(action.dtype, np.integer)):
        value = int(action)
        if value in (0, 1):
            return value
    raise ValueError(f"action must be 0 (join) or 1 (balk) (an integer, a numpy integer or "
                     f"a 0-d integer array; not a bool), got {action!r}")


def check_seed(seed) -> None:
    """Refuse a seed that is not None or an integer >= 0.

    Parameters
    ----------
    seed : int or None
        A seed of the streams (`balking.model.streams`), or None for fresh entropy.

    Raises
    ------
    ValueError
        If `seed` is neither None nor an integer >= 0.
    """
    if not (seed is None or is_int(seed) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")


class Stepper:
    """One episode at a time of a scenario, decision by decision.

    Parameters
    ----------
    scenario : Scenario
        The model (a `Schedule`, which changes it between episodes, is refused).
    streams : {"train", "test"}
        Which streams of a seed the episodes come from: those of `train` or of `evaluate`.
    noise, noise_scale
        `evaluate`'s noise on the generating lam and mu (`noise_half_width`): each
        episode draws its factors from the seed's noise stream, as `evaluate` does.
    features : tuple of str
        The optional entries of `team_view` (`TEAM_FEATURES`), in the order given.

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario.
    ValueError
        If `streams`, `noise`, `noise_scale` or `features` is not allowed.
    """

    def __init__(self, scenario: Scenario, streams: str = "train", noise: float = 0.0,
                 noise_scale: str = "half-width", features: Iterable[str] = ()):
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a Scenario (a Schedule changes the model "
                            f"between episodes, which stepping does not), got "
                            f"{type(scenario).__name__}")
        self.phase = check_choice("streams", streams, PHASES)
        self.half_width = noise_half_width(noise, noise_scale)
        features = tuple(features) if not isinstance(features, str) else (features,)
        for feature in features:
            check_choice("features", feature, TEAM_FEATURES)
        if len(set(features)) != len(features):
            raise ValueError(f"features must be distinct, got {features!r}")
        self.features = features
        self.scenario = scenario
        self.model = environment(scenario)
        self.buffers = kernel.step_buffers(self.model)
        self.rngs = None
        self.factors = (1.0, 1.0)
        self.over = True
        self._team = np.zeros(2 + 2 * scenario.n_boats + len(self.features), np.int64)
        self._n_events = scenario.n_events
        self._parts()
        self._view[0] = self._n_events  # no boat decides before the first episode

    def _parts(self) -> None:
        """The views of `buffers`: the episode's state `sim`, the tasks left and the
        deciding boat's view (`balking.model.kernel.unpack`)."""
        self.sim, self._tasks, self._view = kernel.unpack(self.model.cfg, *self.buffers)
        self._ints = self.sim.ints
        self._arguments = (*self.model, *self.buffers)

    def __getstate__(self) -> dict:
        # The views are rebuilt from the buffers: a pickled or copied view would no
        # longer share their memory.
        return {k: v for k, v in self.__dict__.items()
                if k not in ("sim", "_tasks", "_view", "_ints", "_arguments")}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._parts()

    def start(self, seed: int | None) -> bool:
        """Begin the next episode.

        Parameters
        ----------
        seed : int or None
            Restart on the first episode of this seed's streams; None goes on with the
            streams in use (with fresh entropy's if no seed was ever given).

        Returns
        -------
        bool
            Whether the episode has a decision to make (False: it is already over).

        Raises
        ------
        ValueError
            If `seed` is neither None nor an integer >= 0.
        """
        check_seed(seed)
        if seed is not None or self.rngs is None:
            if seed is None:
                seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> 1)
            self.rngs = streams(int(seed), self.phase)
        if self.half_width > 0:
            u = self.rngs.noise.random(2)
            self.factors = tuple((1.0 + self.half_width * (2.0 * u - 1.0)).tolist())
        more = kernel.reset(*self._arguments, self.rngs.environment, 0, *self.factors)
        self.over = not more
        return more

    def act(self, action: int) -> tuple[float, bool]:
        """Apply the deciding boat's action.

        Parameters
        ----------
        action : int
            0 (join) or 1 (balk), as `as_action` returns it (not checked here).

        Returns
        -------
        reward : float
            The team reward the decision earned.
        more : bool
            Whether another decision follows in the episode.
        """
        reward, more, _ = self.decide(action)
        return reward, more

    def decide(self, action: int) -> tuple[float, bool, dict]:
        """`act`, with what the decision was.

        Parameters
        ----------
        action : int
            0 (join) or 1 (balk), as `as_action` returns it (not checked here).

        Returns
        -------
        reward : float
            The team reward the decision earned.
        more : bool
            Whether another decision follows in the episode.
        decided : dict
            "event" (the type of the event the decision answered), "n_q" (the N_q the
            boat saw) and "outcome" (one of `OUTCOMES`).
        """
        reward, more, event, n_q, outcome = kernel.step(*self._arguments, action)
        if more == kernel.NEW_PAGE:
            more = kernel.resume(*self._arguments, self.rngs.overflow)
        more = more == 1
        self.over = not more
        return reward, more, {"event": event, "n_q": n_q, "outcome": OUTCOMES[outcome]}

    @property
    def boat(self) -> int:
        """The deciding boat."""
        return self._ints.item(kernel.I_BOAT)

    @property
    def event(self) -> int:
        """The type of the event striking the deciding boat."""
        return self._ints.item(kernel.I_EVENT)

    @property
    def failures(self) -> int:
        """The episode's failures so far."""
        return self._ints.item(kernel.I_FAILURES)

    @property
    def decision(self) -> int:
        """The decisions made so far in the episode (the next one's index)."""
        return self._ints.item(kernel.I_DECISIONS)

    @property
    def busy(self) -> int:
        """The operators busy now."""
        return self._ints.item(kernel.I_BUSY)

    def tasks(self) -> np.ndarray:
        """Each boat's tasks left now.

        Returns
        -------
        numpy.ndarray
            int64, one entry per boat: a buffer, rewritten once the episode moves on.
        """
        return self._tasks

    def n_q(self) -> int:
        """The queue size a boat sees now.

        Returns
        -------
        int
            N_q: the boats waiting, and the one served if `Scenario.nq_counts` is
            "system".
        """
        return self._view.item(2)

    def boat_nvec(self) -> list[int]:
        """The number of values of each entry of `boat_view`.

        Returns
        -------
        list of int
            n_events + 1, max(tasks) + 1 and capacity + 1 (a MultiDiscrete's nvec).
        """
        s = self.scenario
        return [s.n_events + 1, max(s.tasks) + 1, s.capacity + 1]

    def boat_view(self, b: int) -> np.ndarray:
        """What boat `b` observes (what an IL-O learner observes).

        Parameters
        ----------
        b : int
            The boat, 0 .. n_boats - 1 (not checked here).

        Returns
        -------
        numpy.ndarray
            int64 `[event, tasks left, N_q]`: the type of the event striking the boat
            (n_events if it is not deciding), its tasks left and N_q.
        """
        view = self._view
        if b == self._ints.item(kernel.I_BOAT):  # its view, written by the kernel's step
            return view.copy()
        return np.array((self._n_events, self._tasks.item(b), view.item(2)), dtype=np.int64)

    def boat_views(self) -> np.ndarray:
        """Every boat's `boat_view`.

        Returns
        -------
        numpy.ndarray
            int64, shape (n_boats, 3), one row per boat (a new array).
        """
        views = np.empty((self.scenario.n_boats, 3), np.int64)
        views[:, 0] = self.scenario.n_events
        if not self.over:
            views[self.boat, 0] = self.event
        views[:, 1] = self.tasks()
        views[:, 2] = self.n_q()
        return views

    def team_nvec(self) -> list[int]:
        """The number of values of each entry of `team_view`.

        Returns
        -------
        list of int
            n_boats + 1, n_events + 1, then 3 and max(tasks) + 1 per boat, then those of
            the `features` (capacity + 1 for N_q, episode_events + 1 for the decision,
            n_operators + 1 for the operators busy).
        """
        s = self.scenario
        extra = {"n_q": s.capacity + 1, "decision": s.episode_events + 1,
                 "busy": s.n_operators + 1}
        return ([s.n_boats + 1, s.n_events + 1] + [3, max(s.tasks) + 1] * s.n_boats
                + [extra[f] for f in self.features])

    def team_view(self) -> np.ndarray:
        """The team's joint state.

        Returns
        -------
        numpy.ndarray
            int64 (a new array): the deciding boat and its event type (n_boats and
            n_events once the episode is over), every boat's status (0 autonomy,
            1 waiting, 2 failed) and tasks left, then the `features` asked for (N_q, the
            decision's index, the operators busy).
        """
        s, out, n = self.scenario, self._team, self.scenario.n_boats
        if self.over:
            out[0], out[1] = s.n_boats, s.n_events
        else:
            out[0], out[1] = self.boat, self.event
        out[2:2 + 2 * n:2] = self.sim.boats[:, kernel.STATUS]
        out[3:3 + 2 * n:2] = self.tasks()
        k = 2 + 2 * n
        for feature in self.features:
            out[k] = (self.n_q() if feature == "n_q" else
                      self.decision if feature == "decision" else self.busy)
            k += 1
        return out.copy()

    def metrics(self) -> dict[str, float]:
        """The episode's metrics so far, final once it is over.

        Returns
        -------
        dict of str to float
            Each of `balking.METRICS` and its value.
        """
        out = np.empty(len(kernel.METRICS))
        sim = self.sim
        kernel.metrics(self.model.cfg, sim.boats, sim.clocks, sim.ints, sim.floats, out)
        return dict(zip(kernel.METRICS, out.tolist()))

    def summary(self) -> dict[str, float]:
        """`metrics`, and the episode's generating rates.

        Returns
        -------
        dict of str to float
            `metrics`, then "lam" and "mu" as the episode drew them (noise included).
        """
        par = self.model.par
        return {**self.metrics(), "lam": par[0, kernel.LAM] * self.factors[0],
                "mu": par[0, kernel.MU] * self.factors[1]}

    def text(self) -> str:
        """The state as text.

        Returns
        -------
        str
            One line: the time, the decisions, each boat's status and tasks left, the
            operator's queue and the team reward so far.
        """
        boats, i, f = self.sim.boats, self.sim.ints, self.sim.floats
        cells = " ".join(f"{b}:{STATUS_NAMES[boats[b, kernel.STATUS]]}{tasks}"
                         for b, tasks in enumerate(self.tasks()))
        c = self.scenario.n_operators
        busy = int(i[kernel.I_BUSY])
        beside = i[kernel.I_BESIDE + kernel.S_BOAT::kernel.SERVER_COLUMNS][:max(busy - 1, 0)]
        served = ", ".join(f"boat {b}" for b in ([i[kernel.I_S_BOAT]] if busy else [])
                           + beside.tolist())
        return (f"t = {f[kernel.F_T]:.2f}, decision {i[kernel.I_DECISIONS]} of "
                f"{self.scenario.episode_events}; boats (status, tasks left) {cells}; "
                f"{'operator' if c == 1 else f'{c} operators'} serving {served or 'nobody'}, "
                f"{i[kernel.I_QUEUED]} waiting; "
                f"team reward {f[kernel.F_REWARD]:.3f}")


@dataclass(frozen=True)
class ExternalPolicy:
    """A policy written outside the package: a function of an observation to an action.

    Parameters
    ----------
    act : callable
        observation -> action (0 join, 1 balk, anything `as_action` accepts).
    view : {"boat", "team"}
        What `act` observes: the deciding boat's `[event, tasks left, N_q]` (as the
        PettingZoo environments' boats, and IL-O), or the team's joint state (as
        `balking.env.TeamEnv`, with `features`).
    features : tuple of str
        The optional entries of the team's view (`TEAM_FEATURES`).
    name : str
        The policy's name in result tables.

    Raises
    ------
    TypeError
        If `act` is not callable.
    ValueError
        If `view` or a feature is not allowed, or `name` is not a non-empty string.

    Examples
    --------
    >>> from balking import Scenario, evaluate
    >>> fifo = ExternalPolicy(lambda observation: 0, name="join always")
    >>> evaluate(Scenario(), fifo, 2, seeds=[0]).joins.tolist()
    [20, 20]
    """

    act: Callable
    view: str = "boat"
    features: tuple = ()
    name: str = "external"

    def __post_init__(self):
        if not callable(self.act):
            raise TypeError(f"act must be a callable (observation -> action), got "
                            f"{type(self.act).__name__}")
        check_choice("view", self.view, VIEWS)
        for feature in self.features:
            check_choice("features", feature, TEAM_FEATURES)
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")


def evaluate_external(scenario: Scenario, policy, episodes: int = 30,
                      seeds: int | Iterable[int] = 30, noise: float = 0.0,
                      noise_scale: str = "half-width") -> pd.DataFrame:
    """Test phase of an outside policy, on exactly the episodes `evaluate` runs.

    Parameters
    ----------
    scenario : Scenario
        The model (not a Schedule).
    policy : callable or ExternalPolicy
        A plain callable is `ExternalPolicy(policy)`: it observes the deciding boat's
        `[event, tasks left, N_q]` (an int64 array) and returns 0 (join) or 1 (balk).
    episodes : int
        Test episodes per seed.
    seeds : int or iterable of int
        A count n (seeds 0 .. n-1) or the seeds; the episodes are their test streams.
    noise, noise_scale
        As `evaluate` (`noise_half_width`), with the same draws.

    Returns
    -------
    pandas.DataFrame
        One row per (seed, episode), the columns of `evaluate`'s: policy, seed, episode,
        lam, mu and `balking.METRICS`.

    Raises
    ------
    TypeError
        If `scenario` is not a Scenario or `policy` is not callable.
    ValueError
        If `episodes`, `seeds` or the noise is out of range, or the policy returns an
        action that is not 0 or 1.
    """
    if not isinstance(policy, ExternalPolicy):
        if not callable(policy):
            raise TypeError(f"policy must be a callable or an ExternalPolicy, got "
                            f"{type(policy).__name__}")
        policy = ExternalPolicy(policy, name=getattr(policy, "__name__", "external"))
    episodes = episode_count(episodes)
    seeds = seed_list(seeds, episodes)
    stepper = Stepper(scenario, "test", noise, noise_scale, policy.features)
    view = (stepper.team_view if policy.view == "team"
            else lambda: stepper.boat_view(stepper.boat))
    rows = []
    for seed in seeds:
        for episode in range(episodes):
            more = stepper.start(int(seed) if episode == 0 else None)
            while more:
                action = policy.act(view())
                try:
                    action = as_action(action)
                except ValueError as error:
                    raise ValueError(f"{policy.name}: {error}") from None
                _, more = stepper.act(action)
            rows.append({"seed": int(seed), "episode": episode, **stepper.summary()})
    frame = pd.DataFrame(rows, columns=["seed", "episode", "lam", "mu", *kernel.METRICS])
    frame.insert(0, "policy", policy.name)
    for metric in COUNTS:
        frame[metric] = frame[metric].astype(np.int64)
    return frame
