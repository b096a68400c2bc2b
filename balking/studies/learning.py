"""How well the learners learn: their learning rules and training lengths against the
best policy of each problem and the best policy each state representation can express.

Two problems (`problems`): the queue-only one (`balking.exact.optimal.queue_only`: tasks never
end), whose exact optimum is `balking.exact.optimal.solve`, and the full one (the scenario as
is), whose reference is the best fixed policy found by `balking.studies.search` (`best_known`),
the best known, not the optimum.

A setting is a dict of `QLearner` fields (the learning rule: target, alpha, step, omega,
epsilon, epsilon_decay, gamma, q_init, ties); {} is the paper's rule. `train_to` trains a
learner under a setting up to the largest of some checkpoints and tests it greedily at
each, keeping its training rewards in log-spaced bins of episodes; `run_jobs` runs many
`Job`s (a learner under a setting on a problem): a grid (`grid_jobs`), then the paper's
and the best setting trained longer (`long_jobs`). `summary` and `curve` turn the tables
into means over seeds, the seeds being the replications.

The representational limit (`class_tables`, `representational_best`): on the queue-only
problem an independent learner sees the event type and its tasks left, which never
change there, and IL-O also N_q; a policy shared by the boats that depends on these only
is a table of P(Join) by [event, N_q], constant in N_q for IL-U. Every deterministic one
is evaluated exactly (`balking.exact.optimal.policies_value`). Per-boat tables could also
express policies that differ between boats, which this class leaves out.
"""

from __future__ import annotations

import itertools
import math
import os
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields, replace

import numpy as np
import pandas as pd
from scipy import stats

from ..agents import registry
from ..model.deprecation import deprecated
from .jobs import run
from ..agents.learners import IndependentLearners, QLearner
from ..exact.optimal import policies_value, queue_only, solve
from ..agents.policies import Policy, ThresholdPolicy
from ..simulation.arguments import seed_list
from ..simulation.runners import evaluate, train
from ..model.scenario import Scenario, check_scenario
from .search import coordinate_ascent, exhaustive, score, validate
from .stats import check_frame, standard_error, t_half_width
from ..model.checks import check_choice, check_int, check_real, require

RULE_FIELDS = ("target", "alpha", "step", "omega", "epsilon", "epsilon_decay", "gamma",
               "q_init", "ties")
"""The `QLearner` fields a setting may change."""

SETTINGS = {
    "paper": {},
    "alpha-0.03": {"alpha": 0.03},
    "alpha-0.01": {"alpha": 0.01},
    "visits-0.6": {"step": "visits", "omega": 0.6},
    "visits-0.8": {"step": "visits", "omega": 0.8},
    "visits-1": {"step": "visits", "omega": 1.0},
    "epsilon-decay": {"epsilon_decay": 1e-3},
    "sarsa": {"target": "sarsa"},
    "expected-sarsa": {"target": "expected-sarsa"},
    "gamma-0": {"gamma": 0.0},
    "optimistic": {"q_init": 10.0},
    "visits-decay": {"step": "visits", "omega": 0.8, "epsilon_decay": 1e-3},
    "visits-decay-gamma-0": {"step": "visits", "omega": 0.8, "epsilon_decay": 1e-3,
                             "gamma": 0.0},
}
"""The study's grid: each setting changes the paper's rule in the fields it names.
Step sizes: constant alpha, or n(s, a)^-omega at the n-th update; exploration at episode
e: epsilon / (1 + epsilon_decay e); q_init 10 is optimistic under the literal reading,
where no reward exceeds R_T = 0.3 and so no Q-value 0.3 / (1 - gamma) = 3."""

PROBLEMS = ("queue-only", "full")

PAPER_EPISODES = 4000
"""The paper's training length."""

CHUNK = 20000
"""Training episodes per `train` call within `train_to` (results do not depend on it)."""

FIRST_BIN = 10
"""Episodes of the first bin of a learning curve (single episodes are mostly noise)."""

LEVEL = 0.95
"""Coverage of the bands and intervals over seeds."""


def problems(scenario: Scenario) -> dict[str, Scenario]:
    """The queue-only problem of `scenario` and the full one (`scenario` itself).

    Parameters
    ----------
    scenario : Scenario
        The full problem.

    Returns
    -------
    dict of Scenario
        By `PROBLEMS` name: "queue-only" (`balking.exact.optimal.queue_only`), "full".

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    """
    check_scenario(scenario)
    return {"queue-only": queue_only(scenario), "full": scenario}


def _settings(settings) -> dict[str, dict]:
    """`settings` checked: a non-empty dict of rules by name, each a dict of
    `RULE_FIELDS` whose values a `QLearner` accepts."""
    if not isinstance(settings, Mapping) or not settings:
        raise TypeError(f"settings must be a non-empty dict of learning rules by name, got "
                        f"{settings!r}")
    for name, rule in settings.items():
        require(isinstance(name, str) and name, "settings", "a dict keyed by non-empty "
                 "names", name)
        if not isinstance(rule, Mapping):
            raise TypeError(f"settings[{name!r}] must be a dict of QLearner fields, got "
                            f"{type(rule).__name__}")
        unknown = sorted(set(rule) - set(RULE_FIELDS))
        if unknown:
            raise ValueError(f"settings[{name!r}] names {unknown}, which are not learning "
                             f"rule fields; those are {RULE_FIELDS}")
        try:
            IndependentLearners(**rule)
        except (TypeError, ValueError) as error:
            raise ValueError(f"settings[{name!r}]: {error}") from None
    return {name: dict(rule) for name, rule in settings.items()}


