"""Tests of balking.exact.naor against an independent generator solve of M/M/1/K."""

import itertools
import math

import numpy as np
import pytest
from scipy.linalg import solve_banded

from balking.exact.naor import (
    MM1K,
    mm1k,
    naor_threshold,
    revenue,
    revenue_threshold,
    social_threshold,
    welfare,
)
from blas import outputs_under_kernels, x86_only

QUEUES = [
    (0.25, 0.27, 5),
    (0.1, 5.0, 30),
    (1.0, 1.0, 7),
    (0.3, 0.3, 1),
    (2.0, 0.5, 10),
    (50.0, 1.0, 40),
    (0.7, 1.3, 1),
]

ECONOMIES = [
    (1.0, 0.1, 0.25, 0.27),
    (1.0, 0.05, 0.9, 1.0),
    (3.0, 0.2, 1.0, 1.0),
    (2.0, 0.1, 1.5, 1.0),
    (5.0, 0.35, 4.0, 1.3),
    (1.0, 0.02, 0.2, 0.5),
]


def generator(lam, mu, K):
    """The (K+1)x(K+1) birth-death generator Q of M/M/1/K."""
    Q = np.diag(np.full(K, float(lam)), 1) + np.diag(np.full(K, float(mu)), -1)
    return Q - np.diag(Q.sum(axis=1))


def generator_pi(lam, mu, K):
    """Solve pi Q = 0, sum(pi) = 1, one balance equation replaced by the normalisation."""
    A = generator(lam, mu, K).T
    A[-1, :] = 1.0
    b = np.zeros(K + 1)
    b[-1] = 1.0
    return np.linalg.solve(A, b)


def banded_generator_pi(lam, mu, K):
    """Solve pi Q = 0 as a tridiagonal system, pinning the most likely state to 1.

    Avoids dense LAPACK (slow under oversubscribed BLAS threads) for the many
    solves of the brute-force searches.
    """
    Q = generator(lam, mu, K)
    if K == 0:
        return np.ones(1)
    pin = K if lam > mu else 0
    keep = np.delete(np.arange(K + 1), pin)
    A = Q[np.ix_(keep, keep)].T
    bands = np.zeros((3, K))
    bands[0, 1:] = np.diag(A, 1)
    bands[1] = np.diag(A)
    bands[2, :-1] = np.diag(A, -1)
    pi = np.empty(K + 1)
    pi[pin] = 1.0
    pi[keep] = solve_banded((1, 1), bands, -Q[pin, keep])
    return pi / pi.sum()


def generator_curves(R, C, lam, mu, K_max):
    """Welfare and revenue for K = 0..K_max from generator-based pi."""
    welfare_values, revenue_values = [], []
    for K in range(K_max + 1):
        pi = banded_generator_pi(lam, mu, K)
        admitted_rate = lam * (1.0 - pi[-1])
        welfare_values.append(admitted_rate * R - C * np.dot(np.arange(K + 1), pi))
        revenue_values.append(admitted_rate * (R - K * C / mu))
    return np.array(welfare_values), np.array(revenue_values)


