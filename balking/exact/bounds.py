"""Upper bounds of what any policy can reach in the full model (tasks that end included).

`bound(scenario, objective)` gives, for one objective of `balking.exact.optimal.OBJECTIVES`
(the team reward, maximised; the idle or the waiting time, minimised), a value that no
policy of the boats passes in expectation over an episode, by one of two methods
(`METHODS`):

"exact optimum" (`full_optimum`)
    Backward induction over the full model with boats told apart by their state only,
    under FIFO operators (`n_operators` of them, the first requests of the system in
    service) and events that strike working boats only (`SOLVED_PROCESSES`), up to
    `MAX_STATES` states (`state_count`). The state after a decision is the content of
    the system in FIFO order (each request's kind and its boat's tasks left) and the
    multiset of the tasks left of the boats in autonomy; at a decision, also the deciding
    boat's tasks left, the event type and the decisions left. Between two decisions task
    ends and service ends each lower the total tasks left or the requests, so each stage
    is one pass over the states in that order. A request's idle and waiting time are
    charged when it enters the system (`_waits` with several operators).
"decision-wise" (`decision_bound`)
    For any operators and event process: each decision's best expected reward at the most
    favourable N_q it can see, each request's own service as its least idle time, and the
    least probability that each decision is reached (`decisions_reached`).

`full_policy_value` evaluates by the same recursion a fixed table P(Join) by (event, tasks
left, N_q) shared by every boat (`Policy.join_table`): the expected values the simulator
estimates. Why the state is Markov, why the idle and waiting time may be charged at entry,
and the decision-wise relaxation's derivation: docs/model.md, section "Upper bounds of the
size claims".
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy import integrate, stats

from ..model.checks import as_floats, check_choice, check_memory, check_probabilities
from ..model.scenario import Scenario, check_scenario
from .optimal import OBJECTIVES, SOLVED_PROCESSES

METHODS = ("exact optimum", "decision-wise")
"""The methods of a bound: the exact optimum of the full model, or the decision-wise
relaxation (see the module's docstring)."""

MAX_STATES = 3_000_000
"""Most states of the full model solved exactly (5 boats of 6 tasks have 457 446):
building the state space is a Python loop of a few microseconds per state, so this keeps
one solution within about a minute; larger fleets get the decision-wise bound."""

_METRICS = tuple(OBJECTIVES)


@dataclass(frozen=True, eq=False)
class Bound:
    """A bound of one objective over every policy of a scenario. Made by `bound`,
    `full_optimum` and `decision_bound`.

    Parameters
    ----------
    scenario : Scenario
        The scenario bounded.
    objective : str
        The objective bounded, a key of `balking.exact.optimal.OBJECTIVES`.
    method : str
        How the bound was obtained, one of `METHODS`.
    value : float
        The most team reward, or the least idle or waiting time, that any policy can
        reach in expectation over an episode (starting with all boats in autonomy and an
        empty queue). With `method` "exact optimum" it is reached, by the optimal policy.
    team_reward, idle_time, wait_time : float, default NaN
        The optimal policy's expected team reward, idle and waiting time of an episode
        (method "exact optimum"); NaN for "decision-wise".
    states : int, default 0
        Post-decision states of the exact solution.
    """

    scenario: Scenario
    objective: str
    method: str
    value: float
    team_reward: float = math.nan
    idle_time: float = math.nan
    wait_time: float = math.nan
    states: int = 0
    """Post-decision states of the exact solution (0 for the decision-wise bound)."""


def _compositions(total: int, parts: int):
    """Every tuple of `parts` non-negative integers summing to `total`."""
    for bars in itertools.combinations(range(total + parts - 1), parts - 1):
        edges = (-1,) + bars + (total + parts - 1,)
        yield tuple(edges[i + 1] - edges[i] - 1 for i in range(parts))


def state_count(n_boats: int, max_tasks: int) -> int:
    """Post-decision states of the full model's exact solution.

    For k = 0 .. n_boats requests in the system, (2 max_tasks)**k ordered contents (kind
    and tasks left of each) times the multisets of tasks left 0 .. max_tasks of the
    n_boats - k others.

    Parameters
    ----------
    n_boats : int
        Boats, >= 1.
    max_tasks : int
        The most tasks a boat has, >= 1.

    Returns
    -------
    int
        The number of states, to compare with `MAX_STATES` before building them.

    Examples
    --------
    >>> state_count(5, 6)
    457446
    """
    return sum((2 * max_tasks) ** k * math.comb(n_boats - k + max_tasks, max_tasks)
               for k in range(n_boats + 1))


class _Space:
    """The states of the full model for `n_boats` boats of at most `max_tasks` tasks and
    `servers` operators, and the index of each state's successors. A request is coded
    kind * max_tasks + (t - 1), kind 0 a join's, 1 a repair, t its boat's tasks left (a
    queued boat has at least 1); the first `servers` requests are in service."""

    def __init__(self, n_boats: int, max_tasks: int, servers: int):
        n, T, m = n_boats, max_tasks, servers
        keys = [(queue, counts) for k in range(n + 1)
                for counts in _compositions(n - k, T + 1)
                for queue in itertools.product(range(2 * T), repeat=k)]
        index = {key: i for i, key in enumerate(keys)}
        S = len(keys)
        dummy = S  # a row of zeros: the successor of an impossible move
        self.n_boats, self.max_tasks, self.n_states = n, T, S
        self.counts = np.array([c for _, c in keys])  # (S, T + 1), tasks left 0 .. T
        # (S, n): each state's request codes from the head, -1 past its last
        codes = np.array([q + (-1,) * (n - len(q)) for q, _ in keys]).reshape(S, n)
        present = codes >= 0
        kinds = np.where(present, codes // T, 0)  # 1 for a repair
        self.length = present.sum(axis=1)
        self.repairs = kinds.sum(axis=1)
        self.kind_code = (kinds << np.arange(n)).sum(axis=1)  # bit j: the j-th is a repair
        # (S, m): whether a request is in service at position j, and whether it is a repair
        self.serving, self.serving_repair = present[:, :m], kinds[:, :m].astype(bool)
        queued = np.where(present, codes % T + 1, 0).sum(axis=1)
        self.total_tasks = self.counts @ np.arange(T + 1) + queued
        self.service = np.full((S, m), dummy)
        self.task = np.full((S, T + 1), dummy)
        pairs = []  # (state, tasks left of the deciding boat, after a join, after a failure)
        for i, (queue, counts) in enumerate(keys):
            for j in range(min(len(queue), m)):
                back = list(counts)
                back[queue[j] % T + 1] += 1
                self.service[i, j] = index[(queue[:j] + queue[j + 1:], tuple(back))]
            for t in range(1, T + 1):
                if counts[t] == 0:
                    continue
                done = list(counts)
                done[t] -= 1
                done[t - 1] += 1
                self.task[i, t] = index[(queue, tuple(done))]
                if len(queue) < n:
                    left = list(counts)
                    left[t] -= 1
                    left = tuple(left)
                    pairs.append((i, t, index[(queue + (t - 1,), left)],
                                  index[(queue + (T + t - 1,), left)]))
        self.pair_state, self.pair_tasks, self.pair_join, self.pair_fail = (
            np.array(column) for column in zip(*pairs))
        # Every move between decisions lowers the total tasks left or the requests: in this
        # order each state comes after the states it moves to.
        self.order = np.argsort(self.total_tasks * (n + 1) + self.length, kind="stable")
        self.index = index


@functools.lru_cache(maxsize=4)
def _space(n_boats: int, max_tasks: int, servers: int = 1) -> _Space:
    return _Space(n_boats, max_tasks, servers)


def _check_exact(scenario: Scenario) -> None:
    check_scenario(scenario)
    if scenario.discipline != "fifo":
        raise ValueError(f"discipline must be 'fifo' for the exact optimum, got "
                         f"{scenario.discipline!r}")
    if scenario.event_process not in SOLVED_PROCESSES:
        raise ValueError(f"event_process must be one of {SOLVED_PROCESSES} for the exact "
                         f"optimum, got {scenario.event_process!r}")
    states = state_count(scenario.n_boats, max(scenario.tasks))
    if states > MAX_STATES:
        raise ValueError(f"the full model with n_boats = {scenario.n_boats} and "
                         f"{max(scenario.tasks)} tasks per boat has {states} states; "
                         f"the exact optimum is solved up to MAX_STATES = {MAX_STATES}")
    # W (two stages), U and the level sums of (S, 3) floats, the pairs' Q-values, and
    # per operator in service a successor and a rate of each state.
    pairs = states * max(scenario.tasks)
    servers = min(scenario.n_operators, scenario.n_boats)
    check_memory(8 * 3 * (6 * states + 6 * pairs) + 16 * servers * states,
                 f"the exact optimum of {states} states")


class _Moves(NamedTuple):
    """The moves of the state space (`_Space`), as `_backward` reads them."""

    pair_state: np.ndarray
    """Per decision pair: the state it is taken in."""
    pair_join: np.ndarray
    """Per pair: the state after a join."""
    pair_fail: np.ndarray
    """Per pair: the state after a balk that fails."""
    service: np.ndarray
    """Per state and position j in service: the state after that service ends (the zero
    row if none)."""
    task: np.ndarray
    """Per state and tasks left t: the state after a boat of t tasks ends one."""
    counts: np.ndarray
    """Per state and tasks left t: the boats in autonomy with t tasks left."""
    order: np.ndarray
    """The states in the order of (total tasks left, requests), which every move lowers."""


class _Rates(NamedTuple):
    """The clocks between two decisions, per state."""

    event: np.ndarray
    """The event rate rho."""
    head: np.ndarray
    """Per position j in service: its service rate (0 where no request is)."""
    task: float
    """The rate at which one working boat ends a task, 1 / task_time."""
    inverse: np.ndarray
    """1 / (the sum of every rate), 0 where nothing moves."""


class _Terms(NamedTuple):
    """A decision's terms: its weight and the (team reward, idle time, waiting time) of
    each outcome, in the order of OBJECTIVES."""

    share: np.ndarray
    """Per pair: P(the event strikes a boat of the pair's tasks left)."""
    join: np.ndarray
    """Per pair, (P, 3): the terms of a join."""
    fail: np.ndarray
    """Per pair, (P, 3): the terms of a balk that fails."""
    ok: np.ndarray
    """(3,): the terms of a balk that ends well."""
    p_fail: np.ndarray
    """Per event type: the probability that a balk fails."""
    mix: np.ndarray
    """Per event type: its probability."""


class _Rule(NamedTuple):
    """The action taken: the best for `column` of OBJECTIVES (`sense` +1 maximised, -1
    minimised) when `column` >= 0, else P(Join) `join_prob[pair, event]`."""

    column: int
    sense: float
    join_prob: np.ndarray


@njit(cache=True)
def _backward(episode_events, moves, rates, terms, rule):  # pragma: no cover (compiled)
    """W after `episode_events` stages of backward induction (see `_solve`), each action
    taken by `rule`."""
    pair_state, pair_join, pair_fail = moves.pair_state, moves.pair_join, moves.pair_fail
    service, task, counts = moves.service, moves.task, moves.counts
    rho, head_rate, task_rate, inverse = rates.event, rates.head, rates.task, rates.inverse
    share, r_join, r_fail, r_ok = terms.share, terms.join, terms.fail, terms.ok
    p_fail, mix = terms.p_fail, terms.mix
    column, sense, join_prob = rule.column, rule.sense, rule.join_prob
    n_rows = len(rho) + 1
    W = np.zeros((n_rows, 3))
    qj, qb = np.zeros(3), np.zeros(3)
    for _ in range(episode_events):
        U = np.zeros((n_rows, 3))
        for i in range(len(pair_state)):
            x = pair_state[i]
            for e in range(len(mix)):
                p = p_fail[e]
                for c in range(3):
                    qj[c] = r_join[i, c] + W[pair_join[i], c]
                    qb[c] = (p * (r_fail[i, c] + W[pair_fail[i], c])
                             + (1 - p) * (r_ok[c] + W[x, c]))
                if column >= 0:
                    j = 1.0 if sense * qj[column] >= sense * qb[column] else 0.0
                else:
                    j = join_prob[i, e]
                w = share[i] * mix[e]
                for c in range(3):
                    U[x, c] += w * (j * qj[c] + (1 - j) * qb[c])
        new = np.zeros((n_rows, 3))
        for x in moves.order:
            # the three objectives' sums side by side, each in the order rho, services, tasks
            r = rho[x]
            a0, a1, a2 = r * U[x, 0], r * U[x, 1], r * U[x, 2]
            for j in range(service.shape[1]):
                h, y = head_rate[x, j], service[x, j]
                a0, a1, a2 = a0 + h * new[y, 0], a1 + h * new[y, 1], a2 + h * new[y, 2]
            for t in range(1, task.shape[1]):
                h, y = task_rate * counts[x, t], task[x, t]
                a0, a1, a2 = a0 + h * new[y, 0], a1 + h * new[y, 1], a2 + h * new[y, 2]
            new[x, 0], new[x, 1], new[x, 2] = a0 * inverse[x], a1 * inverse[x], a2 * inverse[x]
        W = new
    return W


def _waits(length: np.ndarray, code: np.ndarray, servers: int, mu: float,
           repair_factor: float) -> np.ndarray:
    """The expected wait, under FIFO with `servers` operators, of a request that enters
    behind each content (its `length` and `code`: bit j set if the j-th request is a
    repair).

    Behind a content a of at least `servers` requests, the first `servers` are served at
    rates r_j (mu, or mu / repair_factor for a repair) and the request waits T(a) = (1 +
    sum_j r_j T(a without its j-th)) / sum_j r_j; behind fewer it is served at once."""
    rates = (mu, mu / repair_factor)

    @functools.lru_cache(maxsize=None)
    def wait(kinds: tuple[int, ...]) -> float:
        if len(kinds) < servers:
            return 0.0
        serving = [rates[kind] for kind in kinds[:servers]]
        later = sum(r * wait(kinds[:j] + kinds[j + 1:]) for j, r in enumerate(serving))
        return (1.0 + later) / sum(serving)

    keys, inverse = np.unique(np.column_stack([length, code]), axis=0, return_inverse=True)
    values = np.array([wait(tuple((int(c) >> j) & 1 for j in range(int(k)))) for k, c in keys])
    return values[inverse.ravel()]


def _solve(s: Scenario, objective: str | None,
           table: np.ndarray | None) -> tuple[np.ndarray, int]:
    """Backward induction on the full model: the (team reward, idle time, waiting time) of
    an episode under the optimal policy for `objective`, or under the fixed `table`
    P(Join)[event, tasks left, N_q]; and the number of states.

    W_d(x) is the expected sum, over the d decisions left and the drain, of the three
    from the post-decision state x; U_d(x) the same at a decision in x, averaged over the
    deciding boat (a working boat, uniformly) and the event type, the better action (or
    the table's) taken. Between decisions, W_d(x) = (rho U_d(x) + sum_j head_rate_j
    W_d(x, the j-th request in service served) + sum_t task_rate m_t W_d(x, a boat of t
    tasks has t - 1)) / (their sum): the states in the order of (total tasks left,
    requests), which every move lowers."""
    n, T = s.n_boats, max(s.tasks)
    servers = min(s.n_operators, n)
    sp = _space(n, T, servers)
    S = sp.n_states
    working = sp.counts[:, 1:].sum(axis=1)
    if s.event_process == "per-boat":
        rho = s.lam * working / n
    else:
        rho = np.where(working > 0, s.lam, 0.0)
    head_rate = np.where(sp.serving, np.where(sp.serving_repair, s.mu / s.repair_factor,
                                              s.mu), 0.0)
    task_rate = 0.0 if s.task_time == math.inf else 1.0 / s.task_time
    total = rho + head_rate.sum(axis=1) + task_rate * working
    inverse = np.divide(1.0, total, out=np.zeros(S), where=total > 0)
    # Per pair (decision): N_q and the costs of a join, a failure and a balk that ends well.
    x, t = sp.pair_state, sp.pair_tasks
    k = sp.length[x]
    n_q = k if s.nq_counts == "system" else np.maximum(k - 1, 0)
    if servers == 1:  # the means of the services ahead, as _waits gives with one server
        ahead = ((k - sp.repairs[x]) + sp.repairs[x] * s.repair_factor) / s.mu
    else:
        ahead = _waits(k, sp.kind_code[x], servers, s.mu, s.repair_factor)
    r_join = np.column_stack([s.reward_join(n_q), ahead + 1 / s.mu, ahead])
    r_fail = np.column_stack([s.reward_fail(n_q), ahead + s.repair_factor / s.mu, ahead])
    r_ok = np.array([s.R_T, 0.0, 0.0])
    share = sp.counts[x, t] / working[x]  # P(the event strikes a boat of t tasks left)
    if table is None:
        column, sense = _METRICS.index(objective), OBJECTIVES[objective]
        join_prob = np.zeros((1, 1))
    else:
        column, sense = -1, 1.0
        join_prob = np.ascontiguousarray(table[:, t, n_q].T)
    moves = _Moves(x, sp.pair_join, sp.pair_fail, sp.service, sp.task, sp.counts, sp.order)
    rates = _Rates(rho, head_rate, task_rate, inverse)
    terms = _Terms(share, np.ascontiguousarray(r_join), np.ascontiguousarray(r_fail), r_ok,
                   np.asarray(s.p_fail, float), np.asarray(s.event_mix, float))
    W = _backward(s.episode_events, moves, rates, terms, _Rule(column, float(sense), join_prob))
    start = sp.index[((), tuple(int(c) for c in np.bincount(s.tasks, minlength=T + 1)))]
    return W[start], S


def full_optimum(scenario: Scenario, objective: str = "team_reward") -> Bound:
    """The exact optimum of `objective` over every policy of the full model.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a FIFO operator and events that strike working boats only
        (`SOLVED_PROCESSES`), of at most `MAX_STATES` states (`state_count`).
    objective : str
        "team_reward" (maximised), "idle_time" or "wait_time" (minimised).

    Returns
    -------
    Bound
        Method "exact optimum": the optimal expected value of an episode, and the team
        reward, idle and waiting time of the policy that reaches it (ties go to Join).

    Raises
    ------
    ValueError
        For another operator or event process, too many states or an unknown objective.

    Examples
    --------
    >>> import numpy as np
    >>> from balking import Scenario
    >>> s = Scenario(n_boats=2, n_locations=2, episode_events=3)
    >>> b = full_optimum(s, "idle_time")
    >>> always_join = full_policy_value(s, np.ones((s.n_events, s.n_boats + 1)))
    >>> b.method, b.value <= always_join["idle_time"]
    ('exact optimum', True)
    """
    _check_exact(scenario)
    check_choice("objective", objective, _METRICS)
    values, states = _solve(scenario, objective, None)
    return Bound(scenario, objective, METHODS[0], float(values[_METRICS.index(objective)]),
                 *(float(v) for v in values), states=states)


def full_policy_value(scenario: Scenario, join_prob) -> dict[str, float]:
    """The expected team reward, idle and waiting time of an episode of the full model
    under a fixed policy shared by every boat.

    Parameters
    ----------
    scenario : Scenario
        As for `full_optimum`.
    join_prob : array_like
        P(Join) by [event, tasks left, N_q], of shape (n_events, max(tasks) + 1,
        n_boats + 1), or by [event, N_q] for a policy blind to the tasks left, of shape
        (n_events, n_boats + 1): `Policy.join_table(scenario)`.

    Returns
    -------
    dict
        {"team_reward": ..., "idle_time": ..., "wait_time": ...}.

    Raises
    ------
    ValueError
        As `full_optimum`, or for a table of another shape or not of probabilities.
    """
    _check_exact(scenario)
    shape = (scenario.n_events, max(scenario.tasks) + 1, scenario.n_boats + 1)
    table = as_floats("join_prob", join_prob, f"an array of probabilities of shape {shape}")
    if table.shape == (shape[0], shape[2]):
        table = np.broadcast_to(table[:, None, :], shape)
    if table.shape != shape:
        raise ValueError(f"join_prob must have shape {shape} (n_events, max(tasks) + 1, "
                         f"n_boats + 1) or {(shape[0], shape[2])}, got {table.shape}")
    check_probabilities("join_prob", table)
    values, _ = _solve(scenario, None, table)
    return dict(zip(_METRICS, (float(v) for v in values)))


def decisions_reached(scenario: Scenario) -> np.ndarray:
    """Lower bounds, whatever the policy, of the probability that each decision of an
    episode is reached.

    P(decision i) >= P(A_i < S), with A_i ~ Gamma(i, 1/lam) the event clock's time of
    the i-th event and S the least time the clock runs before the last task ends: max_b
    W_b ("autonomy", "any-boat") or sum_b W_b / n_boats ("per-boat"), W_b ~
    Gamma(tasks_b, task_time) the total work of boat b (docs/model.md, section "The
    decision-wise bound"). Each entry is one numerical integral (`scipy.integrate.quad`,
    over the middle of A_i's distribution, which leaves out at most 2e-12 of it), lowered
    by its estimated error or 1e-9, whichever is larger, and clipped to [0, 1].

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    numpy.ndarray
        Of length episode_events: entry i - 1 bounds P(decision i) from below; all ones
        when tasks never end (``task_time = math.inf``).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.

    Examples
    --------
    >>> import math
    >>> from balking import Scenario
    >>> decisions_reached(Scenario(episode_events=3, task_time=math.inf))
    array([1., 1., 1.])
    """
    s = check_scenario(scenario)
    D = s.episode_events
    if s.task_time == math.inf:
        return np.ones(D)
    if s.event_process == "per-boat":
        def survival(a):
            return stats.gamma.sf(a, sum(s.tasks), scale=s.task_time / s.n_boats)
    else:
        def survival(a):
            return 1.0 - math.prod(stats.gamma.cdf(a, k, scale=s.task_time)
                                   for k in s.tasks)
    out = np.empty(D)
    for i in range(1, D + 1):
        arrival = stats.gamma(i, scale=1 / s.lam)
        low, high = arrival.ppf(1e-12), arrival.isf(1e-12)
        value, error = integrate.quad(lambda a: arrival.pdf(a) * survival(a), low, high,
                                      limit=200, epsabs=1e-12)
        out[i - 1] = min(1.0, max(0.0, value - max(error, 1e-9)))
    return out


def decision_bound(scenario: Scenario, objective: str = "team_reward") -> Bound:
    """The decision-wise bound of `objective`, valid for any operator and event process.

    With r_i the best expected reward of decision i at the most favourable N_q it can
    see, c = sum_j mix_j min(1 / mu, p_fail_j repair_factor / mu) a decision's least
    expected idle time and P_i from `decisions_reached`: the team reward is at most
    sum_i max(r_i, P_i r_i), the idle time at least c sum_i P_i, the waiting time at
    least 0 (derived in docs/model.md, section "The decision-wise bound").

    Parameters
    ----------
    scenario : Scenario
        Any scenario.
    objective : str
        "team_reward" (an upper bound), "idle_time" or "wait_time" (lower bounds).

    Returns
    -------
    Bound
        Method "decision-wise".

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        For an unknown objective.

    Examples
    --------
    >>> from balking import Scenario
    >>> decision_bound(Scenario(), "wait_time").value
    0.0
    """
    s = check_scenario(scenario)
    check_choice("objective", objective, _METRICS)
    if objective == "wait_time":
        return Bound(s, objective, METHODS[1], 0.0)
    reached = decisions_reached(s)
    p, mix = np.asarray(s.p_fail), np.asarray(s.event_mix)
    if objective == "idle_time":
        cost = float(mix @ np.minimum(1 / s.mu, p * s.repair_factor / s.mu))
        return Bound(s, objective, METHODS[1], cost * float(reached.sum()))
    i = np.arange(1, s.episode_events + 1)
    most = np.minimum(i - 1, s.capacity - 1)
    n_q = most if s.nq_counts == "system" else np.maximum(most - 1, 0)
    join = s.R_S - s.reward_terms["t_serv"]
    balk = p[None, :] * s.reward_fail(n_q)[:, None] + (1 - p[None, :]) * s.R_T
    best = np.maximum(join, balk) @ mix
    return Bound(s, objective, METHODS[1], float(np.maximum(best, reached * best).sum()))


def exactly_solved(scenario: Scenario) -> bool:
    """Whether `bound` solves `scenario` exactly.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    bool
        True for a FIFO operator, an event process of `SOLVED_PROCESSES` and at most
        `MAX_STATES` states (`state_count`).

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.

    Examples
    --------
    >>> from balking import Scenario
    >>> exactly_solved(Scenario()), exactly_solved(Scenario(discipline="sjf"))
    (True, False)
    """
    s = check_scenario(scenario)
    return (s.discipline == "fifo" and s.event_process in SOLVED_PROCESSES
            and state_count(s.n_boats, max(s.tasks)) <= MAX_STATES)


def bound(scenario: Scenario, objective: str = "team_reward") -> Bound:
    """The sharpest bound of `objective` available for `scenario`: the exact optimum of
    the full model where it is solved (`exactly_solved`), else the decision-wise bound.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.
    objective : str
        "team_reward" (no policy earns more in expectation), "idle_time" or "wait_time"
        (no policy idles or waits less).

    Returns
    -------
    Bound
        Method "exact optimum" where `exactly_solved`, else "decision-wise". Kept for
        the last 256 (scenario, objective) pairs.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        For an unknown objective.
    """
    check_scenario(scenario)
    check_choice("objective", objective, _METRICS)
    return _bound(scenario, objective)


@functools.lru_cache(maxsize=256)
def _bound(scenario: Scenario, objective: str) -> Bound:
    """`bound`, kept for its arguments (checked by `bound`, so hashable)."""
    if exactly_solved(scenario):
        return full_optimum(scenario, objective)
    return decision_bound(scenario, objective)


__all__ = ["METHODS", "SOLVED_PROCESSES", "MAX_STATES", "Bound", "state_count",
           "full_optimum", "full_policy_value", "decisions_reached", "decision_bound",
           "exactly_solved", "bound"]
