"""studies.compare.comparison: an outside policy against the references, paired by seed."""

import math

import numpy as np
import pandas as pd
import pytest

from balking import AlwaysJoin, NaorPolicy, Scenario, evaluate
from balking.exact.optimal import policy_value, solve
from balking.studies import compare
from balking.studies.compare import comparison, exactly_solved, references

QUEUE_ONLY = Scenario(task_time=math.inf)


OUTSIDE = {"join always": lambda observation: 0, "balk always": lambda observation: 1}


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    with pytest.MonkeyPatch.context() as patch:  # the references' kept table: not here
        patch.setenv("BALKING_OUTPUT", str(tmp_path_factory.mktemp("output")))
        return comparison(QUEUE_ONLY, OUTSIDE, episodes=20, seeds=6, train_episodes=300)


def test_a_second_comparison_reads_the_references_kept_and_trains_nothing(
        tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    first = comparison(Scenario(), OUTSIDE, episodes=3, seeds=3, train_episodes=30)
    assert len(list((tmp_path / "data" / "cache").glob("comparison-references-*.json"))) == 1

    def refused(*args, **kwargs):
        raise AssertionError("the references were computed again")

    monkeypatch.setattr(compare, "train", refused)
    monkeypatch.setattr(compare, "best_rules", refused)
    second = comparison(Scenario(), OUTSIDE, episodes=3, seeds=3, train_episodes=30)
    pd.testing.assert_frame_equal(first, second)
    with pytest.raises(AssertionError, match="computed again"):  # other inputs: computed
        comparison(Scenario(), OUTSIDE, episodes=3, seeds=3, train_episodes=31)


def row(table, policy, metric, reference):
    (found,) = table.query("policy == @policy and metric == @metric and "
                           "reference == @reference").itertuples()
    return found


def test_an_outside_copy_of_fifo_differs_from_fifo_by_exactly_nothing(table):
    same = row(table, "join always", "team_reward", "FIFO")
    assert same.difference == 0.0 and same.difference_sem == 0.0
    fifo = evaluate(QUEUE_ONLY, AlwaysJoin(), 20, seeds=6).groupby("seed").team_reward.mean()
    assert same.mean == pytest.approx(fifo.mean(), abs=1e-12)
    assert same.sem == pytest.approx(fifo.std(ddof=1) / np.sqrt(6), abs=1e-12)


def test_paired_differences_are_the_differences_of_the_per_seed_means(table):
    naor = evaluate(QUEUE_ONLY, NaorPolicy(), 20, seeds=6).groupby("seed").idle_time.mean()
    balk = evaluate(QUEUE_ONLY, lambda o: 1, 20, seeds=6).groupby("seed").idle_time.mean()
    d = (balk - naor).to_numpy()
    found = row(table, "balk always", "idle_time", "Naor")
    assert found.difference == pytest.approx(d.mean(), abs=1e-12)
    assert found.difference_sem == pytest.approx(d.std(ddof=1) / np.sqrt(6), abs=1e-12)


def test_the_exact_optimum_is_a_reference_where_it_is_solved(table):
    optimum = solve(QUEUE_ONLY, "team_reward")
    exact = row(table, "join always", "team_reward", "exact optimum")
    assert exact.difference == pytest.approx(exact.mean - optimum.value)
    # FIFO simulated agrees with its exact expectation (6 seeds x 20 episodes, 4 sem)
    fifo = policy_value(QUEUE_ONLY, AlwaysJoin().join_table(QUEUE_ONLY))[0]
    assert abs(exact.mean - fifo) <= 4 * exact.sem
    idle = row(table, "join always", "idle_time", "exact optimum")
    assert idle.difference == pytest.approx(idle.mean - solve(QUEUE_ONLY, "idle_time").idle_time)
    assert idle.difference >= -4 * idle.sem  # nothing beats the optimum, but by chance
    assert set(table.reference) == set(references())
    assert set(table.policy) == {"join always", "balk always", *references()[:-1]}
    assert exactly_solved(QUEUE_ONLY) and not exactly_solved(Scenario())


def test_bad_arguments_are_refused_by_name():
    with pytest.raises(ValueError, match="policies must be a non-empty mapping"):
        comparison(QUEUE_ONLY, {})
    with pytest.raises(ValueError, match="policies must be names other than the references"):
        comparison(QUEUE_ONLY, {"FIFO": lambda o: 0})
    with pytest.raises(ValueError, match="seeds must be seeds other than the search's"):
        comparison(QUEUE_ONLY, {"x": lambda o: 0}, seeds=[0, 1000])
    with pytest.raises(ValueError, match="seeds must be at least 2 seeds"):
        comparison(QUEUE_ONLY, {"x": lambda o: 0}, seeds=[3])
    with pytest.raises(ValueError, match="metrics must be one of"):
        comparison(QUEUE_ONLY, {"x": lambda o: 0}, metrics=["reward"])
