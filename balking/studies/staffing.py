"""The staffing study: how many operators a fleet needs, and what a balking policy is worth
in operators.

A fleet of n boats is the paper's team scaled boat for boat (`fleet`): each boat keeps the
paper's share of the events (the team's rate lam grows with n, so that every working boat
is struck at lam / 5 = 0.05 per time unit), of the locations (6) and of the decisions of an
episode (4), so that an episode lasts as long as the paper's, about one mission. Events
strike each working boat on its own stream (`BASE`: the "per-boat" process), so that a
boat's rate does not grow when others wait. c identical operators serve the one queue
(`Scenario.n_operators`).

`staffing_study` runs, for every fleet and staffing, FIFO (every boat joins), Naor's rule,
IL-O and TL (where its joint table fits: `TL_FLEETS`) on the same test episodes of each
seed, and the exact optimum of each objective where the full model is solved, else the
decision-wise bound (`balking.exact.bounds.bound`). Its tables are kept by
`balking.store.cache.stored` ("staffing"). From them:

- `summary`: each model's idle time and team reward per boat, mean over seeds with a t
  interval;
- `staffing_curve`: the operators each model needs to keep the idle time per boat under
  a target, a multiple of `own_service` (the idle time of a boat that joins at every
  decision and never waits);
- `operators_worth`: the operators FIFO needs to idle as little as the best balking
  policy does with c, read off FIFO's curve by linear interpolation between whole
  operators, minus c: what the policy is worth in operators, with a percentile bootstrap
  interval over seeds (`balking.studies.stats.bootstrap`).

The method and its choices: docs/staffing.md.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import replace

import numpy as np
import pandas as pd

from ..agents import registry
from ..agents.policies import AlwaysJoin, NaorPolicy
from ..exact.bounds import bound
from ..model.checks import check_int, check_real, require
from ..model.scenario import SIZE_LIMITS, Scenario, check_scenario
from ..simulation.runners import evaluate, train
from ..store import cache
from .experiments import Budget, items_of
from .jobs import run
from .stats import LEVEL, bootstrap, check_frame, summary as stats_summary

FLEETS = (5, 10, 20, 50)
"""The fleets of the study, in boats: the paper's 5, then twice, four and ten times it."""

MODELS = ("FIFO", "Naor", "IL-O", "TL")
"""The models run, in the figures' order: FIFO without balking, Naor's rule and the
learners IL-O and TL."""

BALKING = ("Naor", "IL-O", "TL")
"""The models that may balk, among which `operators_worth` takes the best."""

FIXED = {"FIFO": AlwaysJoin, "Naor": NaorPolicy}
"""The fixed policies of `MODELS`, by name."""

TL_FLEETS = (5, 10)
"""The fleets TL is run on. Its table has a row per joint state met (every boat's status
and tasks left): in 4000 training episodes of one seed, about three quarters of the
decisions meet a state for the first time at 5 boats, 94 % at 10 boats (24 MiB a seed)
and 98 % at 20 (60 MiB a seed), states that the test episodes do not meet again, so that
TL would act on untrained rows (docs/staffing.md)."""

TARGETS = (1.25, 1.5)
"""The idle-time targets of the staffing curve, as multiples of `own_service`: waiting
may add a quarter, or a half, to a boat's share of service."""

METRICS = ("team_reward", "idle_time", "wait_time", "joins", "balks", "failures",
           "decisions")
"""The per-episode metrics kept, as means over each seed's test episodes."""

PER_BOAT = {"idle_per_boat": "idle_time", "reward_per_boat": "team_reward"}
"""The per-boat metrics `per_boat` adds, and the team's metric each divides."""

BASE = Scenario(event_process="per-boat")
"""The team the fleets scale: the paper's, with events striking each working boat on its
own stream of rate lam / n_boats. Under the default "autonomy" process the team's one
stream strikes whichever boats work, so in a crowded queue the few working boats of a
large fleet would be struck at up to the whole team's rate (2.5 per time unit at 50 boats,
fifty times a boat's rate in the paper)."""

