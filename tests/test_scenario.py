"""Scenario: the paper's values, the two reward readings, Naor thresholds, schedules, bad input."""

import dataclasses
import math

import numpy as np
import pytest

from balking import NaorPolicy, Scenario, Schedule, ThresholdPolicy, naor_thresholds
from balking.model.scenario import READING_TERMS


def test_defaults_are_the_papers():
    s = Scenario()
    assert (s.n_boats, s.n_locations, s.lam, s.mu, s.episode_events) == (5, 30, 0.25, 0.27, 20)
    assert (s.R_S, s.R_F, s.R_T) == (1.0, -2.0, 0.3)
    assert s.p_fail == (0.9, 0.4, 0.2)
    assert s.n_events == 3 and s.event_mix == pytest.approx((1 / 3,) * 3)
    assert s.discipline == "fifo"


@pytest.mark.parametrize("n_locations, n_boats, tasks", [
    (30, 5, (6, 6, 6, 6, 6)), (7, 3, (3, 2, 2)), (4, 4, (1, 1, 1, 1)), (5, 1, (5,))])
def test_tasks_are_split_evenly(n_locations, n_boats, tasks):
    assert Scenario(n_locations=n_locations, n_boats=n_boats).tasks == tasks


def test_scenario_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Scenario().lam = 0.3


def test_literal_reading_matches_the_model():
    """docs/model.md, literal reading: mu_bar = t_serv = 1/mu; a join costs at least 2.7,
    a failure ~29.6 - N_q."""
    s = Scenario(reading="literal")
    assert s.reward_terms == pytest.approx({"mu_bar": 1 / 0.27, "lam_bar": 0.25,
                                            "t_serv": 1 / 0.27})
    assert s.reward_join(0) == pytest.approx(1 - 1 / 0.27, rel=1e-12)
    assert s.reward_join(1) == pytest.approx(1 - 2 / 0.27, rel=1e-12)
    assert s.reward_fail(0) == pytest.approx(-2 * (1 / 0.27) / 0.25, rel=1e-12)
    assert s.reward_fail(0) == pytest.approx(-29.63, abs=0.005)
    assert s.reward_fail(3) == pytest.approx(s.reward_fail(0) + 3, rel=1e-12)


def test_rates_reading_matches_the_model():
    """docs/model.md, rates reading: mu_bar = t_serv = mu; a join is worth
    1 - 0.27 (N_q + 1), a failure -2.16 + N_q."""
    s = Scenario(reading="rates")
    assert s.reward_terms == pytest.approx({"mu_bar": 0.27, "lam_bar": 0.25, "t_serv": 0.27})
    for n in range(5):
        assert s.reward_join(n) == pytest.approx(1 - 0.27 * (n + 1), rel=1e-12)
        assert s.reward_fail(n) == pytest.approx(-2 * 0.27 / 0.25 + n, rel=1e-12)
    assert s.reward_fail(0) == pytest.approx(-2.16, rel=1e-12)


@pytest.mark.parametrize("reading, terms", [
    ("literal", {"mu_bar": 1 / 0.27, "lam_bar": 0.25, "t_serv": 1 / 0.27}),
    ("rates", {"mu_bar": 0.27, "lam_bar": 0.25, "t_serv": 0.27}),
    ("mixed", {"mu_bar": 0.27, "lam_bar": 0.25, "t_serv": 1 / 0.27}),
    ("times", {"mu_bar": 1 / 0.27, "lam_bar": 4.0, "t_serv": 1 / 0.27})])
def test_every_reading_gives_its_symbols_and_rewards(reading, terms):
    """Each reading's (mu_bar, lam_bar, t_serv), and the rewards of N_q = 3 by hand: a
    join R_S - (3 mu_bar + t_serv), a failure R_F mu_bar / lam_bar + 3."""
    s = Scenario(reading=reading)
    assert s.reward_terms == pytest.approx(terms, rel=1e-12)
    assert s.reward_join(3) == pytest.approx(1 - (3 * terms["mu_bar"] + terms["t_serv"]),
                                             rel=1e-12)
    assert s.reward_fail(3) == pytest.approx(-2 * terms["mu_bar"] / terms["lam_bar"] + 3,
                                             rel=1e-12)


def test_the_readings_differ_in_the_reward():
    """No two readings give the same join and failure rewards at the paper's values."""
    rewards = {r: (Scenario(reading=r).reward_join(2), Scenario(reading=r).reward_fail(2))
               for r in READING_TERMS}
    assert len(set(rewards.values())) == len(READING_TERMS) == 4
    assert rewards["times"][1] == pytest.approx(-2 * 0.25 / 0.27 + 2, rel=1e-12)


