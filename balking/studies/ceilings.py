"""How far the model lets the size claims C1-C3 go: the best rules found, and exact bounds.

A size claim's ceiling (`balking.studies.size_limits.ceiling`) is the best value of its statistic over
the policies of a test phase. `with_best_rules` adds to a test phase the best rules of two
classes for each objective (team reward for C2, idle or waiting time for C1 and C3):

- thresholds per event type (`ThresholdPolicy`): every rule, by `balking.studies.search.exhaustive`;
- thresholds per event type and tasks left (`TaskThresholdPolicy`): coordinate ascent
  from the best rule of the first class (`balking.studies.search.coordinate_ascent`), a local
  optimum of its class;

both searched on their own seeds (`SEARCH_SEEDS`), then run on the test phase's seeds and
episodes beside the learners (common random numbers), which validates them on seeds the
search did not see. With events that may strike a waiting boat ("any-boat") the system
holds up to `episode_events` requests; the thresholds tried are then -1 .. n_boats and
"always" (`search_levels`).

The classes may stay below the optimum. `exact` measures by how much on the queue-only
version of a scenario (`balking.exact.optimal.queue_only`), where the optimum of each objective
is known exactly: the exact optimum, the best threshold rule (exactly evaluated) and FIFO.
`exact_claims` gives the size claims' exact ceilings there beside the learners' values.
On the full model, what no policy can pass is `balking.exact.bounds.bound`, which the
claims give beside their ceilings (`balking.studies.claims.Claim.upper_bound`).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import replace

import numpy as np
import pandas as pd

from .claims import SIZE_METRICS, c1, c2, c3
from .experiments import Runs, tag, per_seed
from .jobs import run
from ..exact.optimal import policy_value, queue_only, solve
from ..agents.policies import AlwaysJoin, Policy, TaskThresholdPolicy, ThresholdPolicy
from ..simulation.arguments import seed_list
from ..simulation.runners import evaluate
from ..model.scenario import Scenario, check_scenario
from .search import OBJECTIVES, coordinate_ascent, exhaustive
from .stats import bootstrap, percent_decrease, percent_gain
from ..model.checks import check_choice

SEARCH_SEEDS = range(1000, 1010)
"""The seeds of the searches: none of the test phases' (0 .. seeds - 1 < 1000)."""
SEARCH_EPISODES = 40
"""Test episodes per search seed."""

METRICS = tuple(OBJECTIVES)
"""team_reward, idle_time, wait_time: the exact values' columns."""

SIZE_CLAIMS = {"C1": (68.0, "FIFO", percent_decrease), "C2": (56.0, "IL-U", percent_gain),
               "C3": (40.0, "IL-U", percent_decrease)}
"""Per size claim: the paper's figure, the reference model and the statistic."""


def search_levels(scenario: Scenario) -> list[int]:
    """The thresholds tried: all, -1 .. capacity - 1, unless the capacity exceeds n_boats,
    then -1 .. n_boats and capacity - 1 (always join).

    Parameters
    ----------
    scenario : Scenario
        The scenario searched.

    Returns
    -------
    list of int
        The thresholds, in increasing order (-1: never join).

    Examples
    --------
    >>> from balking import Scenario
    >>> s = Scenario()
    >>> search_levels(s) == list(range(-1, s.capacity))
    True
    """
    if scenario.capacity <= scenario.n_boats:
        return list(range(-1, scenario.capacity))
    return list(range(-1, scenario.n_boats + 1)) + [scenario.capacity - 1]


def rule_name(policy: Policy) -> str:
    """A threshold rule as text: "thresholds (4, -1, -1)", or, for thresholds by tasks
    left, "thresholds by tasks left 1..T: E1 (...), E2 (...)" (a rule that does not depend
    on the tasks left is named as the first).

    Parameters
    ----------
    policy : ThresholdPolicy or TaskThresholdPolicy
        The rule.

    Returns
    -------
    str
        Its name, the model's name in a test phase (`with_best_rules`).

    Raises
    ------
    TypeError
        If `policy` is not a threshold rule.

    Examples
    --------
    >>> from balking.agents.policies import ThresholdPolicy
    >>> rule_name(ThresholdPolicy((4, -1, -1)))
    'thresholds (4, -1, -1)'
    """
    if isinstance(policy, ThresholdPolicy):
        return f"thresholds {tuple(policy.thresholds)}"
    if not isinstance(policy, TaskThresholdPolicy):
        raise TypeError(f"policy must be a threshold rule, got {type(policy).__name__}")
    rows = [row[1:] for row in policy.thresholds]
    if all(len(set(row)) == 1 for row in rows):
        return rule_name(ThresholdPolicy(tuple(row[0] for row in rows)))
    events = ", ".join(f"E{j + 1} {tuple(row)}" for j, row in enumerate(rows))
    return f"thresholds by tasks left 1..{len(rows[0])}: {events}"


