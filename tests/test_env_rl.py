"""balking.env with libraries no one here wrote: SuperSuit's wrappers and vector envs,
Stable-Baselines3's vector envs, checker and algorithms, and the deep-RL baseline (the
`rl` extra). Each test is skipped, naming the library, when it is not installed: the core
environments need none of them (`make test`'s environment has none)."""

import numpy as np
import pandas as pd
import pytest

from balking import METRICS, Scenario, evaluate
from balking.env import IDS, DecidingBoatEnv, TeamEnv, env, parallel_env
from balking.studies.experiments import Budget


def needs(name):
    """The module, or the test skipped naming it and the `rl` extra."""
    return pytest.importorskip(name, reason=f"{name} is not installed (the `rl` extra)")


WRAPPERS = ("flatten_v0", "dtype_v0", "normalize_obs_v0", "pad_observations_v0",
            "agent_indicator_v0", "frame_stack_v1")


def wrapped(ss, name, e):
    """SuperSuit's wrapper `name` around `e`, with the arguments it needs."""
    wrap = getattr(ss, name)
    return {"dtype_v0": lambda: wrap(e, np.float64),
            "frame_stack_v1": lambda: wrap(e, 3)}.get(name, lambda: wrap(e))()


@pytest.mark.parametrize("name", WRAPPERS)
def test_supersuit_wrappers_take_the_default_observation(name):
    ss = needs("supersuit")
    from pettingzoo.test import api_test, parallel_api_test
    boats = wrapped(ss, name, env(Scenario()))
    api_test(boats, num_cycles=100)
    together = wrapped(ss, name, parallel_env(Scenario()))
    parallel_api_test(together, num_cycles=100)
    observations, _ = together.reset(seed=0)
    for agent, observation in observations.items():
        assert together.observation_space(agent).contains(observation), (name, agent)


def test_supersuit_vector_envs_of_the_parallel_env():
    ss = needs("supersuit")
    vec = ss.pettingzoo_env_to_vec_env_v1(parallel_env(Scenario(), reward="team"))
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