def setting_name(name: str, value) -> None:
    """A notebook rule: `value` must be a setting of `SETTINGS`.

    Parameters
    ----------
    name : str
        The notebook parameter's name, for the message.
    value : object
        Its value.

    Raises
    ------
    ValueError
        If `value` is not a key of `SETTINGS`.
    """
    check_choice(name, value, tuple(SETTINGS))


def increasing(name: str, values) -> None:
    """A notebook rule: `values` must be a list of increasing numbers.

    Parameters
    ----------
    name : str
        The notebook parameter's name, for the message.
    values : list
        Its value.

    Raises
    ------
    ValueError
        If `values` is not strictly increasing.

    Examples
    --------
    >>> increasing("checkpoints", [4000, 2000])
    Traceback (most recent call last):
    ...
    ValueError: checkpoints must be increasing, got [4000, 2000]
    """
    require(all(a < b for a, b in zip(values, values[1:])), name, "increasing", values)


def rule(setting: dict) -> dict:
    """Every field of the learning rule under `setting` (the paper's where it is silent).

    Parameters
    ----------
    setting : dict
        `RULE_FIELDS` to values.

    Returns
    -------
    dict
        Every field of `RULE_FIELDS` to its value.

    Raises
    ------
    TypeError
        If `setting` is not a dict.
    ValueError
        If it names a field outside `RULE_FIELDS` or a value a `QLearner` refuses.

    Examples
    --------
    >>> rule({"alpha": 0.03})["alpha"], rule({})["target"]
    (0.03, 'q-learning')
    """
    defaults = {f.name: f.default for f in fields(QLearner) if f.name in RULE_FIELDS}
    return defaults | _settings({"setting": setting})["setting"]


def learner(name: str, setting: dict) -> QLearner:
    """An untrained TL, IL-U or IL-O (`name`) with the learning rule of `setting`.

    Parameters
    ----------
    name : str
        The name of a registered learner (`balking.agents.registry`).
    setting : dict
        `RULE_FIELDS` to values ({}: the paper's rule).

    Returns
    -------
    QLearner

    Raises
    ------
    TypeError
        If `setting` is not a dict.
    ValueError
        If `name` is not a learner's name, or `setting` names a field outside
        `RULE_FIELDS` or a value a `QLearner` refuses.
    """
    check_choice("learner", name, registry.names(learns=True))
    return replace(registry.model(name).factory(), **_settings({"setting": setting})["setting"])


def _checkpoints(checkpoints) -> list[int]:
    allowed = "a non-empty sequence of increasing integers >= 1"
    require(isinstance(checkpoints, Iterable) and not isinstance(checkpoints, (str, bytes)),
             "checkpoints", allowed, checkpoints)
    values = list(checkpoints)
    require(len(values) >= 1, "checkpoints", allowed, checkpoints)
    values = [check_int(f"checkpoints[{i}]", v, 1) for i, v in enumerate(values)]
    require(all(a < b for a, b in zip(values, values[1:])), "checkpoints", allowed,
             checkpoints)
    return values


def bin_edges(episodes: int, per_decade: int = 10) -> np.ndarray:
    """Edges of log-spaced bins of training episodes 0 .. episodes - 1: 0, then `per_decade`
    points a decade (rounded down) from `FIRST_BIN` to `episodes`.

    Parameters
    ----------
    episodes : int
        Training episodes, >= 1.
    per_decade : int, default 10
        Bins per decade, >= 1.

    Returns
    -------
    numpy.ndarray
        Increasing integer edges, from 0 to `episodes`; bin i holds the episodes
        edges[i] .. edges[i + 1] - 1.

    Raises
    ------
    ValueError
        If an argument is out of its range.

    Examples
    --------
    >>> bin_edges(100, per_decade=2).tolist()
    [0, 10, 31, 100]
    """
    episodes = check_int("episodes", episodes, 1)
    per_decade = check_int("per_decade", per_decade, 1)
    first = min(FIRST_BIN, episodes)
    points = np.geomspace(first, episodes,
                          max(2, round(per_decade * math.log10(episodes / first)) + 1))
    return np.unique(np.concatenate([[0], np.floor(points).astype(np.int64), [episodes]]))


def _binned(frame: pd.DataFrame, edges: np.ndarray) -> pd.DataFrame:
    """Sums and counts of the training rewards and idle times per seed and bin."""
    bin_index = np.searchsorted(edges, frame["episode"].to_numpy(), side="right") - 1
    return (frame.assign(bin=bin_index, n=1)
            .groupby(["seed", "bin"])[["team_reward", "idle_time", "n"]].sum().reset_index())


def _per_seed_test(scenario, trained, test_episodes, episodes, seconds) -> pd.DataFrame:
    """Per seed, the greedy test's mean reward and idle time, and the table's size."""
    test = evaluate(scenario, trained, test_episodes)
    out = test.groupby("seed", sort=True)[["team_reward", "idle_time"]].mean().reset_index()
    out.insert(1, "episodes", episodes)
    out["states"] = [trained.tables[s].n_rows for s in out["seed"]]
    out["table_mib"] = [trained.tables[s].nbytes / 2**20 for s in out["seed"]]
    out["seconds"] = seconds
    return out


