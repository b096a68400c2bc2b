"""balking.env: PettingZoo's and Gymnasium's own checks, exact parity with the compiled
runners, a learner written against the API, bad use."""

import math

import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, seed_test

from balking import (METRICS, AlwaysJoin, IndependentLearners, Scenario, ThresholdPolicy,
                     evaluate, train)
from balking.env import TeamEnv, env, raw_env

SCENARIOS = [Scenario(), Scenario(reading="rates", nq_counts="queue", discipline="sjf"),
             Scenario(n_boats=3, n_locations=7, event_process="any-boat"),
             Scenario(task_time=math.inf, episode_events=300),
             Scenario(n_operators=2, n_boats=6, n_locations=30)]


def scenario_id(s):
    return f"{s.n_boats}-boats-{s.event_process}-{s.episode_events}-events-{s.discipline}"


@pytest.mark.parametrize("s", SCENARIOS, ids=scenario_id)
def test_pettingzoo_api_and_seeding(s):
    api_test(env(s), num_cycles=300)
    seed_test(lambda: env(s), num_cycles=300)
    api_test(env(s, observation="box", streams="test", noise=0.2), num_cycles=300)


@pytest.mark.parametrize("s", SCENARIOS, ids=scenario_id)
def test_gymnasium_checker(s):
    check_env(TeamEnv(s), skip_render_check=True)
    check_env(TeamEnv(s, observation="box", features=("n_q", "decision"), noise=0.2),
              skip_render_check=True)


def run_aec(s, policy, seed, episodes):
    """`policy` (a join table by event and N_q) driven through the PettingZoo env."""
    table = policy.join_table(s)
    e, infos = env(s, streams="test"), []
    for episode in range(episodes):
        e.reset(seed=seed if episode == 0 else None)
        for agent in e.agent_iter():
            obs, reward, done, truncated, info = e.last()
            e.step(None if done else int(table[obs[0], obs[2]] < 1.0))
        infos.append(info)
    return pd.DataFrame(infos)


def run_team(s, policy, seed, episodes):
    """The same through TeamEnv, which observes the joint state."""
    table = policy.join_table(s)
    e, infos = TeamEnv(s, streams="test"), []
    nq = (lambda obs: int((obs[2::2] > 0).sum()) - (s.nq_counts == "queue")
          if (obs[2::2] > 0).any() else 0)
    for episode in range(episodes):
        obs, _ = e.reset(seed=seed if episode == 0 else None)
        done = False
        while not done:
            obs, reward, done, truncated, info = e.step(int(table[obs[1], nq(obs)] < 1.0))
        infos.append(info)
    return pd.DataFrame(infos)


@pytest.mark.parametrize("s", SCENARIOS[:2] + SCENARIOS[3:], ids=scenario_id)
@pytest.mark.parametrize("policy", [ThresholdPolicy((4, 2, 0)), AlwaysJoin()],
                         ids=["threshold", "always-join"])
@pytest.mark.parametrize("run", [run_aec, run_team], ids=["pettingzoo", "gymnasium"])
def test_stepping_gives_exactly_what_evaluate_gives(s, policy, run):
    """Episode e after reset(seed=s) is episode e of evaluate(..., seeds=[s])."""
    stepped = run(s, policy, 11, 25)
    ref = evaluate(s, policy, 25, seeds=[11])
    for metric in METRICS:
        np.testing.assert_array_equal(stepped[metric].to_numpy(), ref[metric].to_numpy(),
                                      err_msg=metric)


def tabular_q_through_env(s, seed, episodes, alpha=0.1, epsilon=0.1, gamma=0.9):
    """IL-O written against the PettingZoo API: one table per boat over its observation,
    epsilon-greedy, the reward of a decision and its successor met at the boat's next
    turn (its next decision, or the episode's end)."""
    rng = np.random.default_rng(seed)
    q = np.zeros((s.n_boats, s.n_events + 1, max(s.tasks) + 1, s.capacity + 1, 2))
    e = raw_env(s)  # the bare class on the training streams: the wrappers' checks are api_test's
    for episode in range(episodes):
        e.reset(seed=seed if episode == 0 else None)
        last = {}
        for agent in e.agent_iter():
            obs, reward, done, truncated, info = e.last()
            b = int(agent.split("_")[1])
            here = q[b][tuple(obs)]
            if agent in last:
                state, action = last.pop(agent)
                target = reward + (0.0 if done else gamma * here.max())
                q[b][state][action] += alpha * (target - q[b][state][action])
            if done:
                e.step(None)
                continue
            if rng.random() < epsilon or here[0] == here[1]:
                action = int(rng.random() < 0.5)
            else:
                action = int(here[1] > here[0])
            last[agent] = (tuple(obs), action)
            e.step(action)
    return q


