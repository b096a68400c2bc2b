"""evaluate() with a policy written outside the package: the same test episodes as the
package's own policies, exactly."""

import math

import numpy as np
import pytest

from balking import (AlwaysJoin, NaorPolicy, Scenario, TaskThresholdPolicy,
                     ThresholdPolicy, evaluate)
from balking.simulation.external import ExternalPolicy, as_action, evaluate_external

SCENARIOS = [Scenario(), Scenario(reading="rates", nq_counts="queue", discipline="sjf"),
             Scenario(n_boats=3, n_locations=7, event_process="any-boat"),
             Scenario(task_time=math.inf, episode_events=300)]


def by_event_and_queue(policy, scenario):
    """A fixed policy (deterministic) as a callable of the boat's [event, tasks, N_q]."""
    table = policy.join_table(scenario)
    return lambda observation: int(table[observation[0], observation[2]] < 1.0)


@pytest.mark.parametrize("s", SCENARIOS, ids=lambda s: f"{s.n_boats}-{s.event_process}-"
                         f"{s.episode_events}-{s.discipline}")
@pytest.mark.parametrize("noise, scale", [(0.0, "half-width"), (0.3, "half-width"),
                                          (0.2, "stdev")])
def test_a_callable_gives_exactly_the_rows_of_the_matching_fixed_policy(s, noise, scale):
    policy = ThresholdPolicy((4, 2, 0))
    theirs = evaluate(s, by_event_and_queue(policy, s), 12, seeds=[0, 7, 31], noise=noise,
                      noise_scale=scale)
    ours = evaluate(s, policy, 12, seeds=[0, 7, 31], noise=noise, noise_scale=scale)
    assert list(theirs.columns) == list(ours.columns)
    assert (theirs.dtypes == ours.dtypes).all()
    for column in ours.columns.drop("policy"):
        np.testing.assert_array_equal(theirs[column], ours[column], err_msg=column)


def test_a_policy_of_the_tasks_left_and_the_team_view():
    s = Scenario()
    rule = TaskThresholdPolicy(((0, 3, 3, 2, 1, 0, -1), (0, 2, 2, 1, 0, -1, -1),
                                (0, 1, 0, 0, -1, -1, -1)))
    table = rule.join_table(s)
    by_tasks = lambda o: int(table[o[0], o[1], o[2]] < 1.0)
    ours = evaluate(s, rule, 10, seeds=3)
    np.testing.assert_array_equal(evaluate(s, by_tasks, 10, seeds=3).team_reward,
                                  ours.team_reward)
    naor = NaorPolicy().join_table(s)
    team = ExternalPolicy(lambda o: int(naor[o[1], o[-1]] < 1.0), view="team",
                          features=("n_q",), name="Naor outside")
    frame = evaluate(s, team, 10, seeds=3)
    assert (frame.policy == "Naor outside").all()
    np.testing.assert_array_equal(frame.idle_time, evaluate(s, NaorPolicy(), 10,
                                                            seeds=3).idle_time)


def test_the_default_seeds_are_a_fixed_policys():
    s = Scenario(episode_events=5)
    assert evaluate(s, lambda o: 0, 2).seed.unique().tolist() == list(range(30))
    np.testing.assert_array_equal(evaluate(s, lambda o: 0, 2).joins,
                                  evaluate(s, AlwaysJoin(), 2).joins)


def test_numpy_actions_are_taken():
    s = Scenario()
    for action in (np.int64(1), np.array(1), np.uint8(1)):
        assert evaluate(s, lambda o, a=action: a, 2, seeds=[0]).balks.eq(20).all()


@pytest.mark.parametrize("bad", [2, 0.0, np.array([1]), None, "join", True, False,
                                 np.bool_(True)])
def test_a_bad_action_names_the_policy(bad):
    with pytest.raises(ValueError, match=r"mine: action must be 0 \(join\) or 1 \(balk\)"):
        evaluate(Scenario(), ExternalPolicy(lambda o: bad, name="mine"), 1, seeds=[0])


def test_bad_arguments_are_refused_by_name():
    s, join = Scenario(), (lambda o: 0)
    with pytest.raises(ValueError, match="episodes must be an integer >= 1"):
        evaluate(s, join, 0)
    with pytest.raises(ValueError, match="seeds must be a count >= 1 or distinct"):
        evaluate(s, join, 1, seeds=[1, 1])
    with pytest.raises(ValueError, match=r"noise must be in \[0, 1/sqrt\(3\)\)"):
        evaluate(s, join, 1, noise=0.6, noise_scale="stdev")
    with pytest.raises(TypeError, match="scenario must be a Scenario"):
        evaluate(s.changed(3, mu=0.5), join, 1)
    with pytest.raises(ValueError, match="view must be one of"):
        ExternalPolicy(join, view="joint")
    with pytest.raises(TypeError, match="act must be a callable"):
        ExternalPolicy(0)
    with pytest.raises(TypeError, match="policy must be a Policy, a QLearner or a callable"):
        evaluate(s, "AlwaysJoin", 1)
    with pytest.raises(TypeError, match="policy must be a callable or an ExternalPolicy"):
        evaluate_external(s, 3)
    with pytest.raises(ValueError, match="action must be 0"):
        as_action(np.uint8(7))
