"""The best fixed policy of a class, found by search on common random numbers.

Two classes of deterministic threshold rules (`balking.agents.policies`): every
`ThresholdPolicy` is scored (`exhaustive`); a `TaskThresholdPolicy` is improved from the
best of them one threshold at a time (`coordinate_ascent`), which finds a local optimum of
its class. Every rule is scored on the same test episodes of the same seeds (`Scorer`,
`score`), and `validate` scores the winner again on other seeds, free of the winner's
curse. Why, and the defaults' sizes, are in docs/model.md, section "Fixed policies".

A search's result is kept like a run (`balking.store.cache.remembered`), found again by its
arguments on the same code. The objective is one column of the runners' tables:
"team_reward" is maximised, "idle_time" and "wait_time" are minimised (`OBJECTIVES`).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..exact.optimal import OBJECTIVES
from ..model import kernel

from ..store import cache
from ..agents.policies import Policy, TaskThresholdPolicy, ThresholdPolicy
from ..model.kernel import environment
from ..simulation.arguments import seed_list
from ..simulation.runners import policy_array, run_fixed
from ..model.scenario import Scenario, check_scenario
from ..model.streams import streams
from ..model.checks import check_choice, check_int, is_int
from .stats import standard_error, t_half_width


@dataclass(frozen=True)
class Found:
    """The best rule found and the rules evaluated on the way.

    Parameters
    ----------
    policy : Policy
        The best rule.
    value : float
        Its mean objective per episode on the search's episodes.
    evaluated : pandas.DataFrame
        One row per rule evaluated: rule (its thresholds), value, sem (over seeds).
    """

    policy: Policy
    value: float
    """The best rule's mean objective per episode on the search's episodes."""
    evaluated: pd.DataFrame
    """One row per rule evaluated: `rule` (its thresholds), `value`, `sem` (over seeds)."""


class Scorer:
    """Policies' mean objective per seed on the same test episodes: what `evaluate`
    gives, without its table, for the many rules of a search. Use it in a `with` block
    (its threads, one per CPU, end there); call it with a policy.

    Parameters
    ----------
    scenario : Scenario
        The scenario the policies act in (checked by the caller).
    objective : str
        A column of `balking.model.kernel.METRICS`.
    seeds : list of int
        The seeds whose test streams are replayed for every policy.
    episodes : int
        Test episodes per seed.
    """

    def __init__(self, scenario: Scenario, objective: str, seeds: list[int], episodes: int):
        self.scenario, self.episodes = scenario, episodes
        self.column = kernel.METRICS.index(objective)
        self.env = environment(scenario)
        self.phase = np.zeros(episodes, np.int64)
        self.factors = np.ones((episodes, 2))
        self.streams = [streams(seed, "test") for seed in seeds]
        self.starts = [[g.bit_generator.state for g in rngs] for rngs in self.streams]
        self.pool = ThreadPoolExecutor(max_workers=os.cpu_count() or 1)

    def _one(self, join, k):
        """Seed k's episodes from its streams' start (a thread runs one seed at a time)."""
        for g, state in zip(self.streams[k], self.starts[k]):
            g.bit_generator.state = state
        out = run_fixed(self.env, join, self.phase, self.factors, self.streams[k],
                         lambda n: None)
        return out[:, self.column].mean()

    def __call__(self, policy: Policy) -> np.ndarray:
        """The policy's mean objective per episode on each seed's episodes.

        Parameters
        ----------
        policy : Policy
            A fixed policy of the scenario.

        Returns
        -------
        numpy.ndarray
            One mean per seed, in the order of `seeds`.
        """
        join = policy_array(policy, self.scenario)
        return np.array(list(self.pool.map(lambda k: self._one(join, k),
                                           range(len(self.streams)))))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.pool.shutdown()


def score(scenario: Scenario, policy: Policy, objective: str, seeds: list[int],
          episodes: int) -> np.ndarray:
    """Per seed, the policy's mean objective per episode over `episodes` test episodes.

    Parameters
    ----------
    scenario : Scenario
        The scenario the policy acts in.
    policy : Policy
        A fixed policy.
    objective : str
        A column of `balking.model.kernel.METRICS`.
    seeds : list of int
        Test seeds.
    episodes : int
        Test episodes per seed.

    Returns
    -------
    numpy.ndarray
        One mean per seed, equal to the per-seed means of
        ``evaluate(scenario, policy, episodes, seeds)``.
    """
    with Scorer(scenario, objective, seeds, episodes) as scorer:
        return scorer(policy)


def _check(scenario, objective, episodes):
    check_scenario(scenario)
    check_choice("objective", objective, tuple(OBJECTIVES))
    return check_int("episodes", episodes, 1)


def _levels(scenario, levels) -> list[int]:
    """The thresholds tried: `levels`, or every one, -1 .. capacity - 1, if None."""
    if levels is None:
        return list(range(-1, scenario.capacity))
    out = list(levels) if isinstance(levels, Iterable) and not isinstance(levels, str) else []
    if not out or not all(is_int(k) and -1 <= k < scenario.capacity for k in out):
        raise ValueError(f"levels must be None or integers in -1 .. {scenario.capacity - 1} "
                         f"(the scenario's capacity - 1), got {levels!r}")
    return sorted({int(k) for k in out})


def _record(rows, rule, per_seed):
    rows.append({"rule": str(rule), "value": per_seed.mean(),
                 "sem": standard_error(per_seed)})


def _remembered(function: str, arguments: dict, search) -> Found:
    """`search()`, or the `Found` that `cache.remembered` kept for `function` called with
    `arguments` (already checked; a scenario or policy among them counts by its repr)."""
    call = (function, *(repr(v) if isinstance(v, (Scenario, Policy)) else v
                        for v in arguments.values()))
    return cache.remembered(lambda: call, search, keep=lambda found: True,
                            spec=dict(kind="search", function=function, arguments=arguments))


def exhaustive(scenario: Scenario, objective: str = "team_reward",
               seeds: int | Iterable[int] = 20, episodes: int = 50,
               levels: Iterable[int] | None = None) -> Found:
    """Every `ThresholdPolicy` of `scenario`, the best by `objective`.

    Parameters
    ----------
    scenario : Scenario
        The scenario the rules act in.
    objective : str, default "team_reward"
        A key of `OBJECTIVES`.
    seeds : int or iterable of int, default 20
        Test seeds (an int n: seeds 0 .. n - 1).
    episodes : int, default 50
        Test episodes per seed, >= 1.
    levels : iterable of int, optional
        The thresholds tried per event type, in -1 .. capacity - 1 (-1: never join); by
        default all of them, (capacity + 1)^n_events rules.

    Returns
    -------
    Found
        The best rule (ties: the first in the order of `itertools.product`), its value
        and every rule's value and standard error over seeds.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `objective`, `seeds`, `episodes` or `levels` is out of its range.
    """
    episodes, seeds = _check(scenario, objective, episodes), seed_list(seeds)
    levels = _levels(scenario, levels)

    def search():
        sense, rows, best = OBJECTIVES[objective], [], None
        with Scorer(scenario, objective, seeds, episodes) as scorer:
            for rule in itertools.product(levels, repeat=scenario.n_events):
                per_seed = scorer(ThresholdPolicy(rule))
                _record(rows, rule, per_seed)
                if best is None or sense * per_seed.mean() > sense * best[1]:
                    best = (rule, per_seed.mean())
        return Found(ThresholdPolicy(best[0]), best[1], pd.DataFrame(rows))

    return _remembered("exhaustive", dict(scenario=scenario, objective=objective,
                                          seeds=seeds, episodes=episodes, levels=levels),
                       search)


def coordinate_ascent(scenario: Scenario, start: ThresholdPolicy,
                      objective: str = "team_reward", seeds: int | Iterable[int] = 20,
                      episodes: int = 50, max_sweeps: int = 10,
                      levels: Iterable[int] | None = None) -> Found:
    """A `TaskThresholdPolicy` improved from `start` one threshold n_{j,t} at a time.

    Each sweep sets each threshold n_{j,t} (t = 1 .. max tasks: a boat with no task left
    never decides) to the best of `levels` with the others fixed; the search stops when
    a sweep improves nothing or after `max_sweeps` sweeps.

    Parameters
    ----------
    scenario : Scenario
        The scenario the rules act in.
    start : ThresholdPolicy
        The first rule, taken with the same threshold at every tasks left.
    objective : str, default "team_reward"
        A key of `OBJECTIVES`.
    seeds : int or iterable of int, default 20
        Test seeds (an int n: seeds 0 .. n - 1).
    episodes : int, default 50
        Test episodes per seed, >= 1.
    max_sweeps : int, default 10
        Most sweeps, >= 1.
    levels : iterable of int, optional
        The thresholds tried, in -1 .. capacity - 1; by default all of them.

    Returns
    -------
    Found
        The rule reached (a local optimum of the class when the sweeps stopped on no
        improvement), its value and every rule evaluated.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `start` not a `ThresholdPolicy`.
    ValueError
        If another argument is out of its range.
    """
    episodes, seeds = _check(scenario, objective, episodes), seed_list(seeds)
    max_sweeps = check_int("max_sweeps", max_sweeps, 1)
    levels = _levels(scenario, levels)
    if not isinstance(start, ThresholdPolicy):
        raise TypeError(f"start must be a ThresholdPolicy, got {type(start).__name__}")

    def search():
        sense, rows = OBJECTIVES[objective], []
        tasks = max(scenario.tasks) + 1
        rule = np.repeat(np.asarray(start.thresholds)[:, None], tasks, axis=1)
        seen = {}

        def value(scorer, candidate):
            key = tuple(tuple(int(k) for k in row) for row in candidate)
            if key not in seen:
                per_seed = scorer(TaskThresholdPolicy(key))
                _record(rows, key, per_seed)
                seen[key] = per_seed.mean()
            return seen[key]

        with Scorer(scenario, objective, seeds, episodes) as scorer:
            rule, best = _ascend(scenario, rule, value_of=lambda c: value(scorer, c),
                                 sense=sense, max_sweeps=max_sweeps, levels=levels)
        return Found(TaskThresholdPolicy(tuple(tuple(int(k) for k in row) for row in rule)),
                     best, pd.DataFrame(rows))

    return _remembered("coordinate_ascent", dict(
        scenario=scenario, start=start, objective=objective, seeds=seeds, episodes=episodes,
        max_sweeps=max_sweeps, levels=levels), search)


def _ascend(scenario, rule, value_of, sense, max_sweeps, levels):
    """Coordinate ascent of `rule` (event types x tasks left) on `value_of`, each
    threshold set to the best of `levels`."""
    best = value_of(rule)
    for _ in range(max_sweeps):
        improved = False
        for j, t in itertools.product(range(scenario.n_events), range(1, rule.shape[1])):
            for level in levels:
                if level == rule[j, t]:
                    continue
                candidate = rule.copy()
                candidate[j, t] = level
                if sense * value_of(candidate) > sense * best:
                    rule, best, improved = candidate, value_of(candidate), True
        if not improved:
            break
    return rule, best


def validate(scenario: Scenario, policy: Policy, objective: str = "team_reward",
             seeds: int | Iterable[int] = range(1000, 1030), episodes: int = 100
             ) -> tuple[float, float, float]:
    """The policy's mean objective per episode on other seeds than the search's, with a
    95 % t interval over seeds.

    Parameters
    ----------
    scenario : Scenario
        The scenario the policy acts in.
    policy : Policy
        A fixed policy, e.g. a search's `Found.policy`.
    objective : str, default "team_reward"
        A key of `OBJECTIVES`.
    seeds : int or iterable of int, default range(1000, 1030)
        Test seeds, other than the search's.
    episodes : int, default 100
        Test episodes per seed, >= 1.

    Returns
    -------
    tuple of float
        (mean, low, high): the mean over seeds and its 95 % t interval.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `objective`, `seeds` or `episodes` is out of its range.
    """
    episodes, seeds = _check(scenario, objective, episodes), seed_list(seeds)
    per_seed = score(scenario, policy, objective, seeds, episodes)
    half = t_half_width(per_seed, 0.95)
    return float(per_seed.mean()), float(per_seed.mean() - half), float(per_seed.mean() + half)


__all__ = ["Found", "Scorer", "score", "exhaustive", "coordinate_ascent",
           "validate"]
