"""train and evaluate: the frame, determinism, seed independence, schedules, noise, bad input."""

import dataclasses
import functools
import math
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from balking import (METRICS, AlwaysBalk, AlwaysJoin, IndependentLearners, NaorPolicy, Policy,
                     RandomPolicy, Scenario, TeamLearner, evaluate, train)
from balking.model import kernel as _kernel
from balking.simulation import runners
from balking.model.streams import streams

assert_same = functools.partial(pd.testing.assert_frame_equal, check_exact=True)
"""Frames equal to the last bit (pandas compares floats to 1e-5 by default)."""

LEARNERS = {
    "TL": TeamLearner,
    "IL-U": IndependentLearners,
    "IL-O": lambda: IndependentLearners(observe_queue=True),
}
COLUMNS = ["policy", "seed", "episode", "lam", "mu", *METRICS]


def assert_same_tables(a, b):
    """Two learners hold the same tables (states, values, order) for the same seeds."""
    assert sorted(a.tables) == sorted(b.tables)
    for seed in a.tables:
        assert_same(a.tables[seed].to_frame(), b.tables[seed].to_frame())


def test_frame_layout():
    f = evaluate(Scenario(), NaorPolicy(), episodes=7, seeds=[2, 5])
    assert list(f.columns) == COLUMNS
    assert len(f) == 14 and (f.policy == "naor").all()
    assert f.seed.tolist() == [2] * 7 + [5] * 7 and f.episode.tolist() == list(range(7)) * 2
    for c in ("seed", "episode", "joins", "balks", "failures", "decisions", "max_in_system",
              "tasks_done"):
        assert f[c].dtype == np.int64, c
    assert (f.lam == 0.25).all() and (f.mu == 0.27).all()
    assert evaluate(Scenario(), AlwaysJoin(), episodes=2).seed.nunique() == 30


@pytest.mark.parametrize("which", sorted(LEARNERS))
def test_learners_are_deterministic(which):
    s = Scenario()
    a, b = LEARNERS[which](), LEARNERS[which]()
    assert_same(train(s, a, 200, seeds=[1, 2]), train(s, b, 200, seeds=[1, 2]))
    assert_same_tables(a, b)
    tested = evaluate(s, a, 20)
    assert_same(tested, evaluate(s, b, 20))
    # Evaluating again gives the same: the test stream restarts from the seed.
    assert_same(tested, evaluate(s, a, 20))


@pytest.mark.parametrize("policy", [AlwaysJoin(), RandomPolicy(0.3), NaorPolicy()],
                         ids=lambda p: p.name)
def test_fixed_policies_are_deterministic(policy):
    s = Scenario()
    assert_same(evaluate(s, policy, 50, seeds=[1, 2]),
                                  evaluate(s, policy, 50, seeds=[1, 2]))


def test_different_seeds_differ():
    s = Scenario()
    f = evaluate(s, RandomPolicy(0.5), 20, seeds=[1, 2])
    one, two = (f[f.seed == k][list(METRICS)].reset_index(drop=True) for k in (1, 2))
    assert not one.equals(two)
    a, b = IndependentLearners(observe_queue=True), IndependentLearners(observe_queue=True)
    train(s, a, 100, seeds=[1])
    train(s, b, 100, seeds=[2])
    assert not np.array_equal(a.tables[1].Q, b.tables[2].Q)


def seed_rows(frame, seed):
    return frame[frame.seed == seed].reset_index(drop=True)


@pytest.mark.parametrize("which", sorted(LEARNERS))
def test_a_seed_does_not_depend_on_the_others(which):
    s = Scenario()
    alone, together = LEARNERS[which](), LEARNERS[which]()
    learned_alone = train(s, alone, 200, seeds=[3])
    learned_together = train(s, together, 200, seeds=[1, 2, 3])
    assert_same(learned_alone, seed_rows(learned_together, 3))
    assert_same(alone.tables[3].to_frame(), together.tables[3].to_frame())
    assert_same(evaluate(s, alone, 20),
                                  seed_rows(evaluate(s, together, 20), 3))
    assert_same(evaluate(s, together, 20, seeds=[3]),
                                  seed_rows(evaluate(s, together, 20), 3))


def test_a_fixed_policys_seed_does_not_depend_on_the_others():
    s = Scenario()
    assert_same(evaluate(s, AlwaysBalk(), 30, seeds=[3]),
                                  seed_rows(evaluate(s, AlwaysBalk(), 30, seeds=[1, 2, 3]), 3))