def train_to(scenario: Scenario, name: str, setting: dict, checkpoints: Iterable[int],
             seeds: int | Iterable[int] = 20, test_episodes: int = 30,
             per_decade: int = 10) -> tuple[pd.DataFrame, pd.DataFrame]:
    """`name` (TL, IL-U, IL-O) under `setting`, trained up to the largest checkpoint and
    tested greedily for `test_episodes` after each.

    Seeds are trained as many at a time as there are cores, in chunks of at most `CHUNK`
    episodes, and dropped after their last test (TL's tables grow large).

    Parameters
    ----------
    scenario : Scenario
        The problem trained on.
    name : str
        The name of a registered learner (`balking.agents.registry`).
    setting : dict
        The learning rule (see `rule`).
    checkpoints : iterable of int
        Increasing training lengths, each >= 1, at which the learner is tested.
    seeds : int or iterable of int, default 20
        Seeds (an int n: seeds 0 .. n - 1).
    test_episodes : int, default 30
        Test episodes per seed and checkpoint.
    per_decade : int, default 10
        Bins per decade of the learning curve (`bin_edges`).

    Returns
    -------
    curve : pandas.DataFrame
        The training rewards per seed and log-spaced bin of episodes: columns seed,
        start, stop, team_reward, idle_time (means per episode).
    tests : pandas.DataFrame
        The test per seed and checkpoint: seed, episodes, team_reward, idle_time, the
        table's states and MiB, and `seconds` (the wall time of training the seed's
        batch, each seed on one core).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `setting` not a dict.
    ValueError
        If another argument is out of its range.
    """
    check_scenario(scenario)
    learner(name, setting)
    checkpoints, seeds = _checkpoints(checkpoints), seed_list(seeds)
    test_episodes = check_int("test_episodes", test_episodes, 1)
    edges = bin_edges(checkpoints[-1], per_decade)
    batch = os.cpu_count() or 1
    bins, tests = [], []
    for i in range(0, len(seeds), batch):
        trained, done, seconds = learner(name, setting), 0, 0.0
        for stop in checkpoints:
            while done < stop:
                n = min(CHUNK, stop - done)
                start = time.perf_counter()
                frame = train(scenario, trained, n, seeds[i:i + batch])
                seconds += time.perf_counter() - start
                bins.append(_binned(frame, edges))
                done += n
            tests.append(_per_seed_test(scenario, trained, test_episodes, stop, seconds))
    curve = pd.concat(bins).groupby(["seed", "bin"]).sum().reset_index()
    curve[["team_reward", "idle_time"]] = curve[["team_reward", "idle_time"]].div(
        curve.pop("n"), axis=0)
    curve.insert(1, "start", edges[curve["bin"]])
    curve.insert(2, "stop", edges[curve.pop("bin") + 1])
    return curve, pd.concat(tests, ignore_index=True)


@dataclass(frozen=True)
class Job:
    """One learner trained under one setting on one problem, tested at each checkpoint.

    Parameters
    ----------
    problem : str
        One of `PROBLEMS`.
    learner : str
        The name of a registered learner (`balking.agents.registry`).
    setting : str
        The name of a setting (a key of the settings `run_jobs` is given).
    checkpoints : tuple of int
        Increasing training lengths.
    """

    problem: str
    learner: str
    setting: str
    checkpoints: tuple[int, ...]


def grid_jobs(names: Iterable[str], settings: Iterable[str], checkpoints: Iterable[int],
              problems: Iterable[str] = PROBLEMS) -> list[Job]:
    """Every problem x learner x setting (names of settings), to the same checkpoints.

    Parameters
    ----------
    names : iterable of str
        Distinct learners' names.
    settings : iterable of str
        Distinct settings' names.
    checkpoints : iterable of int
        Increasing training lengths, each >= 1.
    problems : iterable of str, default PROBLEMS
        Distinct names of `PROBLEMS`.

    Returns
    -------
    list of Job
        In the order problem, learner, setting.

    Raises
    ------
    ValueError
        If an argument is not a non-empty sequence of distinct allowed names, or the
        checkpoints are not increasing integers >= 1.

    Examples
    --------
    >>> [(j.learner, j.setting) for j in grid_jobs(["IL-O"], ["paper", "sarsa"], [100], ["full"])]
    [('IL-O', 'paper'), ('IL-O', 'sarsa')]
    """
    names, checkpoints = _names(names), tuple(_checkpoints(checkpoints))
    labels = _labels("settings", settings)
    problems = _labels("problems", problems, PROBLEMS)
    return [Job(p, n, label, checkpoints)
            for p, n, label in itertools.product(problems, names, labels)]


def long_jobs(best: Mapping[tuple[str, str], str], checkpoints: Iterable[int],
              limits: Mapping[tuple[str, str], int] | None = None,
              baseline: str = "paper") -> list[Job]:
    """Per (problem, learner) of `best`, `baseline` and the best setting trained to every
    checkpoint of `checkpoints`, or only to those up to `limits[(problem, learner)]` and
    that limit; none for a pair whose limit is below the first checkpoint.

    Parameters
    ----------
    best : mapping
        A setting's name by (problem, learner), e.g. from `best_settings`.
    checkpoints : iterable of int
        Increasing training lengths, each >= 1.
    limits : mapping, optional
        The longest training by (problem, learner); a pair not in it: the last
        checkpoint.
    baseline : str, default "paper"
        The setting trained beside the best (once, if it is the best).

    Returns
    -------
    list of Job

    Raises
    ------
    ValueError
        If the checkpoints are not increasing integers >= 1, a limit is not an integer
        >= 1, or `baseline` is not a string.

    Examples
    --------
    >>> [j.checkpoints for j in long_jobs({("full", "IL-O"): "sarsa"}, [4000, 20000],
    ...                                   {("full", "IL-O"): 10000})]
    [(4000, 10000), (4000, 10000)]
    """
    checkpoints, limits = _checkpoints(checkpoints), dict(limits or {})
    require(isinstance(baseline, str), "baseline", "a setting's name", baseline)
    out = []
    for (problem, name), label in best.items():
        limit = check_int(f"limits[{(problem, name)!r}]", limits.get((problem, name),
                                                                        checkpoints[-1]), 1)
        kept = tuple(sorted({c for c in checkpoints if c <= limit}
                            | ({limit} if limit >= checkpoints[0] else set())))
        out += [Job(problem, name, s, kept) for s in dict.fromkeys([baseline, label])
                if kept]
    return out


