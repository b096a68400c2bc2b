"""The learning study run whole: its kept tables and the tables derived from them.

`learning_study` computes, or reads back, the study's three kept tables (`cache.stored`):
the references ("learning-study-references": the queue-only problem's exact values and
the full problem's best known fixed policy), the grid of learning settings
("learning-study-grid") and the longer runs of the paper's and the best settings
("learning-study-long"). Each is kept under a digest of the very arguments its
computation receives (`references`, `stored_jobs`): an argument cannot reach a
computation without reaching its digest, so a table computed under other arguments is
never read as current. It returns a `LearningStudy` with the tables the notebook shows
(`balking.studies.learning.summary`, `gaps`, `curve`, ...).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, fields

import pandas as pd

from ..agents import registry
from ..agents.policies import Policy
from ..model.checks import check_int, require
from ..model.deprecation import deprecated
from ..model.scenario import Scenario, check_scenario
from ..simulation.arguments import seed_list
from ..store import cache
from . import learning as study

VALIDATION_FIRST = 1000
"""The first of the validation seeds of the full problem's best known policy: seeds from
1000 on are none of the training seeds (0 .. seeds - 1) nor the search's."""

__getattr__ = deprecated(__name__, {
    "FIXED": ('balking.agents.registry.fixed_policies("learning study")',
              lambda: registry.fixed_policies(registry.LEARNING_STUDY)),
    "LEARNERS": ('balking.agents.registry.names("learning study", learns=True)',
                 lambda: registry.names(registry.LEARNING_STUDY, learns=True))})


def references(scenario: Scenario, search_seeds: int | Iterable[int] = 20,
               search_episodes: int = 50, validation_seeds: Iterable[int] = range(1000, 1030),
               validation_episodes: int = 100, fixed: Mapping[str, Policy] | None = None
               ) -> dict[str, pd.DataFrame]:
    """The study's references, kept as "learning-study-references".

    Parameters
    ----------
    scenario : Scenario
        The full problem; its queue-only problem is `balking.exact.optimal.queue_only`.
    search_seeds, search_episodes, validation_seeds, validation_episodes
        As in `balking.studies.learning.best_known`.
    fixed : dict of str to Policy, optional
        Policies evaluated beside (default the registry's fixed policies of the study
        "learning study": Naor, FIFO).

    Returns
    -------
    dict of str to pandas.DataFrame
        "exact": `exact_references(scenario, fixed)`; "search": `best_known(...)`.

    Raises
    ------
    TypeError, ValueError
        If an argument is not one `exact_references` or `best_known` accepts.
    """
    check_scenario(scenario)
    fixed = dict(registry.fixed_policies(registry.LEARNING_STUDY) if fixed is None
                 else fixed)
    search_seeds, validation_seeds = seed_list(search_seeds), seed_list(validation_seeds)
    inputs = {"scenario": asdict(scenario), "search_seeds": search_seeds,
              "search_episodes": search_episodes, "validation_seeds": validation_seeds,
              "validation_episodes": validation_episodes,
              "fixed": {name: repr(p) for name, p in fixed.items()}}
    return cache.stored("learning-study-references", inputs, lambda: {
        "exact": study.exact_references(scenario, fixed),
        "search": study.best_known(scenario, search_seeds, search_episodes, validation_seeds,
                                   validation_episodes, fixed)})


