"""Tests of balking.exact.optimal: against the simulator, a brute force over all deterministic
Markov policies with an independent evaluator, every fixed policy and the learners."""

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from balking import (AlwaysBalk, AlwaysJoin, IndependentLearners, NaorPolicy, RandomPolicy,
                     Scenario, TeamLearner, evaluate, train)
from balking.exact.optimal import policy_value, queue_only, solve

VARIANTS = [(reading, nq) for reading in ("literal", "rates") for nq in ("system", "queue")]
OBJECTIVES = {"team_reward": 1.0, "idle_time": -1.0, "wait_time": -1.0}
"""Each objective and its sense (+1 maximised), in the order of the evaluator's columns."""
METRICS = tuple(OBJECTIVES)
FIXED = [AlwaysJoin(), AlwaysBalk(), NaorPolicy(), RandomPolicy(0.5)]


def paper(reading, nq_counts="system"):
    return queue_only(Scenario(reading=reading, nq_counts=nq_counts))


# Small problems (both actions optimal somewhere in every variant and objective): two
# boats and two event types, and three boats and one event type, with two decisions.
TINY = queue_only(Scenario(n_boats=2, n_locations=2, lam=0.6, mu=0.9, episode_events=2,
                           event_names=("E1", "E2"), p_fail=(0.8, 0.05),
                           event_mix=(0.4, 0.6), repair_factor=3.0))
TINY_ONE = replace(TINY, n_boats=3, n_locations=3, mu=0.5, event_names=("E1",),
                   p_fail=(0.3,), event_mix=(1.0,), repair_factor=4.0)


class Expectimax:
    """An independent exact evaluator of deterministic Markov policies, many at once.

    A policy is a boolean array join[d - 1, c, e] over the contents c (tuples, in
    `states`). The next decision's content is the absorption distribution of the content
    chain (services transient, an event absorbing: at rate lam while a boat works, or lam
    per working boat / n_boats with "per-boat"), solved as a linear system. `order` lists
    the contents as strings, head first, in the order of solve()'s arrays. Values are
    (team reward, idle time, waiting time): a request waits for the mean services of the
    requests ahead of it, and idles that plus its own.
    """

    def __init__(self, s, order):
        self.s = s
        self.all = [c for k in range(s.n_boats + 1) for c in itertools.product("SR", repeat=k)]
        self.states = [tuple(c) for c in order]
        assert sorted(self.states) == sorted(c for c in self.all if len(c) < s.n_boats)
        where = {c: i for i, c in enumerate(self.all)}
        T = np.zeros((len(self.all), len(self.all)))
        B = np.zeros((len(self.all), len(self.states)))
        for i, c in enumerate(self.all):
            working = s.n_boats - len(c)
            event = s.lam * (working / s.n_boats if s.event_process == "per-boat"
                             else float(working > 0))
            service = 0.0 if not c else s.mu / (s.repair_factor if c[0] == "R" else 1.0)
            if event:
                B[i, self.states.index(c)] = event / (event + service)
            if service:
                T[i, where[c[1:]]] = service / (event + service)
        self.A = np.linalg.solve(np.eye(len(self.all)) - T, B)
        self.stay = [where[c] for c in self.states]
        self.joined = [where[c + ("S",)] for c in self.states]
        self.failed = [where[c + ("R",)] for c in self.states]
        mean = {"S": 1 / s.mu, "R": s.repair_factor / s.mu}
        wait = np.array([sum(mean[k] for k in c) for c in self.states])
        n_q = np.array([self.n_q(c) for c in self.states])
        self.r_join = np.stack([s.reward_join(n_q), wait + mean["S"], wait], -1)[:, None, :]
        self.r_fail = np.stack([s.reward_fail(n_q), wait + mean["R"], wait], -1)[:, None, :]
        self.p = np.asarray(s.p_fail)[:, None]

    def n_q(self, c):
        return len(c) if self.s.nq_counts == "system" else max(len(c) - 1, 0)

    def values(self, join):
        """V[policy, d - 1, c, e, (reward, idle, wait)] of the rest of the episode."""
        s = self.s
        V = np.zeros(join.shape + (3,))
        W = np.zeros((join.shape[0], len(self.all), 3))
        for d in range(s.episode_events):
            q_join = self.r_join + W[:, self.joined, None, :]
            q_balk = (self.p * (self.r_fail + W[:, self.failed, None, :])
                      + (1 - self.p) * (np.array([s.R_T, 0.0, 0.0]) + W[:, self.stay, None, :]))
            V[:, d] = np.where(join[:, d, ..., None], q_join, q_balk)
            W = np.einsum("xc,pcek,e->pxk", self.A, V[:, d], np.asarray(s.event_mix))
        return V

    def start(self, V):
        """(reward, idle, wait) of each policy's episode."""
        return np.einsum("pek,e->pk", V[:, -1, 0], np.asarray(self.s.event_mix))

    def all_policies(self):
        shape = (self.s.episode_events, len(self.states), self.s.n_events)
        bits = np.arange(2 ** math.prod(shape))[:, None] >> np.arange(math.prod(shape))
        return (bits & 1).astype(bool).reshape((-1,) + shape)