@pytest.mark.parametrize("reading", list(READING_TERMS))
@pytest.mark.parametrize("nq_counts", ["system", "queue"])
def test_one_operator_gives_the_papers_join_to_the_last_bit(reading, nq_counts):
    """At c = 1 the join's reward is R_S - (N_q mu_bar + t_serv) exactly, as the paper's."""
    s = Scenario(reading=reading, nq_counts=nq_counts, n_operators=1)
    t, n_q = s.reward_terms, np.arange(s.capacity + 1)
    np.testing.assert_array_equal(s.reward_join(n_q), s.R_S - (n_q * t["mu_bar"] + t["t_serv"]))
    assert s.reward_join(3) == s.R_S - (3 * t["mu_bar"] + t["t_serv"])


@pytest.mark.parametrize("c", [2, 3, 4])
def test_a_join_with_c_operators_waits_for_the_completions_ahead(c):
    """docs/model.md, "Rewards": k mu_bar / c, k = max(0, N_q - c + 1) counting the system
    (a join that finds an operator free waits for nothing), k = N_q counting the queue;
    the failure's reward does not depend on c."""
    n_q = np.arange(6)
    system, queue = (Scenario(n_operators=c, nq_counts=n) for n in ("system", "queue"))
    mu_bar, t_serv = system.reward_terms["mu_bar"], system.reward_terms["t_serv"]
    wait = np.array([max(0, n - c + 1) for n in n_q]) * mu_bar / c
    np.testing.assert_allclose(system.reward_join(n_q), 1.0 - (wait + t_serv), rtol=1e-14)
    np.testing.assert_allclose(queue.reward_join(n_q), 1.0 - (n_q * mu_bar / c + t_serv),
                               rtol=1e-14)
    assert system.reward_join(c - 1) == 1.0 - t_serv
    assert system.reward_join(c) < system.reward_join(c - 1)
    np.testing.assert_array_equal(system.reward_fail(n_q), Scenario().reward_fail(n_q))


def direct_thresholds(s):
    """Per event type, the largest N_q <= capacity at which joining earns at least the
    expected reward of a balk, -1 if there is none (computed state by state)."""
    out = []
    for p in s.p_fail:
        worth = [n for n in range(s.capacity + 1)
                 if s.reward_join(n) >= p * s.reward_fail(n) + (1 - p) * s.R_T]
        assert worth == list(range(len(worth))), "joining must pay on a prefix of N_q"
        out.append(len(worth) - 1)
    return tuple(out)


@pytest.mark.parametrize("fields, expected", [
    ({}, (5, 2, 0)),
    ({"reading": "rates"}, (2, 2, 1)),
    ({"R_F": -0.1}, (-1, -1, -1)),
    ({"reading": "rates", "R_S": 5.0}, (5, 5, 5)),
    ({"lam": 0.6, "mu": 0.4, "p_fail": (1.0, 0.5, 0.0)}, None),
    ({"reading": "rates", "mu": 0.9, "R_T": 0.0, "n_boats": 3}, None),
])
def test_naor_thresholds_compare_join_with_expected_balk(fields, expected):
    s = Scenario(**fields)
    assert naor_thresholds(s) == direct_thresholds(s)
    if expected is not None:
        assert naor_thresholds(s) == expected


@pytest.mark.parametrize("c", [2, 3, 4])
@pytest.mark.parametrize("nq_counts", ["system", "queue"])
@pytest.mark.parametrize("fields", [{}, {"reading": "rates"}, {"reading": "rates", "R_S": 5.0},
                                    {"lam": 0.6, "mu": 0.4, "p_fail": (1.0, 0.5, 0.0)}])
def test_naor_thresholds_with_c_operators_compare_join_with_expected_balk(fields, nq_counts, c):
    """With c operators too, the threshold is the last N_q at which joining earns at least
    a balk's expected reward (rates with c = 4 and E1: a join gains less than a balk
    already at N_q = c - 1 = 3, where no wait has begun)."""
    s = Scenario(n_operators=c, nq_counts=nq_counts, **fields)
    assert naor_thresholds(s) == direct_thresholds(s)


@pytest.mark.parametrize("c", [1, 2, 3, 4])
@pytest.mark.parametrize("R_S", [6.0, 10.0, 20.0])
def test_naor_thresholds_for_c_servers_are_knudsens(c, R_S):
    """Balks that never fail earn R_T, and under the literal reading a join earns
    R_S - t_serv less its expected wait in M/M/c, (N_q - c + 1) / (c mu): a customer
    with gain R = R_S - t_serv - R_T and a unit waiting cost, whose individual threshold
    for c servers (Knudsen 1972) is floor(R c mu) + c - 1."""
    s = Scenario(n_operators=c, R_S=R_S, p_fail=(0.0, 0.0, 0.0), n_boats=60, n_locations=60)
    R = R_S - 1 / s.mu - s.R_T
    expected = math.floor(R * c * s.mu) + c - 1
    assert expected < s.capacity
    assert naor_thresholds(s) == (expected,) * 3


