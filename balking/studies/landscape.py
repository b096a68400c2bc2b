"""The size claims C1-C3 and their ceilings at every combination of the main open choices.

`landscape` crosses the reward's reading, the event process, the repair factor, what N_q
counts (`Scenario` fields) and whether C1 and C3 compare the idle or the waiting time;
at each combination it trains IL-U and IL-O, runs them beside FIFO and the best rules
found for each objective (`balking.studies.ceilings.with_best_rules`), and measures C1-C3 with
their ceilings, upper bounds and verdicts (`balking.studies.claims`). C1's and C3's
ceilings take the policies of every reading's runs of the same combination
(`balking.studies.size_limits.pool`): a time does not depend on the reward's reading, so C1's
ceiling is one number per combination of the other choices. On each scenario's queue-only
version (where the event process allows it) it also solves each objective exactly
(`balking.studies.ceilings.exact`): how far the best threshold rule stays below the
optimum there, in the claim's points, bounds what the searched ceilings may miss.

`learner_choices` measures, at the default scenario, the choices of the learners and of
the noise that the landscape holds fixed: how ties are broken, the successor s' of Eq. 2,
and what a noise level means.

Both return tidy frames, one row per measured claim; `balking.store.cache.stored` keeps them.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from .ceilings import SEARCH_EPISODES, SEARCH_SEEDS, SIZE_CLAIMS, best_rules, exact, with_best_rules
from .claims import SIZE_METRICS, c1, c2, c3, c10
from .size_limits import pool
from .experiments import Runs, items_of, tag, noise_test, per_seed
from .jobs import run
from ..agents.learners import IndependentLearners
from ..exact.optimal import SOLVED_PROCESSES
from ..agents.policies import AlwaysJoin
from ..simulation.arguments import NOISE_SCALES, seed_list
from ..simulation.runners import evaluate, train
from ..model.scenario import EVENT_PROCESSES, NQ_CONVENTIONS, RATE_RANGE, READING_TERMS, Scenario
from ..model.checks import check_choice, check_int, check_real, require

REPAIR_FACTORS = (1.0, 2.0, 4.0)
"""The repair factors of the landscape: no longer than a service, the default, twice it."""

CHOICES = ("reading", "event_process", "repair_factor", "nq_counts", "metric")
"""The landscape's choices, in the order of its columns."""

LEARNER_CHOICES = {"ties": ("random", "join", "balk"), "successor": ("own", "after-action")}
"""The learners' settings `learner_choices` varies, default first."""


@dataclass(frozen=True)
class Grid:
    """The values of each open choice `landscape` crosses (checked by `landscape`).

    Parameters
    ----------
    readings : iterable of str, default every reading of `READING_TERMS`
        The reward's readings.
    event_processes : iterable of str, default `EVENT_PROCESSES`
        The event processes.
    repair_factors : iterable of float, default `REPAIR_FACTORS`
        The repair factors, each a finite rate.
    nq_counts : iterable of str, default `NQ_CONVENTIONS`
        What N_q counts.
    metrics : iterable of str, default `SIZE_METRICS`
        The times C1 and C3 compare.
    """

    readings: Iterable[str] = tuple(READING_TERMS)
    """The reward's readings."""
    event_processes: Iterable[str] = EVENT_PROCESSES
    """The event processes."""
    repair_factors: Iterable[float] = REPAIR_FACTORS
    """The repair factors."""
    nq_counts: Iterable[str] = NQ_CONVENTIONS
    """What N_q counts."""
    metrics: Iterable[str] = SIZE_METRICS
    """The times C1 and C3 compare."""


def learner_runs(scenario: Scenario, episodes: int = 4000, seeds: int | Iterable[int] = 30,
                 test_episodes: int = 30, executor=None, **settings) -> Runs:
    """IL-U and IL-O (with the learner `settings`, e.g. ties="join") trained on `scenario`
    and tested beside FIFO without balking: the runs of the size claims. FIFO's test and
    each learner are a job (`balking.studies.jobs.run`, through `executor`).

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    episodes : int, default 4000
        Training episodes.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1).
    test_episodes : int, default 30
        Test episodes per seed.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).
    **settings
        `IndependentLearners` fields, the same for both learners.

    Returns
    -------
    Runs
        An empty training table, the test phase of FIFO, IL-U and IL-O, and the two
        trained learners.

    Raises
    ------
    TypeError
        If `settings` names a field `IndependentLearners` lacks.
    ValueError
        If an argument is out of its range (checked by `train` and `evaluate`).
    """
    seeds = seed_list(seeds)
    done = run("learner-runs", _learner_run, [
        dict(scenario=scenario, name=name, observe=observe, episodes=episodes, seeds=seeds,
             test_episodes=test_episodes, settings=settings)
        for name, observe in (("FIFO", None), ("IL-U", False), ("IL-O", True))], executor)
    learners = {name: learner for name, (_, learner) in zip(("FIFO", "IL-U", "IL-O"), done)
                if learner is not None}
    return Runs(scenario, pd.DataFrame(), pd.concat([test for test, _ in done],
                                                    ignore_index=True), learners)