def _labels(name: str, values, allowed: Iterable[str] | None = None) -> list[str]:
    ok = isinstance(values, Iterable) and not isinstance(values, (str, bytes))
    out = list(values) if ok else []
    require(ok and out and all(isinstance(v, str) for v in out) and len(set(out)) == len(out),
             name, "a non-empty sequence of distinct names", values)
    if allowed is not None:
        for i, v in enumerate(out):
            check_choice(f"{name}[{i}]", v, tuple(allowed))
    return out


def run_jobs(scenario: Scenario, jobs: Iterable[Job], settings: dict[str, dict],
             seeds: int | Iterable[int] = 20, test_episodes: int = 30,
             per_decade: int = 10, executor=None) -> dict[str, pd.DataFrame]:
    """`train_to` for every job, on the problem it names (`problems(scenario)`), under the
    rule `settings[job.setting]`. Every argument is checked first; the jobs run through
    `executor` (`balking.studies.jobs.run`: by default here, one after another), the
    tables the same whatever runs them (but for the wall times, `seconds`).

    Parameters
    ----------
    scenario : Scenario
        The full problem.
    jobs : iterable of Job
        A non-empty sequence.
    settings : dict of dict
        Learning rules by name (see `rule`), one for each job's setting.
    seeds : int or iterable of int, default 20
        Seeds (an int n: seeds 0 .. n - 1).
    test_episodes : int, default 30
        Test episodes per seed and checkpoint.
    per_decade : int, default 10
        Bins per decade of the learning curves.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    dict of pandas.DataFrame
        "curves" and "tests", the tables of `train_to` with columns problem, learner and
        setting.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `settings` not a non-empty dict of dicts.
    ValueError
        If another argument, or a job's field, is out of its range.
    """
    by_problem, settings = problems(scenario), _settings(settings)
    jobs = list(jobs) if isinstance(jobs, Iterable) else None
    require(bool(jobs) and all(isinstance(j, Job) for j in jobs), "jobs",
             "a non-empty sequence of Job", jobs)
    for j in jobs:
        check_choice("job.problem", j.problem, PROBLEMS)
        check_choice("job.learner", j.learner, registry.names(learns=True))
        check_choice("job.setting", j.setting, tuple(settings))
        bin_edges(_checkpoints(j.checkpoints)[-1], per_decade)
    seeds, test_episodes = seed_list(seeds), check_int("test_episodes", test_episodes, 1)
    done = run("learning-study", _tagged_run, [
        dict(scenario=by_problem[j.problem], name=j.learner, setting=settings[j.setting],
             checkpoints=list(j.checkpoints), seeds=seeds, test_episodes=test_episodes,
             per_decade=per_decade,
             tags={"problem": j.problem, "learner": j.learner, "setting": j.setting})
        for j in jobs], executor)
    return {"curves": pd.concat([curve for curve, _ in done], ignore_index=True),
            "tests": pd.concat([test for _, test in done], ignore_index=True)}


