"""An outside policy against the package's own, on the same test episodes.

`comparison` runs each policy given (a callable, an `ExternalPolicy`, a fixed policy or a
trained learner) and the references (`references()`: the registry's models of the study
"comparison", FIFO, Naor, and IL-O and TL trained as in the paper; the best threshold
rule by team reward found by search; and the exact optimum of each metric where the
queue-only problem is solved) on the test streams of the same seeds, and returns each
policy's mean and standard error over seeds, and its paired difference from each
reference (common random numbers: the same seed's episodes). The references' per-seed
means are a kept study (`reference_means`): computed once per scenario and arguments,
then read back.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import pandas as pd

from ..agents import registry
from ..exact.optimal import SOLVED_PROCESSES, MAX_BOATS, solve
from ..model.checks import check_choice, check_int, require
from ..model.deprecation import deprecated
from ..model.kernel import METRICS as ALL_METRICS
from ..model.scenario import check_scenario
from ..simulation.arguments import seed_list
from ..simulation.runners import evaluate, train
from ..store import cache
from .ceilings import SEARCH_SEEDS, best_rules
from .stats import standard_error

SEARCHED, EXACT = "best threshold rule", "exact optimum"
"""The references of `comparison` beside the registry's models: the best threshold rule
found by search and the exact optimum."""


def references() -> tuple[str, ...]:
    """The references of `comparison`, in its rows' order.

    Returns
    -------
    tuple of str
        The registry's models of the study "comparison" (`balking.agents.registry`),
        then `SEARCHED` and `EXACT`.

    Examples
    --------
    >>> references()
    ('FIFO', 'Naor', 'IL-O', 'TL', 'best threshold rule', 'exact optimum')
    """
    return registry.names(registry.COMPARISON) + (SEARCHED, EXACT)


__getattr__ = deprecated(__name__, {"REFERENCES": ("balking.studies.compare.references()",
                                                   references)})

METRICS = ("team_reward", "idle_time")
"""The metrics compared by default."""


def exactly_solved(scenario) -> bool:
    """Whether the exact optimum of `scenario` is known to `comparison`.

    Parameters
    ----------
    scenario : Scenario
        The model.

    Returns
    -------
    bool
        Whether it is the queue-only problem (tasks that never end, a FIFO operator) with
        an event process and a fleet `balking.exact.optimal` solves (`SOLVED_PROCESSES`,
        at most `MAX_BOATS` boats).

    Examples
    --------
    >>> from balking import Scenario
    >>> from balking.exact.optimal import queue_only
    >>> exactly_solved(queue_only(Scenario())), exactly_solved(Scenario())
    (True, False)
    """
    return (scenario.task_time == math.inf and scenario.discipline == "fifo"
            and scenario.event_process in SOLVED_PROCESSES and scenario.n_boats <= MAX_BOATS)


def _reference_runs(scenario, episodes: int, seeds: list[int], train_episodes: int,
                    metrics: list[str]) -> pd.DataFrame:
    """The references' per-seed test means (`reference_means` computes them so)."""
    runs = {}
    for name in registry.names(registry.COMPARISON):
        runs[name] = registry.model(name).build(scenario)
        if registry.model(name).learns:
            train(*runs[name], train_episodes, seeds=seeds)
    runs[SEARCHED] = scenario, best_rules(scenario, "team_reward")[0]
    frames = []
    for name, (run_in, policy) in runs.items():
        frame = evaluate(run_in, policy, episodes, seeds=seeds)
        means = frame.groupby("seed")[metrics].mean().loc[seeds].reset_index()
        frames.append(means.assign(policy=name)[["policy", "seed", *metrics]])
    return pd.concat(frames, ignore_index=True)


def reference_means(scenario, episodes: int = 30, seeds=30, train_episodes: int = 4000,
                    metrics: Iterable[str] = METRICS) -> pd.DataFrame:
    """The references' per-seed test means, kept as a study's table.

    FIFO, Naor, IL-O and TL (trained `train_episodes` episodes on each seed's training
    streams) and the best threshold rule by team reward, each run on the test streams of
    every seed. They are kept by `balking.store.cache.stored` (study
    "comparison-references", keyed by these arguments, the package's source and the
    libraries' versions), so that a further comparison on the same arguments reads them
    rather than training IL-O and TL again.

    Parameters
    ----------
    scenario : Scenario
        The model.
    episodes : int
        Test episodes per seed.
    seeds : int or iterable of int
        The test seeds (a count n: 0 .. n-1).
    train_episodes : int
        Learning episodes per seed of IL-O and TL.
    metrics : iterable of str
        The metrics kept (of `balking.METRICS`).

    Returns
    -------
    pandas.DataFrame
        One row per (policy, seed): `policy` (`references()` but the exact optimum, in
        that order), `seed`, then each metric's mean over the seed's test episodes.

    Raises
    ------
    ValueError
        If an argument is out of range.
    """
    scenario = check_scenario(scenario)
    episodes = check_int("episodes", episodes, 1)
    train_episodes = check_int("train_episodes", train_episodes, 1)
    seeds = seed_list(seeds)
    metrics = [check_choice("metrics", m, ALL_METRICS) for m in metrics]
    require(len(metrics) > 0, "metrics", "a non-empty sequence of metrics", metrics)
    inputs = {"scenario": scenario, "episodes": episodes, "seeds": seeds,
              "train_episodes": train_episodes, "metrics": metrics}
    return cache.stored("comparison-references", inputs, lambda: {
        "means": _reference_runs(scenario, episodes, seeds, train_episodes, metrics)})["means"]


