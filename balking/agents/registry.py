"""The models of the studies, one entry each: the home of their names, how each is built
for a scenario, whether it learns, its label and its colour, and which studies run it.

A `Model` is registered under its name, the value of the `model` column of the studies'
tables. The studies (`balking.studies.experiments.test_phase`,
`balking.studies.sensitivity.optimal_gap`, `balking.studies.learning_tables`,
`balking.studies.compare.comparison`) run the models registered for them (`STUDIES`), in
the order `models(study)` gives, and the figures colour each model as its entry says
(`balking.report.figures.PALETTE`). A new fixed policy is then its class (in
`balking.agents.policies` or a module of its own) and one `register` call:

>>> from balking.agents import registry
>>> from balking.agents.policies import RandomPolicy
>>> coin = registry.Model("coin", RandomPolicy, learns=False, label="joins with p = 0.5",
...                       colour="#F0E442", studies=("comparison",))
>>> registry.register(coin)
>>> registry.names("comparison")
('FIFO', 'Naor', 'IL-O', 'TL', 'coin')
>>> registry.unregister("coin")
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, replace

import pandas as pd

from ..model.checks import check_choice, require
from ..model.scenario import DISCIPLINES, Scenario, check_scenario
from .learners import IndependentLearners, QLearner, TeamLearner
from .policies import AlwaysBalk, AlwaysJoin, NaorPolicy, Policy

TEST_PHASE, OPTIMAL_GAP, LEARNING_STUDY, COMPARISON = (
    "test phase", "optimal gap", "learning study", "comparison")
STUDIES = (TEST_PHASE, OPTIMAL_GAP, LEARNING_STUDY, COMPARISON)
"""The studies that read the registry: the test phase (`test_phase`), the exact values
of the fixed policies on the queue-only problem (`optimal_gap`), the learning study's
learners and references (`learning_tables`) and the references of `comparison`."""


@dataclass(frozen=True)
class Model:
    """One model of the studies.

    Parameters
    ----------
    name : str
        Its name: the `model` column's value in the studies' tables, the key of its colour.
    factory : callable
        Called with no argument, returns a fresh decider: a `Policy`, or an untrained
        `QLearner` when `learns`.
    learns : bool
        Whether it is a learner (trained before it is tested) rather than a fixed policy.
    label : str
        A few words on what it is, for the registry's listing (`table`).
    colour : str
        Its colour in the figures, "#RRGGBB".
    discipline : str or None, default None
        The operator's discipline it runs under (one of `DISCIPLINES`), None: the
        scenario's.
    studies : tuple of str, default ()
        The studies that run it, of `STUDIES`.
    paper : bool, default False
        Whether the paper tests it (the test phase without extras runs only those).

    Raises
    ------
    ValueError
        If a field is out of its range.
    """

    name: str
    factory: Callable[[], Policy | QLearner]
    learns: bool
    label: str
    colour: str
    discipline: str | None = None
    studies: tuple[str, ...] = ()
    paper: bool = False

    def __post_init__(self):
        require(isinstance(self.name, str) and self.name.strip() != "", "name",
                "a non-empty string", self.name)
        require(callable(self.factory), "factory", "a callable of no argument", self.factory)
        for flag in ("learns", "paper"):
            require(isinstance(getattr(self, flag), bool), flag, "True or False",
                    getattr(self, flag))
        require(isinstance(self.label, str), "label", "a string", self.label)
        require(isinstance(self.colour, str) and re.fullmatch("#[0-9A-Fa-f]{6}", self.colour)
                is not None, "colour", "a colour '#RRGGBB'", self.colour)
        if self.discipline is not None:
            check_choice("discipline", self.discipline, DISCIPLINES)
        studies = tuple(self.studies)
        for i, study in enumerate(studies):
            check_choice(f"studies[{i}]", study, STUDIES)
        require(len(set(studies)) == len(studies), "studies", "distinct studies", studies)
        object.__setattr__(self, "studies", studies)

    def build(self, scenario: Scenario) -> tuple[Scenario, Policy | QLearner]:
        """The scenario this model runs under and a fresh decider for it.

        Parameters
        ----------
        scenario : Scenario
            The scenario of the study.

        Returns
        -------
        tuple
            `scenario` with this model's discipline (unchanged when `discipline` is
            None), and `factory()`.

        Raises
        ------
        TypeError
            If `scenario` is not a `Scenario`.
        """
        check_scenario(scenario)
        if self.discipline is not None:
            scenario = replace(scenario, discipline=self.discipline)
        return scenario, self.factory()


_MODELS: dict[str, Model] = {}
_ORDER: dict[str, list[str]] = {study: [] for study in STUDIES}


def register(model: Model) -> None:
    """Add `model` to the registry, last of every study it names.

    Parameters
    ----------
    model : Model
        The entry; its name must not be registered already.

    Raises
    ------
    ValueError
        If `model` is not a `Model` or its name is taken.
    """
    require(isinstance(model, Model), "model", "a Model", model)
    require(model.name not in _MODELS, "model", f"a name not registered ({names()})",
            model.name)
    _MODELS[model.name] = model
    for study in model.studies:
        _ORDER[study].append(model.name)


def unregister(name: str) -> None:
    """Remove the model `name` from the registry and from every study.

    Parameters
    ----------
    name : str
        A registered model's name.

    Raises
    ------
    ValueError
        If `name` is not registered.
    """
    check_choice("name", name, names())
    del _MODELS[name]
    for order in _ORDER.values():
        if name in order:
            order.remove(name)


def model(name: str) -> Model:
    """The registered model `name`.

    Parameters
    ----------
    name : str
        A registered model's name.

    Returns
    -------
    Model

    Raises
    ------
    ValueError
        If `name` is not registered.
    """
    check_choice("name", name, names())
    return _MODELS[name]


def names(study: str | None = None, *, learns: bool | None = None,
          paper: bool | None = None) -> tuple[str, ...]:
    """The names of the registered models, in a study's order.

    Parameters
    ----------
    study : str or None, default None
        One of `STUDIES`: the models it runs, in its order; None: every model, in the
        order they were registered (the figures' colour cycle).
    learns : bool or None, default None
        Only the learners (True), only the fixed policies (False), or both (None).
    paper : bool or None, default None
        Only the models the paper tests (True), only the others (False), or both.

    Returns
    -------
    tuple of str

    Raises
    ------
    ValueError
        If `study` is not one of `STUDIES`.

    Examples
    --------
    >>> names("learning study", learns=False), names(learns=True)
    (('Naor', 'FIFO'), ('TL', 'IL-U', 'IL-O'))
    """
    order = list(_MODELS) if study is None else _ORDER[check_choice("study", study, STUDIES)]
    return tuple(n for n in order
                 if learns in (None, _MODELS[n].learns) and paper in (None, _MODELS[n].paper))


def colours() -> dict[str, str]:
    """Each registered model's colour, by name, in the order they were registered.

    Returns
    -------
    dict of str to str
    """
    return {name: m.colour for name, m in _MODELS.items()}


def fixed_policies(study: str) -> dict[str, Policy]:
    """A fresh policy of each fixed policy `study` runs, by name, in its order.

    Parameters
    ----------
    study : str
        One of `STUDIES`.

    Returns
    -------
    dict of str to Policy

    Raises
    ------
    ValueError
        If `study` is not one of `STUDIES`.
    """
    return {name: _MODELS[name].factory() for name in names(study, learns=False)}


def table() -> pd.DataFrame:
    """The registry as a table, one row per model: what `Model` holds but its factory.

    Returns
    -------
    pandas.DataFrame
        Columns name, learns, paper, label, colour, discipline and studies (joined by
        ", "), in the order the models were registered.
    """
    return pd.DataFrame([(m.name, m.learns, m.paper, m.label, m.colour, m.discipline,
                          ", ".join(m.studies)) for m in _MODELS.values()],
                        columns=["name", "learns", "paper", "label", "colour", "discipline",
                                 "studies"])


def _builtins() -> None:
    """The paper's models and the package's own baselines, with the orders of the studies."""
    colours = {"TL": "#0072B2", "IL-U": "#E69F00", "IL-O": "#009E73", "FIFO": "#D55E00",
               "SJF": "#CC79A7", "Naor": "#56B4E9", "always-balk": "#999999"}
    entries = [
        ("TL", TeamLearner, True, True, None, "team learner: one Q-table of the joint state"),
        ("IL-U", lambda: IndependentLearners(observe_queue=False), True, True, None,
         "independent learners, queue unobserved"),
        ("IL-O", lambda: IndependentLearners(observe_queue=True), True, True, None,
         "independent learners, queue observed"),
        ("FIFO", AlwaysJoin, False, True, "fifo", "always join, first come first served"),
        ("SJF", AlwaysJoin, False, True, "sjf", "always join, shortest job first"),
        ("Naor", NaorPolicy, False, False, None, "Naor's individual threshold per event"),
        ("always-balk", AlwaysBalk, False, False, None, "never join"),
    ]
    orders = {TEST_PHASE: ("TL", "IL-U", "IL-O", "FIFO", "SJF", "Naor", "always-balk"),
              OPTIMAL_GAP: ("FIFO", "Naor", "always-balk"),
              LEARNING_STUDY: ("TL", "IL-U", "IL-O", "Naor", "FIFO"),
              COMPARISON: ("FIFO", "Naor", "IL-O", "TL")}
    for name, factory, learns, paper, discipline, label in entries:
        studies = tuple(s for s in STUDIES if name in orders[s])
        _MODELS[name] = Model(name, factory, learns, label, colours[name], discipline,
                              studies, paper)
    for study, order in orders.items():
        _ORDER[study].extend(order)


_builtins()

__all__ = ["STUDIES", "TEST_PHASE", "OPTIMAL_GAP", "LEARNING_STUDY", "COMPARISON", "Model",
           "register", "unregister", "model", "names", "colours", "fixed_policies", "table"]