def learn_and_test():
    """TL and IL-O trained on seeds 1 and 2, then tested: frames and tables."""
    out = {}
    for learner in (TeamLearner(), IndependentLearners(observe_queue=True)):
        learned = train(Scenario(), learner, 100, seeds=[1, 2])
        out[learner.name] = (learned, evaluate(Scenario(), learner, 20),
                             {s: t.to_frame() for s, t in learner.tables.items()})
    return out


FRESH_RUN = """
import pickle, sys
sys.path.insert(0, sys.argv[1])
from test_runners import learn_and_test
with open(sys.argv[2], "wb") as f:
    pickle.dump(learn_and_test(), f)
"""


@pytest.mark.slow
def test_a_fresh_process_gives_the_same(tmp_path):
    """Training then evaluating here, after everything else this session ran, gives what
    a new interpreter gives (no state is carried between runs)."""
    path = tmp_path / "fresh.pkl"
    subprocess.run([sys.executable, "-c", FRESH_RUN, str(Path(__file__).parent), str(path)],
                   check=True, timeout=300)
    with open(path, "rb") as f:
        fresh = pickle.load(f)
    here = learn_and_test()
    assert sorted(here) == sorted(fresh) == ["IL-O", "TL"]
    for name, (learned, tested, tables) in here.items():
        assert_same(learned, fresh[name][0])
        assert_same(tested, fresh[name][1])
        for seed, table in tables.items():
            assert_same(table, fresh[name][2][seed])


@pytest.mark.parametrize("which", list(LEARNERS))
def test_the_chunks_of_a_progress_bar_change_nothing(monkeypatch, which):
    """With a bar, a seed's episodes run in calls of CHUNK decisions between its updates;
    without one, in a single call: the same frames and tables to the last bit."""
    monkeypatch.setattr(runners, "CHUNK", 7 * Scenario().episode_events)
    s, chunked, whole = Scenario(), LEARNERS[which](), LEARNERS[which]()
    assert_same(train(s, chunked, 50, seeds=[1, 2], progress=True),
                train(s, whole, 50, seeds=[1, 2], progress=False))
    assert_same_tables(chunked, whole)
    assert_same(evaluate(s, chunked, 30, progress=True), evaluate(s, whole, 30, progress=False))
    assert_same(evaluate(s, NaorPolicy(), 30, seeds=[4], progress=True),
                evaluate(s, NaorPolicy(), 30, seeds=[4], progress=False))


def short_runs():
    """A few episodes of every kind of loop: TL and IL-O trained on seed 1 and tested, a
    fixed policy under SJF with events striking any boat."""
    out = {}
    for learner in (TeamLearner(), IndependentLearners(observe_queue=True)):
        out[learner.name] = (train(Scenario(), learner, 6, seeds=[1]),
                             evaluate(Scenario(), learner, 3))
    sjf = Scenario(discipline="sjf", event_process="any-boat")
    out["sjf"] = (evaluate(sjf, RandomPolicy(0.5), 4, seeds=[2]),)
    return out


JIT_OFF_RUN = FRESH_RUN.replace("learn_and_test", "short_runs")


@pytest.mark.slow
def test_with_the_jit_off_the_kernel_runs_as_python_and_gives_the_same(tmp_path):
    """NUMBA_DISABLE_JIT=1 (numba's switch for debugging) runs the kernel's functions as
    Python: slowly, to the same numbers as the compiled kernel."""
    path = tmp_path / "python.pkl"
    subprocess.run([sys.executable, "-c", JIT_OFF_RUN, str(Path(__file__).parent), str(path)],
                   check=True, timeout=300, env={**os.environ, "NUMBA_DISABLE_JIT": "1"})
    with open(path, "rb") as f:
        python = pickle.load(f)
    compiled = short_runs()
    assert sorted(python) == sorted(compiled) == ["IL-O", "TL", "sjf"]
    for name, frames in compiled.items():
        for frame, as_python in zip(frames, python[name], strict=True):
            assert_same(frame, as_python)


def test_schedule_changes_mu_from_its_episode():
    schedule = Scenario().changed(50, mu=0.37)
    il_o = IndependentLearners(observe_queue=True)
    learned = train(schedule, il_o, 100, seeds=[0, 1])
    for f in (learned, evaluate(schedule, il_o, 100), evaluate(schedule, AlwaysJoin(), 100, [0])):
        assert (f.mu[f.episode < 50] == 0.27).all() and (f.mu[f.episode >= 50] == 0.37).all()
        assert (f.lam == 0.25).all()


