"""Tests of balking.exact.bounds: the exact optimum of the full model against the queue-only
solution, a brute force over every deterministic policy of labelled boats (evaluated by an
independent continuous-time recursion), the simulator, and every policy evaluated; the
decision-wise bound against the exact optimum and the simulator."""

import functools
import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from balking import (AlwaysBalk, AlwaysJoin, NaorPolicy, RandomPolicy, Scenario,
                     TaskThresholdPolicy, ThresholdPolicy, evaluate)
from balking.exact.bounds import (MAX_STATES, bound, decision_bound, decisions_reached,
                                  exactly_solved, full_optimum, full_policy_value,
                                  state_count)
from balking.exact.optimal import OBJECTIVES, policy_value, queue_only, solve

METRICS = tuple(OBJECTIVES)


def seed_means(frame):
    """Each seed's mean of every metric: the independent replicates."""
    return frame.groupby("seed").mean(numeric_only=True)

# Two boats of one task, two decisions, one event type: small enough to enumerate every
# deterministic policy of labelled boats (12 decision keys), with tasks that end.
TINY = Scenario(n_boats=2, n_locations=2, lam=0.6, mu=0.9, episode_events=2, task_time=2.0,
                event_names=("E1",), p_fail=(0.5,), event_mix=(1.0,), repair_factor=3.0)
# Three boats of two tasks and eight decisions: the simulator's tests.
SMALL = Scenario(n_boats=3, n_locations=6, episode_events=8, task_time=8.0)


@pytest.mark.parametrize("reading", ["literal", "rates"])
@pytest.mark.parametrize("process", ["autonomy", "per-boat"])
@pytest.mark.parametrize("nq_counts", ["system", "queue"])
def test_tasks_that_never_end_give_the_queue_only_optimum(reading, process, nq_counts):
    """With task_time = inf the full model is the queue-only problem: the same optimum of
    each objective, and the same values of a fixed policy, to rounding."""
    s = queue_only(Scenario(n_boats=3, n_locations=6, episode_events=6, reading=reading,
                            event_process=process, nq_counts=nq_counts))
    for objective in METRICS:
        exact, full = solve(s, objective), full_optimum(s, objective)
        np.testing.assert_allclose([full.team_reward, full.idle_time, full.wait_time],
                                   [exact.value, exact.idle_time, exact.wait_time],
                                   rtol=1e-12, atol=1e-12)
    rule = ThresholdPolicy((1, 0, -1))
    full = full_policy_value(s, rule.join_table(s))
    np.testing.assert_allclose([full[m] for m in METRICS],
                               policy_value(s, rule.join_table(s), METRICS),
                               rtol=1e-12, atol=1e-12)