OBJECTIVES = {"idle_time": "idle_per_boat", "team_reward": "reward_per_boat"}
"""The objectives solved exactly or bounded, and their per-boat column."""


def fleet(n_boats: int, n_operators: int = 1, base: Scenario = BASE) -> Scenario:
    """The scenario `base` scaled to `n_boats` boats, each keeping its share, served by
    `n_operators` operators.

    Parameters
    ----------
    n_boats : int
        Boats, 1 to ``SIZE_LIMITS["n_boats"]``.
    n_operators : int, default 1
        Operators, 1 to ``SIZE_LIMITS["n_operators"]``.
    base : Scenario, default `BASE`
        The team scaled: its locations and decisions an episode must be whole multiples
        of its boats.

    Returns
    -------
    Scenario
        `base` with n_boats, n_locations and episode_events multiplied by
        n_boats / base.n_boats, lam by the same factor (the team's rate: each working
        boat is still struck at base.lam / base.n_boats), and n_operators.

    Raises
    ------
    ValueError
        If an argument is out of its range, or `base` does not split its locations and
        decisions evenly among its boats.

    Examples
    --------
    >>> s = fleet(50, 4)
    >>> s.n_boats, s.n_locations, s.episode_events, s.lam, s.n_operators
    (50, 300, 200, 2.5, 4)
    >>> fleet(5) == BASE, fleet(5, base=Scenario()) == Scenario()
    (True, True)
    """
    base = check_scenario(base)
    n_boats = check_int("n_boats", n_boats, 1, SIZE_LIMITS["n_boats"])
    for name in ("n_locations", "episode_events"):
        require(getattr(base, name) % base.n_boats == 0, "base",
                f"a scenario whose {name} is a whole multiple of its n_boats", base)
    return replace(base, n_boats=n_boats,
                   n_locations=base.n_locations // base.n_boats * n_boats,
                   episode_events=base.episode_events // base.n_boats * n_boats,
                   lam=base.lam * n_boats / base.n_boats, n_operators=n_operators)


def own_service(scenario: Scenario) -> float:
    """A boat's share of service in an episode: the idle time per boat of an episode that
    reaches all its decisions, every one a join whose request never waits (the decisions
    per boat times the mean service, 1 / mu). An episode whose tasks all end first has
    fewer decisions.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    float
        episode_events / (n_boats mu), in time units per boat and episode.

    Examples
    --------
    >>> round(own_service(Scenario()), 4)
    14.8148
    """
    s = check_scenario(scenario)
    return s.episode_events / (s.n_boats * s.mu)


def fixed_operators(n_boats: int, most: int) -> list[int]:
    """The staffings FIFO and Naor's rule are run with on a fleet: 1 to `most`, but never
    more operators than boats (an operator beyond the fleet's size never serves).

    Parameters
    ----------
    n_boats : int
        The fleet's boats, >= 1.
    most : int
        The most operators, >= 1.

    Returns
    -------
    list of int
        1 .. min(most, n_boats).

    Examples
    --------
    >>> fixed_operators(5, 16), fixed_operators(50, 3)
    ([1, 2, 3, 4, 5], [1, 2, 3])
    """
    return list(range(1, min(check_int("most", most, 1), check_int("n_boats", n_boats, 1)) + 1))