def _learner_run(scenario, name, observe, episodes, seeds, test_episodes, settings):
    """A job of `learner_runs`: FIFO's test (`observe` None: no learner), or an
    independent learner trained and tested."""
    if observe is None:
        return tag(evaluate(scenario, AlwaysJoin(), test_episodes, seeds), name), None
    learner = IndependentLearners(observe_queue=observe, **settings)
    train(scenario, learner, episodes, seeds)
    return tag(evaluate(scenario, learner, test_episodes), name), learner


def _gaps(table: pd.DataFrame | None, runs: Runs, metric: str) -> dict[str, float]:
    """Per size claim, the best threshold rule's shortfall from the optimum on the
    queue-only version (`table`, from `exact`), in the claim's points on `runs`' scale."""
    if table is None:
        return dict.fromkeys(SIZE_CLAIMS, np.nan)
    means = per_seed(runs.test).groupby("model").mean(numeric_only=True)
    out = {}
    for claim, (_, reference, _) in SIZE_CLAIMS.items():
        column = "team_reward" if claim == "C2" else metric
        rows = table[table.objective == column].set_index("policy")[column]
        shortfall = abs(rows["optimal"] - rows["best threshold rule"])
        out[claim] = 100 * shortfall / abs(means.loc[reference, column])
    return out


def _claim_rows(runs: Runs, timed: Runs, metric: str, gaps: dict, where: dict) -> list[dict]:
    """C1-C3 of `runs`, C1's and C3's ceilings over the policies of `timed` (`pool`)."""
    return [{**where, "metric": metric, **asdict(claim), "ceiling_gap": gaps[claim.claim]}
            for claim in (c1(timed, metric), c2(runs), c3(timed, metric))]


def _choices(name, values, allowed) -> list:
    return items_of(name, values, lambda n, v: check_choice(n, v, allowed))


def landscape(grid: Grid = Grid(), episodes: int = 4000,
              seeds: int | Iterable[int] = 30, test_episodes: int = 30,
              search_seeds: int | Iterable[int] = SEARCH_SEEDS,
              search_episodes: int = SEARCH_EPISODES, executor=None
              ) -> dict[str, pd.DataFrame]:
    """C1-C3 at every combination of the choices of `grid` (`CHOICES`). C1's and C3's
    ceilings are taken over the policies of every reading's runs (`pool`). Jobs
    (`balking.studies.jobs.run`, through `executor`: by default here, in order): the
    best rules of each (event process, repair factor, N_q convention) and metric, then
    each such combination with every reading (one job, for the pooled ceilings).

    Parameters
    ----------
    grid : Grid, default Grid()
        The values of each choice (its fields' names are those of the error messages).
    episodes : int, default 4000
        Training episodes, >= 1.
    seeds : int or iterable of int, default 30
        The learners' and tests' seeds.
    test_episodes : int, default 30
        Test episodes per seed, >= 1.
    search_seeds : int or iterable of int, default SEARCH_SEEDS
        The searches' seeds, none of `seeds`.
    search_episodes : int, default SEARCH_EPISODES
        Test episodes per search seed, >= 1.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    dict of pandas.DataFrame
        "claims": one row per (combination, claim) with the choices, the `Claim`'s fields
        (the ceiling, best found, and the upper bound, what no policy passes) and
        `ceiling_gap` (the best threshold rule's shortfall from the optimum on the
        queue-only version, in the claim's points; NaN where it is not solved); "exact":
        `exact` of each scenario solved, with its choices.

    Raises
    ------
    ValueError
        If an argument is out of its range, or `search_seeds` share a seed with `seeds`.
    """
    require(isinstance(grid, Grid), "grid", "a Grid", grid)
    readings = _choices("readings", grid.readings, tuple(READING_TERMS))
    processes = _choices("event_processes", grid.event_processes, EVENT_PROCESSES)
    repairs = items_of("repair_factors", grid.repair_factors, lambda n, v: check_real(
        n, v, *RATE_RANGE, what="a repair factor"))
    counts = _choices("nq_counts", grid.nq_counts, NQ_CONVENTIONS)
    metrics = _choices("metrics", grid.metrics, SIZE_METRICS)
    for name, value in (("episodes", episodes), ("test_episodes", test_episodes),
                        ("search_episodes", search_episodes)):
        check_int(name, value, 1)
    seeds, search_seeds = seed_list(seeds), seed_list(search_seeds)
    shared = sorted(set(seeds) & set(search_seeds))
    if shared:
        raise ValueError(f"search_seeds must differ from seeds; both hold {shared}")
    choices = list(itertools.product(processes, repairs, counts))
    bases = [Scenario(event_process=process, repair_factor=repair, nq_counts=count)
             for process, repair, count in choices]
    searched = run("landscape-rules", best_rules, [
        dict(scenario=base, objective=m, seeds=search_seeds, episodes=search_episodes)
        for base in bases for m in metrics], executor)
    timed = [[rule for rules in searched[i * len(metrics):(i + 1) * len(metrics)]
              for rule in rules] for i in range(len(bases))]
    cells = run("landscape", _landscape_cell, [
        dict(base=base, readings=list(readings), rules=rules, metrics=metrics,
             where={"event_process": process, "repair_factor": repair, "nq_counts": count},
             budget=(episodes, seeds, test_episodes), search=(search_seeds, search_episodes))
        for base, rules, (process, repair, count) in zip(bases, timed, choices)], executor)
    claims = [row for rows, _ in cells for row in rows]
    exacts = [table for _, tables in cells for table in tables]
    return {"claims": pd.DataFrame(claims),
            "exact": pd.concat(exacts, ignore_index=True) if exacts else pd.DataFrame()}