class Labelled:
    """An independent exact evaluator of the full model with labelled boats.

    A state is (decisions left, status of each boat "A"/"W"/"F", tasks left of each, the
    queue as a tuple of boat numbers, head first). Between decisions the model is a
    continuous-time chain: the next event (rate lam while a boat works, or lam per
    working boat / n_boats with "per-boat"), the services of the first n_operators
    requests (FIFO), each working boat's task end race; idle time accrues at the number
    of boats in W or F, waiting time at the number queued behind those in service, both
    integrated over the holding times, until the queue has drained after the last
    decision. A policy maps a decision's key (state, deciding boat, event type) to Join
    (True) or Balk; `best` finds the best policy by backward induction on this chain.
    """

    def __init__(self, s):
        self.s = s
        self.servers = s.n_operators

    def start(self):
        s = self.s
        return (s.episode_events, ("A",) * s.n_boats, s.tasks, ())

    def decision_keys(self):
        """Every decision key reachable under some policy."""
        keys, seen, todo = [], set(), [self.start()]
        while todo:
            state = todo.pop()
            if state in seen:
                continue
            seen.add(state)
            for key, successors in self._moves(state):
                if key is not None and key not in keys:
                    keys.append(key)
                todo.extend(successors)
        return keys

    def _moves(self, state):
        """(decision key or None, the states after it) of each way `state` can move on."""
        d, status, tasks, queue = state
        s = self.s
        working = [b for b in range(s.n_boats) if status[b] == "A" and tasks[b] > 0]
        out = []
        for j in range(min(len(queue), self.servers)):
            out.append((None, [self._served(state, j)]))
        if d > 0:
            for b in working:
                done = list(tasks)
                done[b] -= 1
                out.append((None, [(d, status, tuple(done), queue)]))
                for e in range(s.n_events):
                    key = (state, b, e)
                    out.append((key, [self._after(key, True, False),
                                      self._after(key, False, True),
                                      self._after(key, False, False)]))
        return out

    def _served(self, state, j):
        """`state` after the service of the j-th request (in service) ends."""
        d, status, tasks, queue = state
        back = list(status)
        back[queue[j]] = "A"
        return (d, tuple(back), tasks, queue[:j] + queue[j + 1:])

    def _after(self, key, join, failed):
        (d, status, tasks, queue), b, _ = key
        new = list(status)
        if join or failed:
            new[b] = "W" if join else "F"
            queue = queue + (b,)
        return (d - 1, tuple(new), tasks, queue)

    def _costs(self, key, join, failed):
        """(reward, idle, wait) charged at the decision: only the reward; the times accrue."""
        (_, _, _, queue), _, _ = key
        s = self.s
        n_q = len(queue) if s.nq_counts == "system" else max(len(queue) - 1, 0)
        if join:
            return np.array([s.reward_join(n_q), 0.0, 0.0])
        return np.array([s.reward_fail(n_q) if failed else s.R_T, 0.0, 0.0])

    def value(self, policy):
        """(team reward, idle time, waiting time) of an episode under `policy`."""
        return self._recursion(lambda key, join, balk: join if policy[key] else balk)

    def best(self, objective):
        """(team reward, idle time, waiting time) of an episode under the best policy for
        `objective`, the better action taken at every key (ties: Join)."""
        column, sense = METRICS.index(objective), OBJECTIVES[objective]
        return self._recursion(lambda key, join, balk: (
            join if sense * join[column] >= sense * balk[column] else balk))

    def _recursion(self, choose):
        """The values of an episode when `choose(key, Q_join, Q_balk)` gives the values of
        the action taken at each decision key."""
        s = self.s

        @functools.lru_cache(maxsize=None)
        def between(state):
            d, status, tasks, queue = state
            working = [b for b in range(s.n_boats) if status[b] == "A" and tasks[b] > 0]
            if d == 0 or not working:
                working = []  # no event comes, no task ends
            if not queue and not working:
                return np.zeros(3)
            event = (s.lam * len(working) / s.n_boats if s.event_process == "per-boat"
                     else s.lam * bool(working))
            served = queue[:self.servers]
            heads = [s.mu / (s.repair_factor if status[b] == "F" else 1.0) for b in served]
            task = 0.0 if s.task_time == math.inf else 1.0 / s.task_time
            total = event + sum(heads) + task * len(working)
            idle = sum(st != "A" for st in status)
            value = np.array([0.0, idle, len(queue) - len(served)]) / total
            for j, head in enumerate(heads):
                value = value + head / total * between(self._served(state, j))
            for b in working:
                done = list(tasks)
                done[b] -= 1
                value = value + task / total * between((d, status, tuple(done), queue))
                for e in range(s.n_events):
                    key = (state, b, e)
                    p = s.p_fail[e]
                    join = (self._costs(key, True, False)
                            + between(self._after(key, True, False)))
                    balk = (p * (self._costs(key, False, True)
                                 + between(self._after(key, False, True)))
                            + (1 - p) * (self._costs(key, False, False)
                                         + between(self._after(key, False, False))))
                    v = choose(key, join, balk)
                    value = value + event / total / len(working) * s.event_mix[e] * v
            return value

        return between(self.start())


def shared_table_policy(s, table, keys):
    """The labelled policy of a table P(Join)[event, tasks left, N_q] in {0, 1}."""
    def n_q(queue):
        return len(queue) if s.nq_counts == "system" else max(len(queue) - 1, 0)
    return {key: bool(table[key[2], key[0][2][key[1]], n_q(key[0][3])]) for key in keys}


