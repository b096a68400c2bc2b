"""Several operators end to end: every learner and fixed policy trains and evaluates with
c = 2, the team's view shows the operators busy, and more operators idle the boats less.
The queueing theory of c operators is checked in test_simulator.py, their rewards and
Naor's thresholds in test_scenario.py, the environments' checks in test_env.py."""

import math

import numpy as np
import pytest

from balking import (METRICS, AlwaysJoin, IndependentLearners, NaorPolicy, RandomPolicy,
                     Scenario, TeamLearner, evaluate, train)
from balking.env import TeamEnv

TWO = Scenario(n_operators=2)

LEARNERS = {"IL-O": lambda: IndependentLearners(observe_queue=True),
            "IL-U": IndependentLearners, "TL": TeamLearner}


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_every_learner_trains_and_evaluates_with_two_operators(name):
    learner = LEARNERS[name]()
    trained = train(TWO, learner, 200, seeds=[0, 1])
    tested = evaluate(TWO, learner, 20)
    assert len(trained) == 400 and len(tested) == 40
    assert learner.tables[0].visits.sum() > 0
    for f in (trained, tested):
        assert np.isfinite(f[list(METRICS)].drop(columns="mean_queue")).all().all()
        assert (f.max_in_system <= TWO.capacity).all()


@pytest.mark.parametrize("policy", [AlwaysJoin(), NaorPolicy(), RandomPolicy()],
                         ids=["fifo", "naor", "random"])
@pytest.mark.parametrize("discipline", ["fifo", "sjf"])
def test_a_second_operator_idles_the_boats_less(policy, discipline):
    """On the same test episodes (common random numbers), a second operator serving the
    same requests cuts the idle time of always joining; with the paper's loads the cut is
    large (the one operator is the bottleneck)."""
    one, two = (evaluate(Scenario(discipline=discipline, n_operators=c), policy, 200,
                         seeds=[3]) for c in (1, 2))
    assert two.idle_time.mean() < one.idle_time.mean()
    if isinstance(policy, AlwaysJoin):
        assert two.idle_time.mean() < 0.75 * one.idle_time.mean()


def test_the_team_view_shows_the_operators_busy():
    """Under the autonomy process every boat has at most one request, so the operators
    busy are min(boats not in autonomy, c), and N_q of the system is the boats not in
    autonomy."""
    e = TeamEnv(Scenario(n_operators=2, task_time=math.inf, lam=1.0, episode_events=200),
                features=("n_q", "busy"))
    assert list(e.observation_space.nvec[-2:]) == [6, 3]
    obs, _ = e.reset(seed=1)
    seen = set()
    for _ in range(150):
        requests = int((obs[2:-2:2] > 0).sum())
        assert obs[-2] == requests and obs[-1] == min(requests, 2)
        seen.add(int(obs[-1]))
        obs, _, done, _, _ = e.step(0)
        if done:
            break
    assert seen == {0, 1, 2}


def test_the_text_of_the_state_names_the_operators():
    e = TeamEnv(Scenario(n_operators=3), render_mode="ansi")
    e.reset(seed=0)
    e.step(0)
    assert "3 operators serving boat" in e.render()
