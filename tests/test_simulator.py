"""The simulator against queueing theory, exact rewards and invariants.

With tasks that never end (task_time = inf) the number of requests in the system is a
birth-death chain: births at rate lam while some boat is in autonomy (fewer than n_boats
requests), deaths at the service rate. Always joining makes it M/M/1/K with K = n_boats;
a threshold policy without failures makes it Naor's M/M/1/(k+1); always balking makes
the repairs an M/M/1/K queue with arrival rate lam * sum(event_mix * p_fail) and service
rate mu / repair_factor. Each long episode of one seed is one replicate; the standard
error of a mean over replicates sets the tolerances (see conftest.assert_mean).
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from balking import (AlwaysBalk, AlwaysJoin, IndependentLearners, QLearner, RandomPolicy,
                     Scenario, TeamLearner, ThresholdPolicy, evaluate, mm1k, train)
from balking.model.scenario import READING_TERMS

LONG = 200_000
"""Decisions of one long episode: its time averages have relative errors ~0.3 %."""

SEEDS = range(12)
"""Twelve independent long episodes give each mean a standard error (11 degrees of freedom)."""

QUEUES = [(0.25, 0.27, 5), (0.6, 0.3, 3), (0.1, 0.5, 2)]
"""(lam, mu, n_boats): the paper's rates, an overloaded team (rho = 2), a light load."""


def long_run(policy, **fields):
    """One long episode per seed of `policy` on tasks that never end."""
    scenario = Scenario(task_time=math.inf, episode_events=LONG, **fields)
    return evaluate(scenario, policy, episodes=1, seeds=SEEDS)


def seen_at_arrival(q):
    """Distribution of the number in system seen by an admitted arrival: pi_n / (1 - pi_K)."""
    return q.pi[:-1] / q.pi[:-1].sum()


# 5 standard errors (assert_mean's default) for every comparison below: a false alarm
# has probability 4e-4 per check under the t distribution with 11 degrees of freedom.

@pytest.mark.parametrize("lam, mu, n_boats", QUEUES)
def test_always_join_is_mm1k(lam, mu, n_boats, assert_mean):
    q = mm1k(lam, mu, n_boats)
    f = long_run(AlwaysJoin(), lam=lam, mu=mu, n_boats=n_boats, n_locations=n_boats)
    assert (f.decisions == LONG).all() and (f.joins == LONG).all()
    assert_mean(f.idle_time / f.mission_time, q.L)
    assert_mean(f.idle_time / f.joins, q.W)
    assert_mean(f.wait_time / f.joins, q.Wq, max_rel_se=0.02)
    assert_mean(f.mean_queue, np.arange(n_boats) @ seen_at_arrival(q))
    assert (f.max_in_system == n_boats).all()


@pytest.mark.parametrize("c", [2, 3])
@pytest.mark.parametrize("lam, mu, n_boats", QUEUES + [(1.0, 0.27, 5)])
def test_always_join_with_c_operators_is_mmck(lam, mu, n_boats, c, assert_mean):
    """Events strike working boats at rate lam while one works: with c operators always
    joining is M/M/c/K, K = n_boats; the events lost while every boat waits are the
    blocked arrivals, a share pi_K of them."""
    pi = mmck(lam, mu, c, n_boats)
    k = np.arange(n_boats + 1)
    L, blocked = k @ pi, pi[-1]
    W = L / (lam * (1 - blocked))
    Wq = (np.maximum(k - c, 0) @ pi) / (lam * (1 - blocked))
    f = long_run(AlwaysJoin(), lam=lam, mu=mu, n_boats=n_boats, n_locations=n_boats,
                 n_operators=c)
    assert (f.joins == LONG).all()
    assert_mean(f.idle_time / f.mission_time, L, n_se=3)
    assert_mean(f.idle_time / f.joins, W, n_se=3)
    if Wq > 0.01 * W:
        assert_mean(f.wait_time / f.joins, Wq, max_rel_se=0.03, n_se=3)
    assert_mean(f.mean_queue, k[:-1] @ pi[:-1] / (1 - blocked), n_se=3)
    if blocked > 0.05:  # the share of events that find every boat waiting
        assert_mean(1 - f.joins / (lam * f.mission_time), blocked, max_rel_se=0.03, n_se=3)


