"""balking.studies.search: the scorer is evaluate, the searches find known answers, the
validation uses other seeds, bad input."""

import itertools
import math

import numpy as np
import pytest

from balking import (AlwaysBalk, AlwaysJoin, NaorPolicy, Scenario, TaskThresholdPolicy,
                     ThresholdPolicy, evaluate)
from balking.studies.search import coordinate_ascent, exhaustive, score, validate


@pytest.mark.parametrize("objective", ["team_reward", "idle_time", "wait_time"])
def test_the_scorer_gives_what_evaluate_gives(objective):
    s, policy = Scenario(), NaorPolicy()
    expected = evaluate(s, policy, 40, seeds=[3, 1, 4]).groupby("seed", sort=False)[
        objective].mean().to_numpy()
    np.testing.assert_allclose(score(s, policy, objective, [3, 1, 4], 40), expected,
                               rtol=1e-13)


def test_free_balks_are_found_best():
    """No balk ever fails and a safe balk earns R_T = 0.3 > any join: never join wins in
    reward, and in idle time (nothing is ever queued)."""
    s = Scenario(p_fail=(0.0, 0.0, 0.0))
    for objective in ("team_reward", "idle_time"):
        found = exhaustive(s, objective, seeds=4, episodes=10)
        assert found.policy == ThresholdPolicy((-1, -1, -1))
        assert len(found.evaluated) == 6**3
    assert exhaustive(s, "idle_time", seeds=2, episodes=5).value == 0.0


def test_costly_failures_make_joining_best():
    """Every balk fails at a cost of thousands: join at any queue size."""
    s = Scenario(p_fail=(1.0, 1.0, 1.0), R_F=-1000.0)
    found = exhaustive(s, "team_reward", seeds=4, episodes=10)
    assert found.policy == ThresholdPolicy((4, 4, 4))
    assert found.value == pytest.approx(score(s, AlwaysJoin(), "team_reward",
                                              list(range(4)), 10).mean())


def test_the_search_beats_the_baselines_it_contains():
    """Always-join and always-balk are threshold rules (4, 4, 4) and (-1, -1, -1)."""
    s = Scenario()
    found = exhaustive(s, "idle_time", seeds=6, episodes=20)
    for baseline in (AlwaysJoin(), AlwaysBalk()):
        assert found.value <= score(s, baseline, "idle_time", list(range(6)), 20).mean()


def test_coordinate_ascent_never_loses_what_it_started_with():
    s = Scenario()
    start = ThresholdPolicy((4, 1, 0))
    found = coordinate_ascent(s, start, "team_reward", seeds=4, episodes=10, max_sweeps=2)
    as_tasks = TaskThresholdPolicy(tuple((k,) * 7 for k in start.thresholds))
    np.testing.assert_array_equal(as_tasks.join_table(s)[:, 3, :], start.join_table(s))
    assert found.value >= score(s, as_tasks, "team_reward", list(range(4)), 10).mean()
    assert found.evaluated.value.max() == found.value
    assert isinstance(found.policy, TaskThresholdPolicy)


def test_levels_restrict_the_thresholds_tried():
    """With thresholds in {-1, 4} only the 8 rules of never and always per type are tried,
    and the best of them by idle time is the best of all 216 rules restricted to them."""
    s = Scenario()
    found = exhaustive(s, "idle_time", seeds=4, episodes=10, levels=[4, -1, 4])
    assert len(found.evaluated) == 8
    every = exhaustive(s, "idle_time", seeds=4, episodes=10).evaluated.set_index("rule")
    corners = every.loc[[str(r) for r in itertools.product((-1, 4), repeat=3)], "value"]
    assert found.value == pytest.approx(corners.min(), rel=1e-12)
    ascent = coordinate_ascent(s, found.policy, "idle_time", seeds=4, episodes=10,
                               max_sweeps=1, levels=[-1, 4])
    assert {k for row in ascent.policy.thresholds for k in row[1:]} <= {-1, 4}


def test_validation_uses_other_seeds():
    s = Scenario()
    mean, low, high = validate(s, NaorPolicy(), "team_reward", seeds=range(50, 60),
                               episodes=20)
    assert low < mean < high
    per_seed = evaluate(s, NaorPolicy(), 20, seeds=range(50, 60)).team_reward
    assert mean == pytest.approx(per_seed.mean())


@pytest.mark.parametrize("call, match", [
    (lambda: exhaustive(Scenario(), "reward"), "objective must be one of"),
    (lambda: exhaustive(Scenario(), episodes=0), "episodes must be"),
    (lambda: coordinate_ascent(Scenario(), NaorPolicy()), "start must be a ThresholdPolicy"),
    (lambda: coordinate_ascent(Scenario(), ThresholdPolicy((1, 1, 1)), max_sweeps=0),
     "max_sweeps must be"),
    (lambda: exhaustive(Scenario().changed(5, mu=0.3)), "scenario must be a Scenario"),
    (lambda: TaskThresholdPolicy(((1, 2), (1,))), "all of one length"),
    (lambda: exhaustive(Scenario(), levels=[0, 5]),
     r"levels must be None or integers in -1 \.\. 4"),
    (lambda: exhaustive(Scenario(), levels=[]), "levels must be"),
    (lambda: coordinate_ascent(Scenario(), ThresholdPolicy((1, 1, 1)), levels="12"),
     "levels must be"),
    (lambda: TaskThresholdPolicy(((1, 2),)).join_table(Scenario()), "must have 3 rows"),
])
def test_bad_input(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_a_task_threshold_rule_reads_tasks_left():
    """Join only with all 6 tasks left: the first decision of a boat joins, later ones of
    the same boat (fewer tasks left) balk."""
    rule = TaskThresholdPolicy(((-1,) * 6 + (4,),) * 3)
    f = evaluate(Scenario(task_time=math.inf), rule, 20, seeds=[0])
    assert (f.joins == f.decisions).all()
    g = evaluate(Scenario(task_time=4.0), rule, 20, seeds=[0])
    assert (g.balks > 0).all() and g.joins.sum() > 0
