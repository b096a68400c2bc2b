"""balking.agents.registry: one entry per model, read by the studies and the figures.

A fixed policy registered in one place (`register`) is run by the comparison table and
coloured by the figures; the built-in models keep the names, orders and colours the
studies' tables were computed with; the names the registry replaced warn and give the
same values."""

import importlib
import math

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from balking import AlwaysBalk, AlwaysJoin, NaorPolicy, RandomPolicy, Scenario  # noqa: E402
from balking.agents import registry  # noqa: E402
from balking.agents.learners import IndependentLearners, TeamLearner  # noqa: E402
from balking.report import figures  # noqa: E402
from balking.studies.compare import comparison, references  # noqa: E402

QUEUE_ONLY = Scenario(task_time=math.inf)
COIN = registry.Model("coin", lambda: RandomPolicy(0.25), learns=False,
                      label="joins with probability 0.25", colour="#F0E442",
                      studies=(registry.COMPARISON,))


@pytest.fixture
def coin():
    """The fixed policy "coin" registered for the comparison, unregistered after."""
    registry.register(COIN)
    try:
        yield COIN
    finally:
        registry.unregister("coin")


def test_a_fixed_policy_registered_once_is_in_the_comparison_and_the_palette(coin):
    table = comparison(QUEUE_ONLY, {"balk always": lambda observation: 1}, episodes=3,
                       seeds=[5, 6], train_episodes=20)
    assert "coin" in set(table.policy) and "coin" in set(table.reference)
    assert references()[:5] == ("FIFO", "Naor", "IL-O", "TL", "coin")
    assert figures.PALETTE["coin"] == figures.palette()["coin"] == "#F0E442"
    fig, ax = plt.subplots()
    data = pd.DataFrame({"model": ["coin", "FIFO"] * 3, "seed": np.repeat([0, 1, 2], 2),
                         "idle_time": np.arange(6.0)})
    figures.bars(ax, data, "idle_time", ["coin", "FIFO"])
    drawn = [matplotlib.colors.to_hex(p.get_facecolor()) for c in ax.containers for p in c]
    plt.close(fig)
    assert drawn == ["#f0e442", figures.PALETTE["FIFO"].lower()]


def test_the_coin_is_gone_once_unregistered(coin):
    registry.unregister("coin")
    assert "coin" not in registry.names() and "coin" not in figures.PALETTE
    assert "coin" not in references()
    registry.register(COIN)  # for the fixture's own unregister


def test_the_built_in_models_keep_the_studies_orders_and_colours():
    assert registry.names() == ("TL", "IL-U", "IL-O", "FIFO", "SJF", "Naor", "always-balk")
    assert registry.names(registry.TEST_PHASE, learns=False, paper=True) == ("FIFO", "SJF")
    assert registry.names(registry.OPTIMAL_GAP) == ("FIFO", "Naor", "always-balk")
    assert registry.names(registry.LEARNING_STUDY, learns=False) == ("Naor", "FIFO")
    assert registry.names(registry.LEARNING_STUDY, learns=True) == ("TL", "IL-U", "IL-O")
    assert references() == ("FIFO", "Naor", "IL-O", "TL", "best threshold rule",
                            "exact optimum")
    assert figures.palette() == {
        "TL": "#0072B2", "IL-U": "#E69F00", "IL-O": "#009E73", "FIFO": "#D55E00",
        "SJF": "#CC79A7", "Naor": "#56B4E9", "always-balk": "#999999", "optimal": "#000000"}


def test_each_entry_builds_its_decider_under_its_discipline():
    s = Scenario(discipline="sjf")
    built = {name: registry.model(name).build(s) for name in registry.names()}
    assert {n: b[0].discipline for n, b in built.items()} == {
        "TL": "sjf", "IL-U": "sjf", "IL-O": "sjf", "FIFO": "fifo", "SJF": "sjf",
        "Naor": "sjf", "always-balk": "sjf"}
    assert built["TL"][1] == TeamLearner()
    assert built["IL-U"][1] == IndependentLearners(observe_queue=False)
    assert built["IL-O"][1] == IndependentLearners(observe_queue=True)
    assert built["FIFO"][1] == built["SJF"][1] == AlwaysJoin()
    assert (built["Naor"][1], built["always-balk"][1]) == (NaorPolicy(), AlwaysBalk())
    assert [n for n in registry.names() if registry.model(n).learns] == ["TL", "IL-U", "IL-O"]
    assert built["TL"][1] is not registry.model("TL").build(s)[1]  # a fresh learner each time


def test_the_table_lists_every_model():
    table = registry.table()
    assert table.name.tolist() == list(registry.names())
    assert table.set_index("name").loc["SJF", ["learns", "paper", "discipline"]].tolist() == [
        False, True, "sjf"]


@pytest.mark.parametrize("field, value, message", [
    ("name", "", "name must be a non-empty string"),
    ("factory", 3, "factory must be a callable"),
    ("learns", 1, "learns must be True or False"),
    ("colour", "red", "colour must be a colour '#RRGGBB'"),
    ("discipline", "lifo", "discipline must be one of"),
    ("studies", ("tests",), r"studies\[0\] must be one of"),
    ("studies", ("comparison", "comparison"), "studies must be distinct studies"),
])
def test_a_bad_entry_is_refused_by_name(field, value, message):
    fields = dict(name="x", factory=AlwaysJoin, learns=False, label="", colour="#000000")
    with pytest.raises(ValueError, match=message):
        registry.Model(**(fields | {field: value}))


def test_a_taken_or_unknown_name_is_refused():
    with pytest.raises(ValueError, match="model must be a name not registered"):
        registry.register(registry.model("FIFO"))
    with pytest.raises(ValueError, match="model must be a Model"):
        registry.register("FIFO")
    with pytest.raises(ValueError, match="name must be one of"):
        registry.unregister("coin")
    with pytest.raises(ValueError, match="study must be one of"):
        registry.names("tests")


@pytest.mark.parametrize("module, name, value", [
    ("balking.studies.compare", "REFERENCES", references),
    ("balking.studies.sensitivity", "FIXED",
     lambda: {"FIFO": AlwaysJoin(), "Naor": NaorPolicy(), "always-balk": AlwaysBalk()}),
    ("balking.studies.learning_tables", "FIXED",
     lambda: {"Naor": NaorPolicy(), "FIFO": AlwaysJoin()}),
    ("balking.studies.learning_tables", "LEARNERS", lambda: ("TL", "IL-U", "IL-O")),
])
def test_the_replaced_names_warn_and_give_the_same_values(module, name, value):
    with pytest.warns(DeprecationWarning, match=f"{module}.{name} is deprecated"):
        found = getattr(importlib.import_module(module), name)
    assert found == value()


def test_the_learners_by_name_warn_and_build_the_same_learners():
    from balking.studies import experiments
    with pytest.warns(DeprecationWarning, match="experiments.LEARNERS is deprecated"):
        learners = experiments.LEARNERS
    assert list(learners) == ["TL", "IL-U", "IL-O"]
    assert [f() for f in learners.values()] == [
        TeamLearner(), IndependentLearners(observe_queue=False),
        IndependentLearners(observe_queue=True)]
    with pytest.raises(AttributeError, match="has no attribute 'NOTHING'"):
        experiments.NOTHING
