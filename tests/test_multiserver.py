"""Tests of balking.exact.multiserver against closed forms and published special cases:
c = 1 is the M/M/1/K queue and Naor's thresholds to the last bit; Erlang's B and C
formulas; the infinite-capacity M/M/c means; the machine repairman's c = 1 and c = N
(independent machines) laws and the simulator under per-boat events; Knudsen's
thresholds by direct comparison of costs and by a brute-force search of the welfare."""

import math

import numpy as np
import pytest

from balking import AlwaysJoin, Scenario, evaluate
from balking.exact import naor
from balking.exact.multiserver import (machine_repair, mmck, multiserver_social_threshold,
                                       multiserver_threshold, multiserver_welfare)

RATES = [(0.25, 0.27), (0.9, 1.0), (3.0, 1.0), (1.0, 1.0), (0.05, 2.0)]


def erlang_b(a: float, c: int) -> float:
    """Erlang's loss formula by its textbook recursion B(0) = 1, B(k) = a B / (k + a B)."""
    b = 1.0
    for k in range(1, c + 1):
        b = a * b / (k + a * b)
    return b


@pytest.mark.parametrize("lam, mu", RATES)
@pytest.mark.parametrize("K", [0, 1, 5, 12])
def test_one_server_is_the_mm1k_queue_to_the_last_bit(lam, mu, K):
    one, ref = mmck(lam, mu, 1, K), naor.mm1k(lam, mu, K)
    assert np.array_equal(one.pi, ref.pi)
    assert (one.L, one.throughput, one.balk_prob) == (ref.L, ref.throughput, ref.balk_prob)
    assert math.isclose(one.Lq, ref.Lq, rel_tol=1e-12, abs_tol=1e-15)
    if K > 0:
        assert one.W == ref.W


@pytest.mark.parametrize("lam, mu", RATES)
@pytest.mark.parametrize("c", [1, 2, 3, 7])
def test_capacity_c_blocks_as_erlang_b(lam, mu, c):
    assert math.isclose(mmck(lam, mu, c, c).balk_prob, erlang_b(lam / mu, c), rel_tol=1e-12)


@pytest.mark.parametrize("a, c", [(0.9, 1), (1.5, 2), (2.2, 3), (0.5, 4)])
def test_a_large_capacity_gives_erlang_c_and_the_mmc_means(a, c):
    mu = 0.7
    q = mmck(a * mu, mu, c, 600)
    b = erlang_b(a, c)
    erlang_c = c * b / (c - a * (1 - b))
    assert math.isclose(q.wait_prob, erlang_c, rel_tol=1e-9)
    # M/M/c: Lq = C a / (c - a), Wq = Lq / lam, L = Lq + a.
    lq = erlang_c * a / (c - a)
    assert math.isclose(q.Lq, lq, rel_tol=1e-9)
    assert math.isclose(q.Wq, lq / (a * mu), rel_tol=1e-9)
    assert math.isclose(q.L, lq + a, rel_tol=1e-9)
    assert math.isclose(q.busy, a, rel_tol=1e-9)


@pytest.mark.parametrize("lam, mu", RATES)
@pytest.mark.parametrize("c, K", [(2, 5), (3, 3), (4, 2), (3, 9)])
def test_the_law_balances_every_cut_and_little_s_law_holds(lam, mu, c, K):
    q = mmck(lam, mu, c, K)
    n = np.arange(K)
    assert np.allclose(lam * q.pi[:-1], np.minimum(n + 1, c) * mu * q.pi[1:], rtol=1e-12,
                       atol=0)
    assert math.isclose(q.throughput, mu * q.busy, rel_tol=1e-12)
    assert math.isclose(q.W, q.Wq + 1 / mu, rel_tol=1e-12)
    assert math.isclose(q.L, q.Lq + q.busy, rel_tol=1e-12)


def test_the_law_stays_finite_at_any_load():
    heavy = mmck(1e90, 1e-90, 3, 50)
    assert np.isfinite(heavy.pi).all() and heavy.balk_prob == pytest.approx(1.0)
    light = mmck(1e-90, 1e90, 3, 50)
    assert light.pi[0] == pytest.approx(1.0)


def test_machine_repair_with_one_repairman_is_the_textbook_law():
    # Gross et al.: pi_0 = 1 / sum_n N! / (N - n)! r**n with r = lam / mu.
    lam, mu, N = 0.05, 0.27, 5
    r = lam / mu
    weights = np.array([math.factorial(N) / math.factorial(N - n) * r**n
                        for n in range(N + 1)])
    q = machine_repair(lam, mu, 1, N)
    assert np.allclose(q.pi, weights / weights.sum(), rtol=1e-12, atol=0)
    # the paper's boats under per-boat events with every boat joining: W = 7.092
    assert round(q.W, 3) == 7.092
    assert math.isclose(q.throughput, mu * (1 - q.pi[0]), rel_tol=1e-12)


@pytest.mark.parametrize("N", [1, 3, 8])
def test_as_many_repairmen_as_machines_make_them_independent(N):
    lam, mu = 0.4, 1.3
    q = machine_repair(lam, mu, N, N)
    p = lam / (lam + mu)
    binomial = np.array([math.comb(N, n) * p**n * (1 - p) ** (N - n) for n in range(N + 1)])
    assert np.allclose(q.pi, binomial, rtol=1e-12, atol=1e-300)
    assert math.isclose(q.W, 1 / mu, rel_tol=1e-12) and q.Lq == 0.0


