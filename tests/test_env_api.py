"""balking.env as reinforcement-learning libraries use it: actions as Gymnasium defines
them, the parallel API, registration, the streams, noise and observation options, infos,
state and action masks."""

import copy
import math
import pickle

import gymnasium
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

from balking import METRICS, AlwaysJoin, Scenario, ThresholdPolicy, evaluate
from balking.agents.policies import NaorPolicy
from balking.env import IDS, TeamEnv, env, parallel_env, raw_env
from balking.model.kernel import environment
from balking.model.streams import streams
from balking.simulation.runners import policy_array, run_fixed

SCENARIOS = [Scenario(), Scenario(reading="rates", nq_counts="queue", discipline="sjf"),
             Scenario(n_boats=3, n_locations=7, event_process="any-boat"),
             Scenario(task_time=math.inf, episode_events=300),
             Scenario(n_operators=2, n_boats=6, n_locations=30)]

CANDIDATES = [0, 1, 2, -1, True, False, np.int64(1), np.int32(0), np.uint8(1),
              np.array(0), np.array(1, np.int8), np.array([0]), np.array(0.0), 0.0, 1.0,
              np.float64(1), np.bool_(True), "0", None, [0]]
"""Values some of which `Discrete(2).contains`: every environment must take exactly those."""


def scenario_id(s):
    return f"{s.n_boats}-boats-{s.event_process}-{s.episode_events}-events-{s.discipline}"


def first_action_result(make, action):
    """Whether one step with `action` is taken (True) or refused by a ValueError."""
    e = make()
    if isinstance(e, parallel_env):
        _, infos = e.reset(seed=0)
        deciding = next(a for a, i in infos.items() if i["deciding"])
        step = lambda: e.step({deciding: action})
    else:
        e.reset(seed=0)
        step = lambda: e.step(action)
    try:
        step()
    except ValueError as error:
        assert "action must be 0 (join) or 1 (balk)" in str(error)
        return False
    return True


@pytest.mark.parametrize("make", [TeamEnv, raw_env, parallel_env],
                         ids=["team", "aec", "parallel"])
def test_an_action_is_taken_exactly_when_the_action_space_contains_it(make):
    space = gymnasium.spaces.Discrete(2)
    for action in CANDIDATES:
        assert first_action_result(make, action) == space.contains(action), repr(action)


class PredictLike:
    """A policy shaped like Stable-Baselines3's `model.predict`: (action, state), the
    action a 0-d int64 array."""

    def __init__(self, table, n_q_of):
        self.table, self.n_q_of = table, n_q_of

    def predict(self, observation, deterministic=True):
        event, n_q = self.n_q_of(observation)
        return np.array(int(self.table[event, n_q] < 1.0)), None


def test_the_predict_step_loop_runs_on_a_made_env_and_gives_evaluate_rows():
    s, rule = Scenario(), NaorPolicy()
    made = gymnasium.make("balking/TeamFlat-v0", scenario=s, streams="test")
    n = s.n_boats
    model = PredictLike(rule.join_table(s), lambda o: (int(o[1]), int(o[2 + 2 * n])))
    rows = []
    observation, info = made.reset(seed=5)
    for episode in range(20):
        if episode:
            observation, info = made.reset()
        done = False
        while not done:
            action, _ = model.predict(observation, deterministic=True)
            observation, reward, terminated, truncated, info = made.step(action)
            done = terminated or truncated
        rows.append(info)
    stepped = pd.DataFrame(rows)
    ref = evaluate(s, rule, 20, seeds=[5])
    for metric in METRICS:
        np.testing.assert_array_equal(stepped[metric], ref[metric], err_msg=metric)


@pytest.mark.parametrize("s", SCENARIOS, ids=scenario_id)
@pytest.mark.parametrize("options", [{}, {"reward": "team", "observation": "box",
                                          "noise": 0.3, "streams": "test"}],
                         ids=["default", "options"])
def test_parallel_api(s, options):
    parallel_api_test(parallel_env(s, **options), num_cycles=300)
    parallel_seed_test(lambda: parallel_env(s, **options))


def run_parallel(s, policy, seed, episodes, **options):
    table = policy.join_table(s)
    e, infos = parallel_env(s, streams="test", **options), []
    for episode in range(episodes):
        observations, info = e.reset(seed=seed if episode == 0 else None)
        while e.agents:
            deciding = [a for a in e.agents if info[a]["deciding"]]
            assert len(deciding) == 1
            # every boat acts; only the deciding boat's action may count
            actions = {a: int(table[o[0], o[2]] < 1.0) if a in deciding else 1 - (a < "boat_2")
                       for a, o in observations.items()}
            observations, rewards, terminations, truncations, info = e.step(actions)
            assert sum(r != 0 for r in rewards.values()) <= (
                len(rewards) if options.get("reward") == "team" else 1)
        infos.append(info["boat_0"])
    return pd.DataFrame(infos)


