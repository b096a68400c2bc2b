"""The scenario: the paper's water-monitoring set-up and every choice it leaves open.

`Scenario` holds the values the paper states (five boats, thirty locations, lam = 0.25,
mu = 0.27, twenty events an episode, the rewards of Section 4, the events of Table 1) and,
as named fields with defaults, every choice the paper leaves open (see the README's
ambiguity ledger). `Schedule` changes some of its values from a given episode on, as in
the paper's service-rate and event-mix experiments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

READINGS = ("literal", "rates")
NQ_CONVENTIONS = ("system", "queue")
DISCIPLINES = ("fifo", "sjf")
EVENT_PROCESSES = ("autonomy", "per-boat", "any-boat")


def _is_int(value) -> bool:
    """An integer that is not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _is_real(value) -> bool:
    """A real number (not a bool); NaN is left to the range checks, which refuse it."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {value!r}")


@dataclass(frozen=True)
class Scenario:
    """One configuration of the boats, the operator's queue and the reward.

    Fields marked [paper] are the paper's values; fields marked [choice] are where the
    paper is silent, each with the default argued in the README's ambiguity ledger.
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
    """[choice] How the reward's mu_bar, lam_bar, t_serv are read: "literal" or "rates"."""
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

    def __post_init__(self) -> None:
        for name in ("n_boats", "n_locations", "episode_events"):
            value = getattr(self, name)
            _require(_is_int(value) and value >= 1, name,
                     "an integer >= 1", value)
        _require(self.n_locations >= self.n_boats, "n_locations",
                 f"an integer >= n_boats ({self.n_boats})", self.n_locations)
        for name in ("lam", "mu"):
            value = getattr(self, name)
            _require(_is_real(value) and math.isfinite(value) and value > 0, name,
                     "a finite rate > 0", value)
        for name in ("R_S", "R_F", "R_T"):
            value = getattr(self, name)
            _require(_is_real(value) and math.isfinite(value), name, "a finite number", value)
        _require(_is_real(self.task_time) and self.task_time > 0, "task_time",
                 "a number > 0 (math.inf for tasks that never end)", self.task_time)
        _require(_is_real(self.repair_factor) and math.isfinite(self.repair_factor)
                 and self.repair_factor > 0, "repair_factor", "a finite number > 0",
                 self.repair_factor)
        n = len(self.event_names)
        _require(n >= 1, "event_names", "a non-empty tuple", self.event_names)
        _require(len(self.p_fail) == n, "p_fail",
                 f"a tuple of {n} probabilities, one per event type", self.p_fail)
        _require(all(_is_real(p) and 0.0 <= p <= 1.0 for p in self.p_fail), "p_fail",
                 "probabilities in [0, 1]", self.p_fail)
        _require(len(self.event_mix) == n, "event_mix",
                 f"a tuple of {n} probabilities, one per event type", self.event_mix)
        _require(all(_is_real(p) and 0.0 <= p <= 1.0 for p in self.event_mix), "event_mix",
                 "probabilities in [0, 1]", self.event_mix)
        _require(abs(sum(self.event_mix) - 1.0) <= 1e-9, "event_mix",
                 "probabilities summing to 1", self.event_mix)
        _require(self.reading in READINGS, "reading", f"one of {READINGS}", self.reading)
        _require(self.nq_counts in NQ_CONVENTIONS, "nq_counts",
                 f"one of {NQ_CONVENTIONS}", self.nq_counts)
        _require(self.discipline in DISCIPLINES, "discipline",
                 f"one of {DISCIPLINES}", self.discipline)
        _require(self.event_process in EVENT_PROCESSES, "event_process",
                 f"one of {EVENT_PROCESSES}", self.event_process)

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
        if self.reading == "literal":
            mu_bar, t_serv = 1 / self.mu, 1 / self.mu
        else:
            mu_bar, t_serv = self.mu, self.mu
        return {"mu_bar": mu_bar, "lam_bar": self.lam, "t_serv": t_serv}

    def reward_join(self, n_q):
        """R(S_i, Join) = R_S - (N_q mu_bar + t_serv), for a number or an array of N_q."""
        t = self.reward_terms
        return self.R_S - (n_q * t["mu_bar"] + t["t_serv"])

    def reward_fail(self, n_q):
        """R(S_i, Balk) when the boat then fails: R_F (mu_bar / lam_bar) + N_q, for a number
        or an array of N_q."""
        t = self.reward_terms
        return self.R_F * (t["mu_bar"] / t["lam_bar"]) + n_q

    def changed(self, at: int, **changes) -> Schedule:
        """This scenario until episode `at`, then with `changes` applied (a `Schedule`)."""
        return Schedule(((0, self),)).changed(at, **changes)


SCHEDULABLE = frozenset({"lam", "mu", "event_mix", "p_fail", "task_time", "repair_factor",
                         "R_S", "R_F", "R_T"})
"""Fields a `Schedule` may change between episodes; the others fix the state space."""


@dataclass(frozen=True)
class Schedule:
    """Scenarios in force from given episodes on: ((0, s0), (2150, s1), ...)."""

    phases: tuple[tuple[int, Scenario], ...] = field(default=((0, Scenario()),))

    def __post_init__(self) -> None:
        _require(len(self.phases) >= 1, "phases", "a non-empty tuple", self.phases)
        starts = [start for start, _ in self.phases]
        _require(starts[0] == 0, "phases", "a tuple whose first phase starts at episode 0",
                 starts)
        _require(all(a < b for a, b in zip(starts, starts[1:])), "phases",
                 "phases with strictly increasing start episodes", starts)
        first = self.phases[0][1]
        for _, s in self.phases:
            _require(isinstance(s, Scenario), "phases", "(episode, Scenario) pairs", s)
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
        """This schedule with `changes` applied from episode `at` on."""
        _require(_is_int(at) and at > self.phases[-1][0], "at",
                 f"an episode after the last change ({self.phases[-1][0]})", at)
        unknown = set(changes) - SCHEDULABLE
        if unknown:
            raise ValueError(f"cannot schedule a change of {sorted(unknown)}; "
                             f"schedulable fields are {sorted(SCHEDULABLE)}")
        return Schedule(self.phases + ((int(at), replace(self.phases[-1][1], **changes)),))

    def at(self, episode: int) -> Scenario:
        """The scenario in force at `episode`."""
        current = self.phases[0][1]
        for start, s in self.phases:
            if start <= episode:
                current = s
        return current


def as_schedule(scenario: Scenario | Schedule) -> Schedule:
    """A `Schedule` for either a scenario (constant) or a schedule."""
    if isinstance(scenario, Schedule):
        return scenario
    if isinstance(scenario, Scenario):
        return Schedule(((0, scenario),))
    raise TypeError(f"scenario must be a Scenario or a Schedule, got {type(scenario).__name__}")
