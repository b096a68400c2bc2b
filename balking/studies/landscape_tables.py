"""The landscape of open choices run whole and kept: `landscape` and `learner_choices` of
`balking.studies.landscape`, their tables kept by `cache.stored` ("landscape") under a
digest of the very arguments the two computations receive, so that a table computed
under other arguments is never read as current.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from ..model.checks import check_int, require
from ..store import cache
from .landscape import Grid, landscape, learner_choices

SEARCH_FIRST = 1000
"""The first of the search seeds: seeds from 1000 on are none of the training seeds
(0 .. seeds - 1)."""


def landscape_study(grid: Grid, seeds: int = 30, episodes: int = 4000,
                    test_episodes: int = 30, search_seeds: int = 10, search_episodes: int = 40,
                    choice_readings: Iterable[str] = ("literal", "rates"), noise: float = 0.5
                    ) -> dict[str, pd.DataFrame]:
    """C1-C3 at every combination of the choices, and the learners' and the noise's
    choices, computed or read back.

    Parameters
    ----------
    grid : Grid
        The values of each choice, as `landscape` takes them.
    seeds, episodes, test_episodes
        Training seeds (0 .. seeds - 1), learning episodes per seed and greedy test
        episodes per seed.
    search_seeds : int
        How many seeds the threshold rules are searched on, from `SEARCH_FIRST` on.
    search_episodes : int
        Test episodes per search seed.
    choice_readings : iterable of str
        The readings of `learner_choices`.
    noise : float
        The noise level at which `learner_choices` reads C10.

    Returns
    -------
    dict of str to pandas.DataFrame
        "claims" and "exact" of `landscape`, the claims with a column `panel` (C2, or the
        claim and its time metric: "C1 idle", "C3 wait"), and "choices" of
        `learner_choices`.

    Raises
    ------
    ValueError
        If an argument is not one `landscape` or `learner_choices` accepts.
    """
    require(isinstance(grid, Grid), "grid", "a Grid", grid)
    search_seeds = check_int("search_seeds", search_seeds, 1)
    inputs = {"readings": list(grid.readings), "event_processes": list(grid.event_processes),
              "repair_factors": list(grid.repair_factors),
              "nq_counts_values": list(grid.nq_counts), "metrics": list(grid.metrics),
              "seeds": seeds, "episodes": episodes,
              "test_episodes": test_episodes, "search_seeds": search_seeds,
              "search_episodes": search_episodes, "choice_readings": list(choice_readings),
              "noise": noise}
    search = dict(search_seeds=range(SEARCH_FIRST, SEARCH_FIRST + search_seeds),
                  search_episodes=search_episodes)

    def compute():
        tables = landscape(Grid(inputs["readings"], inputs["event_processes"],
                                inputs["repair_factors"], inputs["nq_counts_values"],
                                inputs["metrics"]), episodes, seeds, test_episodes, **search)
        tables["choices"] = learner_choices(inputs["choice_readings"], episodes, seeds,
                                            test_episodes, noise, **search)
        return tables

    tables = cache.stored("landscape", inputs, compute)
    claims = tables["claims"]
    claims["panel"] = np.where(claims.claim == "C2", "C2",
                               claims.claim + " " + claims.metric.str.replace("_time", ""))
    return tables


__all__ = ["SEARCH_FIRST", "landscape_study"]