@pytest.mark.parametrize("lam, mu, n_boats", QUEUES)
def test_queue_convention_sees_only_the_waiting(lam, mu, n_boats, assert_mean):
    q = mm1k(lam, mu, n_boats)
    system = long_run(AlwaysJoin(), lam=lam, mu=mu, n_boats=n_boats, n_locations=n_boats)
    queue = long_run(AlwaysJoin(), lam=lam, mu=mu, n_boats=n_boats, n_locations=n_boats,
                     nq_counts="queue")
    # What a boat observes does not change what always-join does: same trajectory.
    assert (queue.idle_time == system.idle_time).all()
    waiting = np.maximum(np.arange(n_boats) - 1, 0)
    assert_mean(queue.mean_queue, waiting @ seen_at_arrival(q), max_rel_se=0.02)


@pytest.mark.parametrize("k", [0, 1, 2])
def test_threshold_policy_is_naors_queue(k, assert_mean):
    """Join iff N_q <= k, balks never fail: M/M/1/(k+1), balking with prob pi_{k+1}."""
    q = mm1k(0.25, 0.27, k + 1)
    f = long_run(ThresholdPolicy((k, k, k)), p_fail=(0.0, 0.0, 0.0))
    assert (f.failures == 0).all() and (f.max_in_system == k + 1).all()
    assert_mean(f.balks / f.decisions, q.balk_prob)
    assert_mean(f.idle_time / f.mission_time, q.L)
    assert_mean(f.idle_time / f.joins, q.W)


def test_sjf_waits_less_than_fifo():
    """Serving the shortest request first cuts the mean wait at the paper's load (~12 %)."""
    waits = {}
    for discipline in ("fifo", "sjf"):
        f = long_run(AlwaysJoin(), discipline=discipline)
        waits[discipline] = f.wait_time / f.joins
    gap = waits["fifo"].mean() - waits["sjf"].mean()
    se = math.hypot(*(w.std(ddof=1) / math.sqrt(len(w)) for w in waits.values()))
    # The gap is ~50 of its standard errors; 10 leaves room and still excludes noise.
    assert gap > 10 * se
    assert waits["fifo"].mean() == pytest.approx(mm1k(0.25, 0.27, 5).Wq, rel=0.01)


@pytest.mark.parametrize("repair_factor", [1.0, 2.0, 4.0])
def test_always_balk_repairs_are_mm1k(repair_factor, assert_mean):
    f = long_run(AlwaysBalk(), repair_factor=repair_factor)
    p = float(np.dot(Scenario().event_mix, Scenario().p_fail))
    assert p == pytest.approx(0.5)
    assert (f.joins == 0).all() and (f.balks == LONG).all()
    q = mm1k(0.25 * p, 0.27 / repair_factor, 5)
    assert_mean(f.service_time / f.failures, repair_factor / 0.27)
    assert_mean(f.idle_time / f.failures, q.W)
    assert_mean(f.idle_time / f.mission_time, q.L)


@pytest.mark.parametrize("event_mix, p", [
    ((1 / 3, 1 / 3, 1 / 3), 0.5),
    ((1.0, 0.0, 0.0), 0.9),
    ((0.0, 1.0, 0.0), 0.4),
    ((0.0, 0.0, 1.0), 0.2),
])
def test_balks_fail_with_p_fail(event_mix, p, assert_proportion):
    s = Scenario(task_time=math.inf, event_mix=event_mix)
    f = evaluate(s, AlwaysBalk(), episodes=2000, seeds=[0, 1])
    assert (f.joins == 0).all()
    # The only requests are repairs: service time exactly when something failed.
    assert ((f.service_time > 0) == (f.failures > 0)).all()
    assert (f.max_in_system <= f.failures).all()
    # Each balk fails independently with probability p: 5 binomial standard errors.
    assert_proportion(f.failures.sum(), f.balks.sum(), p)


def test_balks_that_never_fail_request_nothing():
    f = evaluate(Scenario(p_fail=(0.0, 0.0, 0.0)), AlwaysBalk(), episodes=200, seeds=[0])
    assert (f.failures == 0).all() and (f.joins == 0).all()
    assert (f.idle_time == 0).all() and (f.service_time == 0).all()
    assert (f.max_in_system == 0).all()


