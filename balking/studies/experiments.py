"""The paper's experiments as functions: learning and test phase, rate and event-mix changes,
noise, and the longer or varied runs of the sensitivity study.

Every function calls `train` and `evaluate` and returns tidy frames with a `model` column
(TL, IL-U, IL-O, FIFO, SJF, Naor, always-balk: the names of `balking.agents.registry`).
The seeds are the independent replications: `per_seed` averages the episodes within each
seed, and the claims' intervals resample those per-seed means.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from ..store import cache
from .jobs import run
from ..agents import registry
from ..agents.learners import QLearner
from ..simulation.arguments import NOISE_SCALES, seed_list
from ..simulation.runners import evaluate, train
from ..model.scenario import RATE_RANGE, Scenario, check_scenario, as_schedule
from .stats import check_frame, column_list
from ..model.checks import check_choice, check_int, check_real, require
from ..model.deprecation import deprecated

__getattr__ = deprecated(__name__, {
    "LEARNERS": ("balking.agents.registry (names(learns=True), model(name).factory)",
                 lambda: {n: registry.model(n).factory for n in registry.names(learns=True)}),
    "tagged": ("balking.studies.experiments.tag", lambda: tag)})


def items_of(name: str, values, check: Callable) -> list:
    """`values` as a list, each item passed through `check(f"{name}[i]", item)`.

    Parameters
    ----------
    name : str
        The argument's name, for the messages.
    values : iterable
        A non-empty iterable, not a string.
    check : callable
        Called as ``check(label, item)``; returns the checked item or raises.

    Returns
    -------
    list
        The checked items, in order.

    Raises
    ------
    ValueError
        Unless `values` is a non-empty iterable (not a string); and whatever `check`
        raises.

    Examples
    --------
    >>> from balking.model.checks import check_int
    >>> items_of("episodes", (10, 20), lambda n, v: check_int(n, v, 1))
    [10, 20]
    """
    require(isinstance(values, Iterable) and not isinstance(values, (str, bytes)), name,
             "a non-empty sequence", values)
    items = list(values)
    require(len(items) >= 1, name, "a non-empty sequence", values)
    return [check(f"{name}[{i}]", v) for i, v in enumerate(items)]


def _count(name: str, value) -> int:
    return check_int(name, value, 1)


def _rate(name: str, value) -> float:
    return check_real(name, value, *RATE_RANGE, what="a finite rate")


def _share(name: str, value) -> float:
    return check_real(name, value, 0.0, 1.0, what="a share")


def _noise_levels(name: str, levels, noise_scale: str) -> list[float]:
    """The noise levels, each in [0, 1) as a half-width or [0, 1/sqrt(3)) as a standard
    deviation (`noise_scale`), so that the rates stay > 0."""
    check_choice("noise_scale", noise_scale, NOISE_SCALES)
    high = 1.0 if noise_scale == "half-width" else 3 ** -0.5
    return items_of(name, levels, lambda name, value: check_real(
        name, value, 0.0, high, what="a noise level", open_high=True))


def _change_at(at, episodes: int) -> int:
    """The episode of a change, which must fall within the run."""
    return check_int("at", at, 1, episodes - 1)


def _learner_names(learners) -> list[str]:
    allowed = registry.names(registry.TEST_PHASE, learns=True)
    names = items_of("learners", learners, lambda n, v: check_choice(n, v, allowed))
    require(len(set(names)) == len(names), "learners", "distinct names", learners)
    return names


def tag(frame: pd.DataFrame, model: str, **columns) -> pd.DataFrame:
    """`frame` (a runner's table) without its policy column, `model` and `columns` in front.

    Parameters
    ----------
    frame : pandas.DataFrame
        A table of `train` or `evaluate`, with a policy column.
    model : str
        The model's name, the new first column "model".
    **columns
        Further constant columns, after "model", in order.

    Returns
    -------
    pandas.DataFrame
        A new table; `frame` is left as it is.
    """
    frame = frame.drop(columns="policy")
    for i, (name, value) in enumerate({"model": model, **columns}.items()):
        frame.insert(i, name, value)
    return frame


@dataclass(frozen=True)
class Budget:
    """What a study spends on each model: training episodes, the seeds (the replications)
    and test episodes per seed, each checked when the budget is made.

    Parameters
    ----------
    episodes : int, default 4000
        Training episodes per seed, >= 1 (the paper's 4000).
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), kept as a tuple.
    test_episodes : int, default 30
        Test episodes per seed, >= 1 (the paper's 30).

    Raises
    ------
    ValueError
        If a field is out of its range.

    Examples
    --------
    >>> Budget(100, 3, 5)
    Budget(episodes=100, seeds=(0, 1, 2), test_episodes=5)
    """

    episodes: int = 4000
    """Training episodes per seed."""
    seeds: int | Iterable[int] = 30
    """The seeds, a tuple once checked."""
    test_episodes: int = 30
    """Test episodes per seed."""

    def __post_init__(self):
        object.__setattr__(self, "episodes", _count("episodes", self.episodes))
        object.__setattr__(self, "seeds", tuple(seed_list(self.seeds)))
        object.__setattr__(self, "test_episodes", _count("test_episodes", self.test_episodes))


@dataclass
class Runs:
    """What `paper_runs` (or `test_phase` alone) produced for one scenario.

    Parameters
    ----------
    scenario : Scenario
        The scenario of the runs.
    training : pandas.DataFrame
        Learning phase of TL, IL-U and IL-O: one row per (model, seed, episode).
    test : pandas.DataFrame
        Test phase of every model: one row per (model, seed, episode).
    learners : dict of QLearner, optional
        The trained learners, by model name.
    rate_change, mix_change, noise : pandas.DataFrame, optional
        The results of `rate_change`, `mix_change` and `noise_test` (None if not run).
    at : int, default 2150
        Episode of the rate and event-mix changes.
    """

    scenario: Scenario
    training: pd.DataFrame
    """Learning phase of TL, IL-U and IL-O: one row per (model, seed, episode)."""
    test: pd.DataFrame
    """Test phase of every model: one row per (model, seed, episode)."""
    learners: dict[str, QLearner] = field(default_factory=dict, repr=False)
    """The trained learners, by model name."""
    rate_change: pd.DataFrame | None = None
    """IL-O's learning phase with mu changed at `at`: column `mu_after`."""
    mix_change: pd.DataFrame | None = None
    """IL-O's learning phase with the share of E1 changed at `at`: column `e1_share`."""
    noise: pd.DataFrame | None = None
    """Test phase of IL-O and FIFO under noise on lam and mu: column `noise`."""
    at: int = 2150
    """Episode of the rate and event-mix changes."""


def test_phase(scenario: Scenario, episodes: int = 4000, seeds: int | Iterable[int] = 30,
               test_episodes: int = 30, extras: bool = True,
               learners: Iterable[str] | None = None) -> Runs:
    """Train `learners` (default TL, IL-U, IL-O) and test them beside the fixed policies
    of the test phase: FIFO and SJF without balking and, if `extras`, those the paper does
    not test (Naor's threshold policy and always-balk).

    The models and their order are the registry's (`balking.agents.registry`, study
    "test phase"), each built for `scenario` by its entry: FIFO and SJF are `AlwaysJoin`
    under the scenario with the operator's discipline set to "fifo" and "sjf"; the
    learners and the other policies run under `scenario` as is.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    episodes : int, default 4000
        Training episodes, >= 1.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), the replications.
    test_episodes : int, default 30
        Test episodes per seed, >= 1.
    extras : bool, default True
        Whether to test the fixed policies the paper does not (Naor's, always-balk).
    learners : iterable of str, optional
        Distinct names of the learners the registry gives the test phase
        (`balking.agents.registry`), default all of them.

    Returns
    -------
    Runs
        `training`, `test` and `learners` set; the other experiments None.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If another argument is out of its range.
    """
    check_scenario(scenario)
    episodes, test_episodes = _count("episodes", episodes), _count("test_episodes", test_episodes)
    seeds = seed_list(seeds)
    require(isinstance(extras, bool), "extras", "True or False", extras)
    learners = _learner_names(registry.names(registry.TEST_PHASE, learns=True)
                              if learners is None else learners)
    trained, training, test = {}, [], []
    for name in learners:
        s, learner = registry.model(name).build(scenario)
        training.append(tag(train(s, learner, episodes, seeds), name))
        test.append(tag(evaluate(s, learner, test_episodes), name))
        trained[name] = learner
    for name in registry.names(registry.TEST_PHASE, learns=False, paper=None if extras else True):
        s, policy = registry.model(name).build(scenario)
        test.append(tag(evaluate(s, policy, test_episodes, seeds), name))
    return Runs(scenario, pd.concat(training, ignore_index=True),
                pd.concat(test, ignore_index=True), trained)


test_phase.__test__ = False  # not a pytest test, whatever imports it


def rate_change(scenario: Scenario, values: Iterable[float] = (0.37, 0.17), at: int = 2150,
                episodes: int = 4000, seeds: int | Iterable[int] = 30) -> pd.DataFrame:
    """IL-O's learning phase with mu changed to each of `values` from episode `at` on.

    Parameters
    ----------
    scenario : Scenario or Schedule
        The scenario before the change.
    values : iterable of float, default (0.37, 0.17)
        The new service rates, each a finite rate.
    at : int, default 2150
        Episode of the change, in 1 .. episodes - 1.
    episodes : int, default 4000
        Training episodes, >= 1.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), the replications.

    Returns
    -------
    pandas.DataFrame
        The training tables, model "IL-O", column `mu_after` the new mu.

    Raises
    ------
    TypeError
        If `scenario` is neither a `Scenario` nor a `Schedule`.
    ValueError
        If another argument is out of its range.
    """
    as_schedule(scenario)  # a Scenario or a Schedule, else TypeError
    episodes, seeds = _count("episodes", episodes), seed_list(seeds)
    at = _change_at(at, episodes)
    schedules = [(mu, scenario.changed(at, mu=mu)) for mu in items_of("values", values, _rate)]
    return pd.concat([tag(train(schedule, registry.model("IL-O").factory(), episodes, seeds),
                              "IL-O", mu_after=mu) for mu, schedule in schedules],
                     ignore_index=True)


def e1_mix(scenario: Scenario, share: float) -> tuple[float, ...]:
    """An event mix with E1 at `share` and the rest split evenly among the other types.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose event types are mixed (at least two).
    share : float
        E1's share, in [0, 1].

    Returns
    -------
    tuple of float
        One share per event type, summing to 1.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `share` is out of [0, 1] or the scenario has a single event type.

    Examples
    --------
    >>> from balking import Scenario
    >>> s = Scenario()
    >>> mix = e1_mix(s, 0.5)
    >>> len(mix) == s.n_events, mix[0], round(sum(mix), 12)
    (True, 0.5, 1.0)
    """
    check_scenario(scenario)
    _share("share", share)
    rest = scenario.n_events - 1
    if rest == 0:
        raise ValueError("share needs a scenario with at least two event types")
    return (share,) + ((1.0 - share) / rest,) * rest


def mix_change(scenario: Scenario, shares: Iterable[float] = (1.0, 0.8, 0.5, 0.1, 0.0),
               at: int = 2150, episodes: int = 4000,
               seeds: int | Iterable[int] = 30) -> pd.DataFrame:
    """IL-O's learning phase with the share of E1 set to each of `shares` from `at` on (the
    other types' shares by `e1_mix`).

    Parameters
    ----------
    scenario : Scenario
        The scenario before the change.
    shares : iterable of float, default (1.0, 0.8, 0.5, 0.1, 0.0)
        E1's shares after the change, each in [0, 1].
    at : int, default 2150
        Episode of the change, in 1 .. episodes - 1.
    episodes : int, default 4000
        Training episodes, >= 1.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), the replications.

    Returns
    -------
    pandas.DataFrame
        The training tables, model "IL-O", column `e1_share` the new share.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If another argument is out of its range, or the scenario has a single event type.
    """
    check_scenario(scenario)
    episodes, seeds = _count("episodes", episodes), seed_list(seeds)
    at = _change_at(at, episodes)
    schedules = [(p, scenario.changed(at, event_mix=e1_mix(scenario, p)))
                 for p in items_of("shares", shares, _share)]
    return pd.concat([tag(train(schedule, registry.model("IL-O").factory(), episodes, seeds),
                              "IL-O", e1_share=p) for p, schedule in schedules],
                     ignore_index=True)


def noise_test(scenario: Scenario, learner: QLearner,
               levels: Iterable[float] = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5),
               test_episodes: int = 30, noise_scale: str = "half-width") -> pd.DataFrame:
    """Test phase of a trained learner and of FIFO without balking at each noise level
    (a level's meaning, half-width or standard deviation: `noise_scale`, see `evaluate`).

    Parameters
    ----------
    scenario : Scenario
        The scenario the learner was trained on.
    learner : QLearner
        A trained learner; its seeds are the test's.
    levels : iterable of float, default (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
        Noise levels on lam and mu, in [0, 1) for a half-width, [0, 1/sqrt(3)) for a
        standard deviation.
    test_episodes : int, default 30
        Test episodes per seed, >= 1.
    noise_scale : str, default "half-width"
        One of `balking.simulation.arguments.NOISE_SCALES`.

    Returns
    -------
    pandas.DataFrame
        The test tables of the learner (model: its name) and of FIFO, column `noise`.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `learner` not a `QLearner`.
    ValueError
        If `learner` is untrained, or another argument is out of its range.
    """
    check_scenario(scenario)
    if not isinstance(learner, QLearner):
        raise TypeError(f"learner must be a trained QLearner, got {type(learner).__name__}")
    require(bool(learner.tables), "learner", "a trained QLearner (call train() first)",
             learner)
    levels = _noise_levels("levels", levels, noise_scale)
    test_episodes = _count("test_episodes", test_episodes)
    seeds = sorted(learner.tables)
    fifo, join = registry.model("FIFO").build(scenario)
    frames = []
    for a in levels:
        frames.append(tag(evaluate(scenario, learner, test_episodes, noise=a,
                                       noise_scale=noise_scale), learner.name, noise=float(a)))
        frames.append(tag(evaluate(fifo, join, test_episodes, seeds, noise=a,
                                       noise_scale=noise_scale), "FIFO", noise=float(a)))
    return pd.concat(frames, ignore_index=True)


def paper_runs(scenario: Scenario, budget: Budget = Budget(), at: int = 2150,
               mu_values: Iterable[float] = (0.37, 0.17),
               e1_shares: Iterable[float] = (1.0, 0.8, 0.5, 0.1, 0.0),
               noise_levels: Iterable[float] = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5),
               noise_scale: str = "half-width") -> Runs:
    """Every experiment behind the claims: `test_phase`, `rate_change`, `mix_change` and
    `noise_test` of the trained IL-O (at `noise_levels` read as `noise_scale`), for one
    scenario. Every argument is checked before the first run.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    budget : Budget, default Budget()
        Training episodes, seeds and test episodes per seed (the paper's 4000, 30, 30).
    at : int, default 2150
        Episode of the rate and event-mix changes, in 1 .. budget.episodes - 1.
    mu_values : iterable of float, default (0.37, 0.17)
        The new mu of `rate_change`.
    e1_shares : iterable of float, default (1.0, 0.8, 0.5, 0.1, 0.0)
        The new shares of E1 of `mix_change`.
    noise_levels : iterable of float, default (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
        The levels of `noise_test`.
    noise_scale : str, default "half-width"
        What a noise level means (see `noise_test`).

    Returns
    -------
    Runs
        Every field set.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If another argument is out of its range, or the scenario has a single event type.
    """
    check_scenario(scenario)
    require(isinstance(budget, Budget), "budget", "a Budget", budget)
    episodes, seeds, test_episodes = budget.episodes, list(budget.seeds), budget.test_episodes
    at = _change_at(at, episodes)
    mu_values = items_of("mu_values", mu_values, _rate)
    e1_shares = items_of("e1_shares", e1_shares, _share)
    e1_mix(scenario, e1_shares[0])  # refuses a scenario with a single event type
    noise_levels = _noise_levels("noise_levels", noise_levels, noise_scale)
    runs = test_phase(scenario, episodes, seeds, test_episodes)
    runs.at = int(at)
    runs.rate_change = rate_change(scenario, mu_values, at, episodes, seeds)
    runs.mix_change = mix_change(scenario, e1_shares, at, episodes, seeds)
    runs.noise = noise_test(scenario, runs.learners["IL-O"], noise_levels, test_episodes,
                            noise_scale)
    return runs