@pytest.mark.parametrize("env_id", sorted(IDS))
@pytest.mark.parametrize("kind", ["plain", "subprocess"])
def test_stable_baselines3_make_vec_env(env_id, kind):
    """Plain, and in subprocesses: these start by importing the main module (SB3's
    forkserver), which here is pytest's, so the id names the module that registers it
    (Gymnasium's "module:id" form; a script importing balking.env may give the id alone)."""
    needs("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    if kind == "subprocess":
        vec = make_vec_env(f"balking.env:{env_id}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    else:
        vec = make_vec_env(env_id, n_envs=2, seed=0, vec_env_cls=DummyVecEnv)
    try:
        observations = vec.reset()
        assert observations.shape[0] == 2 and vec.observation_space.contains(observations[0])
        for _ in range(30):
            observations, rewards, dones, infos = vec.step(np.zeros(2, np.int64))
        pictures = vec.get_images()
        assert len(pictures) == 2 and all(p.dtype == np.uint8 and p.shape[2] == 3
                                          for p in pictures)
    finally:
        vec.close()


def test_stable_baselines3_checker_and_predict_step_loop():
    needs("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env
    for team in (TeamEnv(), TeamEnv(features=("n_q", "decision")), DecidingBoatEnv()):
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


class Recorder:
    """A Gymnasium wrapper factory: every step's observation before it and its info."""

    def __init__(self):
        self.steps = []

    def __call__(self, e):
        import gymnasium
        steps = self.steps

        class Recorded(gymnasium.Wrapper):
            def reset(self, **kwargs):
                self.seen, info = self.env.reset(**kwargs)
                return self.seen, info

            def step(self, action):
                before = self.seen
                self.seen, reward, terminated, truncated, info = self.env.step(action)
                steps.append((before, int(action), info))
                return self.seen, reward, terminated, truncated, info

        return Recorded(e)


def test_shared_parameters_train_on_decisions_only():
    """PPO on balking/DecidingBoat-v0, one policy for every boat: each of its samples is a
    decision that counts (a deciding boat's observation, its action taken by the model:
    an outcome follows), where through the parallel API 4 samples in 5 are the other
    boats' ignored actions."""
    needs("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    s, n = Scenario(), 128
    record = Recorder()
    vec = make_vec_env("balking/DecidingBoat-v0", n_envs=1, seed=0, wrapper_class=record)
    model = PPO("MlpPolicy", vec, n_steps=n, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(n)
    samples = model.rollout_buffer.observations.reshape(n, 3)
    assert len(record.steps) == n
    for sample, action, (before, taken, info) in zip(samples, model.rollout_buffer.actions
                                                     .reshape(n), record.steps):
        np.testing.assert_array_equal(sample, before)
        assert int(action) == taken and info["outcome"] in ("join", "balk", "fail")
        event = int(np.rint(sample[0] * s.n_events))
        assert event < s.n_events and event == info["event"]  # the deciding boat's view
    deciding = [info["deciding"] for _ in range(4)
                for info in parallel_steps(s)]
    assert np.mean(deciding) == pytest.approx(1 / s.n_boats)


def parallel_steps(s):
    """Every boat's info at each step of one episode of the parallel env: what a learner
    sharing its parameters over the boats would take as samples."""
    together = parallel_env(s)
    _, infos = together.reset(seed=0)
    seen = []
    while together.agents:
        seen += [infos[a] for a in together.agents]
        _, _, _, _, infos = together.step({a: 0 for a in together.agents})
    return seen


def test_a_trained_agent_is_scored_on_the_test_streams_as_the_env_shows_it():
    needs("stable_baselines3")
    import gymnasium
    from balking.studies.deep_rl import ENV_ID, FEATURES, greedy, train_agent
    s = Scenario()
    model = train_agent(s, "PPO", 0, 64)
    frame = evaluate(s, greedy(model, s, "PPO"), 3, seeds=[0, 1])
    assert len(frame) == 6 and (frame.decisions == frame.joins + frame.balks).all()
    # the external view is the env's own: the model's actions through the made env on
    # the test streams give the same episodes
    made = gymnasium.make(ENV_ID, scenario=s, streams="test")
    assert made.unwrapped._episode.features == FEATURES
    rewards = []
    for episode in range(3):
        observation, _ = made.reset(seed=0 if episode == 0 else None)
        done = False
        while not done:
            action = model.predict(observation, deterministic=True)[0]
            observation, _, done, _, info = made.step(action)
        rewards.append(info["team_reward"])
    np.testing.assert_array_equal(rewards, frame.team_reward[:3])


def test_the_baseline_summarises_over_training_seeds_and_resumes(tmp_path, monkeypatch):
    needs("stable_baselines3")
    from balking.studies import compare, deep_rl
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "output"))
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    arguments = dict(algorithms=("PPO", "DQN"), train_seeds=2, timesteps=64,
                     budget=Budget(20, 3, 2), metrics=("team_reward",))
    first = deep_rl.baseline(Scenario(), **arguments)
    summary, runs = first["summary"], first["runs"]
    assert len(runs) == 4 and set(runs.algorithm) == {"PPO", "DQN"}
    references = compare.reference_means(Scenario(), 2, 3, 20, ("team_reward",))
    naor = references[references.policy == "Naor"].team_reward.to_numpy()
    for name in ("PPO", "DQN"):
        x = runs[runs.algorithm == name]["mean"].to_numpy()
        own = summary[(summary.policy == name) & (summary.reference == "")].iloc[0]
        assert own.over == "training seeds" and own.seeds == 2
        assert own["mean"] == pytest.approx(x.mean())
        half = 12.7062047 * x.std(ddof=1) / np.sqrt(2)  # t(0.975, 1)
        assert (own.low, own.high) == pytest.approx((x.mean() - half, x.mean() + half))
        versus = summary[(summary.policy == name) & (summary.reference == "Naor")].iloc[0]
        assert versus.difference == pytest.approx(x.mean() - naor.mean())
    ilo = summary[(summary.policy == "IL-O") & (summary.reference == "")].iloc[0]
    assert ilo.over == "test seeds" and ilo.seeds == 3
    x = references[references.policy == "IL-O"].team_reward.to_numpy()
    half = 4.30265273 * x.std(ddof=1) / np.sqrt(3)  # t(0.975, 2); IL-O's seeds differ
    assert half > 1 and (ilo.low, ilo.high) == pytest.approx((x.mean() - half,
                                                              x.mean() + half))

    def refused(*args, **kwargs):
        raise AssertionError("computed again")

    # run again: every run is read back, and the references are not trained again
    monkeypatch.setattr(deep_rl, "train_agent", refused)
    monkeypatch.setattr(compare, "train", refused)
    again = deep_rl.baseline(Scenario(), **arguments)
    pd.testing.assert_frame_equal(again["summary"], summary)
    pd.testing.assert_frame_equal(again["runs"], runs)
    with pytest.raises(AssertionError, match="computed again"):
        deep_rl.baseline(Scenario(), **{**arguments, "timesteps": 65})


@pytest.mark.slow
def test_the_baseline_example_runs_and_writes_its_tables(tmp_path, monkeypatch):
    needs("stable_baselines3")
    import importlib.util
    from pathlib import Path
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "output"))
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    path = Path(__file__).resolve().parent.parent / "examples" / "train_ppo.py"
    spec = importlib.util.spec_from_file_location("train_ppo", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    out = tmp_path / "ppo.csv"
    example.main(["--timesteps", "64", "--train-seeds", "2", "--test-seeds", "2",
                  "--episodes", "2", "--train-episodes", "20", "--out", str(out)])
    table = pd.read_csv(out, keep_default_na=False)
    assert {"PPO", "DQN", "FIFO", "Naor", "IL-O", "TL"} <= set(table.policy)
    assert (table.timesteps == 64).all() and table.command.str.contains("--timesteps 64").all()
    runs = pd.read_csv(tmp_path / "deep-rl-runs.csv")
    assert len(runs) == 2 * 2 * 2  # algorithms, seeds, metrics