def test_task_clocks(assert_mean):
    """One boat, three tasks of mean T: it works 3T in all, and is struck 3 lam T times.

    Boats waiting make no progress, so a boat that always joins finishes after its 3T of
    work plus the services of its requests, 3 lam T / mu on average.
    """
    lam, mu, T = 0.25, 0.27, 4.0
    base = dict(n_boats=1, n_locations=3, task_time=T, lam=lam, mu=mu, episode_events=10**6)
    balk = evaluate(Scenario(p_fail=(0.0, 0.0, 0.0), **base), AlwaysBalk(), 4000, seeds=[0])
    join = evaluate(Scenario(**base), AlwaysJoin(), 4000, seeds=[0])
    for f in (balk, join):
        assert (f.tasks_done == 3).all()
        # Episodes are independent: their spread gives the standard error.
        assert_mean(f.decisions, 3 * lam * T, max_rel_se=0.03)
    assert_mean(balk.mission_time, 3 * T, max_rel_se=0.03)
    assert_mean(join.mission_time, 3 * T + 3 * lam * T / mu, max_rel_se=0.03)


def machine_repairman(lam, mu, n, c=1):
    """The finite-source queue M/M/c//n (the machine repairman with c repairmen), each of
    the n - k boats outside the system sending requests at rate lam / n, served at rate
    min(k, c) mu: (L, W, distribution seen at arrivals). pi_k is proportional to
    n! / (n - k)! (lam / (n mu))^k / prod_{j <= k} min(j, c)."""
    k = np.arange(n + 1)
    served = np.minimum(k, c) * mu
    weights = (np.array([math.perm(n, j) for j in k]) * (lam / (n * mu)) ** k
               / np.cumprod(np.maximum(np.minimum(k, c), 1)))
    pi = weights / weights.sum()
    L = k @ pi
    arriving = pi[:-1] * (n - k[:-1])  # arrivals see k with weight pi_k (n - k)
    return L, L / (served @ pi), arriving / arriving.sum()


def mmck(lam, mu, c, K):
    """The M/M/c/K queue (c servers, room for K): the stationary distribution pi, births
    lam while k < K, deaths min(k, c) mu."""
    k = np.arange(K + 1)
    weights = (lam / mu) ** k / np.cumprod(np.maximum(np.minimum(k, c), 1))
    return weights / weights.sum()


def test_the_closed_forms_of_several_servers_reduce_to_one_server_at_c_1():
    q = mm1k(0.6, 0.3, 3)
    np.testing.assert_allclose(mmck(0.6, 0.3, 1, 3), q.pi, rtol=1e-12)
    L, W, _ = machine_repairman(0.25, 0.27, 5, c=5)  # a repairman each: no one waits
    assert W == pytest.approx(1 / 0.27, rel=1e-12)


@pytest.mark.parametrize("c", [1, 2, 3])
@pytest.mark.parametrize("lam, mu, n_boats", QUEUES + [(1.2, 0.27, 6)])
def test_per_boat_clocks_are_the_machine_repairman_queue(lam, mu, n_boats, c, assert_mean):
    """Each working boat with its own clock of rate lam / n_boats: always joining gives
    the finite-source queue with c operators (births (n - k) lam / n, deaths
    min(k, c) mu)."""
    L, W, seen = machine_repairman(lam, mu, n_boats, c)
    f = long_run(AlwaysJoin(), lam=lam, mu=mu, n_boats=n_boats, n_locations=n_boats,
                 event_process="per-boat", n_operators=c)
    assert_mean(f.idle_time / f.mission_time, L, n_se=3)
    assert_mean(f.idle_time / f.joins, W, n_se=3)
    assert_mean(f.mean_queue, np.arange(n_boats) @ seen, n_se=3)


@pytest.mark.parametrize("lam, mu", [(0.1, 0.5), (0.15, 0.27)])
def test_events_that_strike_any_boat_make_an_mm1_queue(lam, mu, assert_mean):
    """Events strike waiting boats too, so always joining leaves the queue uncapped:
    M/M/1, L = rho / (1 - rho), W = 1 / (mu - lam); a boat waits while it has a request
    in the system, so the team idles less than L boats at a time."""
    f = long_run(AlwaysJoin(), lam=lam, mu=mu, event_process="any-boat")
    rho = lam / mu
    assert_mean(f.wait_time / f.joins + f.service_time / f.joins, 1 / (mu - lam),
                max_rel_se=0.02)
    assert_mean(f.mean_queue, rho / (1 - rho), max_rel_se=0.02)
    assert (f.max_in_system > 5).all()
    assert ((f.idle_time / f.mission_time) < rho / (1 - rho)).all()