@pytest.mark.parametrize("s", SCENARIOS[:2] + SCENARIOS[3:], ids=scenario_id)
@pytest.mark.parametrize("noise", [0.0, 0.4])
def test_parallel_stepping_gives_exactly_what_evaluate_gives(s, noise):
    policy = ThresholdPolicy((4, 2, 0))
    stepped = run_parallel(s, policy, 4, 15, noise=noise)
    ref = evaluate(s, policy, 15, seeds=[4], noise=noise)
    for metric in (*METRICS, "lam", "mu"):
        np.testing.assert_array_equal(stepped[metric], ref[metric], err_msg=metric)


def test_the_team_reward_goes_to_every_boat():
    e = parallel_env(Scenario(), reward="team")
    e.reset(seed=0)
    _, rewards, _, _, _ = e.step({a: 0 for a in e.agents})
    assert len(set(rewards.values())) == 1 and rewards["boat_0"] != 0


def test_the_parallel_env_refuses_a_missing_or_foreign_action():
    e = parallel_env(Scenario())
    _, infos = e.reset(seed=0)
    deciding = next(a for a, i in infos.items() if i["deciding"])
    other = next(a for a in e.agents if a != deciding)
    with pytest.raises(ValueError, match=rf"the deciding boat's \({deciding}\) action"):
        e.step({other: 0})
    with pytest.raises(ValueError, match="not agents"):
        e.step({deciding: 0, "boat_9": 0})
    with pytest.raises(TypeError, match="actions must be a dict"):
        e.step(0)
    with pytest.raises(ValueError, match="reward must be one of"):
        parallel_env(Scenario(), reward="shared")


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_registered_ids_make_envs_that_pass_the_checker(env_id):
    made = gymnasium.make(env_id)
    assert made.spec.id == env_id and made.spec.max_episode_steps is None
    assert made.metadata["render_modes"] == ["ansi"]
    check_env(made.unwrapped)
    other = gymnasium.make(env_id, scenario=Scenario(n_boats=3, n_locations=9),
                           render_mode="ansi")
    other.reset(seed=0)
    assert "decision 0 of 20" in other.render()
    assert other.observation_space.shape[0] == 2 + 2 * 3 + len(IDS[env_id].get("features", ()))


def test_the_module_path_form_of_make_imports_the_package():
    made = gymnasium.make("balking.env:balking/Team-v0")
    assert isinstance(made.unwrapped, TeamEnv)


def test_the_training_streams_are_the_default_and_those_train_runs():
    """Episode e after reset(seed=s) is, by default, episode e of seed s's training streams:
    the compiled loop under a fixed policy on those streams gives the same metrics, and
    the test streams (`evaluate`'s) give others."""
    s, rule, seed, episodes = Scenario(), ThresholdPolicy((3, 1, 0)), 8, 12
    table = rule.join_table(s)
    team = TeamEnv(s, features=("n_q",))
    rows = []
    for episode in range(episodes):
        observation, _ = team.reset(seed=seed if episode == 0 else None)
        done = False
        while not done:
            action = int(table[observation[1], observation[-1]] < 1.0)
            observation, reward, done, truncated, info = team.step(action)
        rows.append([info[m] for m in METRICS])
    model = environment(s)
    compiled = run_fixed(model, policy_array(rule, s), np.zeros(episodes, np.int64),
                         np.ones((episodes, 2)), streams(seed, "train"), lambda n: None)
    np.testing.assert_array_equal(np.array(rows), compiled)
    test = evaluate(s, rule, episodes, seeds=[seed])
    assert not np.array_equal(np.array(rows)[:, 0], test.team_reward.to_numpy())


def test_the_team_view_features_and_infos():
    s = Scenario()
    team = TeamEnv(s, streams="test", features=("decision", "n_q"))
    boats = raw_env(s, streams="test")
    observation, info = team.reset(seed=2)
    boats.reset(seed=2)
    assert team.observation_space.nvec[-2:].tolist() == [s.episode_events + 1,
                                                          s.capacity + 1]
    np.testing.assert_array_equal(info["action_mask"], [1, 1])
    step, done = 0, False
    while not done:
        agent = boats.agent_selection
        seen = boats.observe(agent)
        decision, n_q = observation[-2:]
        assert (n_q, decision) == (seen[2], step)
        assert observation[0] == int(agent.split("_")[1]) and observation[1] == seen[0]
        np.testing.assert_array_equal(boats.state(), np.r_[observation[:-2], n_q, decision])
        action = step % 2
        observation, reward, done, truncated, info = team.step(action)
        boats.step(action)
        assert info["boat"] == int(agent.split("_")[1]) and info["n_q"] == n_q
        assert info["outcome"] == ("join" if action == 0 else
                                   "fail" if reward == s.reward_fail(n_q) else "balk")
        step += 1
    assert set(METRICS) <= set(info) and info["decisions"] == step
    assert info["failures"] > 0