def _cell(scenario, model, episodes, seeds, test_episodes):
    """A job of `staffing_study`: one model on one fleet and staffing, the per-seed means
    of its test episodes (a learner trained first, a few seeds at a time, its tables
    dropped after their test), with the rows of the learner's table and its training's
    decisions (NaN for a fixed policy)."""
    states, learned = dict.fromkeys(seeds, math.nan), dict.fromkeys(seeds, math.nan)
    if model in FIXED:
        frame = evaluate(scenario, FIXED[model](), test_episodes, seeds)
    else:
        batch, frames = os.cpu_count() or 1, []
        for i in range(0, len(seeds), batch):
            learner = registry.model(model).factory()
            part = seeds[i:i + batch]
            learned |= train(scenario, learner, episodes, part).groupby("seed")[
                "decisions"].sum().to_dict()
            frames.append(evaluate(scenario, learner, test_episodes))
            states |= {s: learner.tables[s].n_rows for s in part}
        frame = pd.concat(frames, ignore_index=True)
    out = frame.groupby("seed")[list(METRICS)].mean().loc[seeds].reset_index()
    out.insert(0, "model", model)
    out.insert(0, "n_operators", scenario.n_operators)
    out.insert(0, "n_boats", scenario.n_boats)
    out["states"] = out["seed"].map(states).astype(float)
    out["training_decisions"] = out["seed"].map(learned).astype(float)
    return out


def _bounds(scenario):
    """A job of `staffing_study`: the exact optimum, or the bound, of each objective."""
    rows = []
    for objective in OBJECTIVES:
        b = bound(scenario, objective)
        rows.append({"n_boats": scenario.n_boats, "n_operators": scenario.n_operators,
                     "objective": objective, "method": b.method, "value": b.value,
                     "team_reward": b.team_reward, "idle_time": b.idle_time,
                     "states": b.states})
    return pd.DataFrame(rows)


def staffing_jobs(fleets: Iterable[int] = FLEETS, operators: Iterable[int] = (1, 2, 3, 4),
                  most_fixed: int = 16, tl_fleets: Iterable[int] = TL_FLEETS,
                  budget: Budget = Budget(), base: Scenario = BASE
                  ) -> tuple[list[dict], list[dict]]:
    """The jobs of `staffing_study`, checked, without running them.

    Parameters
    ----------
    fleets, operators, most_fixed, tl_fleets, budget, base
        As `staffing_study` takes them.

    Returns
    -------
    cells : list of dict
        One job per (fleet, model, staffing): FIFO and Naor at `fixed_operators`, IL-O
        at `operators`, TL at `operators` on `tl_fleets`.
    bounds : list of dict
        One job per (fleet, staffing of `operators`): the exact optimum or the bound.

    Raises
    ------
    ValueError
        If an argument is out of its range.
    """
    fleets = items_of("fleets", fleets, lambda n, v: check_int(n, v, 1, SIZE_LIMITS["n_boats"]))
    operators = items_of("operators", operators, lambda n, v: check_int(n, v, 1))
    for name, values in (("fleets", fleets), ("operators", operators)):
        require(values == sorted(set(values)), name, "distinct values in increasing order",
                values)
    require(operators[0] == 1, "operators", "staffings starting at 1 operator", operators)
    tl_fleets = list(tl_fleets)
    for i, n in enumerate(tl_fleets):
        require(n in fleets, f"tl_fleets[{i}]", f"one of the fleets {fleets}", n)
    most_fixed = check_int("most_fixed", most_fixed, operators[-1])
    require(isinstance(budget, Budget), "budget", "a balking.studies.experiments.Budget",
            budget)
    episodes, test_episodes = budget.episodes, budget.test_episodes
    seeds = list(budget.seeds)
    require(len(seeds) >= 2, "seeds", "at least 2 seeds (intervals over seeds)", seeds)
    common = dict(episodes=episodes, seeds=seeds, test_episodes=test_episodes)
    cells, bounds = [], []
    for n in fleets:
        staffed = {"FIFO": fixed_operators(n, most_fixed), "Naor": fixed_operators(n, most_fixed),
                   "IL-O": [c for c in operators if c <= n],
                   "TL": [c for c in operators if c <= n] if n in tl_fleets else []}
        for model in MODELS:
            cells += [dict(scenario=fleet(n, c, base), model=model, **common)
                      for c in staffed[model]]
        bounds += [dict(scenario=fleet(n, c, base)) for c in operators if c <= n]
    return cells, bounds