@pytest.mark.parametrize("variant", [{}, {"reading": "rates", "nq_counts": "queue"},
                                     {"event_process": "per-boat"}])
def test_the_exact_optimum_is_the_brute_force_optimum(variant):
    """Every deterministic policy of labelled boats (any function of the whole state, the
    boat and the event type) evaluated by `Labelled`: the best of each objective equals
    `full_optimum`, and a shared table's values equal `full_policy_value`."""
    s = replace(TINY, **variant)
    lab = Labelled(s)
    keys = lab.decision_keys()
    assert 8 <= len(keys) <= 16
    values = np.array([lab.value(dict(zip(keys, actions)))
                       for actions in itertools.product((True, False), repeat=len(keys))])
    for column, (objective, sense) in enumerate(OBJECTIVES.items()):
        best = values[np.argmax(sense * values[:, column]), column]
        assert full_optimum(s, objective).value == pytest.approx(best, rel=1e-10, abs=1e-12)
    # Both actions are optimal somewhere: the brute force is not decided by one action.
    for column, sense in enumerate(OBJECTIVES.values()):
        assert np.ptp(values[:, column]) > 1e-3
    rule = TaskThresholdPolicy(((0, 0),))
    table = rule.join_table(s)
    expected = lab.value(shared_table_policy(s, table, keys))
    full = full_policy_value(s, table)
    np.testing.assert_allclose([full[m] for m in METRICS], expected, rtol=1e-10)


def test_two_operators_exact_optimum_is_the_brute_force_optimum():
    """TINY with two operators, every deterministic policy of labelled boats enumerated:
    the best team reward and idle time equal `full_optimum`; with two boats nobody ever
    waits."""
    s = replace(TINY, n_operators=2)
    lab = Labelled(s)
    keys = lab.decision_keys()
    values = np.array([lab.value(dict(zip(keys, actions)))
                       for actions in itertools.product((True, False), repeat=len(keys))])
    for column, (objective, sense) in enumerate(list(OBJECTIVES.items())[:2]):
        best = values[np.argmax(sense * values[:, column]), column]
        assert full_optimum(s, objective).value == pytest.approx(best, rel=1e-10, abs=1e-12)
        assert np.ptp(values[:, column]) > 1e-3
    assert np.abs(values[:, 2]).max() == 0.0 and full_optimum(s, "wait_time").value == 0.0


# Three boats of two tasks, three decisions, two event types: the brute force solves the
# labelled chain by backward induction (`Labelled.best`), too many policies to list.
THREE = Scenario(n_boats=3, n_locations=6, lam=0.7, mu=0.8, episode_events=3, task_time=3.0,
                 event_names=("E1", "E2"), p_fail=(0.7, 0.1), event_mix=(0.5, 0.5),
                 repair_factor=3.0)


@pytest.mark.parametrize("variant", [{}, {"reading": "rates", "nq_counts": "queue"},
                                     {"event_process": "per-boat"}])
@pytest.mark.parametrize("servers", [1, 2, 3])
def test_several_operators_exact_optimum_is_the_labelled_optimum(variant, servers):
    """With c operators, the best policy of labelled boats (an independent recursion over
    the continuous-time chain, the times integrated over the holding times) has the
    values of `full_optimum` in each objective, and a shared table's values are
    `full_policy_value`'s; the best policy beats always joining and always balking, so
    the comparison is not decided by one action."""
    s = replace(THREE, n_operators=servers, **variant)
    lab = Labelled(s)
    keys = lab.decision_keys()
    join = lab.value(dict.fromkeys(keys, True))
    balk = lab.value(dict.fromkeys(keys, False))
    for column, (objective, sense) in enumerate(OBJECTIVES.items()):
        best, exact = lab.best(objective), full_optimum(s, objective)
        np.testing.assert_allclose([exact.team_reward, exact.idle_time, exact.wait_time],
                                   best, rtol=1e-10, atol=1e-12)
        if servers < s.n_boats or objective != "wait_time":  # else nobody waits
            assert sense * best[column] > sense * max(join[column], balk[column],
                                                      key=lambda v: sense * v) + 1e-6
    table = TaskThresholdPolicy(((0, 1, 0), (0, 0, -1))).join_table(s)
    full = full_policy_value(s, table)
    np.testing.assert_allclose([full[m] for m in METRICS],
                               lab.value(shared_table_policy(s, table, keys)), rtol=1e-10)