def best_rules(scenario: Scenario, objective: str, seeds: int | Iterable[int] = SEARCH_SEEDS,
               episodes: int = SEARCH_EPISODES) -> list[Policy]:
    """The best threshold rule of `scenario` by `objective` (every rule tried) and the
    best thresholds by tasks left that coordinate ascent reaches from it.

    Parameters
    ----------
    scenario : Scenario
        The scenario searched.
    objective : str
        A key of `balking.studies.search.OBJECTIVES`.
    seeds : int or iterable of int, default SEARCH_SEEDS
        The search's seeds (an int n: seeds 0 .. n - 1).
    episodes : int, default SEARCH_EPISODES
        Test episodes per seed.

    Returns
    -------
    list of Policy
        The best `ThresholdPolicy` (`balking.studies.search.exhaustive` over
        `search_levels`), then the `TaskThresholdPolicy` of
        `balking.studies.search.coordinate_ascent` from it.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `objective`, `seeds` or `episodes` is out of its range.
    """
    levels = search_levels(scenario)
    found = exhaustive(scenario, objective, seeds, episodes, levels)
    ascent = coordinate_ascent(scenario, found.policy, objective, seeds, episodes,
                               levels=levels)
    return [found.policy, ascent.policy]


def _test_shape(runs: Runs) -> tuple[list[int], int]:
    """The seeds and episodes per seed of a test phase."""
    if not isinstance(runs, Runs):
        raise TypeError(f"runs must be Runs (see balking.studies.experiments), got "
                        f"{type(runs).__name__}")
    return sorted(int(s) for s in runs.test.seed.unique()), int(runs.test.episode.max()) + 1


def with_best_rules(runs: Runs, objectives: Iterable[str] = ("team_reward", "idle_time"),
                    seeds: int | Iterable[int] = SEARCH_SEEDS,
                    episodes: int = SEARCH_EPISODES,
                    rules: Iterable[Policy] = (), executor=None) -> Runs:
    """`runs` with the best rules for each of `objectives` (searched on `seeds`, which must
    differ from the test phase's) and any other `rules`, run in its test phase under
    `runs.scenario`: one model each, named by `rule_name`. Each objective's search and
    each rule's test is a job (`balking.studies.jobs.run`, through `executor`).

    Parameters
    ----------
    runs : Runs
        The runs whose test phase is extended (its seeds and episodes are reused).
    objectives : iterable of str, default ("team_reward", "idle_time")
        Each a key of `METRICS`; empty: no search.
    seeds : int or iterable of int, default SEARCH_SEEDS
        The searches' seeds, none of the test phase's.
    episodes : int, default SEARCH_EPISODES
        Test episodes per search seed.
    rules : iterable of Policy, default ()
        Threshold rules added as they are (e.g. those of another search).
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`); None: here, in order.

    Returns
    -------
    Runs
        A copy of `runs` whose test phase also holds each new rule (a rule whose name the
        test phase already holds is not run again).

    Raises
    ------
    TypeError
        If `runs` is not `Runs`, or a rule is not a threshold rule.
    ValueError
        If an objective is not one of `METRICS`, or `seeds` share a seed with the test
        phase.
    """
    objectives = [check_choice("objectives", o, METRICS) for o in objectives]
    test_seeds, test_episodes = _test_shape(runs)
    seeds = seed_list(seeds)
    shared = sorted(set(seeds) & set(test_seeds))
    if shared:
        raise ValueError(f"seeds must differ from the test phase's seeds; both hold {shared}")
    found = list(rules)
    if objectives:
        found += [rule for searched in run("best-rules", best_rules, [
            dict(scenario=runs.scenario, objective=o, seeds=seeds, episodes=episodes)
            for o in objectives], executor) for rule in searched]
    named = {rule_name(p): p for p in found}
    new = [(name, p) for name, p in named.items() if name not in set(runs.test.model)]
    frames = run("rule-tests", _rule_test, [
        dict(scenario=runs.scenario, policy=p, name=name, episodes=test_episodes,
             seeds=test_seeds) for name, p in new], executor) if new else []
    return replace(runs, test=pd.concat([runs.test, *frames], ignore_index=True))


def _rule_test(scenario, policy, name, episodes, seeds) -> pd.DataFrame:
    """A job of `with_best_rules`: a rule's test phase, as model `name`."""
    return tag(evaluate(scenario, policy, episodes, seeds), name)


