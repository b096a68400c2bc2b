"""Fixed policies: the paper's baselines without balking, Naor's threshold rule, sanity checks.

A fixed policy is a table of join probabilities indexed by event type and the queue size
N_q the deciding boat sees (counted as `Scenario.nq_counts` says), or by event type, the
deciding boat's tasks left and N_q. FIFO and SJF without balking are `AlwaysJoin` run
under the scenario's `discipline`. The policies and where each comes from are listed in
docs/model.md, section "Fixed policies".
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..exact.naor import naor_threshold
from ..model.scenario import Scenario, check_scenario
from ..model.checks import as_tuple, check_real, is_int, require


class Policy(ABC):
    """A fixed decision rule: `join_table(scenario)[event, n_q]` is P(Join).

    A subclass defines `name` and `join_table(scenario)`: an array of probabilities in
    [0, 1] of shape (scenario.n_events, scenario.capacity + 1), by event type and N_q, or
    (scenario.n_events, max(scenario.tasks) + 1, scenario.capacity + 1), by event type,
    the deciding boat's tasks left and N_q. A probability strictly between 0 and 1 is
    settled by a draw of the agent stream.
    """

    name = "policy"

    @abstractmethod
    def join_table(self, scenario: Scenario) -> np.ndarray:
        """P(Join) per event type, (tasks left,) and N_q = 0..capacity.

        Parameters
        ----------
        scenario : Scenario
            The scenario the policy acts in.

        Returns
        -------
        numpy.ndarray
            Probabilities in [0, 1] of shape (n_events, capacity + 1), or
            (n_events, max(tasks) + 1, capacity + 1) for a policy that sees tasks left.

        Raises
        ------
        TypeError
            If `scenario` is not a `Scenario`.
        ValueError
            If the policy does not fit the scenario (e.g. thresholds for another number
            of event types).
        """


def _shape(scenario: Scenario) -> tuple[int, int]:
    """(n_events, capacity + 1), the shape of `scenario`'s join table by event and N_q."""
    check_scenario(scenario)
    return scenario.n_events, scenario.capacity + 1


@dataclass(frozen=True)
class AlwaysJoin(Policy):
    """Every boat always joins the queue: FIFO or SJF without balking."""

    name = "always-join"

    def join_table(self, scenario):
        return np.ones(_shape(scenario))


@dataclass(frozen=True)
class AlwaysBalk(Policy):
    """No boat ever joins; the only requests are repairs after failures."""

    name = "always-balk"

    def join_table(self, scenario):
        return np.zeros(_shape(scenario))


@dataclass(frozen=True)
class RandomPolicy(Policy):
    """Join with probability `p_join` whatever the state.

    Parameters
    ----------
    p_join : float, default 0.5
        The probability of joining, in [0, 1].

    Raises
    ------
    ValueError
        If `p_join` is not a probability.
    """

    p_join: float = 0.5
    name = "random"

    def __post_init__(self):
        check_real("p_join", self.p_join, 0.0, 1.0, what="a probability")

    def join_table(self, scenario):
        return np.full(_shape(scenario), self.p_join)


@dataclass(frozen=True)
class ThresholdPolicy(Policy):
    """Join an event of type j iff N_q <= thresholds[j] (a negative threshold: never).

    Parameters
    ----------
    thresholds : tuple of int
        One threshold per event type of the scenario it acts in.

    Raises
    ------
    ValueError
        If `thresholds` is not a non-empty sequence of integers.

    Examples
    --------
    >>> from balking import Scenario, ThresholdPolicy
    >>> ThresholdPolicy((2, 1, -1)).join_table(Scenario())
    array([[1., 1., 1., 0., 0., 0.],
           [1., 1., 0., 0., 0., 0.],
           [0., 0., 0., 0., 0., 0.]])
    """

    thresholds: tuple[int, ...]
    name = "threshold"

    def __post_init__(self):
        allowed = "a tuple of integers, one per event type"
        thresholds = as_tuple("thresholds", self.thresholds, allowed)
        require(len(thresholds) >= 1 and all(is_int(k) for k in thresholds), "thresholds",
                 allowed, self.thresholds)
        object.__setattr__(self, "thresholds", thresholds)

    def join_table(self, scenario):
        if len(self.thresholds) != _shape(scenario)[0]:
            raise ValueError(f"thresholds must have one entry per event type "
                             f"({scenario.n_events}), got {self.thresholds!r}")
        n_q = np.arange(_shape(scenario)[1])
        return (n_q[None, :] <= np.asarray(self.thresholds)[:, None]).astype(float)