def greedy_through_env(s, q, seed, episodes):
    e, rewards = raw_env(s, streams="test"), []
    for episode in range(episodes):
        e.reset(seed=seed if episode == 0 else None)
        total = 0.0
        for agent in e.agent_iter():
            obs, reward, done, truncated, info = e.last()
            total += reward
            here = q[int(agent.split("_")[1])][tuple(obs)]
            e.step(None if done else int(here[1] > here[0]))
        rewards.append(total)
    return np.mean(rewards)


def test_a_learner_through_the_api_learns_what_the_compiled_one_learns():
    """Trained 600 episodes on 8 seeds and tested on the same 30 test episodes of each
    (common random numbers), the outside learner's mean team reward is within 3 standard
    errors of the paired difference from compiled IL-O's."""
    s, seeds, episodes = Scenario(), range(8), 600
    compiled = IndependentLearners(observe_queue=True)
    train(s, compiled, episodes, seeds=seeds)
    ours = evaluate(s, compiled, 30).groupby("seed").team_reward.mean().to_numpy()
    theirs = np.array([greedy_through_env(s, tabular_q_through_env(s, 1000 + k, episodes),
                                          k, 30) for k in seeds])
    diff = theirs - ours
    se = diff.std(ddof=1) / np.sqrt(len(diff))
    assert abs(diff.mean()) <= 3 * se, (diff.mean(), se, theirs.mean(), ours.mean())
    assert theirs.mean() > evaluate(s, AlwaysJoin(), 30, seeds=seeds).team_reward.mean()


def test_the_episode_end_brings_the_metrics():
    e = env(Scenario())
    e.reset(seed=3)
    for agent in e.agent_iter():
        obs, reward, done, truncated, info = e.last()
        e.step(None if done else 0)
    assert set(METRICS) <= set(info)
    assert info["decisions"] == info["joins"] == 20


def test_rewards_go_to_the_acting_boat_alone_and_are_collected_at_its_next_turn():
    """At every step the rewards dict gives the decision's reward to the boat that acted
    and 0 to every other; each boat's cumulative reward is what it earned since its last
    turn (its decision's reward); the team's rewards sum to the episode's team reward."""
    e = raw_env(Scenario(), streams="test")
    for seed in range(3):
        e.reset(seed=seed)
        earned = dict.fromkeys(e.agents, 0.0)
        total = 0.0
        for agent in e.agent_iter():
            obs, reward, done, truncated, info = e.last()
            assert reward == earned[agent]
            earned[agent] = 0.0
            if done:
                e.step(None)
                continue
            e.step(seed % 2)
            nonzero = {a: r for a, r in e.rewards.items() if r != 0.0}
            assert set(nonzero) <= {agent}
            earned[agent] = e.rewards[agent]
            total += e.rewards[agent]
        assert total == pytest.approx(info["team_reward"], abs=1e-9)


def test_an_action_outside_join_and_balk_is_refused():
    bare = raw_env(Scenario())
    bare.reset(seed=0)
    for bad in (2, -1, 0.5, None, np.float64(0), np.array([0]), np.bool_(False), "0"):
        with pytest.raises(ValueError, match=r"action must be 0 \(join\) or 1 \(balk\)"):
            bare.step(bad)
    wrapped = env(Scenario())
    wrapped.reset(seed=0)
    with pytest.raises(AssertionError, match="action is not in action space"):
        wrapped.step(2)
    team = TeamEnv()
    team.reset(seed=0)
    with pytest.raises(ValueError, match="action must be 0"):
        team.step(3)


def test_a_step_after_the_end_is_refused():
    bare = raw_env(Scenario(episode_events=1))
    bare.reset(seed=0)
    bare.step(0)
    for agent in list(bare.agents):
        bare.step(None)
    with pytest.raises(RuntimeError, match="after the episode ended"):
        bare.step(0)
    team = TeamEnv(Scenario(episode_events=1))
    team.reset(seed=0)
    team.step(0)
    with pytest.raises(RuntimeError, match="after the episode ended"):
        team.step(0)


@pytest.mark.parametrize("make", [raw_env, TeamEnv])
def test_what_the_environments_cannot_represent_is_refused(make):
    with pytest.raises(TypeError, match="scenario must be a Scenario"):
        make(Scenario().changed(5, mu=0.37))
    with pytest.raises(ValueError, match="render_mode"):
        make(Scenario(), render_mode="rgb_array")
    e = make(Scenario())
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        e.reset(seed=-1)


def test_text_render():
    e = raw_env(Scenario(), render_mode="ansi")
    e.reset(seed=0)
    e.step(0)
    text = e.render()
    assert "decision 1 of 20" in text and "operator serving boat" in text


def test_an_episode_without_a_decision_is_refused_by_the_team_env_and_ends_the_boats():
    """With events so rare that every boat finishes first, the team env cannot begin an
    episode (a clear error, not a failure at the first step), while the AEC env's agents
    end at once."""
    s = Scenario(lam=0.01, task_time=1.0)
    with pytest.raises(ValueError, match="no decision"):
        TeamEnv(s).reset(seed=0)
    boats = raw_env(s)
    boats.reset(seed=0)
    assert all(boats.terminations.values())