def stored_jobs(name: str, scenario: Scenario, jobs: Iterable[study.Job],
                settings: Mapping[str, dict], seeds: int | Iterable[int] = 20,
                test_episodes: int = 30, per_decade: int = 10) -> dict[str, pd.DataFrame]:
    """`balking.studies.learning.run_jobs` of these arguments, kept as `name` under a
    digest of every one of them.

    Parameters
    ----------
    name : str
        The name the tables are kept under.
    scenario, jobs, settings, seeds, test_episodes, per_decade
        As in `run_jobs`.

    Returns
    -------
    dict of str to pandas.DataFrame
        The tables "curves" and "tests" of `run_jobs`.

    Raises
    ------
    TypeError, ValueError
        If an argument is not one `run_jobs` accepts.
    """
    check_scenario(scenario)
    jobs, seeds = list(jobs), seed_list(seeds)
    require(all(isinstance(j, study.Job) for j in jobs), "jobs", "a sequence of Job", jobs)
    settings = {label: dict(rule) for label, rule in settings.items()}
    inputs = {"scenario": asdict(scenario), "jobs": [asdict(j) for j in jobs],
              "settings": settings, "seeds": seeds, "test_episodes": test_episodes,
              "per_decade": per_decade}
    return cache.stored(name, inputs, lambda: study.run_jobs(
        scenario, jobs, settings, seeds, test_episodes, per_decade))


@dataclass
class LearningStudy:
    """The tables of `learning_study`.

    Parameters
    ----------
    learners : list of str
        The learners, in the tables' order.
    settings : list of str
        The names of the grid's settings (of `balking.studies.learning.SETTINGS`).
    checkpoints, long_checkpoints : list of int
        The training lengths of the grid and of the long runs.
    tl_full_max : int
        Most training episodes of TL on the full problem.
    exact : pandas.DataFrame
        `exact_references` of the queue-only problem.
    search : pandas.DataFrame
        `best_known` of the full problem.
    reference : dict of str to tuple of float
        (value, idle time) of each problem's reference.
    naor_value : dict of str to float
        Naor's rule's value on each problem.
    grid, long : dict of str to pandas.DataFrame
        The kept tables ("curves", "tests") of the grid and of the long runs.
    best : dict of tuple to str
        The best setting of each (problem, learner) at the grid's last checkpoint.
    long_jobs : list of Job
        The jobs of the long runs.
    tests : pandas.DataFrame
        The grid's and the long runs' tests per seed, merged.
    table : pandas.DataFrame
        `summary` of `tests` with each setting's rule.
    well : pandas.DataFrame
        `best_rows(table)` indexed by (problem, learner).
    split : pandas.DataFrame
        `gaps` of the queue-only problem's `chosen` rows.
    full_split : pandas.DataFrame
        The full problem's `chosen` rows of `table`.
    curves : pandas.DataFrame
        `curve` of the long runs.
    """

    learners: list[str]
    settings: list[str]
    """The names of the grid's settings (of `balking.studies.learning.SETTINGS`)."""
    checkpoints: list[int]
    long_checkpoints: list[int]
    tl_full_max: int
    exact: pd.DataFrame
    """`exact_references` of the queue-only problem."""
    search: pd.DataFrame
    """`best_known` of the full problem."""
    reference: dict[str, tuple[float, float]]
    """(value, idle time) of each problem's reference: the exact optimum of the
    queue-only problem, the best task-threshold rule found for the full one."""
    naor_value: dict[str, float]
    """Naor's rule's value on each problem (exact, or on the validation seeds)."""
    grid: dict[str, pd.DataFrame]
    long: dict[str, pd.DataFrame]
    best: dict[tuple[str, str], str]
    """The best setting of each (problem, learner) at the grid's last checkpoint."""
    long_jobs: list[study.Job]
    tests: pd.DataFrame
    """The grid's and the long runs' tests per seed, merged (`balking.studies.learning.merge`)."""
    table: pd.DataFrame
    """`summary` of `tests` with each setting's rule."""
    well: pd.DataFrame
    """`best_rows(table)` indexed by (problem, learner): each learner trained well."""
    split: pd.DataFrame
    """`gaps` of the queue-only problem's `chosen` rows."""
    full_split: pd.DataFrame
    """The full problem's `chosen` rows of `table` (learner, setting, episodes, reward,
    reward_sem, optimum, gap)."""
    curves: pd.DataFrame
    """`curve` of the long runs."""

    @property
    def best_known(self) -> pd.Series:
        """The full problem's best known fixed policy: its row of `search`."""
        return self.search.set_index("policy").loc["best task-threshold rule"]

    @property
    def long_table(self) -> pd.DataFrame:
        """The rows of `table` of the (problem, learner, setting) trained longer."""
        keys = pd.DataFrame([asdict(j) for j in self.long_jobs])[["problem", "learner",
                                                                 "setting"]]
        return self.table.merge(keys)

    def chosen(self, problem: str) -> list[tuple[str, str, int]]:
        """The rows of a problem the study's tables single out.

        Parameters
        ----------
        problem : {"queue-only", "full"}
            The problem (a key of `balking.studies.learning.PROBLEMS`).

        Returns
        -------
        list of tuple
            (learner, setting, episodes) of the paper's setting at the paper's length for
            each learner, then of each learner's best row (`well`).

        Raises
        ------
        KeyError
            If `well` has no row of `problem` for a learner.
        """
        keys = [(name, "paper", study.PAPER_EPISODES) for name in self.learners]
        return keys + [(name, self.well.loc[(problem, name), "setting"],
                        self.well.loc[(problem, name), "episodes"]) for name in self.learners]

    def key(self, problem: str, learner: str) -> tuple:
        """The key of `learner` trained well on `problem`.

        Parameters
        ----------
        problem : {"queue-only", "full"}
            The problem.
        learner : str
            One of `learners`.

        Returns
        -------
        tuple
            (problem, learner, setting, episodes) of its row of `well`.

        Raises
        ------
        KeyError
            If `well` has no row (problem, learner).
        """
        row = self.well.loc[(problem, learner)]
        return (problem, learner, row["setting"], row["episodes"])


