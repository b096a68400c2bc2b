"""Tests of the common-random-numbers comparison on a short run: its differences are the
per-seed means' and the paired SEM is the SEM of the per-seed differences."""

import numpy as np
import pytest

from balking import AlwaysJoin, IndependentLearners, Scenario, evaluate, train
from balking.studies.crn import common_random_numbers


@pytest.fixture(scope="module")
def crn():
    return common_random_numbers(Scenario(), seeds=3, episodes=40, test_episodes=3)


def test_the_table_holds_every_comparison_and_metric(crn):
    assert crn[["comparison", "metric"]].values.tolist() == [
        ["IL-O - FIFO", "idle_time"], ["IL-O - FIFO", "team_reward"],
        ["IL-O - IL-U", "idle_time"], ["IL-O - IL-U", "team_reward"]]
    np.testing.assert_allclose(crn.variance_ratio, (crn.se_independent / crn.se_common) ** 2)


def test_the_paired_difference_is_that_of_the_per_seed_means(crn):
    scenario = Scenario()
    ilo = IndependentLearners(observe_queue=True)
    train(scenario, ilo, 40, seeds=[0, 1, 2])
    a = evaluate(scenario, ilo, 3).groupby("seed").idle_time.mean().to_numpy()
    b = evaluate(scenario, AlwaysJoin(), 3, seeds=[0, 1, 2]).groupby("seed").idle_time.mean()
    d = a - b.to_numpy()
    row = crn.iloc[0]
    assert row.difference == pytest.approx(d.mean(), rel=1e-12)
    assert row.se_common == pytest.approx(d.std(ddof=1) / np.sqrt(3), rel=1e-12)


def test_one_seed_is_refused():
    with pytest.raises(ValueError, match="seeds"):
        common_random_numbers(Scenario(), seeds=1)