def _landscape_cell(base, readings, rules, metrics, where, budget, search):
    """A job of `landscape`: the size claims at one combination of the event process,
    repair factor and N_q convention (`where`), under every reading, beside the best
    `rules` of that combination, the learners trained and tested on `budget` (episodes,
    seeds, test episodes), the rules tested on `search` (seeds, episodes): (the claims'
    rows, the exact tables with the choices)."""
    (episodes, seeds, test_episodes), (search_seeds, search_episodes) = budget, search
    cell = {}
    for reading in readings:
        s = replace(base, reading=reading)
        at = {"reading": reading, **where}
        table = exact(s) if s.event_process in SOLVED_PROCESSES else None
        runs = with_best_rules(learner_runs(s, episodes, seeds, test_episodes),
                               ("team_reward",), search_seeds, search_episodes, rules)
        cell[reading] = runs, table, at
    by_reading = {reading: runs for reading, (runs, _, _) in cell.items()}
    claims = [row for reading, (runs, table, at) in cell.items() for metric in metrics
              for row in _claim_rows(runs, pool(by_reading, reading), metric,
                                     _gaps(table, runs, metric), at)]
    return claims, [table.assign(**at) for runs, table, at in cell.values()
                    if table is not None]


def learner_choices(readings: Iterable[str] = ("literal", "rates"), episodes: int = 4000,
                    seeds: int | Iterable[int] = 30, test_episodes: int = 30,
                    noise: float = 0.5, search_seeds: int | Iterable[int] = SEARCH_SEEDS,
                    search_episodes: int = SEARCH_EPISODES, executor=None) -> pd.DataFrame:
    """At the default scenario of each reading: C1-C3 (idle time, with the ceilings of the
    best rules for reward and idle time) with IL-U and IL-O trained under each value of
    `LEARNER_CHOICES`, and C10 with the default IL-O under `noise` read as each of
    `NOISE_SCALES`. The learners' runs go through `executor` (`learner_runs`).

    Parameters
    ----------
    readings : iterable of str, default ("literal", "rates")
        Readings of `READING_TERMS`.
    episodes : int, default 4000
        Training episodes.
    seeds : int or iterable of int, default 30
        The learners' and tests' seeds.
    test_episodes : int, default 30
        Test episodes per seed.
    noise : float, default 0.5
        C10's noise level, in (0, 1/sqrt(3)) (a level both scales allow).
    search_seeds : int or iterable of int, default SEARCH_SEEDS
        The searches' seeds, none of `seeds`.
    search_episodes : int, default SEARCH_EPISODES
        Test episodes per search seed.
    executor : optional
        What runs the learners' jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    pandas.DataFrame
        One row per (reading, choice, value, claim): those four and the `Claim`'s fields.

    Raises
    ------
    ValueError
        If an argument is out of its range, or `search_seeds` share a seed with `seeds`.
    """
    readings = _choices("readings", readings, tuple(READING_TERMS))
    check_real("noise", noise, 0.0, 3 ** -0.5, what="a noise level", open_low=True,
                open_high=True)
    rows = []
    for reading in readings:
        s = Scenario(reading=reading)
        rules = [rule for objective in ("team_reward", "idle_time")
                 for rule in best_rules(s, objective, search_seeds, search_episodes)]

        def runs_with(**setting):
            return with_best_rules(learner_runs(s, episodes, seeds, test_episodes, executor,
                                                **setting),
                                   (), search_seeds, search_episodes, rules)

        default = runs_with()
        for choice, values in LEARNER_CHOICES.items():
            for value in values:
                runs = default if value == values[0] else runs_with(**{choice: value})
                rows += [{"reading": reading, "choice": choice, "value": value, **asdict(c)}
                         for c in (c1(runs), c2(runs), c3(runs))]
        for scale in NOISE_SCALES:
            noisy = replace(default, noise=noise_test(s, default.learners["IL-O"],
                                                      [0.0, noise], test_episodes, scale))
            rows.append({"reading": reading, "choice": "noise_scale", "value": scale,
                         **asdict(c10(noisy))})
    return pd.DataFrame(rows)


__all__ = ["REPAIR_FACTORS", "CHOICES", "LEARNER_CHOICES", "Grid", "learner_runs", "landscape",
           "learner_choices"]