@pytest.mark.parametrize("lam, mu, K", QUEUES)
def test_pi_matches_generator_solve(lam, mu, K):
    q = mm1k(lam, mu, K)
    assert isinstance(q, MM1K)
    assert q.pi.shape == (K + 1,)
    assert q.pi.sum() == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(q.pi, generator_pi(lam, mu, K), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(q.pi, banded_generator_pi(lam, mu, K), rtol=1e-12)


@pytest.mark.parametrize("lam, mu, K", QUEUES)
def test_closed_forms_and_little(lam, mu, K):
    q = mm1k(lam, mu, K)
    rho = lam / mu
    if lam == mu:
        L = K / 2
        pi_K = 1 / (K + 1)
    else:
        L = rho / (1 - rho) - (K + 1) * rho ** (K + 1) / (1 - rho ** (K + 1))
        pi_K = rho**K * (1 - rho) / (1 - rho ** (K + 1))
    assert q.L == pytest.approx(L, rel=1e-10)
    assert q.balk_prob == pytest.approx(pi_K, rel=1e-10)
    assert q.throughput == pytest.approx(lam * (1 - pi_K), rel=1e-10)
    assert q.throughput == pytest.approx(mu * (1 - q.pi[0]), rel=1e-10)
    assert q.Lq == pytest.approx(L - (1 - q.pi[0]), rel=1e-10, abs=1e-15)
    assert q.L == pytest.approx(q.throughput * q.W, rel=1e-12)
    assert q.Lq == pytest.approx(q.throughput * q.Wq, rel=1e-12, abs=1e-15)
    assert q.W == pytest.approx(q.Wq + 1 / mu, rel=1e-10)


def test_rho_one_is_exactly_uniform():
    q = mm1k(0.27, 0.27, 9)
    np.testing.assert_array_equal(q.pi, np.full(10, 0.1))


def test_extreme_loads_stay_finite():
    light = mm1k(1e-3, 1e3, 500)
    heavy = mm1k(1e3, 1e-3, 500)
    for q in (light, heavy):
        assert np.all(np.isfinite(q.pi))
        assert q.pi.sum() == pytest.approx(1.0, abs=1e-14)
    assert light.pi[0] == pytest.approx(1 - 1e-6, rel=1e-12)
    assert light.L == pytest.approx(1e-6 / (1 - 1e-6), rel=1e-9)
    assert heavy.balk_prob == pytest.approx(1 - 1e-6, rel=1e-12)
    assert heavy.throughput == pytest.approx(1e-3 * (1 - heavy.pi[0]), rel=1e-9)
    assert heavy.L == pytest.approx(500 - 1e-6 / (1 - 1e-6), rel=1e-12)


def test_zero_capacity_admits_nobody():
    q = mm1k(0.25, 0.27, 0)
    np.testing.assert_array_equal(q.pi, [1.0])
    assert q.L == 0 and q.Lq == 0 and q.throughput == 0
    assert q.balk_prob == 1
    assert math.isnan(q.W) and math.isnan(q.Wq)


def test_mm1k_is_frozen():
    q = mm1k(0.25, 0.27, 3)
    with pytest.raises(AttributeError):
        q.K = 4
    with pytest.raises(ValueError):
        q.pi[0] = 0.5


@pytest.mark.parametrize("R, C, lam, mu", ECONOMIES)
def test_welfare_and_revenue_curves_match_generator(R, C, lam, mu):
    ks = np.arange(41)
    expected_welfare, expected_revenue = generator_curves(R, C, lam, mu, 40)
    np.testing.assert_allclose(welfare(R, C, lam, mu, ks), expected_welfare, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(revenue(R, C, lam, mu, ks), expected_revenue, rtol=1e-9, atol=1e-12)
    q = mm1k(lam, mu, 7)
    assert welfare(R, C, lam, mu, 7) == pytest.approx(q.throughput * R - C * q.L, rel=1e-12)
    assert revenue(R, C, lam, mu, 7) == pytest.approx(q.throughput * (R - 7 * C / mu), rel=1e-12)
    assert isinstance(welfare(R, C, lam, mu, 7), float)


@pytest.mark.parametrize("R, C, lam, mu", ECONOMIES)
def test_thresholds_match_brute_force(R, C, lam, mu):
    expected_welfare, expected_revenue = generator_curves(R, C, lam, mu, 200)
    assert social_threshold(R, C, lam, mu) == int(np.argmax(expected_welfare))
    assert revenue_threshold(R, C, lam, mu) == int(np.argmax(expected_revenue))


@pytest.mark.parametrize(
    "R, C, mu, expected",
    [
        (1.0, 0.1, 0.3, 3),
        (1.0, 0.2, 0.6, 3),
        (2.0, 0.3, 0.9, 6),
        (1.0, 0.1, 0.7, 7),
        (1.0, 0.1, 0.27, 2),
        (1.0, 1.0, 0.99999, 0),
        (1.0, 1.0, 1.0, 1),
        (2, 1, 3, 6),
    ],
)
def test_naor_threshold(R, C, mu, expected):
    assert naor_threshold(R, C, mu) == expected


def test_naor_threshold_survives_round_off():
    assert math.floor(1.0 * 0.3 / 0.1) == 2
    assert naor_threshold(1.0, 0.1, 0.3) == 3


@pytest.mark.parametrize(
    "R, C, mu", list(itertools.product([0.5, 1.0, 2.5], [0.05, 0.1, 0.37, 1.0], [0.17, 0.27, 1.0]))
)
def test_threshold_is_individually_rational(R, C, mu):
    n_s = naor_threshold(R, C, mu)
    assert R - n_s * C / mu >= -1e-12 * R
    assert R - (n_s + 1) * C / mu < 0


GRID = list(
    itertools.product([1.0, 2.5], [0.1, 0.37, 1.0], [0.05, 0.25, 1.0, 3.0], [0.27, 1.0, 2.0])
)


@pytest.mark.parametrize("R, C, lam, mu", GRID)
def test_naor_ordering(R, C, lam, mu):
    n_r = revenue_threshold(R, C, lam, mu)
    n_o = social_threshold(R, C, lam, mu)
    n_s = naor_threshold(R, C, mu)
    assert 0 <= n_r <= n_o <= n_s <= n_s + 1


def test_no_one_served_when_service_is_not_worth_it():
    assert naor_threshold(1.0, 1.0, 0.5) == 0
    assert social_threshold(1.0, 1.0, 0.25, 0.5) == 0
    assert revenue_threshold(1.0, 1.0, 0.25, 0.5) == 0


def test_exact_tie_goes_to_smallest_capacity():
    assert welfare(1.0, 1.0, 0.5, 1.0, 1) == pytest.approx(0.0, abs=1e-15)
    assert social_threshold(1.0, 1.0, 0.5, 1.0) == 0
    assert revenue_threshold(1.0, 1.0, 0.5, 1.0) == 0


BAD_REALS = [0, -1, math.nan, math.inf, "1", True]


@pytest.mark.parametrize("bad", BAD_REALS)
@pytest.mark.parametrize("name", ["lam", "mu"])
def test_mm1k_rejects_bad_rates(name, bad):
    kwargs = {"lam": 0.25, "mu": 0.27, "K": 3, name: bad}
    with pytest.raises(ValueError, match=rf"^{name} must"):
        mm1k(**kwargs)


@pytest.mark.parametrize("bad", [-1, 2.5, 3.0, "3", None, True])
def test_mm1k_rejects_bad_capacity(bad):
    with pytest.raises(ValueError, match=r"^K must"):
        mm1k(0.25, 0.27, bad)


@pytest.mark.parametrize("bad", BAD_REALS)
@pytest.mark.parametrize("name", ["R", "C", "mu"])
def test_naor_threshold_rejects_bad_inputs(name, bad):
    kwargs = {"R": 1.0, "C": 0.1, "mu": 0.27, name: bad}
    with pytest.raises(ValueError, match=rf"^{name} must"):
        naor_threshold(**kwargs)


@pytest.mark.parametrize("bad", BAD_REALS)
@pytest.mark.parametrize("name", ["R", "C", "lam", "mu"])
@pytest.mark.parametrize("func", [social_threshold, revenue_threshold, welfare, revenue])
def test_economics_reject_bad_inputs(func, name, bad):
    kwargs = {"R": 1.0, "C": 0.1, "lam": 0.25, "mu": 0.27, name: bad}
    if func in (welfare, revenue):
        kwargs["K"] = 3
    with pytest.raises(ValueError, match=rf"^{name} must"):
        func(**kwargs)


@pytest.mark.parametrize("bad", [-1, 2.5, [1, -2], [0.5, 1.0], "3", True])
@pytest.mark.parametrize("func", [welfare, revenue])
def test_curves_reject_bad_capacity(func, bad):
    with pytest.raises(ValueError, match=r"^K must"):
        func(1.0, 0.1, 0.25, 0.27, bad)


@pytest.mark.parametrize("bad", [-1e-9, math.nan, "0"])
@pytest.mark.parametrize(
    "call",
    [
        lambda rtol: naor_threshold(1.0, 0.1, 0.3, rtol=rtol),
        lambda rtol: social_threshold(1.0, 0.1, 0.25, 0.27, rtol=rtol),
        lambda rtol: revenue_threshold(1.0, 0.1, 0.25, 0.27, rtol=rtol),
    ],
)
def test_thresholds_reject_bad_tolerance(call, bad):
    with pytest.raises(ValueError, match=r"^rtol must"):
        call(bad)


MM1K_BITS = """
from balking.exact.naor import mm1k
for K in (1, 5, 17, 31, 35, 38, 39, 333, 4097):
    for lam, mu in ((0.25, 0.27), (1.3, 0.7), (0.5, 0.5001)):
        q = mm1k(lam, mu, K)
        print(repr(q.L), repr(q.Lq), repr(q.W))
"""


@pytest.mark.slow
@x86_only
def test_mm1k_gives_the_same_bits_under_every_blas_kernel():
    """L does not depend on the kernel OpenBLAS selects for the CPU (as a dot product of
    the states and their probabilities did, in the last bits)."""
    assert len(outputs_under_kernels(MM1K_BITS)) == 1