def test_the_aec_infos_carry_the_decision_and_the_mask():
    """A boat meets its decision's outcome at its next turn, with the decision's reward."""
    s = Scenario()
    e = raw_env(s, streams="test")
    e.reset(seed=1)
    first = e.agent_selection
    np.testing.assert_array_equal(e.infos[first]["action_mask"], [1, 1])
    assert e.state_space.contains(e.state())
    last, turns = {}, 0
    for agent in e.agent_iter():
        observation, reward, done, truncated, info = e.last()
        if done:
            e.step(None)
            continue
        np.testing.assert_array_equal(info["action_mask"], [1, 1])
        if agent in last:
            action, n_q = last[agent]
            assert info["n_q"] == n_q
            expected = {0: s.reward_join(n_q), 1: s.R_T if info["outcome"] == "balk"
                        else s.reward_fail(n_q)}[action]
            assert info["outcome"] in (("join",) if action == 0 else ("balk", "fail"))
            assert reward == pytest.approx(expected)
            turns += 1
        action = turns % 2
        last[agent] = (action, observation[2])
        e.step(action)
    assert turns > 5


def test_the_box_observation_holds_the_same_values():
    s = Scenario()
    for kinds in ((TeamEnv(s, features=("n_q",)), TeamEnv(s, observation="box",
                                                          features=("n_q",))),):
        a, b = kinds
        oa, _ = a.reset(seed=3)
        ob, _ = b.reset(seed=3)
        assert ob.dtype == np.float32 and b.observation_space.contains(ob)
        np.testing.assert_array_equal(oa, ob)
        assert (b.observation_space.high == a.observation_space.nvec.max() - 1).all()
    p = parallel_env(s, observation="box")
    observations, _ = p.reset(seed=0)
    assert all(p.observation_space(a).contains(o) for a, o in observations.items())
    assert p.state_space.contains(p.state())


def test_noise_draws_the_factors_evaluate_draws():
    s, noise = Scenario(), 0.25
    team = TeamEnv(s, streams="test", noise=noise, noise_scale="stdev")
    rows = []
    for episode in range(6):
        team.reset(seed=9 if episode == 0 else None)
        done = False
        while not done:
            _, _, done, _, info = team.step(0)
        rows.append(info)
    stepped = pd.DataFrame(rows)
    ref = evaluate(s, AlwaysJoin(), 6, seeds=[9], noise=noise, noise_scale="stdev")
    for metric in ("lam", "mu", *METRICS):
        np.testing.assert_array_equal(stepped[metric], ref[metric], err_msg=metric)
    assert stepped.lam.std() > 0


@pytest.mark.parametrize("bad, match", [({"streams": "valid"}, "streams must be one of"),
                                        ({"noise": 1.0}, r"noise must be in \[0, 1\)"),
                                        ({"noise_scale": "sd"}, "noise_scale must be one of"),
                                        ({"observation": "dict"}, "observation must be one of"),
                                        ({"features": ("tasks",)}, "features must be one of"),
                                        ({"features": ("n_q", "n_q")}, "features must be distinct")])
def test_bad_options_are_refused_by_name(bad, match):
    for make in (TeamEnv, raw_env, parallel_env):
        if "features" in bad and make is not TeamEnv:
            continue
        with pytest.raises(ValueError, match=match):
            make(Scenario(), **bad)


@pytest.mark.parametrize("make", [TeamEnv, lambda: env(Scenario()), parallel_env],
                         ids=["team", "aec", "parallel"])
def test_an_env_pickled_or_copied_mid_episode_goes_on_as_the_original(make):
    e = make()
    e.reset(seed=4)
    for _ in range(3):
        step(e)
    copies = [pickle.loads(pickle.dumps(e)), copy.deepcopy(e)]
    ours = [step(e) for _ in range(5)]
    for other in copies:
        assert [step(other) for _ in range(5)] == ours


def step(e):
    """One decision of AlwaysJoin, whatever the API; the reward it gives."""
    if isinstance(e, gymnasium.Env):
        _, reward, done, _, _ = e.step(0)
        if done:
            e.reset()
        return reward
    if isinstance(e, parallel_env):
        if not e.agents:
            e.reset()
        _, rewards, _, _, _ = e.step({a: 0 for a in e.agents})
        return sum(rewards.values())
    agent = e.agent_selection
    _, _, done, _, _ = e.last()
    e.step(None if done else 0)
    if not e.agents:
        e.reset()
    return e.rewards.get(agent, 0.0)


def test_gymnasium_vector_envs_and_wrappers_run_the_registered_ids():
    vec = gymnasium.make_vec("balking/TeamFlat-v0", num_envs=3, vectorization_mode="sync")
    observations, infos = vec.reset(seed=[0, 1, 2])
    assert observations.shape == (3, vec.single_observation_space.shape[0])
    ends = 0
    for _ in range(60):
        observations, rewards, terminated, truncated, infos = vec.step(np.zeros(3, np.int64))
        ends += terminated.sum()
        assert not truncated.any()
    assert ends >= 3
    wrapped = gymnasium.wrappers.RecordEpisodeStatistics(
        gymnasium.wrappers.FlattenObservation(gymnasium.make("balking/Team-v0")))
    wrapped.reset(seed=0)
    done = False
    while not done:
        _, _, done, _, info = wrapped.step(0)
    assert info["episode"]["l"] == info["decisions"]
    assert info["episode"]["r"] == pytest.approx(info["team_reward"])
