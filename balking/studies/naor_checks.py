"""Naor's analysis beside the model: the thresholds of the individual, social and revenue
rules over R/C, the M/M/1/K queue by capacity, the simulator's always-join queue against
M/M/1/K, and the join tables IL-O learns against Naor's thresholds.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

from ..agents.learners import IndependentLearners
from ..agents.policies import AlwaysJoin, naor_thresholds
from ..exact.naor import mm1k, naor_threshold, revenue_threshold, social_threshold
from ..model.checks import check_int, require
from ..model.scenario import Scenario
from ..simulation.runners import evaluate, train
from .stats import check_frame, summary


def threshold_rules(rc: Iterable[float], lam: float, mu: float) -> pd.DataFrame:
    """The capacities of Naor's rules at each R/C (with C = 1).

    Parameters
    ----------
    rc : iterable of float
        Values of R/C (time units).
    lam, mu : float
        Arrival and service rates.

    Returns
    -------
    pandas.DataFrame
        Columns R_over_C; "individual, eq. (B-Thresh)" (Naor's n_s + 1: the most
        requests in the system under the individual rule); "individual, Naor n_s";
        "social optimum n_o"; "revenue maximum n_r".

    Raises
    ------
    ValueError
        If a value of `rc`, `lam` or `mu` is out of `balking.exact.naor.REAL_RANGE`.
    """
    rc = np.asarray(list(rc), dtype=float)
    rules = {
        "individual, eq. (B-Thresh)": [naor_threshold(x, 1.0, mu) + 1 for x in rc],
        "individual, Naor n_s": [naor_threshold(x, 1.0, mu) for x in rc],
        "social optimum n_o": [social_threshold(x, 1.0, lam, mu) for x in rc],
        "revenue maximum n_r": [revenue_threshold(x, 1.0, lam, mu) for x in rc],
    }
    return pd.DataFrame({"R_over_C": rc, **rules})


def mm1k_by_capacity(lam: float, mu: float, k_max: int) -> pd.DataFrame:
    """The stationary M/M/1/K queue for K = 1 .. k_max.

    Parameters
    ----------
    lam, mu : float
        Arrival and service rates.
    k_max : int
        The largest capacity K, >= 1.

    Returns
    -------
    pandas.DataFrame
        Columns K, L (mean number in the system), W (mean sojourn) and balk_prob (pi_K),
        one row per K.

    Raises
    ------
    ValueError
        If `k_max` is not an integer >= 1, or a rate is out of range.

    Examples
    --------
    >>> mm1k_by_capacity(1.0, 2.0, 3).round(3)
       K      L      W  balk_prob
    0  1  0.333  0.500      0.333
    1  2  0.571  0.667      0.143
    2  3  0.733  0.786      0.067
    """
    ks = np.arange(1, check_int("k_max", k_max, 1) + 1)
    queues = [mm1k(lam, mu, int(K)) for K in ks]
    return pd.DataFrame({"K": ks, "L": [q.L for q in queues], "W": [q.W for q in queues],
                         "balk_prob": [q.balk_prob for q in queues]})


def simulated_mm1k(scenarios: Mapping[int, Scenario], seeds: int) -> tuple[pd.DataFrame,
                                                                           pd.DataFrame]:
    """The simulator's always-join queue against M/M/1/K: one episode per seed of each
    scenario (K boats, tasks that never end), its time-average number in the system
    L = idle time / mission time and mean sojourn W = idle time / joins.

    Parameters
    ----------
    scenarios : dict of int to Scenario
        The scenario of each capacity K (K boats).
    seeds : int
        Episodes (one per seed) per K.

    Returns
    -------
    runs : pandas.DataFrame
        One row per (K, seed): evaluate's columns, K, L and W.
    sim : pandas.DataFrame
        `summary` of L and W by K, with the M/M/1/K value (`theory`, at each scenario's
        lam and mu) and z = (mean - theory) / sem.

    Raises
    ------
    ValueError
        If `scenarios` is not a non-empty dict of Scenario by K.
    """
    require(isinstance(scenarios, Mapping) and len(scenarios) > 0
            and all(isinstance(s, Scenario) for s in scenarios.values()), "scenarios",
            "a non-empty dict of Scenario by capacity K", scenarios)
    runs = pd.concat([evaluate(s, AlwaysJoin(), episodes=1, seeds=seeds).assign(K=K)
                      for K, s in scenarios.items()], ignore_index=True)
    runs["L"] = runs["idle_time"] / runs["mission_time"]
    runs["W"] = runs["idle_time"] / runs["joins"]
    sim = summary(runs, by="K", metrics=("L", "W"))
    sim["theory"] = [getattr(mm1k(scenarios[K].lam, scenarios[K].mu, int(K)), m)
                     for K, m in zip(sim["K"], sim["metric"])]
    sim["z"] = (sim["mean"] - sim["theory"]) / sim["sem"]
    return runs, sim


MAP_COLUMNS = ["reading", "event", "tasks", "queue", "join", "naor_threshold"]
"""The columns of `learned_policy_maps`' table."""