@dataclass(frozen=True)
class TaskThresholdPolicy(Policy):
    """Join an event of type j with t tasks left iff N_q <= thresholds[j][t] (a negative
    threshold: never).

    Parameters
    ----------
    thresholds : tuple of tuple of int
        One row per event type, each with one entry per t = 0 .. max(scenario.tasks).

    Raises
    ------
    ValueError
        If `thresholds` is not a non-empty sequence of rows of integers, all of one
        length.
    """

    thresholds: tuple[tuple[int, ...], ...]
    name = "task-threshold"

    def __post_init__(self):
        allowed = "a tuple of rows of integers, one row per event type"
        rows = as_tuple("thresholds", self.thresholds, allowed)
        rows = tuple(as_tuple("thresholds", row, allowed) for row in rows)
        require(len(rows) >= 1 and len({len(r) for r in rows}) == 1
                 and all(is_int(k) for r in rows for k in r), "thresholds",
                 f"{allowed}, all of one length", self.thresholds)
        object.__setattr__(self, "thresholds", rows)

    def join_table(self, scenario):
        n_events, n_q = _shape(scenario)
        tasks = max(scenario.tasks) + 1
        table = np.asarray(self.thresholds)
        if table.shape != (n_events, tasks):
            raise ValueError(f"thresholds must have {n_events} rows (event types) of "
                             f"{tasks} (tasks left 0 .. {tasks - 1}), got shape {table.shape}")
        return (np.arange(n_q)[None, None, :] <= table[:, :, None]).astype(float)


def _join_gain(scenario: Scenario, p: float, n_q: int) -> float:
    """A join's reward less the expected reward of a balk that fails with probability p,
    at N_q = n_q."""
    return scenario.reward_join(n_q) - (p * scenario.reward_fail(n_q) + (1 - p) * scenario.R_T)


def naor_thresholds(scenario: Scenario) -> tuple[int, ...]:
    """Per event type, Naor's individual threshold read off the reward, for c operators.

    A join waits for nothing up to N_q = f (f = c - 1 when N_q counts the system, 0 when
    it counts the queue); R is a join's gain over a balk at N_q = f and C / (c mu) =
    mu_bar / c + p_j the gain lost per boat beyond it, so that the threshold is
    f + floor(R c mu / C) (Knudsen's rule for c servers; Naor's floor(R mu / C) at
    c = 1). The derivation: docs/model.md, section "Fixed policies".

    Parameters
    ----------
    scenario : Scenario
        The scenario whose reward, p_fail and operators give R and C.

    Returns
    -------
    tuple of int
        Per event type, ``f + naor_threshold(R, C, c mu)`` capped at the capacity; f
        where R = 0; where R < 0, the largest N_q < f at which a join still gains, -1
        (never join) if there is none.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.

    Examples
    --------
    >>> from balking import Scenario, naor_thresholds
    >>> naor_thresholds(Scenario()), naor_thresholds(Scenario(reading="rates"))
    ((5, 2, 0), (2, 2, 1))
    >>> naor_thresholds(Scenario(n_operators=2))
    (5, 4, 2)
    """
    check_scenario(scenario)
    c, mu_bar = scenario.n_operators, scenario.reward_terms["mu_bar"]
    free = c - 1 if scenario.nq_counts == "system" else 0
    out = []
    for p in scenario.p_fail:
        R = _join_gain(scenario, p, free)
        if R >= 0:
            C = (mu_bar + c * p) * scenario.mu
            k = free if R == 0 else free + naor_threshold(R, C, c * scenario.mu)
        else:
            k = max((n for n in range(free) if _join_gain(scenario, p, n) >= 0), default=-1)
        out.append(min(k, scenario.capacity))
    return tuple(out)


@dataclass(frozen=True)
class NaorPolicy(Policy):
    """Naor's individual threshold per event type, derived from the scenario's reward."""

    name = "naor"

    def join_table(self, scenario):
        return ThresholdPolicy(naor_thresholds(scenario)).join_table(scenario)


__all__ = ["Policy", "AlwaysJoin", "AlwaysBalk", "RandomPolicy", "ThresholdPolicy",
           "TaskThresholdPolicy", "NaorPolicy", "naor_thresholds"]
