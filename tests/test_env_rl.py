"""balking.env with libraries no one here wrote: SuperSuit's wrappers and vector envs,
Stable-Baselines3's checker, predict-step loop and PPO (the `rl` extra). Skipped when they
are not installed: the core environments need neither."""

import numpy as np
import pytest

from balking import METRICS, Scenario, evaluate
from balking.env import TeamEnv, env, parallel_env
from balking.simulation.external import ExternalPolicy


def test_supersuit_wrappers_and_vector_envs():
    ss = pytest.importorskip("supersuit")
    from pettingzoo.test import api_test
    for wrap in (ss.flatten_v0, lambda e: ss.dtype_v0(e, np.float64),
                 ss.pad_observations_v0, ss.agent_indicator_v0):
        api_test(wrap(env(Scenario(), observation="box")), num_cycles=100)
    vec = ss.pettingzoo_env_to_vec_env_v1(parallel_env(Scenario(), observation="box",
                                                       reward="team"))
    vec = ss.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="gymnasium")
    observations, _ = vec.reset(seed=0)
    assert observations.shape == (2 * Scenario().n_boats, 3)
    episodes = 0
    for _ in range(100):
        observations, rewards, terminations, truncations, infos = vec.step(
            np.zeros(2 * Scenario().n_boats, np.int64))
        episodes += terminations.sum()
        # the team reward: every boat of one env gets the same
        assert np.all(rewards.reshape(2, -1) == rewards.reshape(2, -1)[:, :1])
    assert episodes >= 2 * Scenario().n_boats


def test_stable_baselines3_checker_and_predict_step_loop():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env
    for team in (TeamEnv(), TeamEnv(observation="box", features=("n_q", "decision"))):
        check_env(team)
        model = PPO("MlpPolicy", team, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                    device="cpu")
        observation, _ = team.reset(seed=0)
        done = False
        while not done:
            action, _ = model.predict(observation, deterministic=True)
            assert isinstance(action, np.ndarray) and action.shape == ()
            observation, reward, done, truncated, info = team.step(action)
        assert set(METRICS) <= set(info)


def test_a_ppo_policy_is_scored_on_the_test_streams():
    pytest.importorskip("stable_baselines3")
    import gymnasium
    from stable_baselines3 import PPO
    features = ("n_q", "decision")
    made = gymnasium.make("balking/TeamFlat-v0")
    model = PPO("MlpPolicy", made, n_steps=64, batch_size=32, n_epochs=1, seed=0,
                device="cpu")
    model.learn(128)
    act = lambda observation: model.predict(observation, deterministic=True)[0]
    frame = evaluate(Scenario(), ExternalPolicy(act, view="team", features=features,
                                                name="PPO"), 3, seeds=[0, 1])
    assert len(frame) == 6 and (frame.decisions == frame.joins + frame.balks).all()
    # the external view is the env's own: the same actions through TeamEnv on the test
    # streams give the same episodes
    team = TeamEnv(observation="box", features=features, streams="test")
    rewards = []
    for episode in range(3):
        observation, _ = team.reset(seed=0 if episode == 0 else None)
        done = False
        while not done:
            observation, _, done, _, info = team.step(act(observation))
        rewards.append(info["team_reward"])
    np.testing.assert_array_equal(rewards, frame.team_reward[:3])


@pytest.mark.slow
def test_the_ppo_example_runs_and_writes_its_table(tmp_path):
    pytest.importorskip("stable_baselines3")
    import importlib.util
    from pathlib import Path
    import pandas as pd
    path = Path(__file__).resolve().parent.parent / "examples" / "train_ppo.py"
    spec = importlib.util.spec_from_file_location("train_ppo", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    out = tmp_path / "ppo.csv"
    example.main(["--steps", "64", "--test-seeds", "2", "--episodes", "2",
                  "--train-episodes", "20", "--out", str(out)])
    table = pd.read_csv(out)
    assert {"PPO", "FIFO", "Naor", "IL-O", "TL"} <= set(table.policy)
    assert (table.timesteps == 64).all() and table.command.str.contains("--steps 64").all()
