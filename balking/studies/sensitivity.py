"""The sensitivity study: the paper's headline ratios of a test phase (`headline`) as one
factor changes at a time (`headline_sensitivity`), the fixed policies beside the
learners, the gap of every model to the exact optimum of the queue-only problem, and TL
trained much longer than the paper, with the trend of its learning curve.

The tables beyond the headline ratios take the runs of one scenario per reward reading
(a dict keyed by the reading's name) and return tidy frames with a `reading` column; the
seeds are the replications (`per_seed`), summarised by `balking.studies.stats.summary`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..agents import registry
from ..agents.policies import Policy
from ..exact.optimal import policy_value, queue_only, solve
from ..model.checks import check_choice, check_int, check_real, require
from ..model.deprecation import deprecated
from ..model.scenario import READINGS, Scenario, check_scenario
from ..simulation.arguments import seed_list
from ..store import cache
from .experiments import (Runs, long_training, one_at_a_time_settings, per_seed,
                          seed_columns, test_phase)
from .jobs import run
from .stats import bootstrap, check_frame, percent_decrease, percent_gain, summary

PAPER = {"idle IL-O vs FIFO": 68.0, "reward IL-O vs IL-U": 56.0, "idle IL-O vs IL-U": 40.0}
"""The paper's figures (in %) for the headline ratios it quantifies
(`HEADLINES`): C1, C2 and C3."""

__getattr__ = deprecated(__name__, {"FIXED": (
    'balking.agents.registry.fixed_policies("optimal gap")',
    lambda: registry.fixed_policies(registry.OPTIMAL_GAP))})

OPTIMAL_COLUMNS = ["reading", "model", "reward", "reward_sem", "reward_exact", "idle",
                   "idle_sem", "idle_exact", "gap"]
"""The columns of `optimal_gap`'s table."""


def _by_reading(name: str, value, kind: type) -> dict:
    """`value` checked: a non-empty dict of `kind` by reading name."""
    ok = (isinstance(value, Mapping) and len(value) > 0
          and all(isinstance(k, str) and isinstance(v, kind) for k, v in value.items()))
    require(ok, name, f"a non-empty dict of {kind.__name__} by reading", value)
    return dict(value)


HEADLINES = {
    "idle IL-O vs FIFO": (["IL-O", "FIFO"], "idle_time", percent_decrease),
    "reward IL-O vs IL-U": (["IL-O", "IL-U"], "team_reward", percent_gain),
    "idle IL-O vs IL-U": (["IL-O", "IL-U"], "idle_time", percent_decrease),
    "reward IL-O vs TL": (["IL-O", "TL"], "team_reward", percent_gain),
    "idle IL-O vs TL": (["IL-O", "TL"], "idle_time", percent_decrease),
}
"""The headline ratios, in %, positive when IL-O is better: an idle time's decrease
100 (1 - I_ILO / I_other), a reward's gain 100 (R_ILO - R_other) / |R_other|."""


def headline(runs: Runs) -> pd.DataFrame:
    """The headline ratios (`HEADLINES`) of a test phase.

    Parameters
    ----------
    runs : Runs
        Runs whose test phase holds IL-O, IL-U, TL and FIFO.

    Returns
    -------
    pandas.DataFrame
        One row per ratio: ratio, mean, ci_low, ci_high (%).

    Raises
    ------
    TypeError
        If `runs` is not `Runs`.
    ValueError
        If the test phase lacks a model.
    """
    if not isinstance(runs, Runs):
        raise TypeError(f"runs must be Runs (see balking.studies.experiments), got {type(runs).__name__}")
    rows = []
    for name, (models, metric, statistic) in HEADLINES.items():
        point, low, high = bootstrap(seed_columns(runs.test, models, metric), statistic)
        rows.append((name, point, low, high))
    return pd.DataFrame(rows, columns=["ratio", "mean", "ci_low", "ci_high"])


