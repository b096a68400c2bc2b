"""What common random numbers buy: the standard error of a paired difference between two
models run on the same seeds (the same event streams), against that of the same
difference between runs on independent seeds."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..agents.learners import IndependentLearners
from ..agents.policies import AlwaysJoin
from ..model.checks import check_int
from ..model.scenario import Scenario, check_scenario
from ..simulation.runners import evaluate, train
from .experiments import per_seed
from .stats import standard_error

OTHER_FIRST = 1000
"""FIFO's independent seeds start here, none of them a training seed."""


def common_random_numbers(scenario: Scenario, seeds: int = 30, episodes: int = 4000,
                          test_episodes: int = 30) -> pd.DataFrame:
    """IL-O's differences from FIFO and from IL-U, in idle time and team reward, paired on
    common random numbers and between independent runs.

    IL-O and IL-U are trained on seeds 0 .. seeds - 1 and IL-U again on seeds .. 2 seeds - 1;
    FIFO is tested on seeds 0 .. seeds - 1 and on `OTHER_FIRST` on. Each model's per-seed
    test means give the paired difference's mean and SEM (same seeds) and the independent
    difference's mean and SEM (hypot of the two SEMs).

    Parameters
    ----------
    scenario : Scenario
        The scenario of every run.
    seeds : int
        Seeds of each comparison, at least 2.
    episodes, test_episodes : int
        Learning episodes and greedy test episodes per seed.

    Returns
    -------
    pandas.DataFrame
        One row per (comparison, metric): difference, se_common, difference_independent,
        se_independent, and variance_ratio = (se_independent / se_common)^2.

    Raises
    ------
    ValueError
        If `seeds` is not an integer >= 2 or a run's argument is out of range.
    """
    check_scenario(scenario)
    seeds = check_int("seeds", seeds, 2)
    same = list(range(seeds))
    other = list(range(seeds, 2 * seeds))
    trained = {}
    for name, observe_queue, seed_list in (("IL-O", True, same), ("IL-U", False, same),
                                           ("IL-U other seeds", False, other)):
        trained[name] = IndependentLearners(observe_queue=observe_queue)
        train(scenario, trained[name], episodes, seeds=seed_list)
    tests = {name: per_seed(evaluate(scenario, learner, test_episodes).assign(model=name))
             for name, learner in trained.items()}
    tests["FIFO"] = per_seed(evaluate(scenario, AlwaysJoin(), test_episodes, seeds=same)
                             .assign(model="FIFO"))
    tests["FIFO other seeds"] = per_seed(evaluate(scenario, AlwaysJoin(), test_episodes,
                                                  seeds=OTHER_FIRST + np.array(same))
                                         .assign(model="FIFO other seeds"))
    rows = []
    for other_name in ("FIFO", "IL-U"):
        for metric in ("idle_time", "team_reward"):
            a = tests["IL-O"][metric].to_numpy()
            with_crn = a - tests[other_name][metric].to_numpy()
            b = tests[f"{other_name} other seeds"][metric].to_numpy()
            without = np.hypot(standard_error(a), standard_error(b))
            rows.append({"comparison": f"IL-O - {other_name}", "metric": metric,
                         "difference": with_crn.mean(), "se_common": standard_error(with_crn),
                         "difference_independent": a.mean() - b.mean(),
                         "se_independent": without,
                         "variance_ratio": (without / standard_error(with_crn)) ** 2})
    return pd.DataFrame(rows)


__all__ = ["OTHER_FIRST", "common_random_numbers"]
