"""The size claims C1-C3 on the queue-only problem of each reading, beside that problem's
exact ceilings: where the optimum is known, how far the learners, and the best threshold
rule, stand from it."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import pandas as pd

from ..exact.optimal import queue_only
from ..model.checks import check_choice, require
from ..model.scenario import Scenario
from .ceilings import exact, exact_claims
from .claims import SIZE_METRICS
from .landscape import learner_runs


def queue_only_claims(scenarios: Mapping[str, Scenario], episodes: int = 4000,
                      seeds: int = 30, test_episodes: int = 30,
                      metrics: Iterable[str] = SIZE_METRICS
                      ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """`exact` and `exact_claims` of the queue-only problem of each reading's scenario,
    IL-U, IL-O and FIFO trained and tested on it (`learner_runs`).

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The scenario of each reading.
    episodes, seeds, test_episodes
        As in `learner_runs`.
    metrics : iterable of str
        C1's and C3's time metrics (of `SIZE_METRICS`), each a set of claims.

    Returns
    -------
    exact_values : pandas.DataFrame
        The rows of `exact` of each reading, with a column `reading`.
    claims : pandas.DataFrame
        The rows of `exact_claims` of each reading and metric, with a column `reading`.

    Raises
    ------
    ValueError
        If `scenarios` is not a non-empty dict of Scenario, or a metric is not one of
        `SIZE_METRICS`.
    """
    require(isinstance(scenarios, Mapping) and len(scenarios) > 0
            and all(isinstance(s, Scenario) for s in scenarios.values()), "scenarios",
            "a non-empty dict of Scenario by reading", scenarios)
    metrics = [check_choice(f"metrics[{i}]", m, SIZE_METRICS) for i, m in enumerate(metrics)]
    exact_tables, claims = [], []
    for reading, s in scenarios.items():
        problem = queue_only(s)
        values = exact(problem).assign(reading=reading)
        exact_tables.append(values)
        runs = learner_runs(problem, episodes, seeds, test_episodes)
        for metric in metrics:
            claims.append(exact_claims(runs, values, metric).assign(reading=reading))
    return pd.concat(exact_tables, ignore_index=True), pd.concat(claims, ignore_index=True)


__all__ = ["queue_only_claims"]