def test_schedule_reaches_the_reward_and_the_service():
    """The first join earns the phase's reward_join(0); services have the phase's mean."""
    s = Scenario(episode_events=1, task_time=math.inf)
    schedule = s.changed(500, mu=0.37)
    f = evaluate(schedule, AlwaysJoin(), 1000, seeds=[0])
    before, after = f[f.episode < 500], f[f.episode >= 500]
    assert (before.team_reward == s.reward_join(0)).all()
    assert (after.team_reward == schedule.at(500).reward_join(0)).all()
    # One Exp(mu) service an episode: 500 draws give a relative standard error of 4.5 %;
    # 1/0.27 and 1/0.37 are 6-8 standard errors apart; allow 4.
    for part, mu in ((before, 0.27), (after, 0.37)):
        assert part.service_time.mean() == pytest.approx(1 / mu, rel=4 / math.sqrt(500))


def test_schedule_of_the_event_mix(assert_proportion):
    schedule = Scenario(task_time=math.inf).changed(200, event_mix=(1.0, 0.0, 0.0))
    f = evaluate(schedule, AlwaysBalk(), 400, seeds=[0])
    before, after = f[f.episode < 200], f[f.episode >= 200]
    assert_proportion(before.failures.sum(), before.balks.sum(), 0.5)
    assert_proportion(after.failures.sum(), after.balks.sum(), 0.9)


def test_a_learner_trained_on_another_shape_is_refused():
    il_o = IndependentLearners(observe_queue=True)
    train(Scenario(), il_o, 5, seeds=[0])
    with pytest.raises(ValueError, match="shape"):
        evaluate(Scenario(n_boats=4, n_locations=24), il_o)
    with pytest.raises(ValueError, match="shape"):
        train(Scenario(n_boats=4, n_locations=24), il_o, 5, seeds=[0])


@pytest.mark.parametrize("a", [0.1, 0.5])
def test_noise_on_the_generating_rates(a):
    s = Scenario()
    f = evaluate(s, AlwaysJoin(), episodes=300, seeds=[0, 1], noise=a)
    for rate, nominal in (("lam", s.lam), ("mu", s.mu)):
        factor = f[rate] / nominal - 1
        assert factor.between(-a, a).all()
        # 600 uniform draws: each end of [-a, a] is approached within a / 50 (the chance
        # of missing it is (1 - 1/100)^600 ~ 0.2 %).
        assert factor.min() < -0.98 * a and factor.max() > 0.98 * a
        assert f[rate].nunique() == len(f)
    # lam and mu get independent factors: correlation within 5 standard errors (1/sqrt(600)).
    assert abs(np.corrcoef(f.lam, f.mu)[0, 1]) < 5 / math.sqrt(len(f))


def test_noise_zero_is_nominal():
    s = Scenario()
    f = evaluate(s, AlwaysJoin(), episodes=30, seeds=[0], noise=0.0)
    assert (f.lam == s.lam).all() and (f.mu == s.mu).all()
    assert_same(f, evaluate(s, AlwaysJoin(), episodes=30, seeds=[0]))


def test_noise_drives_the_simulation_not_the_reward():
    """With a = 0.5 the reward keeps the nominal rates, while each service is Exp(mu_e)
    of its own episode: E[service * mu_e] = 1, where the nominal mu would give
    E[mu / mu_e] = ln 3 = 1.099."""
    s = Scenario(episode_events=1, task_time=math.inf)
    f = evaluate(s, AlwaysJoin(), episodes=20_000, seeds=[0], noise=0.5)
    assert (f.team_reward == s.reward_join(0)).all()
    scaled = f.service_time * f.mu
    # A unit exponential: standard error 1/sqrt(20 000) = 0.007; 5 of them is 0.035.
    assert scaled.mean() == pytest.approx(1.0, abs=5 / math.sqrt(len(f)))


def test_noise_for_a_learner():
    il_o = IndependentLearners(observe_queue=True)
    train(Scenario(), il_o, 20, seeds=[0])
    f = evaluate(Scenario(), il_o, 20, noise=0.2)
    assert f.mu.between(0.27 * 0.8, 0.27 * 1.2).all() and f.mu.nunique() == 20


@pytest.mark.parametrize("noise", [-0.1, 1.0, 1.5, math.nan])
def test_bad_noise(noise):
    with pytest.raises(ValueError, match="^noise must"):
        evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0], noise=noise)