def factor_label(value) -> str:
    """A factor's value as `headline_sensitivity` writes it (a float to 4 digits).

    Parameters
    ----------
    value : object
        A factor's value.

    Returns
    -------
    str

    Examples
    --------
    >>> factor_label(0.123456), factor_label(30), factor_label("rates")
    ('0.1235', '30', 'rates')
    """
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def headline_sensitivity(readings: Iterable[str], factors: dict[str, Iterable],
                         episodes: int = 4000, seeds: int = 30,
                         test_episodes: int = 30, executor=None) -> pd.DataFrame:
    """The headline ratios (`headline`) of `one_at_a_time` from the default scenario of
    each reading, the reading itself a factor. A study (its table kept by
    `cache.stored`); each distinct setting is a job (`balking.studies.jobs.run`, through
    `executor`: by default here, one after another), the table the same whatever runs
    them.

    Parameters
    ----------
    readings : iterable of str
        A non-empty list of `balking.model.scenario.READINGS`.
    factors : dict
        Values by Scenario field or "episodes", as `one_at_a_time_settings` takes them.
    episodes : int, default 4000
        Training episodes of the default setting.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1).
    test_episodes : int, default 30
        Test episodes per seed.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    pandas.DataFrame
        Columns factor, value (`factor_label`), reading, ratio, mean, ci_low, ci_high.

    Raises
    ------
    TypeError
        If `factors` is not a dict.
    ValueError
        If an argument is out of its range (a factor's value checked as a Scenario's).
    """
    listed = isinstance(readings, Iterable) and not isinstance(readings, str)
    require(listed, "readings", f"a non-empty list of {READINGS}", readings)
    readings = [check_choice(f"readings[{i}]", r, READINGS) for i, r in enumerate(readings)]
    require(len(readings) > 0, "readings", f"a non-empty list of {READINGS}", readings)
    seed_values, test_count = seed_list(seeds), check_int("test_episodes", test_episodes, 1)
    settings = {r: one_at_a_time_settings(Scenario(reading=r), {"reading": [r], **factors}
                                          if isinstance(factors, Mapping) else factors,
                                          episodes) for r in readings}

    def compute():
        distinct = list(dict.fromkeys((scenario, n) for listed in settings.values()
                                      for _, _, scenario, n in listed))
        found = run("sensitivity", _headline_of, [
            dict(scenario=scenario, episodes=n, seeds=seed_values, test_episodes=test_count)
            for scenario, n in distinct], executor)
        of = dict(zip(distinct, found))
        rows = [of[(scenario, n)].assign(reading=reading, factor=factor,
                                         value=factor_label(value))
                for reading, listed in settings.items() for factor, value, scenario, n in listed]
        columns = ["factor", "value", "reading", "ratio", "mean", "ci_low", "ci_high"]
        return {"headlines": pd.concat(rows, ignore_index=True)[columns]}

    inputs = dict(readings=readings, factors={f: list(v) for f, v in factors.items()},
                  episodes=episodes, seeds=seeds, test_episodes=test_episodes)
    return cache.stored("sensitivity", inputs, compute)["headlines"]


def _headline_of(scenario: Scenario, episodes: int, seeds: list[int],
                 test_episodes: int) -> pd.DataFrame:
    """A job of `headline_sensitivity`: the headline ratios of one setting's test phase."""
    return headline(test_phase(scenario, episodes, seeds, test_episodes))


def model_summary(runs: Mapping[str, Runs], metrics: Iterable[str] = ("team_reward", "idle_time")
                  ) -> pd.DataFrame:
    """Mean and SEM over seeds of each model's per-seed test metrics (by default team
    reward and idle time), for the runs of each reading.

    Parameters
    ----------
    runs : dict of str to Runs
        A test phase (`test_phase`) by reading.
    metrics : iterable of str
        Columns of the test phase.

    Returns
    -------
    pandas.DataFrame
        The rows of `summary` (model, metric, n, mean, sem, ci_low, ci_high) of each
        reading, with a column `reading`, in the order of `runs`.

    Raises
    ------
    ValueError
        If `runs` is not a non-empty dict of Runs by reading, or a metric not a numeric
        column of its test phases.
    """
    runs, metrics = _by_reading("runs", runs, Runs), tuple(metrics)
    return pd.concat([summary(per_seed(r.test), "model", metrics).assign(reading=reading)
                      for reading, r in runs.items()], ignore_index=True)


