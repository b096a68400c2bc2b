"""balking.studies.ceilings: the rules searched and added to a test phase, the exact bounds of the
queue-only problem, against known answers."""

import itertools
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from balking import (AlwaysJoin, NaorPolicy, Scenario, TaskThresholdPolicy, ThresholdPolicy,
                     evaluate)
from balking.studies.ceilings import (best_rules, exact, exact_claims, rule_name, search_levels,
                              with_best_rules)
from balking.studies.claims import c1
from balking.studies.experiments import Runs, tag
from balking.exact.optimal import policy_value, queue_only, solve


def test_search_levels():
    assert search_levels(Scenario()) == [-1, 0, 1, 2, 3, 4]
    assert search_levels(Scenario(event_process="any-boat")) == [-1, 0, 1, 2, 3, 4, 5, 19]


def test_rule_names():
    assert rule_name(ThresholdPolicy((4, -1, -1))) == "thresholds (4, -1, -1)"
    flat = TaskThresholdPolicy(((0, 4, 4), (9, -1, -1)))
    assert rule_name(flat) == "thresholds (4, -1)"
    rule = TaskThresholdPolicy(((0, 4, 3), (0, -1, -1)))
    assert rule_name(rule) == "thresholds by tasks left 1..2: E1 (4, 3), E2 (-1, -1)"
    with pytest.raises(TypeError, match="threshold rule"):
        rule_name(NaorPolicy())


def test_free_balks_are_the_least_idle_rules():
    """Balks never fail: never joining idles 0, in both classes."""
    s = Scenario(p_fail=(0.0, 0.0, 0.0))
    rules = best_rules(s, "idle_time", seeds=2, episodes=5)
    assert rules[0] == ThresholdPolicy((-1, -1, -1))
    assert rule_name(rules[1]) == "thresholds (-1, -1, -1)"


def fifo_runs(s, seeds=(0, 1, 2), episodes=8):
    test = tag(evaluate(s, AlwaysJoin(), episodes, list(seeds)), "FIFO")
    return Runs(s, None, test)


def test_the_rules_run_on_the_test_phase_episodes():
    """A rule added to the test phase meets its seeds and episodes: its rows are those of
    evaluate on the same seeds (common random numbers), and a searched rule is there."""
    s = Scenario()
    runs = with_best_rules(fifo_runs(s), ("idle_time",), seeds=[7, 8], episodes=5,
                           rules=[ThresholdPolicy((4, 1, 0))])
    models = list(runs.test.model.unique())
    assert models[:2] == ["FIFO", "thresholds (4, 1, 0)"] and len(models) >= 3
    direct = evaluate(s, ThresholdPolicy((4, 1, 0)), 8, [0, 1, 2])
    mine = runs.test[runs.test.model == "thresholds (4, 1, 0)"]
    np.testing.assert_array_equal(mine.idle_time.to_numpy(), direct.idle_time.to_numpy())
    assert (runs.test.groupby("model").size() == 24).all()


def test_search_seeds_must_differ_from_the_test_seeds():
    with pytest.raises(ValueError, match=r"seeds must differ .* both hold \[1, 2\]"):
        with_best_rules(fifo_runs(Scenario()), seeds=[1, 2, 9])
    with pytest.raises(ValueError, match="objectives must be one of"):
        with_best_rules(fifo_runs(Scenario()), ("reward",))
    with pytest.raises(TypeError, match="runs must be Runs"):
        with_best_rules(None)


@pytest.mark.parametrize("reading", ["literal", "rates"])
def test_exact_bounds_of_the_queue_only_problem(reading):
    """FIFO's row is policy_value of always-join; each objective's best threshold rule is
    the best of all 216 (evaluated one by one) and no better than the optimum."""
    s = Scenario(reading=reading)
    table = exact(s).set_index(["objective", "policy"])
    problem = queue_only(s)
    metrics = ("team_reward", "idle_time", "wait_time")
    np.testing.assert_allclose(table.loc[("none", "FIFO"), list(metrics)].to_numpy(float),
                               policy_value(problem, AlwaysJoin().join_table(problem),
                                            metrics), rtol=1e-12)
    rules = list(itertools.product(range(-1, 5), repeat=3))
    for column, (metric, sense) in enumerate(zip(metrics, (1, -1, -1))):
        values = [policy_value(problem, ThresholdPolicy(r).join_table(problem), (metric,))[0]
                  for r in rules]
        best = rules[int(np.argmax(sense * np.array(values)))]
        assert table.loc[(metric, "best threshold rule"), "rule"] == rule_name(
            ThresholdPolicy(best))
        optimum = table.loc[(metric, "optimal"), metric]
        assert optimum == pytest.approx(getattr(solve(problem, metric),
                                                {"team_reward": "value"}.get(metric, metric)))
        assert sense * optimum >= sense * max(values, key=lambda v: sense * v) - 1e-9


@pytest.mark.slow
def test_exact_claims_on_a_problem_with_free_balks():
    """Balks never fail: the least idle time is 0, so C1's and C3's exact ceilings are
    100 % with no interval, reached by never joining; the learners' C1 lies below it."""
    s = queue_only(Scenario(p_fail=(0.0, 0.0, 0.0)))
    table = exact(s)
    row = table[(table.objective == "idle_time") & (table.policy == "optimal")]
    assert row.idle_time.iloc[0] == 0.0
    runs = fifo_runs(s)
    ilo = runs.test.assign(model="IL-O", idle_time=runs.test.idle_time / 2,
                           wait_time=runs.test.wait_time / 2)
    ilu = runs.test.assign(model="IL-U", team_reward=runs.test.team_reward - 1.0)
    runs = replace(runs, test=pd.concat([runs.test, ilo, ilu], ignore_index=True))
    claims = exact_claims(runs, table).set_index("claim")
    for claim in ("C1", "C3"):
        assert claims.loc[claim, ["ceiling", "ceiling_low", "ceiling_high"]].tolist() == [
            100.0, 100.0, 100.0]
        assert claims.loc[claim, "threshold_gap"] == 0.0
    assert claims.loc["C1", "measured"] == pytest.approx(50.0)
    assert claims.loc["C1", "measured"] == pytest.approx(c1(runs).measured)
    assert claims.loc["C2", "ceiling_low"] <= claims.loc["C2", "ceiling"]
    with pytest.raises(ValueError, match="metric must be one of"):
        exact_claims(runs, table, "team_reward")


def test_exact_refuses_what_it_cannot_solve():
    with pytest.raises(ValueError, match="event_process must be one of"):
        exact(Scenario(event_process="any-boat"))
    assert math.isinf(queue_only(Scenario()).task_time)