@pytest.mark.parametrize("episodes", [0, -3, 2.5])
def test_bad_episodes(episodes):
    il_o = IndependentLearners()
    with pytest.raises(ValueError, match="^episodes must"):
        train(Scenario(), il_o, episodes, seeds=[0])
    train(Scenario(), il_o, 1, seeds=[0])
    for policy in (il_o, AlwaysJoin()):
        with pytest.raises(ValueError, match="^episodes must"):
            evaluate(Scenario(), policy, episodes, seeds=[0])


BAD_SEEDS = [0, -2, [], [-1], [1, 1], 2.0, [1.5], "12", [True], True]


@pytest.mark.parametrize("seeds", BAD_SEEDS)
def test_bad_seeds(seeds):
    with pytest.raises(ValueError, match="^seeds must"):
        train(Scenario(), IndependentLearners(), 2, seeds=seeds)
    with pytest.raises(ValueError, match="^seeds must"):
        evaluate(Scenario(), AlwaysJoin(), 2, seeds=seeds)


def test_evaluating_an_untrained_learner():
    with pytest.raises(ValueError, match="not been trained"):
        evaluate(Scenario(), TeamLearner())


def test_evaluating_seeds_not_trained():
    tl = TeamLearner()
    train(Scenario(), tl, 2, seeds=[0, 1])
    with pytest.raises(ValueError, match=r"^seeds \[2\] were not trained"):
        evaluate(Scenario(), tl, seeds=[1, 2])


@pytest.mark.parametrize("p_join", [-0.1, 1.1, math.nan])
def test_bad_random_policy(p_join):
    with pytest.raises(ValueError, match="^p_join must"):
        RandomPolicy(p_join)


def test_policies_on_one_seed_meet_the_same_environment():
    """Common random numbers: a join and a failure enqueue a request of the same length
    (repair_factor = 1), so always-join and always-balk-and-fail run the same trajectory
    on the same seed, decision for decision; only the rewards differ."""
    s = Scenario(repair_factor=1.0, p_fail=(1.0, 1.0, 1.0))
    join, balk = evaluate(s, AlwaysJoin(), 40, seeds=[3, 8]), evaluate(s, AlwaysBalk(), 40,
                                                                     seeds=[3, 8])
    same = ["idle_time", "wait_time", "service_time", "mission_time", "max_in_system",
            "tasks_done", "decisions", "mean_queue"]
    assert_same(join[same], balk[same])
    assert (join.joins == balk.failures).all()
    assert not np.allclose(join.team_reward, balk.team_reward)


def test_noise_levels_share_their_uniforms():
    """The noise factor of an episode is 1 + a (2u - 1) with the same u at every level."""
    s = Scenario()
    small, large = (evaluate(s, AlwaysJoin(), 50, seeds=[1], noise=a) for a in (0.1, 0.3))
    for rate, nominal in (("lam", 0.25), ("mu", 0.27)):
        np.testing.assert_allclose(large[rate] - nominal, 3 * (small[rate] - nominal),
                                   rtol=1e-9, atol=1e-15)


def test_a_noise_level_as_a_standard_deviation(assert_mean):
    """noise_scale="stdev": the factor's standard deviation is the level."""
    f = evaluate(Scenario(), AlwaysJoin(), 2000, seeds=[0, 1], noise=0.2, noise_scale="stdev")
    factors = f.lam / 0.25
    assert factors.between(1 - 0.2 * 3**0.5, 1 + 0.2 * 3**0.5).all()
    assert factors.std() == pytest.approx(0.2, rel=0.05)


def test_exploration_draws_do_not_move_the_environment():
    """The agent's draws come from their own stream: a greedy learner that breaks ties
    at random and one that always joins meet the same first event of every episode."""
    s = Scenario(episode_events=1, task_time=math.inf, p_fail=(1.0, 1.0, 1.0),
                 repair_factor=1.0)
    coin, join = (IndependentLearners(epsilon=0.0, ties=t) for t in ("random", "join"))
    a, b = train(s, coin, 300, seeds=[2]), train(s, join, 300, seeds=[2])
    assert (a.joins != b.joins).any()
    np.testing.assert_array_equal(a.idle_time, b.idle_time)


@dataclasses.dataclass(frozen=True)
class FlatRewards(Scenario):
    """A scenario whose reward ignores the queue: one edit, in the Scenario only."""

    def reward_join(self, n_q):
        return self.R_S - 0.0 * np.asarray(n_q)

    def reward_fail(self, n_q):
        return self.R_F + 0.0 * np.asarray(n_q)