@pytest.mark.parametrize("reading,nq_counts", VARIANTS)
@pytest.mark.parametrize("policy", FIXED, ids=lambda p: p.name)
def test_policy_value_matches_simulator(policy, reading, nq_counts):
    """Exact team reward, idle and waiting time vs the simulator's means, within 4 SEM."""
    s = paper(reading, nq_counts)
    exact = policy_value(s, policy.join_table(s), METRICS)
    frame = evaluate(s, policy, episodes=4000, seeds=[0, 1])
    for metric, value in zip(METRICS, exact):
        mean, sem = frame[metric].mean(), frame[metric].sem()
        assert sem > 0
        assert abs(mean - value) <= 4 * sem, (metric, mean, sem, value)


@pytest.mark.parametrize("policy", [AlwaysBalk(), NaorPolicy(), RandomPolicy(0.5)],
                         ids=lambda p: p.name)
def test_a_non_uniform_event_mix_matches_the_simulator(policy):
    """With most events of the type that fails most (mix 0.6, 0.3, 0.1 over p_fail 0.9,
    0.4, 0.2) the exact values still match the simulator (4 SEM), and their team reward
    differs from that of the uniform mix by more than 10 SEM: a mix ignored on either
    side fails the comparison."""
    s = replace(paper("literal"), event_mix=(0.6, 0.3, 0.1))
    exact = policy_value(s, policy.join_table(s), METRICS)
    frame = evaluate(s, policy, episodes=4000, seeds=[0, 1])
    for metric, value in zip(METRICS, exact):
        mean, sem = frame[metric].mean(), frame[metric].sem()
        assert sem > 0
        assert abs(mean - value) <= 4 * sem, (metric, mean, sem, value)
    uniform = paper("literal")
    assert uniform.event_mix != s.event_mix
    exact_uniform = policy_value(uniform, policy.join_table(uniform), ("team_reward",))[0]
    assert abs(exact_uniform - exact[0]) > 10 * frame.team_reward.sem()


@pytest.mark.parametrize("policy", [AlwaysJoin(), NaorPolicy()], ids=lambda p: p.name)
def test_per_boat_events_match_the_simulator(policy):
    """With a clock per working boat the exact values still match the simulator (4 SEM),
    and differ from those of the team's clock by more than 10 SEM in idle time."""
    s = replace(paper("literal"), event_process="per-boat")
    exact = policy_value(s, policy.join_table(s), METRICS)
    frame = evaluate(s, policy, episodes=4000, seeds=[0, 1])
    for metric, value in zip(METRICS, exact):
        assert abs(frame[metric].mean() - value) <= 4 * frame[metric].sem(), metric
    team = policy_value(paper("literal"), policy.join_table(s), ("idle_time",))[0]
    assert abs(team - exact[1]) > 10 * frame.idle_time.sem()