def per_seed(frame: pd.DataFrame, by: str | Iterable[str] = "model",
             last: int | None = None) -> pd.DataFrame:
    """Mean of the episodes within each seed and group of `by` (the replications); with
    `last`, of the `last` highest-numbered episodes of each seed and group only (e.g. the
    end of a learning phase).

    Parameters
    ----------
    frame : pandas.DataFrame
        A tidy table with a seed column, the columns of `by` and, with `last`, episode.
    by : str or iterable of str, default "model"
        The grouping columns.
    last : int, optional
        Episodes kept per seed and group, >= 1; None: all.

    Returns
    -------
    pandas.DataFrame
        One row per group and seed: the columns of `by`, seed, and the mean of each other
        numeric column (episode aside).

    Raises
    ------
    TypeError
        If `frame` is not a DataFrame.
    ValueError
        If it lacks a column, or `last` is out of its range.

    Examples
    --------
    >>> import pandas as pd
    >>> frame = pd.DataFrame({"model": ["a"] * 4, "seed": [0, 0, 1, 1],
    ...                       "episode": [0, 1, 0, 1], "team_reward": [1.0, 3.0, 2.0, 6.0]})
    >>> per_seed(frame)
      model  seed  team_reward
    0     a     0          2.0
    1     a     1          4.0
    """
    by = column_list("by", by)
    check_frame(frame, [*by, "seed"] + (["episode"] if last is not None else []))
    if last is not None:
        _count("last", last)
        final = frame.groupby([*by, "seed"], sort=False)["episode"].transform("max")
        frame = frame[frame["episode"] > final - last]
    metrics = [c for c in frame.columns
               if c not in (*by, "seed", "episode") and pd.api.types.is_numeric_dtype(frame[c])]
    return frame.groupby([*by, "seed"], sort=False)[metrics].mean().reset_index()