def optimal_gap(scenarios: Mapping[str, Scenario], episodes: int = 4000,
                seeds: int | Iterable[int] = 30, test_episodes: int = 30,
                fixed: Mapping[str, Policy] | None = None
                ) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Every model's test phase on the queue-only problem beside that problem's exact
    optimum and the exact values of the fixed policies.

    For each reading, the queue-only problem of its scenario (`queue_only`: tasks never
    end, FIFO operator) is solved exactly (`solve`), each of `fixed` is evaluated exactly
    (`policy_value`), and the models of the test phase (TL, IL-U, IL-O, FIFO, SJF, Naor
    and always-balk) are trained and tested on it (`test_phase`).

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The default scenario of each reading, by reading.
    episodes, seeds, test_episodes
        As in `test_phase`.
    fixed : dict of str to Policy, optional
        The policies evaluated exactly, by model name (default the registry's fixed
        policies of the study "optimal gap": FIFO, Naor, always-balk).

    Returns
    -------
    table : pandas.DataFrame
        Columns `OPTIMAL_COLUMNS`: per reading and model the mean and SEM over seeds of
        the test reward and idle time per episode, their exact values (NaN for the
        learners and SJF), then a row `optimal` with the optimum's exact values; `gap` is
        the optimum's value minus the model's mean test reward (its exact value for the
        optimum, so 0).
    seed_means : dict of str to pandas.DataFrame
        The per-seed test means (`per_seed`) of each reading.

    Raises
    ------
    ValueError
        If `scenarios` is not a non-empty dict of Scenario, or a run's argument is out
        of range.

    Examples
    --------
    >>> table, _ = optimal_gap({"literal": Scenario()}, episodes=50, seeds=2,
    ...                        test_episodes=2)  # doctest: +SKIP
    """
    scenarios = _by_reading("scenarios", scenarios, Scenario)
    fixed = dict(registry.fixed_policies(registry.OPTIMAL_GAP) if fixed is None else fixed)
    require(all(isinstance(k, str) and isinstance(p, Policy) for k, p in fixed.items()),
            "fixed", "a dict of Policy by model name", fixed)
    rows, seed_means = [], {}
    for reading, base in scenarios.items():
        check_scenario(base, f"scenarios[{reading!r}]")
        problem = queue_only(base)
        optimum = solve(problem)
        exact = {name: policy_value(problem, p.join_table(problem)) for name, p in fixed.items()}
        seed_means[reading] = per_seed(test_phase(problem, episodes, seeds, test_episodes).test)
        stats = summary(seed_means[reading], "model", ("team_reward", "idle_time"))
        for model, group in stats.groupby("model", sort=False):
            reward, idle = group.set_index("metric").loc[["team_reward", "idle_time"]].itertuples()
            value, time = exact.get(model, (np.nan, np.nan))
            rows.append((reading, model, reward.mean, reward.sem, value, idle.mean, idle.sem,
                         time))
        rows.append((reading, "optimal", np.nan, np.nan, optimum.value, np.nan, np.nan,
                     optimum.idle_time))
    table = pd.DataFrame(rows, columns=OPTIMAL_COLUMNS[:-1])
    best = table[table.model == "optimal"].set_index("reading").reward_exact
    table["gap"] = table.reading.map(best) - table.reward.fillna(table.reward_exact)
    return table, seed_means


def fixed_agreement(table: pd.DataFrame, models: Iterable[str] | None = None
                    ) -> tuple[float, float]:
    """How far the simulated values of the fixed policies lie from their exact values.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `optimal_gap`.
    models : iterable of str
        The fixed policies compared (default those `optimal_gap` evaluates exactly by
        default, the registry's of the study "optimal gap").

    Returns
    -------
    tuple of float
        The largest |z| over `models` and readings of the reward and of the idle time,
        z being (simulated mean - exact value) / SEM over seeds.

    Raises
    ------
    ValueError
        If `table` lacks a column of `OPTIMAL_COLUMNS` or holds none of `models`.
    """
    check_frame(table, OPTIMAL_COLUMNS, "table")
    if models is None:
        models = registry.names(registry.OPTIMAL_GAP, learns=False)
    rows = table[table.model.isin(list(models))]
    require(len(rows) > 0, "models", "models of table", models)
    z_reward = ((rows.reward - rows.reward_exact) / rows.reward_sem).abs().max()
    z_idle = ((rows.idle - rows.idle_exact) / rows.idle_sem).abs().max()
    return float(z_reward), float(z_idle)


@dataclass
class LongRuns:
    """What `long_runs` returns: a learner trained long, beside another's usual runs.

    Parameters
    ----------
    blocks : pandas.DataFrame
        Learning curves per reading, model, seed and block of episodes.
    curve : pandas.DataFrame
        Mean and SEM over seeds of `blocks` per reading, model and block.
    seed_means : pandas.DataFrame
        Per-seed test means per reading, model and trained_episodes.
    test : pandas.DataFrame
        `summary` of `seed_means`.
    """

    blocks: pd.DataFrame
    """Learning curves per reading, model, seed and block of episodes (block_start,
    team_reward, idle_time: means per episode over the block)."""
    curve: pd.DataFrame
    """Mean and SEM over seeds of `blocks` per reading, model and block (columns
    team_reward_mean, team_reward_sem, idle_time_mean, idle_time_sem)."""
    seed_means: pd.DataFrame
    """Per-seed test means per reading, model and `trained_episodes`."""
    test: pd.DataFrame
    """`summary` of `seed_means` by reading, model and trained_episodes."""


def long_runs(scenarios: Mapping[str, Scenario], runs: Mapping[str, Runs],
              checkpoints: Iterable[int] = (4000, 20000, 100000),
              seeds: int | Iterable[int] = 30, test_episodes: int = 30, block: int = 100,
              learner: str = "TL", beside: str = "IL-O") -> LongRuns:
    """`learner` trained up to the largest of `checkpoints` episodes (`long_training`)
    on each reading's scenario, beside `beside`'s learning phase and test phase in `runs`.

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The scenario of each reading.
    runs : dict of str to Runs
        The usual test phase of each reading (`test_phase` of the same scenario), whose
        `beside` rows are shown at the length they were trained for (`episodes`, read off
        their learning phase).
    checkpoints, seeds, test_episodes, block, learner
        As in `long_training`.
    beside : str
        The learner of `runs` shown beside (default IL-O).

    Returns
    -------
    LongRuns

    Raises
    ------
    ValueError
        If `runs` lacks a reading of `scenarios`, `beside` is not a learner, or an
        argument of `long_training` is out of range.
    """
    scenarios = _by_reading("scenarios", scenarios, Scenario)
    runs = _by_reading("runs", runs, Runs)
    check_choice("beside", beside, registry.names(learns=True))
    missing = [r for r in scenarios if r not in runs]
    require(not missing, "runs", f"the runs of every reading of scenarios {missing}", runs)
    curves, tests = [], []
    for reading, base in scenarios.items():
        curve, test = long_training(base, learner, checkpoints, seeds, test_episodes, block)
        usual = runs[reading]
        other = usual.training.query("model == @beside").copy()
        episodes = int(other.episode.max()) + 1
        other["block_start"] = other.episode // block * block
        other = other.groupby(["model", "seed", "block_start"])[["team_reward", "idle_time"]].mean()
        curves.append(pd.concat([curve, other.reset_index()]).assign(reading=reading))
        other_test = usual.test.query("model == @beside").assign(trained_episodes=episodes)
        tests.append(pd.concat([test, other_test]).assign(reading=reading))
    blocks = pd.concat(curves, ignore_index=True)
    long_curve = (blocks.groupby(["reading", "model", "block_start"])
                  [["team_reward", "idle_time"]].agg(["mean", "sem"]))
    long_curve.columns = [f"{m}_{s}" for m, s in long_curve.columns]
    long_curve = long_curve.reset_index()
    keys = ["reading", "model", "trained_episodes"]
    seed_means = per_seed(pd.concat(tests), keys)
    return LongRuns(blocks, long_curve, seed_means,
                    summary(seed_means, keys, ("team_reward", "idle_time")))


def trend(blocks: pd.DataFrame, reading: str, model: str = "TL", tail: float = 0.2,
          per: float = 1e4) -> tuple[float, float]:
    """Mean and SEM over seeds of the least-squares slope of a learning curve over the
    last `tail` of its training, per `per` episodes.

    Parameters
    ----------
    blocks : pandas.DataFrame
        Learning curves in blocks (`LongRuns.blocks`: reading, model, seed, block_start,
        team_reward).
    reading, model : str
        The curve's reading and model.
    tail : float
        The share of training fitted: the blocks that start at or after (1 - tail) times
        the last block's start (default the last fifth).
    per : float
        Episodes per unit of slope (default 10000).

    Returns
    -------
    tuple of float
        (mean, sem) over seeds of the slope of team reward against block_start.

    Raises
    ------
    ValueError
        If `blocks` lacks a column, `tail` is not in (0, 1], `per` not > 0, or no block
        matches `reading` and `model`.
    """
    check_frame(blocks, ["reading", "model", "seed", "block_start", "team_reward"], "blocks")
    check_real("tail", tail, 0.0, 1.0, what="a share", open_low=True)
    check_real("per", per, 0.0, np.inf, what="a number of episodes", open_low=True,
               open_high=True)
    part = blocks[(blocks.reading == reading) & (blocks.model == model)]
    require(len(part) > 0, "reading and model", "a curve of blocks", (reading, model))
    last = part[part.block_start >= (1 - tail) * part.block_start.max()]
    slopes = last.groupby("seed").apply(
        lambda s: per * np.polyfit(s.block_start, s.team_reward, 1)[0], include_groups=False)
    return slopes.mean(), slopes.sem()


__all__ = ["PAPER", "HEADLINES", "headline", "factor_label", "headline_sensitivity", "OPTIMAL_COLUMNS", "model_summary", "optimal_gap",
           "fixed_agreement", "LongRuns", "long_runs", "trend"]