def test_the_simulator_takes_the_scenarios_own_reward():
    s = FlatRewards(p_fail=(1.0, 1.0, 1.0))
    join, fail = evaluate(s, AlwaysJoin(), 20, seeds=[0]), evaluate(s, AlwaysBalk(), 20,
                                                                    seeds=[0])
    assert (join.mean_queue > 0).any()
    np.testing.assert_array_equal(join.team_reward, s.R_S * join.decisions)
    np.testing.assert_array_equal(fail.team_reward, s.R_F * fail.decisions)


class BadTable(Policy):
    def __init__(self, table):
        self.table = table

    def join_table(self, scenario):
        return self.table


@pytest.mark.parametrize("table, match", [
    (np.ones((1, 1)), "must have shape"),
    (np.ones((3, 6, 2)), "must have shape"),
    (np.full((3, 6), np.nan), r"probabilities in \[0, 1\]"),
    (np.full((3, 6), 7.0), r"probabilities in \[0, 1\]"),
    (-np.ones((3, 7, 6)), r"probabilities in \[0, 1\]"),
])
def test_a_fixed_policys_table_is_checked_against_the_scenario(table, match):
    with pytest.raises(ValueError, match=f"join_table {match}|join_table must hold {match}"):
        evaluate(Scenario(), BadTable(table), 5, seeds=[0])


def test_a_table_by_event_tasks_and_queue_is_read_as_such():
    """A (event, tasks, N_q) table: join only with 6 tasks left (the first task)."""
    table = np.zeros((3, 7, 6))
    table[:, 6, :] = 1.0
    f = evaluate(Scenario(), BadTable(table), 200, seeds=[0])
    joined_early = evaluate(Scenario(), AlwaysJoin(), 200, seeds=[0])
    assert 0 < f.joins.sum() < joined_early.joins.sum()


def test_a_policy_blind_to_the_tasks_gives_what_its_table_by_tasks_gives():
    """Such a policy runs on a table without the tasks, and the loop does not count the
    deciding boat's tasks; its numbers are those of the same table by (event, tasks, N_q)."""
    s = Scenario()
    join = np.random.default_rng(3).uniform(0.2, 0.9, (3, 6))  # the agent's draws matter
    got = evaluate(s, BadTable(join), 200, seeds=[4])
    by_tasks = np.ascontiguousarray(np.broadcast_to(join[:, None, :], (3, 7, 6)))
    table = _kernel.dense_table(by_tasks.size, 1, 0.0)
    table.Q[:, _kernel.JOIN] = by_tasks.reshape(-1)
    spec = _kernel.Spec(np.array([0, 7 * 6, 6, 1], np.int64), 0, 7, 0)
    out, _ = runners._run(_kernel.environment(s), runners._Decider(table, spec, _kernel.FIXED,
                                                                   False, 0),
                          np.zeros(200, np.int64), np.ones((200, 2)), streams(4, "test"),
                          lambda n: None)
    assert np.array_equal(got[list(METRICS)].to_numpy(float), out)


def test_a_change_beyond_the_run_is_refused():
    late = Scenario().changed(10**6, mu=0.37)
    with pytest.raises(ValueError, match="would never apply"):
        train(late, IndependentLearners(), 100, seeds=[0])
    with pytest.raises(ValueError, match="would never apply"):
        evaluate(late, AlwaysJoin(), 100, seeds=[0])


def test_a_run_too_large_for_memory_is_refused_before_it_starts():
    with pytest.raises(ValueError, match="GiB for the result table"):
        train(Scenario(), IndependentLearners(), 10**9, seeds=[0])


def test_training_further_on_another_scenario_is_refused():
    learner = IndependentLearners(observe_queue=True)
    train(Scenario(), learner, 20, seeds=[0])
    train(Scenario(mu=0.3), learner, 20, seeds=[0])  # mu may change, as in a schedule
    with pytest.raises(ValueError, match="trained with other reading"):
        train(Scenario(reading="rates"), learner, 20, seeds=[0])
    evaluate(Scenario(reading="rates"), learner, 5)  # testing elsewhere is allowed


def test_a_setting_assigned_after_construction_is_checked():
    learner = IndependentLearners()
    learner.alpha = 50.0
    with pytest.raises(ValueError, match=r"alpha must be a learning rate in \(0, 1\]"):
        train(Scenario(), learner, 5, seeds=[0])


def test_a_sparse_table_too_large_for_memory_is_refused():
    s = Scenario(n_boats=1000, n_locations=1000, episode_events=10**7)
    with pytest.raises(ValueError, match="would need .* of memory"):
        train(s, TeamLearner(), 1, seeds=[0])