@pytest.mark.parametrize("policy", [AlwaysJoin(), ThresholdPolicy((2, 0, -1)),
                                    TaskThresholdPolicy(((0, 2, 1), (0, 0, 2), (0, -1, 0))),
                                    RandomPolicy(0.5)])
@pytest.mark.parametrize("operators", [1, 2])
def test_the_simulator_meets_the_exact_values(policy, operators, assert_mean):
    """The simulator's means of a fixed policy agree with `full_policy_value` within 5
    standard errors (fixed seeds 0..39, 50 episodes each), in each metric, with one
    operator and with two. The standard error must be within 5 % of the value; with two
    operators the waiting time is a small part of the idle time (0.2 to 0.6 time units an
    episode against 17 to 23), and its standard error must be within 5 % of the idle
    time."""
    s = replace(SMALL, n_operators=operators)
    exact = full_policy_value(s, policy.join_table(s))
    means = seed_means(evaluate(s, policy, 50, range(40)))
    for metric in METRICS:
        scale = exact["idle_time"] if operators > 1 and metric == "wait_time" else exact[metric]
        assert_mean(means[metric], exact[metric], n_se=5.0,
                    max_rel_se=0.05 * abs(scale / exact[metric]))


def test_no_policy_passes_the_exact_optimum():
    """Every threshold rule by event type, and a sample of rules by event type and tasks
    left (fixed seed), evaluated exactly, stays within the optimum of each objective; the
    optimum's own values are those of a policy (no better than itself)."""
    s = replace(SMALL, episode_events=6)
    optimum = {m: full_optimum(s, m) for m in METRICS}
    rules = [ThresholdPolicy(r) for r in itertools.product(range(-1, 3), repeat=3)]
    rng = np.random.default_rng(4)
    rules += [TaskThresholdPolicy(tuple(tuple(row) for row in rng.integers(-1, 3, (3, 3))))
              for _ in range(40)]
    for rule in rules:
        value = full_policy_value(s, rule.join_table(s))
        for objective, sense in OBJECTIVES.items():
            assert sense * value[objective] <= sense * optimum[objective].value + 1e-9
    for objective, b in optimum.items():
        assert getattr(b, objective) == b.value


@pytest.mark.slow
def test_no_simulated_policy_passes_the_bound_of_the_paper_scenario():
    """At the paper's scenario, the simulated means (seeds 0..9, 30 episodes) of FIFO, Naor,
    always-balk and the best rule found for the idle time stay within 4 standard errors
    of the exact optimum of each objective; the decision-wise bound is weaker."""
    s = Scenario()
    best_idle = TaskThresholdPolicy(((0, 4, 4, 4, 4, 4, 4), (0, -1, -1, 0, 0, -1, -1),
                                     (0,) + (-1,) * 6))
    optimum = {m: bound(s, m) for m in METRICS}
    assert all(b.method == "exact optimum" for b in optimum.values())
    for policy in (AlwaysJoin(), NaorPolicy(), AlwaysBalk(), best_idle):
        means = seed_means(evaluate(s, policy, 30, range(10)))
        for objective, sense in OBJECTIVES.items():
            se = means[objective].std(ddof=1) / math.sqrt(len(means))
            assert sense * means[objective].mean() <= sense * optimum[objective].value + 4 * se
    for objective, sense in OBJECTIVES.items():
        assert sense * decision_bound(s, objective).value >= sense * optimum[objective].value


def test_the_decision_wise_bound_is_weaker_than_the_exact_optimum():
    for s in (SMALL, replace(SMALL, event_process="per-boat", reading="rates"),
              replace(SMALL, nq_counts="queue", repair_factor=4.0),
              replace(SMALL, n_operators=2), replace(SMALL, n_operators=3, reading="rates")):
        for objective, sense in OBJECTIVES.items():
            assert (sense * decision_bound(s, objective).value
                    >= sense * full_optimum(s, objective).value - 1e-9)


