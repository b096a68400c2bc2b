"""The scenario: the paper's water-monitoring set-up and every choice it leaves open.

`Scenario` holds the values the paper states (five boats, thirty locations, lam = 0.25,
mu = 0.27, twenty events an episode, the rewards of its Problem Formulation, the events of
Table 1) and, as named fields with defaults, every choice the paper leaves open (the table
of docs/model.md, section "Parameters"; the reasons in docs/ambiguity-ledger.md).
`Schedule` changes some of its values from a given episode on, as in the paper's
service-rate and event-mix experiments. `as_schedule` and `check_scenario` are the checks
the other modules share.

Bounds. The rates, the reward constants and the sizes are bounded (`RATE_RANGE`,
`REWARD_LIMIT`, `SIZE_LIMITS`) so that every reward, team reward and Q-value stays
finite. A deciding boat sees N_q <= n_boats - 1 < 1e3; mu_bar and t_serv (1/mu or mu, by
`READING_TERMS`) are at most 1e9 and lam_bar (lam or 1/lam) at least 1e-9. A join thus
earns at most |R_S| + N_q mu_bar + t_serv < 1e13 in size, a failure
|R_F| mu_bar / lam_bar + N_q < 2e27 and a balk that ends well |R_T| <= 1e9. A team reward
sums at most episode_events <= 1e7 of them (< 1e35), and a Q-value (gamma <= 1) is an
average of sums of the rewards left in an episode, no larger: all far below the largest
float, 1.8e308. A request lasts on average at most repair_factor / mu <= 1e18 time units.
The sizes keep a fixed policy's table, n_events x (n_boats + 1), and an episode's row of
parameters within a few MiB.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from .checks import (as_tuple, check_choice, check_int, check_real, is_int,
                         is_real, require)

READING_TERMS = {
    "literal": ("time", "time", "rate"),
    "rates": ("rate", "rate", "rate"),
    "mixed": ("rate", "time", "rate"),
    "times": ("time", "time", "time"),
}
"""How each reading takes the reward's symbols (mu_bar, t_serv, lam_bar): "time" is the
mean time (1/mu for mu_bar and t_serv, 1/lam for lam_bar), "rate" the rate (mu, lam).

- "literal": the paper's words: mu_bar "the average service time" and t_serv "the average
  time needed to resolve the request" are 1/mu, lam_bar "the events arrival rate" is lam;
- "rates": the symbols' names and "the same as lambda and mu": mu_bar = t_serv = mu,
  lam_bar = lam;
- "mixed": mu_bar the rate mu (its name), t_serv the time 1/mu (its words), lam_bar = lam;
- "times": every symbol a mean time: mu_bar = t_serv = 1/mu, lam_bar = 1/lam (the mean
  time between events), so that a failure costs R_F lam / mu + N_q.