def staffing_study(fleets: Iterable[int] = FLEETS, operators: Iterable[int] = (1, 2, 3, 4),
                   most_fixed: int = 16, tl_fleets: Iterable[int] = TL_FLEETS,
                   budget: Budget = Budget(), base: Scenario = BASE,
                   executor=None) -> dict[str, pd.DataFrame]:
    """Every model on every fleet and staffing, computed or read back.

    The jobs (`staffing_jobs`) run through `balking.studies.jobs.run` ("staffing",
    through `executor`); the tables are kept by `balking.store.cache.stored`
    ("staffing") under a digest of the arguments.

    Parameters
    ----------
    fleets : iterable of int, default `FLEETS`
        Fleet sizes in boats, increasing.
    operators : iterable of int, default (1, 2, 3, 4)
        Staffings of the learners and of the bounds, increasing from 1.
    most_fixed : int, default 16
        The most operators FIFO and Naor's rule are run with (`fixed_operators`), at
        least the last of `operators`.
    tl_fleets : iterable of int, default `TL_FLEETS`
        The fleets TL is run on, among `fleets`.
    budget : Budget, default Budget()
        `balking.studies.experiments.Budget`: the learning episodes per seed (the paper's
        4000), the seeds (at least 2; every model meets the same test episodes of each
        seed) and the test episodes per seed (30).
    base : Scenario, default `BASE`
        The team each fleet scales (`fleet`).
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    dict of str to pandas.DataFrame
        "runs": one row per (n_boats, n_operators, model, seed), the seed's mean of each
        of `METRICS` over its test episodes, `states` (rows of a learner's table: the
        training decisions that met a state for the first time) and
        `training_decisions` (NaN for a fixed policy); "bounds": one row per (n_boats, n_operators,
        objective) with the method ("exact optimum" or "decision-wise"), the value, and
        the optimal policy's team_reward and idle_time (NaN for a bound).

    Raises
    ------
    ValueError
        If an argument is out of its range.
    """
    cells, bounds = staffing_jobs(fleets, operators, most_fixed, tl_fleets, budget, base)
    inputs = {"cells": cells, "bounds": bounds}

    def compute():
        return {"runs": pd.concat(run("staffing", _cell, cells, executor), ignore_index=True),
                "bounds": pd.concat(run("staffing-bounds", _bounds, bounds, executor),
                                    ignore_index=True)}

    return cache.stored("staffing", {k: repr(v) for k, v in inputs.items()}, compute)


def per_boat(runs: pd.DataFrame) -> pd.DataFrame:
    """`runs` with the idle time and the team reward per boat (`PER_BOAT`).

    Parameters
    ----------
    runs : pandas.DataFrame
        With the columns n_boats, idle_time and team_reward.

    Returns
    -------
    pandas.DataFrame
        A copy with `idle_per_boat` and `reward_per_boat`.

    Examples
    --------
    >>> per_boat(pd.DataFrame({"n_boats": [5], "idle_time": [100.0],
    ...                        "team_reward": [-50.0]}))
       n_boats  idle_time  team_reward  idle_per_boat  reward_per_boat
    0        5      100.0        -50.0           20.0            -10.0
    """
    check_frame(runs, ["n_boats", *PER_BOAT.values()], "runs")
    out = runs.copy()
    for column, metric in PER_BOAT.items():
        out[column] = out[metric] / out["n_boats"]
    return out


def summary(runs: pd.DataFrame, level: float = LEVEL) -> pd.DataFrame:
    """Each model's idle time and team reward per boat on each fleet and staffing: mean
    over seeds, standard error and t interval.

    Parameters
    ----------
    runs : pandas.DataFrame
        One row per (n_boats, n_operators, model, seed), as `staffing_study`'s "runs".
    level : float, default `LEVEL`
        The intervals' coverage.

    Returns
    -------
    pandas.DataFrame
        One row per (n_boats, n_operators, model, metric): n, mean, sem, ci_low,
        ci_high (`balking.studies.stats.summary`), metric one of `PER_BOAT`.
    """
    return stats_summary(per_boat(runs), ["n_boats", "n_operators", "model"], list(PER_BOAT),
                         level)