def seed_columns(frame: pd.DataFrame, models, metric: str, by: str = "model") -> np.ndarray:
    """Per-seed means of `metric`, one column per entry of `models`, seeds aligned.

    Parameters
    ----------
    frame : pandas.DataFrame
        A runner's table with columns `by`, seed and `metric`.
    models : iterable
        The values of `by` whose columns are taken, in order.
    metric : str
        The column averaged within each seed (`per_seed`).
    by : str, default "model"
        The column naming the models.

    Returns
    -------
    numpy.ndarray
        Shape (seeds, len(models)), the seeds in increasing order.

    Raises
    ------
    ValueError
        If `frame` lacks one of `models`, or they are not run on the same seeds.
    """
    table = per_seed(frame, by).pivot(index="seed", columns=by, values=metric)
    missing = [m for m in models if m not in table.columns]
    if missing:
        raise ValueError(f"the runs lack {missing} (have {sorted(table.columns)})")
    table = table[list(models)]
    if table.isna().any().any():
        raise ValueError(f"{list(models)} must be run on the same seeds")
    return table.to_numpy()



def one_at_a_time(base: Scenario, factors: dict[str, Iterable], episodes: int = 4000,
                  seeds: int | Iterable[int] = 30, test_episodes: int = 30
                  ) -> Iterator[tuple[str, object, Runs]]:
    """`test_phase` of `base` and of `base` with one factor changed at a time.

    The settings are those of `one_at_a_time_settings`; the default setting's runs are
    made once, for every value equal to the default. Runs are made lazily, one setting at
    a time.

    Parameters
    ----------
    base : Scenario
        The default scenario.
    factors : dict
        Values by Scenario field, or by "episodes" (training episodes).
    episodes : int, default 4000
        The default setting's training episodes.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), the replications.
    test_episodes : int, default 30
        Test episodes per seed.

    Returns
    -------
    iterator of tuple
        (factor, value, runs) for every value of every factor.

    Raises
    ------
    TypeError
        If `base` is not a `Scenario` or `factors` not a dict.
    ValueError
        If a factor is not a Scenario field or "episodes", or an argument or value is out
        of its range.
    """
    check_scenario(base, "base")
    episodes, test_episodes = _count("episodes", episodes), _count("test_episodes", test_episodes)
    seeds = seed_list(seeds)
    return _settings(one_at_a_time_settings(base, factors, episodes), (base, episodes), seeds,
                     test_episodes)


