"""Fixed policies: the paper's baselines without balking, Naor's threshold rule, sanity checks.

A fixed policy is a table of join probabilities indexed by event type and the queue size
N_q the deciding boat sees (counted as `Scenario.nq_counts` says), or by event type, the
deciding boat's tasks left and N_q. FIFO and SJF without balking are `AlwaysJoin` run
under the scenario's `discipline`.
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
    the deciding boat's tasks left and N_q.
    """

    name = "policy"

    @abstractmethod
    def join_table(self, scenario: Scenario) -> np.ndarray:
        """P(Join) per event type, (tasks left,) and N_q = 0..capacity."""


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
    """Join with probability `p_join` whatever the state."""

    p_join: float = 0.5
    name = "random"

    def __post_init__(self):
        check_real("p_join", self.p_join, 0.0, 1.0, what="a probability")

    def join_table(self, scenario):
        return np.full(_shape(scenario), self.p_join)


@dataclass(frozen=True)
class ThresholdPolicy(Policy):
    """Join an event of type j iff N_q <= thresholds[j] (a negative threshold: never)."""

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
    threshold: never); thresholds[j] has one entry per t = 0 .. max(scenario.tasks)."""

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


def naor_thresholds(scenario: Scenario) -> tuple[int, ...]:
    """Per event type, Naor's individual threshold floor(R mu / C) read off the reward.

    With N_q = n, a join earns R_S - t_serv - n mu_bar and a balk of type j earns, in
    expectation, p_j (R_F mu_bar / lam_bar + n) + (1 - p_j) R_T. Joining pays while
    R - n C / mu >= 0 with R = the join's gain over a balk at n = 0 and
    C / mu = mu_bar + p_j, the gain lost per boat already there: Naor's rule for a boat
    that weighs only its own decision's reward. A type with R < 0 is never joined (-1);
    with R = 0 joining pays (ties with balking) only at N_q = 0.
    """
    check_scenario(scenario)
    out = []
    for p in scenario.p_fail:
        R = scenario.reward_join(0) - (p * scenario.reward_fail(0) + (1 - p) * scenario.R_T)
        C = (scenario.reward_terms["mu_bar"] + p) * scenario.mu
        out.append(-1 if R < 0 else 0 if R == 0
                   else min(naor_threshold(R, C, scenario.mu), scenario.capacity))
    return tuple(out)


@dataclass(frozen=True)
class NaorPolicy(Policy):
    """Naor's individual threshold per event type, derived from the scenario's reward."""

    name = "naor"

    def join_table(self, scenario):
        return ThresholdPolicy(naor_thresholds(scenario)).join_table(scenario)


__all__ = ["Policy", "AlwaysJoin", "AlwaysBalk", "RandomPolicy", "ThresholdPolicy",
           "TaskThresholdPolicy", "NaorPolicy", "naor_thresholds"]