SCENARIOS = [
    {},
    {"reading": "rates"},
    {"lam": 0.3, "mu": 0.7, "R_F": -3.0},
    {"lam": 0.3, "mu": 0.7, "R_F": -3.0, "reading": "rates"},
    {"reading": "mixed"},
    {"lam": 0.3, "mu": 0.7, "R_F": -3.0, "reading": "times"},
]
def scenario_id(fields):
    return ",".join(f"{k}={v}" for k, v in fields.items()) or "paper"


@pytest.mark.parametrize("fields", SCENARIOS, ids=scenario_id)
def test_first_join_earns_reward_join_0(fields):
    s = Scenario(episode_events=1, task_time=math.inf, **fields)
    f = evaluate(s, AlwaysJoin(), episodes=50, seeds=[0, 1])
    assert (f.team_reward == s.reward_join(0)).all()


@pytest.mark.parametrize("fields", SCENARIOS, ids=scenario_id)
def test_first_failure_earns_reward_fail_0(fields):
    s = Scenario(episode_events=1, task_time=math.inf, p_fail=(1.0, 1.0, 1.0), **fields)
    f = evaluate(s, AlwaysBalk(), episodes=50, seeds=[0, 1])
    assert (f.failures == 1).all()
    assert (f.team_reward == s.reward_fail(0)).all()


@pytest.mark.parametrize("fields", SCENARIOS, ids=scenario_id)
def test_first_safe_balk_earns_R_T(fields):
    s = Scenario(episode_events=1, task_time=math.inf, p_fail=(0.0, 0.0, 0.0), **fields)
    f = evaluate(s, AlwaysBalk(), episodes=50, seeds=[0, 1])
    assert (f.team_reward == s.R_T).all()


@pytest.mark.parametrize("reading, join_0, fail_0", [
    ("literal", 1 - 1 / 0.27, -2 * (1 / 0.27) / 0.25),
    ("rates", 1 - 0.27, -2 * 0.27 / 0.25),
])
def test_simulated_first_rewards_are_the_models(reading, join_0, fail_0):
    """The first rewards that docs/model.md gives for each reading, from the simulator."""
    s = Scenario(episode_events=1, task_time=math.inf, reading=reading)
    join = evaluate(s, AlwaysJoin(), 5, seeds=[0])
    fail = evaluate(dataclasses.replace(s, p_fail=(1.0, 1.0, 1.0)), AlwaysBalk(), 5, seeds=[0])
    np.testing.assert_allclose(join.team_reward, join_0, rtol=1e-12)
    np.testing.assert_allclose(fail.team_reward, fail_0, rtol=1e-12)


@pytest.mark.parametrize("nq_counts", ["system", "queue"])
def test_rewards_use_the_queue_seen(nq_counts):
    """A join's reward and a failure's are linear in N_q, so an episode's mean reward is
    the reward at the mean N_q its decisions saw (up to round-off)."""
    s = Scenario(nq_counts=nq_counts, p_fail=(1.0, 1.0, 1.0))
    join = evaluate(s, AlwaysJoin(), episodes=100, seeds=[0])
    fail = evaluate(s, AlwaysBalk(), episodes=100, seeds=[0])
    assert (join.mean_queue > 0).any() and (fail.mean_queue > 0).any()
    np.testing.assert_allclose(join.team_reward / join.decisions,
                               [s.reward_join(n) for n in join.mean_queue], rtol=1e-12)
    np.testing.assert_allclose(fail.team_reward / fail.decisions,
                               [s.reward_fail(n) for n in fail.mean_queue], rtol=1e-12)