def learned_policy_maps(scenarios: Mapping[str, Scenario], episodes: int = 4000,
                        seeds: int = 30) -> tuple[pd.DataFrame, dict[str, int]]:
    """IL-O trained on each scenario, its greedy join tables beside Naor's thresholds.

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The scenario of each reading.
    episodes, seeds
        Learning episodes per seed, and the seeds.

    Returns
    -------
    maps : pandas.DataFrame
        Columns `MAP_COLUMNS`: per reading, event, tasks left (> 0) and N_q, the share of
        seeds x boats whose table joins, and Naor's threshold of the event.
    ties : dict of str to int
        Per reading, the decision states with tied Q-values (acted on at random).

    Raises
    ------
    ValueError
        If `episodes` or `seeds` is out of range (as `train`).
    """
    maps, ties = [], {}
    for r, s in scenarios.items():
        learner = IndependentLearners(observe_queue=True)
        train(s, learner, episodes, seeds=seeds)
        policy = learner.policy_frame()
        policy = policy[policy["tasks"] > 0].assign(join=lambda f: (f["action"] == "join") * 1.0)
        ties[r] = int((policy["action"] == "tie").sum())
        cells = policy.groupby(["event", "tasks", "queue"], as_index=False)["join"].mean()
        cells["naor_threshold"] = cells["event"].map(dict(enumerate(naor_thresholds(s))))
        maps.append(cells.assign(reading=r))
    return pd.concat(maps, ignore_index=True)[MAP_COLUMNS], ties


def panel_summary(maps: pd.DataFrame) -> pd.DataFrame:
    """One row per (reading, event) of `maps`: Naor's n, capped at the largest N_q a boat
    sees; the largest N_q at which most tables join (-1: none); how far the tables agree
    with their majority (mean of max(join, 1 - join)); how much the joining share changes
    with the tasks left (largest spread over tasks at one N_q).

    Parameters
    ----------
    maps : pandas.DataFrame
        The table of `learned_policy_maps`.

    Returns
    -------
    pandas.DataFrame
        Columns reading, event ("E1", ...), naor_n, majority_joins_to, agreement,
        tasks_spread.

    Raises
    ------
    ValueError
        If `maps` lacks a column of `MAP_COLUMNS`.
    """
    check_frame(maps, MAP_COLUMNS, "maps")
    q_max = int(maps["queue"].max())

    def summarised(cells):
        by_queue = cells.groupby("queue")["join"]
        majority = [q for q, share in by_queue.mean().items() if share >= 0.5]
        return {"naor_n": min(int(cells["naor_threshold"].iloc[0]), q_max),
                "majority_joins_to": max(majority, default=-1),
                "agreement": np.maximum(cells["join"], 1 - cells["join"]).mean(),
                "tasks_spread": (by_queue.max() - by_queue.min()).max()}

    return pd.DataFrame([{"reading": r, "event": f"E{e + 1}", **summarised(cells)}
                         for (r, e), cells in maps.groupby(["reading", "event"], sort=False)])


__all__ = ["threshold_rules", "mm1k_by_capacity", "simulated_mm1k", "MAP_COLUMNS",
           "learned_policy_maps", "panel_summary"]