def one_at_a_time_settings(base: Scenario, factors: dict[str, Iterable],
                           episodes: int = 4000) -> list[tuple[str, object, Scenario, int]]:
    """The settings of `one_at_a_time`, checked, without their runs.

    Parameters
    ----------
    base : Scenario
        The default scenario.
    factors : dict
        Values by Scenario field, or by "episodes" (training episodes); each a non-empty
        sequence.
    episodes : int, default 4000
        The default setting's training episodes.

    Returns
    -------
    list of tuple
        (factor, value, scenario, training episodes) for every value of every factor; a
        value equal to the default gives `base` and `episodes` themselves.

    Raises
    ------
    TypeError
        If `base` is not a `Scenario` or `factors` not a dict.
    ValueError
        If a factor is not a Scenario field or "episodes", or a value is not one its
        field accepts.
    """
    check_scenario(base, "base")
    episodes = _count("episodes", episodes)
    if not isinstance(factors, Mapping):
        raise TypeError(f"factors must be a dict of values by Scenario field or 'episodes', "
                        f"got {type(factors).__name__}")
    fields = set(Scenario.__dataclass_fields__) | {"episodes"}
    unknown = set(factors) - fields
    if unknown:
        raise ValueError(f"factors must be Scenario fields or 'episodes', got {sorted(unknown)}")

    def setting(factor):
        def check(name, value):
            if factor == "episodes":
                return _count(name, value)
            replace(base, **{factor: value})
            return value
        return check

    out = []
    for factor, values in factors.items():
        for value in items_of(factor, values, setting(factor)):
            current = episodes if factor == "episodes" else getattr(base, factor)
            if value == current:
                out.append((factor, value, base, episodes))
            elif factor == "episodes":
                out.append((factor, value, base, value))
            else:
                out.append((factor, value, replace(base, **{factor: value}), episodes))
    return out