@st.composite
def scenarios(draw):
    n_boats = draw(st.integers(1, 6))
    n_events = draw(st.integers(1, 3))
    weights = draw(st.lists(st.integers(0, 3), min_size=n_events, max_size=n_events))
    weights[draw(st.integers(0, n_events - 1))] += 1
    return Scenario(
        n_boats=n_boats,
        n_locations=draw(st.integers(n_boats, 40)),
        lam=draw(st.floats(0.05, 5.0)),
        mu=draw(st.floats(0.05, 5.0)),
        episode_events=draw(st.integers(1, 30)),
        event_names=tuple(f"E{j + 1}" for j in range(n_events)),
        p_fail=tuple(draw(st.lists(st.floats(0.0, 1.0), min_size=n_events,
                                   max_size=n_events))),
        event_mix=tuple(w / sum(weights) for w in weights),
        task_time=draw(st.one_of(st.floats(0.5, 50.0), st.just(math.inf))),
        repair_factor=draw(st.floats(0.5, 4.0)),
        reading=draw(st.sampled_from(tuple(READING_TERMS))),
        nq_counts=draw(st.sampled_from(["system", "queue"])),
        discipline=draw(st.sampled_from(["fifo", "sjf"])),
        event_process=draw(st.sampled_from(["autonomy", "per-boat", "any-boat"])),
        n_operators=draw(st.integers(1, 3)),
    )


POLICIES = {
    "always-join": lambda p_join: AlwaysJoin(),
    "always-balk": lambda p_join: AlwaysBalk(),
    "random": RandomPolicy,
    "IL-O": lambda p_join: IndependentLearners(observe_queue=True),
    "IL-U": lambda p_join: IndependentLearners(),
    "TL": lambda p_join: TeamLearner(),
}


@pytest.mark.parametrize("which", sorted(POLICIES))
@settings(max_examples=15, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(s=scenarios(), p_join=st.floats(0.0, 1.0), seed=st.integers(0, 2**16))
def test_invariants(which, s, p_join, seed):
    policy = POLICIES[which](p_join)
    frames = [train(s, policy, episodes=5, seeds=[seed])] if isinstance(policy, QLearner) else []
    frames.append(evaluate(s, policy, episodes=5, seeds=[seed]))
    n_q = np.arange(s.capacity)
    rewards = np.concatenate([[s.reward_join(n) for n in n_q],
                              [s.reward_fail(n) for n in n_q], [s.R_T]])
    for f in frames:
        scale = 1e-9 * (1 + f.idle_time)
        assert (f.max_in_system <= s.capacity).all()
        if s.event_process != "any-boat":  # one request a boat: idle = wait + service
            np.testing.assert_allclose(f.idle_time, f.wait_time + f.service_time,
                                       rtol=1e-9, atol=1e-9)
        assert (f.max_in_system <= f.joins + f.failures).all()
        # A boat is served by at most c operators at once (two requests of its own, when
        # events strike any boat).
        assert (f.idle_time >= f.service_time / s.n_operators - scale).all()
        assert (f.idle_time <= s.n_boats * f.mission_time + scale).all()
        assert ((f.service_time > 0) == (f.joins + f.failures > 0)).all()
        assert (f.joins + f.balks == f.decisions).all()
        assert (f.decisions <= s.episode_events).all()
        assert (f.failures <= f.balks).all()
        assert (f.tasks_done <= s.n_locations).all()
        # An episode stops taking events early only when every task is done.
        assert (f.tasks_done[f.decisions < s.episode_events] == s.n_locations).all()
        if math.isinf(s.task_time):
            assert (f.decisions == s.episode_events).all() and (f.tasks_done == 0).all()
        seen = f.decisions > 0
        assert f.mean_queue[~seen].isna().all()
        assert f.mean_queue[seen].between(0, s.capacity - 1).all()
        slack = 1e-9 * (1 + np.abs(rewards).max()) * f.decisions
        assert (f.team_reward >= f.decisions * rewards.min() - slack).all()
        assert (f.team_reward <= f.decisions * rewards.max() + slack).all()
        if which == "always-join":
            assert (f.balks == 0).all()
            assert (f.team_reward >= f.decisions * s.reward_join(s.capacity - 1) - slack).all()
            assert (f.team_reward <= f.decisions * s.reward_join(0) + slack).all()
        if which == "always-join" and s.n_operators == 1:  # a join's reward linear in N_q
            expected = f.decisions * s.reward_join(0) - s.reward_terms["mu_bar"] * (
                f.mean_queue.fillna(0) * f.decisions)
            np.testing.assert_allclose(f.team_reward, expected, rtol=1e-9, atol=1e-9)
        if which == "always-balk":
            assert (f.joins == 0).all()
