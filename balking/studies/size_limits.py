"""What a size claim's measured figure is read against: the best policy found and the
best any policy can do.

Ceilings. The ceiling of a size claim is the best value of its statistic that any policy
of the test phase reaches, the claim's reference fixed (C1: the least idle time's
decrease against FIFO's, C2: the best team reward's gain over IL-U's, C3: the least idle
time's decrease against IL-U's): the learners, the fixed policies and whatever else the
runs' test phase holds (`balking.studies.ceilings.with_best_rules` adds the best threshold
rules found by search), except those run under another operator (`CEILING_EXCLUDED`).
The policy is chosen by its point estimate, then its interval is bootstrapped like the
claim's (`ceiling`). It is a lower bound of the best any policy could do: how far below
the optimum it may stay is measured on the queue-only problem
(`balking.studies.ceilings.exact`). The idle and waiting times do not depend on the
reward's reading: C1's and C3's ceilings take the policies of every reading's runs of the
same dynamics (`pool`), so that a time ceiling does not depend on which reading's runs
found its policy.

Upper bounds. The upper bound of a size claim is the claim's statistic of the best value
that any policy can reach in expectation (`upper_bound`: `balking.exact.bounds.bound`,
the exact optimum of the full model where it is solved, else a decision-wise bound),
against the claim's reference: FIFO valued exactly where the model is solved
(`exact_reference`), so that the bound is one number; otherwise as measured, its
interval from the reference's seeds alone.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pandas as pd

from ..agents.policies import AlwaysJoin
from ..exact.bounds import Bound, bound, exactly_solved, full_policy_value
from ..model.deprecation import deprecated
from ..model.scenario import READINGS, Scenario
from .experiments import Runs, seed_columns
from .stats import apply_statistic, bootstrap


CEILING_EXCLUDED = ("SJF",)
"""Models of a test phase that are no candidates for a ceiling: SJF changes the operator's
discipline, not the boats' decisions."""


def _time_scenario(scenario: Scenario, objective: str) -> Scenario:
    """`scenario` under the first main reading for a time, which no reading changes."""
    return scenario if objective == "team_reward" else replace(scenario, reading=READINGS[0])


def upper_bound(scenario: Scenario, objective: str) -> Bound:
    """`balking.exact.bounds.bound` of `objective` under `scenario` (a time's under the
    first main reading, since the idle and waiting times do not depend on the reward).

    Parameters
    ----------
    scenario : Scenario
        The scenario of the claim's runs.
    objective : str
        "team_reward", "idle_time" or "wait_time".

    Returns
    -------
    Bound
        The best value any policy can reach in expectation, and how it was obtained.
    """
    return bound(_time_scenario(scenario, objective), objective)


@functools.lru_cache(maxsize=64)
def _fifo_value(scenario: Scenario, metric: str) -> float:
    return full_policy_value(scenario, AlwaysJoin().join_table(scenario))[metric]


def exact_reference(scenario: Scenario, reference: str, metric: str) -> float | None:
    """The exact expected `metric` of an episode of the claim's `reference` where it is a
    fixed policy of a model solved exactly (FIFO without balking: `full_policy_value`),
    else None (a learner's, or a model not solved: measured).

    Parameters
    ----------
    scenario : Scenario
        The scenario of the claim's runs (anything else, e.g. a schedule: None).
    reference : str
        The claim's reference model ("FIFO", "IL-U").
    metric : str
        A column of `balking.model.kernel.METRICS`.

    Returns
    -------
    float or None
        The exact value, or None where it is measured.
    """
    if reference != "FIFO" or not isinstance(scenario, Scenario):
        return None
    scenario = _time_scenario(scenario, metric)
    return _fifo_value(scenario, metric) if exactly_solved(scenario) else None


def ceiling(test: pd.DataFrame, reference: str, metric: str,
            statistic: Callable[[np.ndarray], np.ndarray]
            ) -> tuple[tuple[float, float, float], str]:
    """The best `statistic` of (policy, `reference`) in `metric` over the policies of a test
    phase (all but `CEILING_EXCLUDED`): its (point, low, high) and the policy's name.

    The policy is chosen by its point estimate, then its interval is bootstrapped
    (`bootstrap`).

    Parameters
    ----------
    test : pandas.DataFrame
        A test phase, columns model, seed, episode and `metric`.
    reference : str
        The claim's reference model, a model of `test`.
    metric : str
        The column compared.
    statistic : callable
        As `bootstrap` takes it: columns (policy, reference).

    Returns
    -------
    tuple
        ((point, low, high), the best policy's model name).

    Raises
    ------
    ValueError
        If `test` lacks `reference` or its models are not run on the same seeds.
    """
    models = [m for m in test.model.unique() if m not in CEILING_EXCLUDED]
    means = seed_columns(test, models + [reference], metric)
    points = [float(apply_statistic(statistic, means[:, [i, -1]].mean(axis=0, keepdims=True))[0])
              for i in range(len(models))]
    best = models[int(np.argmax(points))]
    return bootstrap(seed_columns(test, [best, reference], metric), statistic), best


def _dynamics(runs: Runs):
    """What the policies' times depend on: the scenario but its reading, and the test
    phase's seeds and episodes (None for a schedule: never pooled)."""
    if not isinstance(runs.scenario, Scenario):
        return None
    test = runs.test
    return (replace(runs.scenario, reading=READINGS[0]),
            tuple(sorted(test.seed.unique())), int(test.episode.max()))


def pool(runs_by_reading: dict[str, Runs], reading: str) -> Runs:
    """The runs of `reading`, their test phase joined by the policies of the other
    readings' runs of the same dynamics, named "<model> [<reading>]" (those of
    `CEILING_EXCLUDED` left out).

    The reward's reading changes no time: a policy found under one reading is a policy of
    every reading, with the same idle and waiting time on the same episodes. These are
    the candidates of C1's and C3's ceilings, the same for every reading.

    Parameters
    ----------
    runs_by_reading : dict of Runs
        Runs by reading, as `claims_table` takes them.
    reading : str
        A key of `runs_by_reading`.

    Returns
    -------
    Runs
        The runs of `reading` with the other readings' policies in their test phase.
    """
    own = runs_by_reading[reading]
    key = _dynamics(own)
    frames = [own.test]
    for other, runs in runs_by_reading.items():
        if other == reading or key is None or _dynamics(runs) != key:
            continue
        test = runs.test[~runs.test.model.isin(CEILING_EXCLUDED)]
        frames.append(test.assign(model=test.model + f" [{other}]"))
    return replace(own, test=pd.concat(frames, ignore_index=True))


__getattr__ = deprecated(__name__, {"pooled": ("balking.studies.size_limits.pool", lambda: pool)})

__all__ = ["CEILING_EXCLUDED", "ceiling", "upper_bound", "exact_reference", "pool"]