def comparison(scenario, policies: Mapping, episodes: int = 30, seeds=30,
               train_episodes: int = 4000, metrics: Iterable[str] = METRICS) -> pd.DataFrame:
    """Each policy's mean and its paired difference from each reference, over seeds.

    Parameters
    ----------
    scenario : Scenario
        The model.
    policies : mapping of str to policy
        The policies to compare, by name: callables (the deciding boat's observation ->
        action), `balking.simulation.external.ExternalPolicy`, fixed policies or trained
        learners (evaluated on their trained seeds, which must hold `seeds`).
    episodes : int
        Test episodes per seed.
    seeds : int or iterable of int
        The test seeds (a count n: 0 .. n-1); they must differ from the best threshold
        rule's search seeds (`balking.studies.ceilings.SEARCH_SEEDS`).
    train_episodes : int
        Learning episodes per seed of IL-O and TL (the paper's 4000).
    metrics : iterable of str
        The metrics compared (of `balking.METRICS`); the exact optimum of a metric is the
        expectation under the policy optimal for it (`balking.exact.optimal.solve`),
        known for the team reward, the idle and the waiting time.

    Returns
    -------
    pandas.DataFrame
        One row per (policy, metric, reference): `policy`, `metric`, `mean` and `sem` of
        the per-seed means, `reference`, `difference` (the policy's mean minus the
        reference's) and `difference_sem` (of the paired per-seed differences; for the
        exact optimum, an expectation, the policy's own sem). The references run are rows
        too (`policy` one of `references()`, each built for `scenario` by its registry
        entry); the exact optimum is a reference only, where
        `exactly_solved`.

    Raises
    ------
    ValueError
        If `policies` is empty or names a reference, or the arguments are out of range.

    Examples
    --------
    >>> table = comparison(Scenario(), {"join": lambda observation: 0})  # doctest: +SKIP
    """
    scenario = check_scenario(scenario)
    require(isinstance(policies, Mapping) and len(policies) > 0
            and all(isinstance(k, str) for k in policies), "policies",
            "a non-empty mapping of names to policies", policies)
    named = references()
    clash = sorted(set(policies) & set(named))
    require(not clash, "policies", f"names other than the references {named}", clash)
    episodes = check_int("episodes", episodes, 1)
    train_episodes = check_int("train_episodes", train_episodes, 1)
    seeds = seed_list(seeds)
    require(len(seeds) >= 2, "seeds", "at least 2 seeds (a standard error over seeds)", seeds)
    shared = sorted(set(seeds) & set(SEARCH_SEEDS))
    require(not shared, "seeds", f"seeds other than the search's {list(SEARCH_SEEDS)}",
            shared)
    metrics = [check_choice("metrics", m, ALL_METRICS) for m in metrics]
    require(len(metrics) > 0, "metrics", "a non-empty sequence of metrics", metrics)
    per_seed = {name: evaluate(scenario, policy, episodes, seeds=seeds)
                .groupby("seed")[metrics].mean().loc[seeds]
                for name, policy in policies.items()}
    kept = reference_means(scenario, episodes, seeds, train_episodes, metrics)
    for name, table in kept.groupby("policy", sort=False):
        per_seed[name] = table.set_index("seed")[metrics]
    exact = None
    if exactly_solved(scenario):  # each objective's optimum, by the policy optimal for it
        exact = {"team_reward": solve(scenario, "team_reward").value,
                 "idle_time": solve(scenario, "idle_time").idle_time,
                 "wait_time": solve(scenario, "wait_time").wait_time}
    rows = []
    for name, table in per_seed.items():
        for metric in metrics:
            x = table[metric].to_numpy(float)
            mean, sem = x.mean(), standard_error(x)
            for reference in named:
                if reference == name:
                    continue
                if reference == EXACT:
                    if exact is None or metric not in exact:
                        continue
                    rows.append((name, metric, mean, sem, reference, mean - exact[metric],
                                 sem))
                    continue
                d = x - per_seed[reference][metric].to_numpy(float)
                rows.append((name, metric, mean, sem, reference, d.mean(),
                             standard_error(d)))
    return pd.DataFrame(rows, columns=["policy", "metric", "mean", "sem", "reference",
                                       "difference", "difference_sem"])