def _tagged_run(scenario, name, setting, checkpoints, seeds, test_episodes, per_decade,
                tags) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One job of `run_jobs`: `train_to`'s tables with the job's `tags` as columns."""
    curve, test = train_to(scenario, name, setting, checkpoints, seeds, test_episodes,
                           per_decade)
    return curve.assign(**tags), test.assign(**tags)


KEYS = ["problem", "learner", "setting", "episodes"]
"""What identifies a row of `summary`: a learner under a setting after some episodes."""


def merge(first: pd.DataFrame, then: pd.DataFrame) -> pd.DataFrame:
    """The tests of `first` and those of `then` at (problem, learner, setting, episodes)
    that `first` does not hold (a longer run repeats the shorter one's checkpoints).

    Parameters
    ----------
    first, then : pandas.DataFrame
        Tests tables of `run_jobs`, columns `KEYS` at least.

    Returns
    -------
    pandas.DataFrame
        The rows of `first`, then the new rows of `then`.

    Raises
    ------
    TypeError
        If either is not a DataFrame.
    ValueError
        If either lacks a column of `KEYS`.
    """
    check_frame(first, KEYS, "first")
    check_frame(then, KEYS, "then")
    known = pd.MultiIndex.from_frame(first[KEYS].drop_duplicates())
    new = ~pd.MultiIndex.from_frame(then[KEYS]).isin(known)
    return pd.concat([first, then[new]], ignore_index=True)


def _names(names) -> list[str]:
    return _labels("names", names, registry.names(learns=True))


def _mean_sem(x: pd.Series) -> tuple[float, float]:
    x = x.to_numpy(float)
    return x.mean(), standard_error(x)


def fraction(reward, optimum: float):
    """Share of the optimum reached: 1 - (optimum - reward) / |optimum| (1 at the
    optimum, lower below it, for either sign of the optimum).

    Parameters
    ----------
    reward : float or array_like
        Rewards.
    optimum : float
        The reference value, finite and non-zero.

    Returns
    -------
    numpy.ndarray or float
        One share per reward.

    Raises
    ------
    ValueError
        If `optimum` is not a finite non-zero number.

    Examples
    --------
    >>> fraction([-2.0, -1.5], -1.0).tolist(), float(fraction(0.5, 1.0))
    ([0.0, 0.5], 0.5)
    """
    check_real("optimum", optimum, -math.inf, math.inf, what="a non-zero number",
                open_low=True, open_high=True)
    require(optimum != 0, "optimum", "a non-zero number", optimum)
    return 1 - (optimum - np.asarray(reward, dtype=float)) / abs(optimum)


def _references(references) -> dict[str, tuple[float, float]]:
    allowed = "a dict of (value, idle_time) by problem"
    require(isinstance(references, Mapping) and references
             and all(p in PROBLEMS and isinstance(v, tuple) and len(v) == 2
                     for p, v in references.items()), "references", allowed, references)
    return {p: (check_real(f"references[{p!r}]", v, -math.inf, math.inf, open_low=True,
                            open_high=True), float(i)) for p, (v, i) in references.items()}


def summary(tests: pd.DataFrame, references: Mapping[str, tuple[float, float]],
            settings: dict[str, dict] | None = None) -> pd.DataFrame:
    """One row per (problem, learner, setting, episodes) of `tests` (from `run_jobs`):
    mean and standard error over seeds of the per-seed test reward and idle time; the
    problem's reference value (`optimum`) and idle time (`optimum_idle_time`) from
    `references`; `gap` = optimum - reward; `fraction` (see `fraction`); the table's mean
    states and MiB; the training's wall time per seed; with `settings`, each setting's
    full rule.

    Parameters
    ----------
    tests : pandas.DataFrame
        The "tests" table of `run_jobs`.
    references : mapping
        (value, idle_time) by problem, for every problem of `tests`.
    settings : dict of dict, optional
        The learning rules by name, whose fields become columns.

    Returns
    -------
    pandas.DataFrame
        Columns `KEYS`, seeds, reward, reward_sem, idle_time, idle_sem, states,
        table_mib, seconds, optimum, optimum_idle_time, gap, fraction (and the rule's
        fields with `settings`).

    Raises
    ------
    TypeError
        If `tests` is not a DataFrame or `settings` not a dict of dicts.
    ValueError
        If `tests` lacks a column, or `references` a problem or a finite value.
    """
    check_frame(tests, KEYS + ["seed", "team_reward", "idle_time", "states", "table_mib",
                                "seconds"], "tests")
    references = _references(references)
    missing = sorted(set(tests["problem"]) - set(references))
    require(not missing, "references", f"a value for every problem of tests {missing}",
             references)
    rows = []
    for key, group in tests.groupby(KEYS, sort=False):
        reward, reward_sem = _mean_sem(group["team_reward"])
        idle, idle_sem = _mean_sem(group["idle_time"])
        rows.append(dict(zip(KEYS, key)) | {
            "seeds": len(group), "reward": reward, "reward_sem": reward_sem,
            "idle_time": idle, "idle_sem": idle_sem, "states": group["states"].mean(),
            "table_mib": group["table_mib"].mean(), "seconds": group["seconds"].mean()})
    out = pd.DataFrame(rows)
    out["optimum"] = out["problem"].map(lambda p: references[p][0])
    out["optimum_idle_time"] = out["problem"].map(lambda p: references[p][1])
    out["gap"] = out["optimum"] - out["reward"]
    out["fraction"] = [fraction(r, o) for r, o in zip(out["reward"], out["optimum"])]
    if settings is not None:
        full = {label: rule(s) for label, s in _settings(settings).items()}
        for f in RULE_FIELDS:
            out[f] = [full[label][f] for label in out["setting"]]
    return out


def curve(curves: pd.DataFrame, references: Mapping[str, tuple[float, float]]
          ) -> pd.DataFrame:
    """Per (problem, learner, setting, bin) of `curves` (from `run_jobs`): the mean over
    seeds of the training reward as a `fraction` of the problem's reference value, with
    a 95 % t band over seeds (low, high).

    Parameters
    ----------
    curves : pandas.DataFrame
        The "curves" table of `run_jobs`.
    references : mapping
        (value, idle_time) by problem.

    Returns
    -------
    pandas.DataFrame
        Columns problem, learner, setting, start, stop, mean, sem, seeds, low, high.

    Raises
    ------
    TypeError
        If `curves` is not a DataFrame.
    ValueError
        If it lacks a column, or `references` is not a dict of (value, idle_time) by
        problem.
    """
    check_frame(curves, ["problem", "learner", "setting", "seed", "start", "stop",
                          "team_reward"], "curves")
    references = _references(references)
    share = pd.concat([part.assign(fraction=fraction(part["team_reward"], references[p][0]))
                       for p, part in curves.groupby("problem", sort=False)])
    by = ["problem", "learner", "setting", "start", "stop"]
    out = share.groupby(by, sort=False)["fraction"].agg(["mean", "sem", "count"]).reset_index()
    half = stats.t.ppf(0.5 + LEVEL / 2, np.maximum(out["count"] - 1, 1)) * out["sem"]
    out["low"], out["high"] = out["mean"] - half, out["mean"] + half
    return out.rename(columns={"count": "seeds"})


def best_settings(table: pd.DataFrame) -> dict[tuple[str, str], str]:
    """Per (problem, learner) of a `summary` table, the setting of the highest mean test
    reward at the most episodes every setting of that learner was trained for.

    Parameters
    ----------
    table : pandas.DataFrame
        A `summary`.

    Returns
    -------
    dict
        A setting's name by (problem, learner), as `long_jobs` takes it.

    Raises
    ------
    TypeError
        If `table` is not a DataFrame.
    ValueError
        If it lacks a column of `KEYS` or reward.
    """
    check_frame(table, KEYS + ["reward"], "table")
    out = {}
    for (problem, name), group in table.groupby(["problem", "learner"], sort=False):
        common = group.groupby("setting")["episodes"].max().min()
        at = group[group["episodes"] == common]
        out[(problem, name)] = at.loc[at["reward"].idxmax(), "setting"]
    return out


def best_rows(table: pd.DataFrame, at_most: int | None = None) -> pd.DataFrame:
    """Per (problem, learner) of a `summary` table, the row of the highest mean test
    reward among those at the learner's longest training (up to `at_most` episodes).

    Parameters
    ----------
    table : pandas.DataFrame
        A `summary`.
    at_most : int, optional
        The longest training considered, >= 1; None: any.

    Returns
    -------
    pandas.DataFrame
        One row of `table` per (problem, learner).

    Raises
    ------
    TypeError
        If `table` is not a DataFrame.
    ValueError
        If it lacks a column of `KEYS` or reward, or `at_most` is out of its range.
    """
    check_frame(table, KEYS + ["reward"], "table")
    if at_most is not None:
        table = table[table["episodes"] <= check_int("at_most", at_most, 1)]
    longest = table.groupby(["problem", "learner"])["episodes"].transform("max")
    final = table[table["episodes"] == longest]
    return final.loc[final.groupby(["problem", "learner"], sort=False)["reward"].idxmax()
                     ].reset_index(drop=True)


# --- the representational limit on the queue-only problem ---

def _seen_queue_sizes(scenario: Scenario) -> int:
    """How many values of N_q a deciding boat can see on the queue-only problem (the
    boat itself is never in the system): 0 .. this - 1."""
    return scenario.n_boats if scenario.nq_counts == "system" else max(scenario.n_boats - 1, 1)


CLASS_LIMIT = 2**20
"""Most policies `class_tables` enumerates."""


def class_tables(scenario: Scenario, name: str) -> np.ndarray:
    """Every deterministic policy shared by the boats that `name` (IL-U or IL-O) can
    express on the queue-only problem, as P(Join) tables by [event, N_q].

    Parameters
    ----------
    scenario : Scenario
        The scenario (its queue-only problem: `problems`).
    name : str
        "IL-U" or "IL-O".

    Returns
    -------
    numpy.ndarray
        Shape (2^(n_events x sizes), n_events, n_boats + 1), sizes = 1 for IL-U and the
        number of N_q values a deciding boat can see for IL-O (the unseen ones copy the
        largest); entries 0 or 1.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `name` is neither, or the class holds more than `CLASS_LIMIT` policies.
    """
    scenario = problems(scenario)["queue-only"]
    check_choice("name", name, ("IL-U", "IL-O"))
    sizes = _seen_queue_sizes(scenario) if name == "IL-O" else 1
    cells = scenario.n_events * sizes
    if 2**cells > CLASS_LIMIT:
        raise ValueError(f"{name}'s class holds 2^{cells} policies, more than CLASS_LIMIT "
                         f"= 2^{int(math.log2(CLASS_LIMIT))}")
    bits = ((np.arange(2**cells)[:, None] >> np.arange(cells)[::-1]) & 1).astype(float)
    bits = bits.reshape(-1, scenario.n_events, sizes)
    width = scenario.n_boats + 1
    return np.concatenate([bits, np.repeat(bits[:, :, -1:], width - sizes, axis=2)], axis=2)


@dataclass(frozen=True)
class Best:
    """The best policy of a class on the queue-only problem, evaluated exactly.

    Parameters
    ----------
    join : numpy.ndarray
        Its P(Join) by [event, N_q].
    value : float
        Its expected team reward of an episode.
    idle_time : float
        Its expected idle time of an episode.
    policies : int
        Policies of the class evaluated.
    """

    join: np.ndarray
    """Its P(Join) by [event, N_q]."""
    value: float
    idle_time: float
    policies: int
    """Policies of the class evaluated."""


def best_of(scenario: Scenario, tables: np.ndarray) -> Best:
    """The best of the policies `tables` (P(Join) by [event, N_q]) on the queue-only
    problem of `scenario`, by exact expected team reward.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its queue-only problem: `problems`).
    tables : numpy.ndarray
        Policies, shape (k, n_events, n_boats + 1).

    Returns
    -------
    Best

    Raises
    ------
    TypeError, ValueError
        As `balking.exact.optimal.policies_value`.
    """
    values, idle = policies_value(problems(scenario)["queue-only"], tables)
    i = int(np.argmax(values))
    return Best(np.asarray(tables[i]), float(values[i]), float(idle[i]), len(values))


def representational_best(scenario: Scenario, name: str) -> Best:
    """The best deterministic policy shared by the boats that `name` (IL-U or IL-O) can
    express on the queue-only problem (`class_tables`).

    Parameters
    ----------
    scenario : Scenario
        The scenario (its queue-only problem: `problems`).
    name : str
        "IL-U" or "IL-O".

    Returns
    -------
    Best

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        As `class_tables`.
    """
    return best_of(scenario, class_tables(scenario, name))


def threshold_tables(scenario: Scenario, name: str | None = None) -> np.ndarray:
    """Every `ThresholdPolicy` of the queue-only problem as a P(Join) table by [event,
    N_q]; with `name` (IL-U or IL-O), only those that learner's class holds (for IL-U:
    each event type always or never joined, whatever N_q it can see).

    Parameters
    ----------
    scenario : Scenario
        The scenario (its queue-only problem: `problems`).
    name : str, optional
        "IL-U" or "IL-O"; None: every rule.

    Returns
    -------
    numpy.ndarray
        Shape (rules, n_events, n_boats + 1).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `name` is not None, "IL-U" or "IL-O".
    """
    scenario = problems(scenario)["queue-only"]
    levels = range(-1, scenario.n_boats)
    tables = np.array([ThresholdPolicy(rule).join_table(scenario)
                       for rule in itertools.product(levels, repeat=scenario.n_events)])
    if name is None:
        return tables
    check_choice("name", name, ("IL-U", "IL-O"))
    if name == "IL-O":
        return tables
    seen = tables[:, :, :_seen_queue_sizes(scenario)]
    return tables[(seen == seen[:, :, :1]).all(axis=(1, 2))]


def exact_references(scenario: Scenario, fixed: dict[str, Policy]) -> pd.DataFrame:
    """The queue-only problem's exact values: the optimum, the best threshold rule, the
    best policy of IL-U's and IL-O's classes, and each of the `fixed` policies.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its queue-only problem: `problems`).
    fixed : dict of Policy
        Fixed policies by label.

    Returns
    -------
    pandas.DataFrame
        Columns policy, value, idle_time, policies (how many were searched), join (the
        P(Join) table by event, N_q = 0 .. n_boats - 1, as rows of 0 and 1).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `fixed` not a dict of Policy by name.
    ValueError
        If a class holds more than `CLASS_LIMIT` policies.
    """
    q, fixed = problems(scenario)["queue-only"], _policies(fixed)
    optimum = solve(q)
    found = {"best threshold rule": best_of(q, threshold_tables(q)),
             "best IL-U class": representational_best(q, "IL-U"),
             "best IL-O class": representational_best(q, "IL-O")}
    found |= {label: best_of(q, p.join_table(q)[None]) for label, p in fixed.items()}
    rows = [{"policy": "optimum", "value": optimum.value, "idle_time": optimum.idle_time,
             "policies": np.nan, "join": "by content and decisions left"}]
    rows += [{"policy": label, "value": b.value, "idle_time": b.idle_time,
              "policies": b.policies, "join": _rows(b.join[:, :_seen_queue_sizes(q)])}
             for label, b in found.items()]
    return pd.DataFrame(rows)


CLASS_OF = {"IL-U": "best IL-U class", "IL-O": "best IL-O class", "TL": "best IL-O class"}
"""Which row of `exact_references` bounds each learner's class from below: its own for
IL-U and IL-O; for TL, IL-O's (TL's joint state determines N_q, so it can express every
IL-O policy; its own class is too large to enumerate)."""


def gaps(table: pd.DataFrame, exact: pd.DataFrame, keys: Iterable[tuple]) -> pd.DataFrame:
    """On the queue-only problem, each learner's gap to the optimum split in two: the
    representation gap (optimum - the best policy of its class) and the learning gap (the
    best of its class - its test reward).

    For TL the class best is IL-O's (`CLASS_OF`): its representation gap is an upper
    bound and its learning gap a lower bound (`exact` False).

    Parameters
    ----------
    table : pandas.DataFrame
        A `summary`.
    exact : pandas.DataFrame
        The `exact_references` of the same problem.
    keys : iterable of tuple
        (learner, setting, episodes) rows of `table`'s queue-only problem.

    Returns
    -------
    pandas.DataFrame
        One row per key: learner, setting, episodes, reward, reward_sem, optimum,
        class_best, representation_gap, learning_gap, exact.

    Raises
    ------
    TypeError
        If `table` or `exact` is not a DataFrame.
    ValueError
        If either lacks a column, or a key is not a row of `table`.
    """
    check_frame(table, KEYS + ["reward", "reward_sem"], "table")
    check_frame(exact, ["policy", "value"], "exact")
    values = exact.set_index("policy")["value"]
    queue = table[table["problem"] == "queue-only"].set_index(KEYS[1:])
    rows = []
    for key in keys:
        require(key in queue.index, "keys", "(learner, setting, episodes) rows of table's "
                 "queue-only problem", key)
        row = queue.loc[key]
        best = values[CLASS_OF[key[0]]]
        rows.append(dict(zip(KEYS[1:], key)) | {
            "reward": row["reward"], "reward_sem": row["reward_sem"],
            "optimum": values["optimum"], "class_best": best,
            "representation_gap": values["optimum"] - best,
            "learning_gap": best - row["reward"], "exact": key[0] != "TL"})
    return pd.DataFrame(rows)


def _policies(fixed) -> dict[str, Policy]:
    """`fixed`, or TypeError unless it is a dict of fixed policies by name."""
    if not (isinstance(fixed, Mapping) and all(isinstance(k, str) and isinstance(p, Policy)
                                               for k, p in fixed.items())):
        raise TypeError(f"fixed must be a dict of Policy by name, got {fixed!r}")
    return dict(fixed)


def _rows(join: np.ndarray) -> str:
    return " / ".join("".join(str(int(p)) for p in row) for row in join)


# --- the full problem's best known fixed policy ---

def best_known(scenario: Scenario, seeds: int | Iterable[int] = 20, episodes: int = 50,
               validation_seeds: Iterable[int] = range(1000, 1030),
               validation_episodes: int = 100, fixed: dict[str, Policy] | None = None,
               executor=None) -> pd.DataFrame:
    """The best fixed policy found for `scenario`: the best `ThresholdPolicy`
    (`exhaustive`), improved by `coordinate_ascent` over thresholds by event and tasks
    left, both on `seeds` x `episodes`; then each (and the `fixed` policies) evaluated on
    `validation_seeds` x `validation_episodes` (`validate`), each a job
    (`balking.studies.jobs.run`, through `executor`).

    Parameters
    ----------
    scenario : Scenario
        The full problem.
    seeds : int or iterable of int, default 20
        The searches' seeds.
    episodes : int, default 50
        Test episodes per search seed.
    validation_seeds : iterable of int, default range(1000, 1030)
        At least two seeds, for the validation.
    validation_episodes : int, default 100
        Test episodes per validation seed.
    fixed : dict of Policy, optional
        Further policies, by label, validated beside.
    executor : optional
        What runs the validations (see `balking.studies.jobs.run`).

    Returns
    -------
    pandas.DataFrame
        One row per policy: policy, rule, reward, reward_low, reward_high, reward_sem,
        idle_time, idle_sem, rules (how many were searched).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario` or `fixed` not a dict of Policy by name.
    ValueError
        If another argument is out of its range.
    """
    check_scenario(scenario)
    validation_seeds, fixed = seed_list(validation_seeds), _policies(fixed or {})
    require(len(validation_seeds) >= 2, "validation_seeds", "at least two seeds",
             validation_seeds)
    threshold = exhaustive(scenario, "team_reward", seeds, episodes)
    ascent = coordinate_ascent(scenario, threshold.policy, "team_reward", seeds, episodes)
    found = {"best threshold rule": (threshold.policy, len(threshold.evaluated)),
             "best task-threshold rule": (ascent.policy, len(ascent.evaluated))}
    found |= {label: (p, np.nan) for label, p in fixed.items()}
    rows = run("best-known", _validated, [
        dict(scenario=scenario, label=label, policy=policy, searched=searched,
             seeds=validation_seeds, episodes=validation_episodes)
        for label, (policy, searched) in found.items()], executor)
    return pd.DataFrame(rows)


def _validated(scenario, label, policy, searched, seeds, episodes) -> dict:
    """A job of `best_known`: one policy's row, evaluated on the validation seeds."""
    reward, low, high = validate(scenario, policy, "team_reward", seeds, episodes)
    idle = score(scenario, policy, "idle_time", seeds, episodes)
    half = stats.t.ppf(0.975, len(seeds) - 1)
    return {"policy": label, "rule": str(getattr(policy, "thresholds", policy.name)),
            "reward": reward, "reward_low": low, "reward_high": high,
            "reward_sem": (high - low) / 2 / half, "idle_time": idle.mean(),
            "idle_sem": standard_error(idle), "rules": searched}


# --- comparisons ---

def difference(tests: pd.DataFrame, a: tuple, b: tuple, metric: str = "team_reward"
               ) -> tuple[float, float, float]:
    """Mean over seeds of `metric` of a minus b, each a (problem, learner, setting,
    episodes) of `tests`, paired by seed (on a seed, every policy is tested on the same
    episodes), with a 95 % t interval.

    Parameters
    ----------
    tests : pandas.DataFrame
        A tests table of `run_jobs` (or `merge`).
    a, b : tuple
        (problem, learner, setting, episodes), each.
    metric : str, default "team_reward"
        The column compared.

    Returns
    -------
    tuple of float
        (difference, low, high).

    Raises
    ------
    TypeError
        If `tests` is not a DataFrame.
    ValueError
        If it lacks a column, a key is not a tuple of `KEYS`, or a and b share fewer than
        two seeds.
    """
    check_frame(tests, KEYS + ["seed", metric], "tests")

    def pick(key):
        require(isinstance(key, tuple) and len(key) == len(KEYS), "key",
                 f"a tuple ({', '.join(KEYS)})", key)
        rows = tests[np.logical_and.reduce([tests[k] == v for k, v in zip(KEYS, key)])]
        return rows.set_index("seed")[metric]
    x, y = pick(a), pick(b)
    d = (x - y).dropna().to_numpy(float)
    require(len(d) >= 2, "tests", f"at least two seeds shared by {a} and {b}", len(d))
    half = t_half_width(d, LEVEL)
    return float(d.mean()), float(d.mean() - half), float(d.mean() + half)


def holds(differences: Iterable[tuple[float, float, float]]) -> str:
    """Whether an ordering a > b > ... holds, from the intervals of its successive
    differences a - b, b - c, ...: "holds" (every interval above 0), "does not hold" (one
    below 0) or "is not resolved".

    Parameters
    ----------
    differences : iterable of tuple
        (difference, low, high) of each, as `difference` gives them.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If `differences` is empty.

    Examples
    --------
    >>> holds([(1.0, 0.2, 1.8), (0.5, 0.1, 0.9)]), holds([(1.0, -0.2, 2.0)])
    ('holds', 'is not resolved')
    """
    differences = list(differences)
    require(len(differences) >= 1, "differences", "a non-empty sequence of (difference, "
             "low, high)", differences)
    if all(low > 0 for _, low, _ in differences):
        return "holds"
    if any(high < 0 for _, _, high in differences):
        return "does not hold"
    return "is not resolved"


def similar(diff: tuple[float, float, float], reference: float) -> bool:
    """C5's rule for "a similar team reward": the interval of the difference covers 0,
    or the difference is within 5 % of |reference|.

    Parameters
    ----------
    diff : tuple of float
        (difference, low, high), as `difference` gives it.
    reference : float
        The value the 5 % is of.

    Returns
    -------
    bool

    Examples
    --------
    >>> similar((0.3, -0.1, 0.7), 10.0), similar((1.0, 0.5, 1.5), 10.0)
    (True, False)
    """
    point, low, high = diff
    return bool(low <= 0 <= high or abs(point) <= 0.05 * abs(reference))


__getattr__ = deprecated(__name__, {"merged": ("balking.studies.learning.merge",
                                                lambda: merge)})

__all__ = ["RULE_FIELDS", "SETTINGS", "PROBLEMS", "CHUNK", "CLASS_LIMIT", "Best",
           "PAPER_EPISODES", "Job", "KEYS", "CLASS_OF", "problems", "setting_name",
           "increasing", "rule", "learner", "bin_edges",
           "train_to", "grid_jobs", "long_jobs", "run_jobs", "merge", "fraction", "gaps",
           "summary", "curve", "best_settings", "best_rows", "class_tables", "best_of",
           "representational_best", "threshold_tables", "exact_references", "best_known",
           "difference", "holds", "similar", "FIRST_BIN"]