def _settings(settings, default, seeds, test_episodes):
    """The runs of `one_at_a_time`, made one setting at a time, those of the `default`
    (scenario, episodes) once."""
    kept = None
    for factor, value, scenario, episodes in settings:
        if (scenario, episodes) != default:
            yield factor, value, test_phase(scenario, episodes, seeds, test_episodes)
            continue
        if kept is None:
            kept = test_phase(scenario, episodes, seeds, test_episodes)
        yield factor, value, kept


def long_training(scenario: Scenario, learner: str = "TL",
                  checkpoints: Iterable[int] = (4000, 20000, 100000),
                  seeds: int | Iterable[int] = 30, test_episodes: int = 30,
                  block: int = 100, executor=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A learner trained up to the largest of `checkpoints` episodes, tested at each.

    Training continues each seed's table and stream, so the policy tested after n
    episodes is that of a run of n episodes. Seeds are trained a few at a time (as many as
    the calling machine's cores), each batch a job (`balking.studies.jobs.run`, through
    `executor`: by default here, one after another), and dropped after their last test,
    to bound memory. A study: its two tables are kept by `cache.stored`
    ("long-training"), the same whatever runs the jobs.

    Parameters
    ----------
    scenario : Scenario or Schedule
        What the learner is trained and tested on.
    learner : str, default "TL"
        The name of a registered learner (`balking.agents.registry`).
    checkpoints : iterable of int, default (4000, 20000, 100000)
        Training lengths at which it is tested, each >= 1.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1), the replications.
    test_episodes : int, default 30
        Test episodes per seed and checkpoint.
    block : int, default 100
        Episodes per block of the learning curve.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    curve : pandas.DataFrame
        The learning curve in blocks of `block` episodes: columns model, seed,
        block_start, team_reward, idle_time (means per episode).
    tests : pandas.DataFrame
        The test phase after each checkpoint (column `trained_episodes`).

    Raises
    ------
    TypeError
        If `scenario` is neither a `Scenario` nor a `Schedule`.
    ValueError
        If another argument is out of its range.
    """
    as_schedule(scenario)  # a Scenario or a Schedule, else TypeError
    check_choice("learner", learner, registry.names(learns=True))
    checkpoints = sorted(set(items_of("checkpoints", checkpoints, _count)))
    seeds, block = seed_list(seeds), _count("block", block)
    test_episodes = _count("test_episodes", test_episodes)
    args = (scenario, learner, checkpoints, seeds, test_episodes, block, executor)
    inputs = dict(scenario=repr(scenario), learner=learner, checkpoints=checkpoints,
                  seeds=seeds, test_episodes=test_episodes, block=block)
    tables = cache.stored("long-training", inputs,
                          lambda: dict(zip(("curve", "tests"), _long_training(*args))))
    return tables["curve"], tables["tests"]


def _long_training(scenario, learner, checkpoints, seeds, test_episodes, block, executor):
    batch = os.cpu_count() or 1
    done = run("long-training", _long_batch, [
        dict(scenario=scenario, learner=learner, checkpoints=checkpoints,
             seeds=seeds[i:i + batch], test_episodes=test_episodes, block=block)
        for i in range(0, len(seeds), batch)], executor)
    # A block cut by a checkpoint is summed in two parts, then averaged whole.
    curve = pd.concat([c for curves, _ in done for c in curves]).groupby(
        ["seed", "block_start"]).sum().reset_index()
    size = np.minimum(block, checkpoints[-1] - curve["block_start"])
    curve[["team_reward", "idle_time"]] = curve[["team_reward", "idle_time"]].div(size, axis=0)
    curve.insert(0, "model", learner)
    # In the order of the checkpoints, then the seeds: the same however the seeds are cut
    # into jobs (a batch per core of the calling machine).
    tests = pd.concat([t for _, tests in done for t in tests]).sort_values(
        ["trained_episodes", "seed", "episode"], kind="stable", ignore_index=True)
    return curve, tests


def _long_batch(scenario, learner, checkpoints, seeds, test_episodes, block):
    """A job of `long_training`: a batch of seeds trained to every checkpoint, tested at
    each: (the blocks' sums per checkpoint, the tests per checkpoint)."""
    trained, done = registry.model(learner).factory(), 0
    curves, tests = [], []
    for n in checkpoints:
        frame = train(scenario, trained, n - done, seeds)
        done = n
        frame["block_start"] = frame["episode"] // block * block
        curves.append(frame.groupby(["seed", "block_start"])[
            ["team_reward", "idle_time"]].sum().reset_index())
        tests.append(tag(evaluate(scenario, trained, test_episodes), learner,
                             trained_episodes=n))
    return curves, tests


__all__ = ["Budget", "Runs", "test_phase", "rate_change", "e1_mix", "mix_change",
           "noise_test", "paper_runs", "per_seed", "seed_columns", "one_at_a_time", "one_at_a_time_settings",
           "long_training"]