@pytest.mark.parametrize("objective", METRICS)
@pytest.mark.parametrize("reading,nq_counts", VARIANTS)
@pytest.mark.parametrize("tiny", [TINY, TINY_ONE, replace(TINY, event_process="per-boat")],
                         ids=["two-types", "one-type", "per-boat"])
def test_optimum_is_the_best_markov_policy(tiny, reading, nq_counts, objective):
    """The best over all deterministic Markov policies for the objective (each evaluated
    exactly by the independent evaluator) equals the backward induction at every state,
    to 1e-9, and every optimiser takes the optimal action wherever the two Q-values
    differ; the solution's reward, idle and waiting times are those of its policy."""
    s = replace(tiny, reading=reading, nq_counts=nq_counts)
    sol = solve(s, objective)
    sense, column = OBJECTIVES[objective], METRICS.index(objective)
    ex = Expectimax(s, sol.contents)
    policies = ex.all_policies()
    V = sense * ex.values(policies)[..., column]
    best = V.max(axis=0)
    np.testing.assert_allclose(best, np.maximum(sense * sol.q_join, sense * sol.q_balk),
                               rtol=0, atol=1e-9)
    strict = np.abs(sol.q_join - sol.q_balk) > 1e-9
    assert sol.join[strict].any() and not sol.join[strict].all()
    optimisers = np.all(V >= best - 1e-9, axis=(1, 2, 3))
    assert optimisers.any()
    assert (policies[optimisers][:, strict] == sol.join[strict]).all()
    np.testing.assert_allclose(sense * ex.start(ex.values(policies[optimisers]))[:, column],
                               sense * ex.start(ex.values(sol.join[None]))[0, column],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(ex.start(ex.values(sol.join[None]))[0],
                               (sol.value, sol.idle_time, sol.wait_time), rtol=0, atol=1e-9)


def test_the_objectives_have_different_optima():
    """In the paper's queue-only problem the idle-optimal policy idles less than the
    reward-optimal one and earns less, each by more than 1 %, and the wait-optimal one
    waits least (literal reading)."""
    s = paper("literal")
    reward, idle, wait = solve(s), solve(s, "idle_time"), solve(s, "wait_time")
    assert idle.idle_time < 0.99 * reward.idle_time
    assert reward.value > idle.value + 0.01 * abs(idle.value)
    assert wait.wait_time <= idle.wait_time and wait.wait_time < reward.wait_time


@pytest.mark.parametrize("reading,nq_counts", VARIANTS)
def test_evaluators_agree(reading, nq_counts):
    """The independent evaluator and policy_value agree on the fixed deterministic
    policies, of the tiny problem and of the paper's, to 1e-9."""
    for s in (replace(TINY, reading=reading, nq_counts=nq_counts), paper(reading, nq_counts)):
        ex = Expectimax(s, solve(s).contents)
        n_q = np.array([ex.n_q(c) for c in ex.states])
        for policy in FIXED[:3]:
            table = policy.join_table(s)
            join = np.broadcast_to(table.T[n_q].astype(bool),
                                   (s.episode_events, len(n_q), s.n_events))
            np.testing.assert_allclose(policy_value(s, table, METRICS),
                                       ex.start(ex.values(join[None]))[0], rtol=0, atol=1e-9)


@pytest.mark.parametrize("reading,nq_counts", VARIANTS)
def test_optimum_beats_fixed_policies(reading, nq_counts):
    """solve().value >= the exact value of every fixed policy (to float rounding, 1e-9)
    and of 50 random join tables (seed 7), half of them deterministic."""
    s = paper(reading, nq_counts)
    best = solve(s).value
    rng = np.random.default_rng(7)
    shape = (s.n_events, s.n_boats + 1)
    tables = [p.join_table(s) for p in FIXED]
    tables += [rng.random(shape) for _ in range(25)]
    tables += [rng.integers(0, 2, shape).astype(float) for _ in range(25)]
    values = [policy_value(s, t)[0] for t in tables]
    assert best >= max(values) - 1e-9
    assert best > min(values)


@pytest.mark.parametrize("reading", ["literal", "rates"])
def test_optimum_bounds_the_learners(reading):
    """Each learner (2000 training episodes x 4 seeds, 200 greedy test episodes a seed)
    has a test mean team reward <= the optimum + 3 SEM (its estimate is noisy)."""
    s = paper(reading)
    best = solve(s).value
    for learner in (TeamLearner(), IndependentLearners(observe_queue=False),
                    IndependentLearners(observe_queue=True)):
        train(s, learner, 2000, seeds=4, progress=False)
        reward = evaluate(s, learner, episodes=200, progress=False)["team_reward"]
        assert best >= reward.mean() - 3 * reward.sem(), learner.name


def test_last_decision_is_myopic():
    """With one decision left, Q-values are the immediate expected rewards."""
    s = paper("literal")
    sol = solve(s)
    frame = sol.policy_frame()
    assert len(frame) == s.episode_events * (2**s.n_boats - 1) * s.n_events
    assert frame.content.str.len().max() == s.n_boats - 1
    assert (frame.n_q == frame.content.str.len()).all()
    last = frame[frame.decisions_left == 1]
    p = np.asarray(s.p_fail)[last.event]
    np.testing.assert_allclose(last.q_join, [s.reward_join(n) for n in last.n_q], atol=1e-12)
    np.testing.assert_allclose(
        last.q_balk, p * np.array([s.reward_fail(n) for n in last.n_q]) + (1 - p) * s.R_T,
        atol=1e-12)
    assert ((frame.action == "join") == (frame.q_join >= frame.q_balk)).all()
    assert set(frame.action) == {"join", "balk"}


def test_ties_go_to_join():
    """One decision, no failure and R_T = R_S - t_serv (exact in binary): an exact tie,
    resolved to Join, whose idle time 1 / mu counts."""
    s = replace(TINY, reading="rates", mu=0.5, R_S=0.75, R_T=0.25, p_fail=(0.0, 0.0),
                episode_events=1)
    sol = solve(s)
    assert sol.q_join[0, 0, 0] == sol.q_balk[0, 0, 0]
    assert sol.join[0, 0].all()
    assert sol.idle_time == 2.0


def test_bad_input():
    with pytest.raises(ValueError, match="task_time"):
        solve(Scenario())
    with pytest.raises(ValueError, match="discipline"):
        solve(replace(paper("literal"), discipline="sjf"))
    with pytest.raises(ValueError, match="task_time"):
        policy_value(Scenario(task_time=10.0, discipline="fifo"),
                     AlwaysJoin().join_table(Scenario()))
    with pytest.raises(ValueError, match="n_boats"):
        solve(queue_only(Scenario(n_boats=13, n_locations=13)))
    s = paper("literal")
    with pytest.raises(ValueError, match="join_prob"):
        policy_value(s, np.ones((s.n_events, s.n_boats)))
    with pytest.raises(ValueError, match="join_prob"):
        policy_value(s, np.full((s.n_events, s.n_boats + 1), 1.5))
    with pytest.raises(ValueError, match="objective must be one of"):
        solve(s, "reward")
    with pytest.raises(ValueError, match=r"metrics\[1\] must be one of"):
        policy_value(s, AlwaysJoin().join_table(s), ("idle_time", "idle"))
    with pytest.raises(ValueError, match="metrics must be a non-empty tuple"):
        policy_value(s, AlwaysJoin().join_table(s), "idle_time")
    with pytest.raises(ValueError, match="event_process must be one of"):
        solve(replace(s, event_process="any-boat"))
    with pytest.raises(ValueError, match="n_operators must be 1 for the queue-only"):
        solve(replace(s, n_operators=2))
    assert queue_only(Scenario(discipline="sjf")).task_time == math.inf
    assert queue_only(Scenario(discipline="sjf")).discipline == "fifo"