def exact(scenario: Scenario) -> pd.DataFrame:
    """On `queue_only(scenario)`, exactly: per objective, the optimal policy's and the best
    threshold rule's expected team reward, idle and waiting time of an episode; and
    FIFO's (objective "none").

    Parameters
    ----------
    scenario : Scenario
        The scenario whose queue-only version is solved.

    Returns
    -------
    pandas.DataFrame
        Columns objective, policy ("FIFO", "optimal", "best threshold rule"), rule (the
        best rule's `rule_name`, else empty), team_reward, idle_time, wait_time.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    """
    problem = queue_only(check_scenario(scenario))
    every = itertools.product(range(-1, problem.n_boats), repeat=problem.n_events)
    values = {rule: policy_value(problem, ThresholdPolicy(rule).join_table(problem), METRICS)
              for rule in every}
    rows = [("none", "FIFO", "", *policy_value(problem, AlwaysJoin().join_table(problem),
                                               METRICS))]
    for column, (objective, sense) in enumerate(OBJECTIVES.items()):
        optimum = solve(problem, objective)
        rows.append((objective, "optimal", "", optimum.value, optimum.idle_time,
                     optimum.wait_time))
        best = max(values, key=lambda rule: sense * values[rule][column])
        rows.append((objective, "best threshold rule", rule_name(ThresholdPolicy(best)),
                     *values[best]))
    return pd.DataFrame(rows, columns=["objective", "policy", "rule", *METRICS])


def _value(table: pd.DataFrame, objective: str, policy: str) -> float:
    """The exact value of `policy` ("optimal", "best threshold rule") for `objective`."""
    row = table[(table.objective == objective) & (table.policy == policy)]
    return float(row[objective].iloc[0])


def _against(value: float, reference: np.ndarray, statistic) -> tuple[float, float, float]:
    """The statistic of a policy of exact `value` against the per-seed `reference`."""
    return bootstrap(np.column_stack([np.full(len(reference), value), reference]), statistic)


def exact_claims(runs: Runs, table: pd.DataFrame, metric: str = "idle_time") -> pd.DataFrame:
    """The size claims on the queue-only problem: measured on `runs` (IL-O, IL-U and FIFO
    run on it), with the exact ceiling (the optimum of `table`, from `exact`) and the
    best threshold rule's; C1's reference is FIFO's exact value, C2's and C3's IL-U's
    per-seed values, so that only they make the ceilings' intervals.

    Parameters
    ----------
    runs : Runs
        Runs on the queue-only problem, their test phase holding IL-O, IL-U and FIFO.
    table : pandas.DataFrame
        `exact` of the same problem.
    metric : str, default "idle_time"
        C1's and C3's time: one of `balking.studies.claims.SIZE_METRICS`.

    Returns
    -------
    pandas.DataFrame
        One row per size claim: claim, metric, paper, measured, ci_low, ci_high, ceiling,
        ceiling_low, ceiling_high, threshold_ceiling (the best threshold rule's statistic)
        and threshold_gap (ceiling - threshold_ceiling).

    Raises
    ------
    TypeError
        If `runs` is not `Runs`.
    ValueError
        If `metric` is not one of `SIZE_METRICS`, or the runs lack a model.
    """
    check_choice("metric", metric, SIZE_METRICS)
    _test_shape(runs)
    measured = {"C1": c1(runs, metric), "C2": c2(runs), "C3": c3(runs, metric)}
    fifo = float(table.loc[table.policy == "FIFO", metric].iloc[0])
    seeds = per_seed(runs.test).set_index(["model", "seed"])
    rows = []
    for claim, (paper, reference, statistic) in SIZE_CLAIMS.items():
        column = "team_reward" if claim == "C2" else metric
        ref = (np.full(2, fifo) if reference == "FIFO"
               else seeds.loc[reference, column].to_numpy())
        bound = _against(_value(table, column, "optimal"), ref, statistic)
        rule = _against(_value(table, column, "best threshold rule"), ref, statistic)
        m = measured[claim]
        rows.append((claim, metric, paper, m.measured, m.ci_low, m.ci_high, *bound,
                     rule[0], bound[0] - rule[0]))
    return pd.DataFrame(rows, columns=[
        "claim", "metric", "paper", "measured", "ci_low", "ci_high", "ceiling", "ceiling_low",
        "ceiling_high", "threshold_ceiling", "threshold_gap"])


__all__ = ["SEARCH_SEEDS", "SEARCH_EPISODES", "SIZE_CLAIMS", "search_levels", "rule_name",
           "best_rules", "with_best_rules", "exact", "exact_claims"]