@dataclass(frozen=True)
class StudyPlan:
    """How long the learning study trains, on how many seeds, and how it finds its
    references (checked by `learning_study`).

    Parameters
    ----------
    checkpoints, long_checkpoints : iterable of int
        Increasing training lengths of the grid and of the long runs; `checkpoints` must
        hold `PAPER_EPISODES`, every long checkpoint exceed the grid's last.
    tl_full_max : int, default 100000
        Most training episodes of TL on the full problem (at least the grid's last).
    seeds, test_episodes, per_decade : int, default 20, 100, 10
        As in `balking.studies.learning.run_jobs`.
    search_seeds, search_episodes, validation_episodes : int, default 20, 50, 100
        As in `balking.studies.learning.best_known`.
    validation_seeds : int, default 30
        How many validation seeds, from `VALIDATION_FIRST` on.
    learners : iterable of str, optional
        The learners (default the registry's learners of the study "learning study": TL,
        IL-U, IL-O).
    """

    checkpoints: Iterable[int] = (1000, 4000, 10000, 40000)
    """The grid's training lengths."""
    long_checkpoints: Iterable[int] = (100000, 400000)
    """The long runs' training lengths beyond the grid's."""
    tl_full_max: int = 100000
    """Most training episodes of TL on the full problem."""
    seeds: int | Iterable[int] = 20
    """The training seeds."""
    test_episodes: int = 100
    """Test episodes per seed at each checkpoint."""
    per_decade: int = 10
    """Bins of the learning curve per decade of episodes."""
    search_seeds: int = 20
    """Seeds of the search for the full problem's best known fixed policy."""
    search_episodes: int = 50
    """Test episodes per search seed."""
    validation_seeds: int = 30
    """How many validation seeds of the best known policy."""
    validation_episodes: int = 100
    """Test episodes per validation seed."""
    learners: Iterable[str] | None = None
    """The learners; None: the registry's of the study."""