def bounds_per_boat(bounds: pd.DataFrame) -> pd.DataFrame:
    """The exact optima and bounds per boat.

    Parameters
    ----------
    bounds : pandas.DataFrame
        As `staffing_study`'s "bounds".

    Returns
    -------
    pandas.DataFrame
        Its rows with metric (the objective's column of `OBJECTIVES`) and the value per
        boat, `per_boat`.
    """
    check_frame(bounds, ["n_boats", "objective", "value"], "bounds")
    return bounds.assign(metric=bounds["objective"].map(OBJECTIVES),
                         per_boat=bounds["value"] / bounds["n_boats"])


def _least(at: pd.Series, ok: pd.Series) -> float:
    """The least staffing of `at` where `ok` holds, NaN if none."""
    hits = at[ok.to_numpy()]
    return float(hits.min()) if len(hits) else math.nan


def staffing_curve(table: pd.DataFrame, targets: dict[float, float]) -> pd.DataFrame:
    """The operators each model needs to keep the idle time per boat at or under each
    target, on each fleet.

    Parameters
    ----------
    table : pandas.DataFrame
        `summary`'s table (rows of metric idle_per_boat are read).
    targets : dict of float to float
        The targets by name (a multiple of `own_service`) to their value in time units
        per boat.

    Returns
    -------
    pandas.DataFrame
        One row per (target, n_boats, model): `factor` (the target's name), `target`,
        `operators` (the least staffing whose mean is at or under the target),
        `operators_low` (the least whose interval's lower end is: fewer are not enough
        at the interval's level), `operators_high` (the least whose upper end is: that
        many are enough), each NaN when no staffing run reaches it, and `most` (the most
        operators run).
    """
    check_frame(table, ["n_boats", "n_operators", "model", "metric", "mean", "ci_low",
                        "ci_high"], "table")
    idle = table[table.metric == "idle_per_boat"].sort_values(["n_boats", "model",
                                                               "n_operators"])
    rows = []
    for factor, target in targets.items():
        check_real("targets", target, 0.0, math.inf, what="an idle time per boat")
        for (n, model), group in idle.groupby(["n_boats", "model"], sort=False):
            at = group["n_operators"]
            rows.append({"factor": factor, "target": target, "n_boats": n, "model": model,
                         "operators": _least(at, group["mean"] <= target),
                         "operators_low": _least(at, group["ci_low"] <= target),
                         "operators_high": _least(at, group["ci_high"] <= target),
                         "most": int(at.max())})
    out = pd.DataFrame(rows)
    order = {m: i for i, m in enumerate(MODELS)}
    return out.sort_values(["factor", "n_boats", "model"], key=lambda c: c.map(order)
                           if c.name == "model" else c, kind="stable", ignore_index=True)


def fifo_equivalent(curve, idle: float) -> float:
    """The operators at which FIFO's idle time per boat, linear between whole operators,
    first comes down to `idle`.

    Parameters
    ----------
    curve : array_like
        FIFO's idle time per boat with 1, 2, ... operators.
    idle : float
        The idle time to match.

    Returns
    -------
    float
        c in [1, len(curve)]; -inf if FIFO with one operator idles less already, inf if
        it idles more with every staffing of `curve`.

    Examples
    --------
    >>> fifo_equivalent([40.0, 20.0, 16.0], 30.0), fifo_equivalent([40.0, 20.0], 10.0)
    (1.5, inf)
    """
    curve = np.asarray(curve, dtype=float)
    below = np.flatnonzero(curve <= idle)
    if len(below) == 0:
        return math.inf
    i = int(below[0])
    if i == 0:
        return 1.0 if curve[0] == idle else -math.inf
    return i + float((curve[i - 1] - idle) / (curve[i - 1] - curve[i]))


def _wide(frame: pd.DataFrame, n_boats: int, model: str, staffings) -> np.ndarray:
    """Per-seed idle time per boat of `model` on the fleet, a column per staffing."""
    part = frame[(frame.n_boats == n_boats) & (frame.model == model)]
    return part.pivot(index="seed", columns="n_operators", values="idle_per_boat")[
        list(staffings)].to_numpy(float)