@pytest.mark.parametrize("process", ["autonomy", "any-boat", "per-boat"])
def test_decisions_reached_when_no_boat_idles(process, assert_proportion):
    """Balks that never fail keep every boat working: the event clock then runs exactly
    the bound's S, and the share of episodes that reach decision i is P(A_i < S)."""
    s = replace(SMALL, p_fail=(0.0, 0.0, 0.0), event_process=process)
    reached = decisions_reached(s)
    assert np.all(np.diff(reached) <= 0) and 0 < reached[-1] < reached[0] <= 1
    decisions = evaluate(s, AlwaysBalk(), 100, range(20)).decisions.to_numpy()
    for i in (2, 5, 8):
        assert_proportion(int((decisions >= i).sum()), decisions.size, reached[i - 1])


@pytest.mark.parametrize("variant", [{}, {"reading": "rates"}, {"nq_counts": "queue"}])
def test_the_decision_wise_bound_holds_where_events_strike_waiting_boats(variant):
    """Under "any-boat", where the exact optimum is not solved, `bound` is decision-wise and
    the simulated means of fixed policies (seeds 0..19, 40 episodes) stay within it, up to
    4 standard errors."""
    s = replace(SMALL, event_process="any-boat", **variant)
    assert not exactly_solved(s)
    bounds = {m: bound(s, m) for m in METRICS}
    assert {b.method for b in bounds.values()} == {"decision-wise"}
    for policy in (AlwaysJoin(), AlwaysBalk(), ThresholdPolicy((0, 1, 7)), RandomPolicy(0.3)):
        means = seed_means(evaluate(s, policy, 40, range(20)))
        for objective, sense in OBJECTIVES.items():
            se = means[objective].std(ddof=1) / math.sqrt(len(means))
            assert sense * means[objective].mean() <= sense * bounds[objective].value + 4 * se


def test_state_count_and_refusals():
    assert state_count(5, 6) == 457446
    assert state_count(2, 1) == full_optimum(TINY, "idle_time").states
    with pytest.raises(ValueError, match="discipline must be 'fifo'"):
        full_optimum(replace(SMALL, discipline="sjf"))
    with pytest.raises(ValueError, match="event_process must be one of"):
        full_optimum(replace(SMALL, event_process="any-boat"))
    with pytest.raises(ValueError, match="MAX_STATES"):
        full_optimum(Scenario(n_boats=12, n_locations=60))
    assert state_count(12, 5) > MAX_STATES
    with pytest.raises(ValueError, match="objective must be one of"):
        bound(SMALL, "reward")
    with pytest.raises(ValueError, match=r"join_prob must have shape \(3, 3, 4\)"):
        full_policy_value(SMALL, np.ones((3, 5)))
    with pytest.raises(ValueError, match="probabilities"):
        full_policy_value(SMALL, np.full((3, 3, 4), 2.0))
    with pytest.raises(TypeError, match="scenario must be a Scenario"):
        bound(None)


@pytest.mark.parametrize("scenario, objective, error, match", [
    ({}, "team_reward", TypeError, "scenario"),
    (Scenario(), ["team_reward"], ValueError, "objective"),
    (Scenario(), "reward", ValueError, "objective")])
def test_bound_names_a_bad_argument_before_keeping_anything(scenario, objective, error, match):
    with pytest.raises(error, match=match):
        bound(scenario, objective)


def test_decisions_reached_is_lowered_by_the_integrals_estimated_error(monkeypatch):
    """Each entry is a lower bound although its integral is only computed to within its
    estimated error: it is lowered by that error when it exceeds the 1e-9 margin (here a
    stand-in integral of 0.5 with an error of 0.1), by the margin otherwise."""
    from balking.exact import bounds
    s = Scenario(episode_events=3)
    monkeypatch.setattr(bounds.integrate, "quad", lambda *args, **kwargs: (0.5, 0.1))
    assert decisions_reached(s) == pytest.approx([0.4] * 3, abs=1e-15)
    monkeypatch.setattr(bounds.integrate, "quad", lambda *args, **kwargs: (0.5, 1e-13))
    assert decisions_reached(s) == pytest.approx([0.5 - 1e-9] * 3, abs=1e-15)