def learning_study(scenario: Scenario, settings: Iterable[str],
                   plan: StudyPlan = StudyPlan()) -> LearningStudy:
    """The learning study: every learner under every setting of the grid to
    `plan.checkpoints`, then the paper's and the best setting of each (problem, learner)
    to `plan.long_checkpoints` (TL on the full problem only to `plan.tl_full_max`),
    against the references.

    Parameters
    ----------
    scenario : Scenario
        The full problem.
    settings : iterable of str
        Names of `balking.studies.learning.SETTINGS`; must hold "paper".
    plan : StudyPlan, default StudyPlan()
        The lengths, seeds and references' budget (its fields' names are those of the
        error messages).

    Returns
    -------
    LearningStudy

    Raises
    ------
    ValueError
        If a setting is unknown or "paper" missing, the checkpoints break their rules, or
        an argument is out of range.
    """
    require(isinstance(plan, StudyPlan), "plan", "a StudyPlan", plan)
    (checkpoints, long_checkpoints, tl_full_max, seeds, test_episodes, per_decade,
     search_seeds, search_episodes, validation_seeds, validation_episodes,
     learners) = (getattr(plan, f.name) for f in fields(plan))
    check_scenario(scenario)
    names = list(settings)
    for i, s in enumerate(names):
        study.setting_name(f"settings[{i}]", s)
    require("paper" in names, "settings", "a list holding 'paper'", names)
    checkpoints, long_checkpoints = list(checkpoints), list(long_checkpoints)
    study.increasing("checkpoints", checkpoints)
    study.increasing("long_checkpoints", long_checkpoints)
    require(study.PAPER_EPISODES in checkpoints, "checkpoints",
            f"a list holding {study.PAPER_EPISODES}", checkpoints)
    require(min(long_checkpoints) > max(checkpoints), "long_checkpoints",
            f"checkpoints above {max(checkpoints)}", long_checkpoints)
    tl_full_max = check_int("tl_full_max", tl_full_max, max(checkpoints))
    validation_seeds = check_int("validation_seeds", validation_seeds, 2)
    learners = list(registry.names(registry.LEARNING_STUDY, learns=True)
                    if learners is None else learners)
    grid_settings = {name: study.SETTINGS[name] for name in names}

    refs = references(scenario, search_seeds, search_episodes,
                      range(VALIDATION_FIRST, VALIDATION_FIRST + validation_seeds),
                      validation_episodes)
    exact, search = refs["exact"], refs["search"]
    exact_rows, searched = exact.set_index("policy"), search.set_index("policy")
    best_known = searched.loc["best task-threshold rule"]
    reference = {"queue-only": tuple(exact_rows.loc["optimum", ["value", "idle_time"]]),
                 "full": (best_known["reward"], best_known["idle_time"])}
    naor_value = {"queue-only": exact_rows.loc["Naor", "value"],
                  "full": searched.loc["Naor", "reward"]}

    grid_jobs = study.grid_jobs(learners, names, checkpoints)
    grid = stored_jobs("learning-study-grid", scenario, grid_jobs, grid_settings, seeds,
                       test_episodes, per_decade)
    best = study.best_settings(study.summary(grid["tests"], reference))
    long_jobs = study.long_jobs(best, checkpoints + long_checkpoints,
                                {("full", "TL"): tl_full_max})
    long = stored_jobs("learning-study-long", scenario, long_jobs, grid_settings, seeds,
                       test_episodes, per_decade)
    tests = study.merge(grid["tests"], long["tests"])
    table = study.summary(tests, reference, grid_settings)
    out = LearningStudy(learners, names, checkpoints, long_checkpoints, tl_full_max, exact,
                        search, reference, naor_value, grid, long, best, long_jobs, tests,
                        table, study.best_rows(table).set_index(["problem", "learner"]),
                        pd.DataFrame(), pd.DataFrame(), study.curve(long["curves"], reference))
    out.split = study.gaps(table, exact, out.chosen("queue-only"))
    out.full_split = (table[table.problem == "full"].set_index(["learner", "setting", "episodes"])
                      .loc[out.chosen("full")].reset_index()
                      [["learner", "setting", "episodes", "reward", "reward_sem", "optimum",
                        "gap"]])
    return out


__all__ = ["VALIDATION_FIRST", "StudyPlan", "references", "stored_jobs",
           "LearningStudy", "learning_study"]