def operators_worth(runs: pd.DataFrame, bounds: pd.DataFrame | None = None) -> pd.DataFrame:
    """What the best balking policy is worth in operators, on each fleet and staffing.

    At each staffing c the learners were run with, the best of `BALKING` (the least
    mean idle time per boat) idles I; FIFO's curve over its staffings reaches I at c*
    operators (`fifo_equivalent`); the policy is worth c* - c operators. The interval
    resamples the seeds (FIFO's and the policy's runs on the same test episodes
    together: `bootstrap`), each resample's c* clipped to [0, most + 1], which stand for
    under one operator and beyond FIFO's staffings. Where the bounds hold the exact
    optimum of the idle time, the same for it (its value is exact: the interval is
    FIFO's alone).

    Parameters
    ----------
    runs : pandas.DataFrame
        `staffing_study`'s "runs".
    bounds : pandas.DataFrame, optional
        `staffing_study`'s "bounds".

    Returns
    -------
    pandas.DataFrame
        One row per (n_boats, n_operators, policy) with `policy` (the best balking
        model, or "exact optimum"), `idle` (its idle time per boat), `fifo_operators`
        (c*), `fifo_needs` (the least whole staffing at which FIFO idles no more),
        `worth` (c* - c) with `ci_low` and `ci_high`, and `most` (FIFO's most
        operators). c*, `fifo_needs` and `worth` are inf where FIFO idles more with
        every staffing, -inf where it idles less with one operator already.
    """
    frame = per_boat(runs)
    check_frame(frame, ["n_operators", "model", "seed"], "runs")
    exact = {}
    if bounds is not None:
        b = bounds[(bounds.objective == "idle_time") & (bounds.method == "exact optimum")]
        exact = {(r.n_boats, r.n_operators): r.value / r.n_boats for r in b.itertuples()}
    rows = []
    for n, group in frame.groupby("n_boats", sort=True):
        fifo_c = sorted(group.loc[group.model == "FIFO", "n_operators"].unique())
        require(fifo_c == list(range(1, len(fifo_c) + 1)), "runs",
                "FIFO at 1, 2, ... operators on every fleet", fifo_c)
        fifo = _wide(frame, n, "FIFO", fifo_c)
        means = group.groupby(["n_operators", "model"])["idle_per_boat"].mean()
        for c in sorted(group.loc[group.model == "IL-O", "n_operators"].unique()):
            at = means.loc[c]
            best = min((m for m in BALKING if m in at.index), key=lambda m: at[m])
            candidates = [(best, _wide(frame, n, best, [c])[:, 0])]
            if (n, c) in exact:
                candidates.append(("exact optimum", np.full(len(fifo), exact[(n, c)])))
            for policy, idle in candidates:
                def worth(m, c=c, most=len(fifo_c)):
                    return np.array([np.clip(fifo_equivalent(row[:-1], row[-1]), 0, most + 1)
                                     for row in m]) - c
                _, low, high = bootstrap(np.column_stack([fifo, idle]), worth)
                c_star = fifo_equivalent(fifo.mean(axis=0), float(idle.mean()))
                rows.append({"n_boats": n, "n_operators": c, "policy": policy,
                             "idle": float(idle.mean()), "fifo_operators": c_star,
                             "fifo_needs": math.ceil(c_star) if math.isfinite(c_star)
                             else c_star, "worth": c_star - c, "ci_low": low, "ci_high": high,
                             "most": len(fifo_c)})
    return pd.DataFrame(rows)


__all__ = ["FLEETS", "MODELS", "BALKING", "FIXED", "TL_FLEETS", "TARGETS", "METRICS",
           "PER_BOAT", "BASE", "OBJECTIVES", "fleet", "own_service", "fixed_operators",
           "staffing_jobs", "staffing_study", "per_boat", "summary", "bounds_per_boat",
           "staffing_curve", "fifo_equivalent", "operators_worth"]