@pytest.mark.parametrize("c", [1, 2, 3])
@pytest.mark.parametrize("N", [2, 5, 9])
def test_machine_repair_balances_flows(c, N):
    lam, mu = 0.15, 0.27
    q = machine_repair(lam, mu, c, N)
    n = np.arange(N)
    assert np.allclose((N - n) * lam * q.pi[:-1], np.minimum(n + 1, c) * mu * q.pi[1:],
                       rtol=1e-12, atol=0)
    assert math.isclose(q.throughput, mu * q.busy, rel_tol=1e-12)
    assert math.isclose(q.W, q.Wq + 1 / mu, rel_tol=1e-12)


def test_more_repairmen_never_lengthen_the_sojourn():
    sojourns = [machine_repair(0.3, 0.5, c, 6).W for c in range(1, 7)]
    assert all(a > b for a, b in zip(sojourns, sojourns[1:-1]))
    assert sojourns[-1] == pytest.approx(2.0)


GRID = [(R, C, mu) for R in (1.0, 2.5, 10.0) for C in (0.1, 0.37, 1.0) for mu in (0.27, 1.0)]


@pytest.mark.parametrize("R, C, mu", GRID)
@pytest.mark.parametrize("c", [1, 2, 3, 5])
def test_the_individual_capacity_admits_exactly_those_whose_cost_is_below_their_gain(
        R, C, mu, c):
    n_e = multiserver_threshold(R, C, mu, c)
    for n in range(n_e + 3):
        cost = C * (max(n - c + 1, 0) / (c * mu) + 1 / mu)
        assert (n < n_e) == (cost <= R * (1 + 1e-12)), (n, n_e, cost)
    if c == 1:
        assert n_e == naor.naor_threshold(R, C, mu)


@pytest.mark.parametrize("R, C, mu", GRID)
@pytest.mark.parametrize("lam", [0.25, 0.9, 2.0])
def test_the_social_capacity_with_one_server_is_naor_s(R, C, mu, lam):
    assert multiserver_social_threshold(R, C, lam, mu, 1) == naor.social_threshold(R, C,
                                                                                   lam, mu)
    assert math.isclose(multiserver_welfare(R, C, lam, mu, 1, 3),
                        naor.welfare(R, C, lam, mu, 3), rel_tol=1e-12)


@pytest.mark.parametrize("R, C, mu", GRID)
@pytest.mark.parametrize("lam", [0.25, 0.9, 2.0])
@pytest.mark.parametrize("c", [2, 3])
def test_the_social_capacity_maximises_the_welfare_and_is_at_most_the_individual(
        R, C, mu, lam, c):
    n_o = multiserver_social_threshold(R, C, lam, mu, c)
    n_e = multiserver_threshold(R, C, mu, c)
    assert n_o <= n_e  # Knudsen (1972)
    # brute force over K = 0 .. n_e + 10, each welfare from its own M/M/c/K law
    values = [multiserver_welfare(R, C, lam, mu, c, K) for K in range(n_e + 11)]
    best = max(values)
    assert values[n_o] >= best - 1e-9 * max(abs(v) for v in values)
    assert all(v < best - 1e-9 * abs(best) for v in values[:n_o])


@pytest.mark.parametrize("call, message", [
    (lambda: mmck(0.0, 1.0, 2, 3), "lam must be a finite real number"),
    (lambda: mmck(1.0, 1.0, 0, 3), "c must be an integer >= 1"),
    (lambda: mmck(1.0, 1.0, 2, -1), "K must be an integer >= 0"),
    (lambda: machine_repair(1.0, 1.0, 1, 0), "N must be an integer >= 1"),
    (lambda: multiserver_threshold(1.0, 1.0, 1.0, 1.5), "c must be an integer >= 1"),
    (lambda: multiserver_social_threshold(1.0, 1.0, 1.0, 1.0, 2, rtol=1.0), "rtol must be"),
])
def test_bad_input_is_refused_by_name(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def replications(frame) -> np.ndarray:
    """Per episode: (mean sojourn of a request, requests served per unit of time)."""
    return np.column_stack([frame["idle_time"] / frame["joins"],
                            frame["joins"] / frame["mission_time"]])


@pytest.mark.parametrize("c", [1, 2, 3])
def test_the_simulator_with_per_boat_events_and_every_boat_joining_is_the_machine_repairman(c):
    """Endless tasks, per-boat events, FIFO and always joining: the simulator's mean
    sojourn and throughput over 40 seeded episodes of 4 000 decisions agree with
    `machine_repair` within |z| < 4 (each episode one replication; starting empty and
    the final drain bias each by about W / 16 000, far below a standard error)."""
    s = Scenario(task_time=math.inf, event_process="per-boat", episode_events=4000,
                 n_operators=c)
    runs = replications(evaluate(s, AlwaysJoin(), episodes=1, seeds=range(40)))
    q = machine_repair(s.lam / s.n_boats, s.mu, c, s.n_boats)
    se = runs.std(axis=0, ddof=1) / np.sqrt(len(runs))
    z = (runs.mean(axis=0) - [q.W, q.throughput]) / se
    assert (np.abs(z) < 4).all(), (z, runs.mean(axis=0), q.W, q.throughput)