"""
READINGS = ("literal", "rates")
"""The two main readings, under which every claim is reported; `READING_TERMS` holds
every valid reading."""
NQ_CONVENTIONS = ("system", "queue")
DISCIPLINES = ("fifo", "sjf")
EVENT_PROCESSES = ("autonomy", "per-boat", "any-boat")

RATE_RANGE = (1e-9, 1e9)
"""Range of the rates lam and mu, of task_time (besides math.inf) and of repair_factor."""
REWARD_LIMIT = 1e9
"""Largest size of the reward constants R_S, R_F and R_T."""
SIZE_LIMITS = {"n_boats": 1000, "n_locations": 10**7, "episode_events": 10**7,
               "event types": 1000, "n_operators": 64}
"""Largest number of boats, locations, decisions an episode, event types and operators."""


@dataclass(frozen=True)
class Scenario:
    """One configuration of the boats, the operator's queue and the reward.

    Fields marked [paper] are the paper's values; fields marked [choice] are where the
    paper is silent, each with the default argued in docs/ambiguity-ledger.md. Each
    field's own docstring says what it means; docs/model.md ("Parameters") gives the
    table with the paper's symbols. Every field is checked when the scenario is built.

    Parameters
    ----------
    n_boats : int, default 5
        Number of boats, 1 to ``SIZE_LIMITS["n_boats"]``.
    n_locations : int, default 30
        Locations to visit (tasks), at least `n_boats`.
    lam, mu : float, default 0.25, 0.27
        Event rate and the operator's service rate, in `RATE_RANGE`.
    episode_events : int, default 20
        Decisions an episode, 1 to ``SIZE_LIMITS["episode_events"]``.
    R_S, R_F, R_T : float, default 1.0, -2.0, 0.3
        The reward constants of a join, a failed balk and a balk that ends well, of size
        at most `REWARD_LIMIT`.
    event_names : tuple of str
        Distinct names of the event types (Table 1's three by default).
    p_fail, event_mix : tuple of float
        Per event type, the probability that a balking boat fails, and the probability of
        the type (summing to 1); one entry per event type.
    task_time : float, default 80 / 6
        Mean time of one task in autonomy, in `RATE_RANGE`, or ``math.inf``.
    repair_factor : float, default 2.0
        How many times longer than a service a repair takes on average, in `RATE_RANGE`.
    reading : str, default "literal"
        A key of `READING_TERMS`.
    nq_counts : str, default "system"
        One of `NQ_CONVENTIONS`.
    discipline : str, default "fifo"
        One of `DISCIPLINES`.
    event_process : str, default "autonomy"
        One of `EVENT_PROCESSES`.
    n_operators : int, default 1
        Identical operators serving the one queue, 1 to ``SIZE_LIMITS["n_operators"]``.

    Raises
    ------
    ValueError
        If a field is out of its range or not one of its choices; the message names the
        field and what it allows.

    See Also
    --------
    Schedule : scenarios that change from given episodes on.

    Examples
    --------
    >>> from balking import Scenario
    >>> s = Scenario()
    >>> s.tasks
    (6, 6, 6, 6, 6)
    >>> s.reward_terms
    {'mu_bar': 3.7037037037037033, 'lam_bar': 0.25, 't_serv': 3.7037037037037033}
    >>> round(Scenario(reading="rates").reward_join(2), 12)
    0.19
    >>> Scenario(lam=0)
    Traceback (most recent call last):
    ...
    ValueError: lam must be a finite rate in [1e-9, 1e9] (> 0, ...), got 0
    """

    n_boats: int = 5
    """[paper] Number of boats (autonomous surface vessels)."""
    n_locations: int = 30
    """[paper] Locations to visit, split as evenly as possible among the boats [choice]."""
    lam: float = 0.25
    """[paper] Rate of the team's Poisson stream of events, per time unit."""
    mu: float = 0.27
    """[paper] Service rate of the operator: a request takes Exp(mu) time."""
    episode_events: int = 20
    """[paper] Decisions after which an episode stops taking events."""
    R_S: float = 1.0
    """[paper] Reward constant of a join."""
    R_F: float = -2.0
    """[paper] Reward constant of a balk that ends in failure."""
    R_T: float = 0.3
    """[paper] Reward of a balk that ends well."""
    event_names: tuple[str, ...] = (
        "Battery-Recharge",
        "Traversing-Dangerous-Area",
        "Losing-Connection",
    )
    """[paper, Table 1] Event types E1, E2, E3."""
    p_fail: tuple[float, ...] = (0.9, 0.4, 0.2)
    """[paper, Table 1] Probability that a boat balking at each event type fails."""
    event_mix: tuple[float, ...] = (1 / 3, 1 / 3, 1 / 3)
    """[paper] Probability of each event type; uniform in the paper's main runs."""
    task_time: float = 80 / 6
    """[choice] Mean Exp time for a boat in autonomy to finish one task; math.inf: never."""
    repair_factor: float = 2.0
    """[choice] A failed boat's repair takes Exp(mu / repair_factor): this many times longer."""
    reading: str = "literal"
    """[choice] How the reward's mu_bar, t_serv, lam_bar are read: a key of
    `READING_TERMS`, "literal", "rates", "mixed" or "times"."""
    nq_counts: str = "system"
    """[choice] N_q and S_q count the requests in the "system" or only in the "queue"."""
    discipline: str = "fifo"
    """[paper] Operator's order: "fifo", or "sjf" (shortest service first, non-preemptive)."""
    event_process: str = "autonomy"
    """[choice] Which boats events strike: "autonomy" (the team's stream of rate lam, while
    some boat works, strikes a working boat), "per-boat" (each working boat has its own
    stream of rate lam / n_boats), "any-boat" (the team's stream, while some boat has
    tasks left, strikes any such boat, waiting or failed ones too, which may then queue
    a second request)."""
    n_operators: int = 1
    """[choice] Identical operators c serving the one queue, each one request at a time in
    the order of `discipline`, non-preemptive; the paper's is one."""

    def __post_init__(self) -> None:
        for name in ("n_boats", "n_locations", "episode_events", "n_operators"):
            check_int(name, getattr(self, name), 1, SIZE_LIMITS[name])
        if self.n_boats > self.n_locations:
            # The field moved from its default is the one told: n_boats=50 is about the fleet.
            if self.n_boats != Scenario.n_boats:
                raise ValueError(
                    f"n_boats must be an integer in [1, n_locations] = [1, {self.n_locations}] "
                    f"(every boat has locations to visit; more boats, up to "
                    f"{SIZE_LIMITS['n_boats']}, need as many locations), got {self.n_boats!r}")
            raise ValueError(
                f"n_locations must be an integer in [n_boats, {SIZE_LIMITS['n_locations']}] = "
                f"[{self.n_boats}, {SIZE_LIMITS['n_locations']}] (every boat has locations to "
                f"visit), got {self.n_locations!r}")
        for name in ("lam", "mu"):
            check_real(name, getattr(self, name), *RATE_RANGE, what="a finite rate",
                        note=" (> 0, and bounded so that every reward stays finite)")
        for name in ("R_S", "R_F", "R_T"):
            check_real(name, getattr(self, name), -REWARD_LIMIT, REWARD_LIMIT,
                        what="a finite number")
        if not (is_real(self.task_time) and self.task_time == math.inf):
            check_real("task_time", self.task_time, *RATE_RANGE,
                        what="math.inf (tasks that never end) or a mean time")
        check_real("repair_factor", self.repair_factor, *RATE_RANGE, what="a finite number")
        names = as_tuple("event_names", self.event_names, "a tuple of event type names")
        n = len(names)
        require(1 <= n <= SIZE_LIMITS["event types"]
                 and all(isinstance(e, str) and e for e in names) and len(set(names)) == n,
                 "event_names", f"a tuple of 1 to {SIZE_LIMITS['event types']} distinct "
                 "non-empty strings", self.event_names)
        object.__setattr__(self, "event_names", names)
        for name in ("p_fail", "event_mix"):
            allowed = f"a tuple of {n} probabilities in [0, 1], one per event type"
            values = as_tuple(name, getattr(self, name), allowed)
            require(len(values) == n and all(is_real(p) and 0.0 <= p <= 1.0 for p in values),
                     name, allowed, getattr(self, name))
            object.__setattr__(self, name, values)
        require(abs(sum(self.event_mix) - 1.0) <= 1e-9, "event_mix",
                 "probabilities summing to 1", self.event_mix)
        check_choice("reading", self.reading, tuple(READING_TERMS))
        check_choice("nq_counts", self.nq_counts, NQ_CONVENTIONS)
        check_choice("discipline", self.discipline, DISCIPLINES)
        check_choice("event_process", self.event_process, EVENT_PROCESSES)

    @property
    def n_events(self) -> int:
        """Number of event types."""
        return len(self.event_names)

    @property
    def tasks(self) -> tuple[int, ...]:
        """Tasks of each boat at the start of an episode (an even split)."""
        q, r = divmod(self.n_locations, self.n_boats)
        return tuple(q + (b < r) for b in range(self.n_boats))

    @property
    def capacity(self) -> int:
        """Most requests the system can hold: one per boat, unless events also strike
        waiting boats ("any-boat"), when each decision may add one."""
        if self.event_process == "any-boat":
            return max(self.n_boats, self.episode_events)
        return self.n_boats

    @property
    def reward_terms(self) -> dict[str, float]:
        """The reward's estimated symbols mu_bar, lam_bar and t_serv under `reading`."""
        mu_bar, t_serv, lam_bar = READING_TERMS[self.reading]
        service = {"time": 1 / self.mu, "rate": self.mu}
        events = {"time": 1 / self.lam, "rate": self.lam}
        return {"mu_bar": service[mu_bar], "lam_bar": events[lam_bar], "t_serv": service[t_serv]}

    def ahead(self, n_q):
        """The requests a joining boat waits for, k, where it sees N_q: with c operators
        max(0, N_q - c + 1) when N_q counts the system, N_q when it counts the queue.

        Parameters
        ----------
        n_q : float or numpy.ndarray
            The queue size N_q the deciding boat sees (a number, or an array of them).

        Returns
        -------
        float or numpy.ndarray
            k, of the shape of `n_q`; `n_q` itself with one operator.
        """
        c = self.n_operators
        if c == 1 or self.nq_counts == "queue":
            return n_q
        return np.maximum(n_q - (c - 1), 0)

    def reward_join(self, n_q):
        """The reward of a join, R(S_i, Join) = R_S - (k mu_bar / c + t_serv).

        k = `ahead(n_q)` is the number of completions the join waits for; with c = 1
        operator it is N_q, and this is the paper's R_S - (N_q mu_bar + t_serv).

        Parameters
        ----------
        n_q : float or numpy.ndarray
            The queue size N_q the deciding boat sees (a number, or an array of them).

        Returns
        -------
        float or numpy.ndarray
            The reward, of the shape of `n_q`; mu_bar and t_serv are `reward_terms`.
        """
        t = self.reward_terms
        return self.R_S - (self.ahead(n_q) * t["mu_bar"] / self.n_operators + t["t_serv"])

    def reward_fail(self, n_q):
        """The reward of a failed balk, R(S_i, Balk) = R_F (mu_bar / lam_bar) + N_q.

        Parameters
        ----------
        n_q : float or numpy.ndarray
            The queue size N_q the deciding boat sees (a number, or an array of them).

        Returns
        -------
        float or numpy.ndarray
            The reward, of the shape of `n_q`; mu_bar and lam_bar are `reward_terms`.
        """
        t = self.reward_terms
        return self.R_F * (t["mu_bar"] / t["lam_bar"]) + n_q

    def changed(self, at: int, **changes) -> Schedule:
        """This scenario until episode `at`, then with `changes` applied.

        Parameters
        ----------
        at : int
            The first episode (> 0) of the changed scenario.
        **changes
            New values of fields of `SCHEDULABLE`.

        Returns
        -------
        Schedule
            ``((0, self), (at, self with changes))``.

        Raises
        ------
        ValueError
            If `at` is not an integer > 0, or a field changed is not in `SCHEDULABLE`.

        Examples
        --------
        >>> from balking import Scenario
        >>> schedule = Scenario().changed(2150, mu=0.5)
        >>> schedule.at(2149).mu, schedule.at(2150).mu
        (0.27, 0.5)
        """
        return Schedule(((0, self),)).changed(at, **changes)


SCHEDULABLE = frozenset({"lam", "mu", "event_mix", "p_fail", "task_time", "repair_factor",
                         "R_S", "R_F", "R_T"})
"""Fields a `Schedule` may change between episodes; the others fix the state space."""


@dataclass(frozen=True)
class Schedule:
    """Scenarios in force from given episodes on: ((0, s0), (2150, s1), ...).

    Parameters
    ----------
    phases : tuple of (int, Scenario)
        Pairs of (first episode, scenario), the first at episode 0, the episodes strictly
        increasing; by default the paper's scenario throughout. The scenarios may differ
        only in the fields of `SCHEDULABLE` (the others fix the state space).

    Raises
    ------
    ValueError
        If `phases` is not such a tuple, or a scenario changes a field not in
        `SCHEDULABLE`.

    See Also
    --------
    Scenario.changed : the usual way to build one.
    """

    phases: tuple[tuple[int, Scenario], ...] = field(default=((0, Scenario()),))

    def __post_init__(self) -> None:
        allowed = "a non-empty tuple of (episode, Scenario) pairs"
        phases = as_tuple("phases", self.phases, allowed)
        require(len(phases) >= 1, "phases", allowed, self.phases)
        for pair in phases:
            require(isinstance(pair, (tuple, list)) and len(pair) == 2, "phases", allowed,
                     pair)
            require(is_int(pair[0]) and pair[0] >= 0, "phases",
                     "pairs whose episode is an integer >= 0", pair[0])
            require(isinstance(pair[1], Scenario), "phases", "(episode, Scenario) pairs",
                     pair[1])
        object.__setattr__(self, "phases", tuple((int(start), s) for start, s in phases))
        starts = [start for start, _ in self.phases]
        require(starts[0] == 0, "phases", "a tuple whose first phase starts at episode 0",
                 starts)
        require(all(a < b for a, b in zip(starts, starts[1:])), "phases",
                 "phases with strictly increasing start episodes", starts)
        first = self.phases[0][1]
        for _, s in self.phases:
            for f in fields(Scenario):
                if f.name not in SCHEDULABLE and getattr(s, f.name) != getattr(first, f.name):
                    raise ValueError(
                        f"{f.name} cannot change within a schedule (it fixes the state "
                        f"space); only {sorted(SCHEDULABLE)} can")

    @property
    def base(self) -> Scenario:
        """The scenario of episode 0."""
        return self.phases[0][1]

    def changed(self, at: int, **changes) -> Schedule:
        """This schedule with `changes` applied to its last scenario from episode `at` on.

        Parameters
        ----------
        at : int
            The first episode of the new phase, after the last phase's start.
        **changes
            New values of fields of `SCHEDULABLE`.

        Returns
        -------
        Schedule
            The phases of this schedule and the new one.

        Raises
        ------
        ValueError
            If `at` is not after the last phase's start, or a field changed is not in
            `SCHEDULABLE`.
        """
        require(is_int(at) and at > self.phases[-1][0], "at",
                 f"an episode after the last change ({self.phases[-1][0]})", at)
        unknown = set(changes) - SCHEDULABLE
        if unknown:
            raise ValueError(f"cannot schedule a change of {sorted(unknown)}; "
                             f"schedulable fields are {sorted(SCHEDULABLE)}")
        return Schedule(self.phases + ((int(at), replace(self.phases[-1][1], **changes)),))

    def at(self, episode: int) -> Scenario:
        """The scenario in force at `episode`.

        Parameters
        ----------
        episode : int
            An episode number, >= 0.

        Returns
        -------
        Scenario
            The scenario of the last phase starting at or before `episode`.

        Raises
        ------
        ValueError
            If `episode` is not an integer >= 0.
        """
        check_int("episode", episode, 0)
        current = self.phases[0][1]
        for start, s in self.phases:
            if start <= episode:
                current = s
        return current


def as_schedule(scenario: Scenario | Schedule) -> Schedule:
    """A `Schedule` for either a scenario (constant) or a schedule.

    Parameters
    ----------
    scenario : Scenario or Schedule
        What to run.

    Returns
    -------
    Schedule
        `scenario` itself if a schedule, else the schedule of that scenario alone.

    Raises
    ------
    TypeError
        If `scenario` is neither.
    """
    if isinstance(scenario, Schedule):
        return scenario
    if isinstance(scenario, Scenario):
        return Schedule(((0, scenario),))
    raise TypeError(f"scenario must be a Scenario or a Schedule, got {type(scenario).__name__}")


def check_scenario(scenario, name: str = "scenario") -> Scenario:
    """`scenario`, checked to be a `Scenario`.

    Parameters
    ----------
    scenario : Scenario
        The value to check (a `Schedule` is refused).
    name : str, default "scenario"
        The argument's name in the error message.

    Returns
    -------
    Scenario
        `scenario`.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` (for a schedule, the message says to pass one of
        its scenarios).
    """
    if not isinstance(scenario, Scenario):
        hint = (" (for a Schedule, pass one of its scenarios: schedule.base or "
                "schedule.at(episode))" if isinstance(scenario, Schedule) else "")
        raise TypeError(f"{name} must be a Scenario, got {type(scenario).__name__}{hint}")
    return scenario