@pytest.mark.parametrize("reading", ["literal", "rates"])
def test_naor_policy_joins_up_to_its_thresholds(reading):
    s = Scenario(reading=reading)
    table = NaorPolicy().join_table(s)
    n_q = np.arange(s.n_boats + 1)
    for j, k in enumerate(naor_thresholds(s)):
        np.testing.assert_array_equal(table[j], (n_q <= k).astype(float))


def test_threshold_policy_needs_one_threshold_per_event():
    np.testing.assert_array_equal(ThresholdPolicy((-1, 0, 5)).join_table(Scenario()),
                                  [[0] * 6, [1] + [0] * 5, [1] * 6])
    with pytest.raises(ValueError, match="^thresholds must"):
        ThresholdPolicy((1, 2)).join_table(Scenario())


def test_changed_gives_a_schedule():
    s = Scenario()
    schedule = s.changed(2150, mu=0.37).changed(3000, event_mix=(1.0, 0.0, 0.0))
    assert isinstance(schedule, Schedule) and schedule.base == s
    assert schedule.at(0) == s and schedule.at(2149) == s
    assert schedule.at(2150) == dataclasses.replace(s, mu=0.37)
    assert schedule.at(2999).event_mix == s.event_mix
    assert schedule.at(3000) == dataclasses.replace(s, mu=0.37, event_mix=(1.0, 0.0, 0.0))


@pytest.mark.parametrize("field, value", [("n_boats", 3), ("n_locations", 20),
                                          ("episode_events", 10), ("reading", "rates"),
                                          ("nq_counts", "queue"), ("discipline", "sjf")])
def test_structural_fields_cannot_change(field, value):
    with pytest.raises(ValueError, match=rf"\b{field}\b"):
        Scenario().changed(50, **{field: value})
    with pytest.raises(ValueError, match=rf"^{field} cannot change"):
        Schedule(((0, Scenario()), (50, Scenario(**{field: value}))))


@pytest.mark.parametrize("at", [0, -5, 50, 40, 50.5])
def test_changes_must_come_in_order(at):
    with pytest.raises(ValueError, match="^at must"):
        Scenario().changed(50, mu=0.37).changed(at, mu=0.17)


def test_schedule_phases_are_checked():
    with pytest.raises(ValueError, match="^phases must"):
        Schedule(((10, Scenario()),))
    with pytest.raises(ValueError, match="^phases must"):
        Schedule(((0, Scenario()), (20, Scenario()), (20, Scenario())))


def test_a_scheduled_value_is_checked():
    with pytest.raises(ValueError, match="^mu must"):
        Scenario().changed(50, mu=-0.37)


@pytest.mark.parametrize("field, bad", [
    ("lam", 0.0), ("lam", -0.25), ("lam", math.inf), ("lam", math.nan),
    ("mu", 0.0), ("mu", -0.27), ("mu", math.inf),
    ("p_fail", (1.2, 0.4, 0.2)), ("p_fail", (0.9, -0.1, 0.2)), ("p_fail", (0.9, 0.4)),
    ("event_mix", (0.5, 0.5, 0.5)), ("event_mix", (1.5, -0.5, 0.0)), ("event_mix", (0.5, 0.5)),
    ("n_boats", 0), ("n_boats", 2.5), ("n_locations", 0), ("n_locations", 4),
    ("episode_events", 0), ("episode_events", -1),
    ("reading", "literally"), ("discipline", "lifo"), ("nq_counts", "both"),
    ("task_time", 0.0), ("task_time", -1.0), ("task_time", math.nan),
    ("repair_factor", 0.0), ("repair_factor", -2.0), ("repair_factor", math.inf),
    ("R_S", math.inf), ("R_F", math.nan), ("R_T", -math.inf),
    ("n_boats", True), ("episode_events", True), ("lam", True), ("mu", "0.27"),
    ("task_time", "inf"), ("p_fail", (0.9, "0.4", 0.2)),
    ("n_operators", 0), ("n_operators", 65), ("n_operators", 1.5), ("n_operators", True),
    ("n_operators", "2"),
])
def test_bad_values_are_refused(field, bad):
    with pytest.raises(ValueError, match=rf"^{field} must"):
        Scenario(**{field: bad})


def test_inf_task_time_is_valid():
    assert math.isinf(Scenario(task_time=math.inf).task_time)
