"""The exact optimal policy of the queue-only problem, by backward induction.

The queue-only problem is the simulator with tasks that never end (task_time = math.inf)
and a FIFO operator (`queue_only`): every episode has exactly `episode_events` decisions
and between two decisions nothing but the operator's queue evolves. It is a finite-horizon
Markov decision process, solved (`solve`) for one of three objectives (`OBJECTIVES`), and
fixed policies are evaluated by the same recursion (`policy_value`, `policies_value`).
Its states, transitions and costs, and why the idle and waiting times follow the reward's
recursion, are in docs/model.md, section "Naor's queue and the exact optimum".

What the code computes:

State
    At a decision: the content c of the system (the kinds of its requests in FIFO order,
    the head in service: "S" a join's request, "R" a repair), len(c) <= n_boats - 1; the
    event type e; the decisions left d = episode_events, ..., 1.
Rewards
    As the simulator's, with N_q = len(c) ("system") or max(len(c) - 1, 0) ("queue"):
    Join earns `reward_join(N_q)` and appends "S"; Balk fails with probability p_fail[e],
    earning `reward_fail(N_q)` and appending "R", and otherwise earns R_T.
Transition
    The next decision sees a suffix of the content c' after the decision, reached through
    a product of the probabilities that the next event comes before the head's service
    ends (`SOLVED_PROCESSES`: "autonomy" or "per-boat").
Value
    V_d(c, e) = the better of Q_join and Q_balk for the objective, V_0 = 0,
    Q = E[r + V_{d-1}(next)], undiscounted. Ties go to Join.

Contents are numbered by length, then by a binary code (bit j = 1 if the j-th request
from the head is "R"): content (k, code) has index 2**k - 1 + code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..model.scenario import Scenario, check_scenario
from ..model.checks import as_floats, check_choice, check_memory, check_probabilities

OBJECTIVES = {"team_reward": 1.0, "idle_time": -1.0, "wait_time": -1.0}
"""The objectives and their sense: +1 maximised, -1 minimised."""

MAX_BOATS = 12
"""Largest n_boats solved: the contents number 2**(n_boats + 1) - 1."""

KINDS = "SR"

SOLVED_PROCESSES = ("autonomy", "per-boat")
"""The event processes solved exactly, with a FIFO operator: the queue-only problem
here, the full model in `balking.exact.bounds`."""


def queue_only(scenario: Scenario) -> Scenario:
    """`scenario` with tasks that never end and a FIFO operator: the queue-only problem.

    Parameters
    ----------
    scenario : Scenario
        Any scenario.

    Returns
    -------
    Scenario
        `scenario` with ``task_time = math.inf`` and ``discipline = "fifo"``.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    """
    return replace(check_scenario(scenario), task_time=math.inf, discipline="fifo")


def _check(scenario: Scenario) -> None:
    check_scenario(scenario)
    if scenario.task_time != math.inf:
        raise ValueError(f"task_time must be math.inf for the queue-only problem "
                         f"(see queue_only), got {scenario.task_time!r}")
    if scenario.discipline != "fifo":
        raise ValueError(f"discipline must be 'fifo' for the queue-only problem "
                         f"(see queue_only), got {scenario.discipline!r}")
    if scenario.event_process not in SOLVED_PROCESSES:
        raise ValueError(f"event_process must be one of {SOLVED_PROCESSES} for the exact "
                         f"solution, got {scenario.event_process!r}")
    if scenario.n_operators != 1:
        raise ValueError(f"n_operators must be 1 for the queue-only solution "
                         f"(balking.exact.bounds.full_optimum solves several operators, "
                         f"with tasks that never end too), got {scenario.n_operators}")
    if scenario.n_boats > MAX_BOATS:
        raise ValueError(f"n_boats must be <= {MAX_BOATS} for the exact solution, "
                         f"got {scenario.n_boats}")
    # Q_join, Q_balk (3 floats each) and P(Join) per (decision left, content, event type),
    # kept in lists and then stacked: twice 7 floats of 8 bytes.
    cells = scenario.episode_events * (2**scenario.n_boats - 1) * scenario.n_events
    check_memory(112 * cells, f"the exact solution with episode_events = "
                  f"{scenario.episode_events}, n_boats = {scenario.n_boats} and "
                  f"{scenario.n_events} event types")


class _Queue:
    """The contents of a scenario's system and the race between event and service."""

    def __init__(self, s: Scenario):
        n = s.n_boats
        self.length = np.concatenate([np.full(2**k, k) for k in range(n + 1)])
        self.code = np.concatenate([np.arange(2**k) for k in range(n + 1)])
        self.n_contents = len(self.length)
        self.n_decision = 2**n - 1
        dec = slice(0, self.n_decision)
        k, code = self.length[dec], self.code[dec]
        repairs = np.array([bin(c).count("1") for c in code])
        self.n_q = k if s.nq_counts == "system" else np.maximum(k - 1, 0)
        ahead = ((k - repairs) + repairs * s.repair_factor) / s.mu
        self.join = 2 ** (k + 1) - 1 + code
        self.fail = self.join + 2**k
        # Reward, idle and waiting time of a join, a failure and a balk that ends well, in
        # the order of OBJECTIVES: (M, E, 3).
        r_join = np.stack([s.reward_join(self.n_q), ahead + 1 / s.mu, ahead], axis=-1)
        r_fail = np.stack([s.reward_fail(self.n_q), ahead + s.repair_factor / s.mu, ahead],
                          axis=-1)
        self.r_join = np.broadcast_to(r_join[:, None, :], (len(k), s.n_events, 3))
        self.r_fail = np.broadcast_to(r_fail[:, None, :], (len(k), s.n_events, 3))
        self.r_ok = np.array([s.R_T, 0.0, 0.0])
        self.p_fail = np.asarray(s.p_fail)[None, :, None]
        self.mix = np.asarray(s.event_mix)
        head_rate = np.where(self.code % 2 == 0, s.mu, s.mu / s.repair_factor)
        working = n - self.length
        event_rate = s.lam * (working / n if s.event_process == "per-boat" else 1.0)
        self.p_event = np.where(self.length == 0, 1.0,
                                event_rate / (event_rate + head_rate))
        self.p_event[self.length == n] = 0.0
        self.suffix = np.where(self.length > 0, 2 ** np.maximum(self.length - 1, 0) - 1
                               + self.code // 2, 0)

    def names(self) -> list[str]:
        return ["".join(KINDS[(c >> j) & 1] for j in range(k))
                for k, c in zip(self.length[: self.n_decision], self.code[: self.n_decision])]

    def ahead(self, U: np.ndarray) -> np.ndarray:
        """W(c') = E[U(content at the next decision)] for every post-decision content c'.

        W(c') = p_event(c') U(c') + (1 - p_event(c')) W(c' without its head), by length.
        """
        W = np.zeros((self.n_contents,) + U.shape[1:])
        U_all = np.zeros_like(W)
        U_all[: self.n_decision] = U
        W[0] = U_all[0]
        for k in range(1, self.length[-1] + 1):
            level = slice(2**k - 1, 2 ** (k + 1) - 1)
            p = self.p_event[level, None]
            W[level] = p * U_all[level] + (1 - p) * W[self.suffix[level]]
        return W

    def backward(self, episode_events: int, objective: str = "team_reward"):
        """Backward induction for the best policy for `objective` (a key of `OBJECTIVES`).

        Returns the (team reward, idle time, waiting time) of an episode under it and, per
        d - 1, the arrays Q_join, Q_balk (of the three, shape (M, E, 3)) and P(Join) (M, E).
        """
        column, sense = list(OBJECTIVES).index(objective), OBJECTIVES[objective]
        W = np.zeros((self.n_contents, 3))
        q_join, q_balk, joins = [], [], []
        for _ in range(episode_events):
            qj, qb = self._q(W)
            p = (sense * qj[..., column] >= sense * qb[..., column]).astype(float)
            V = p[..., None] * qj + (1 - p[..., None]) * qb
            U = np.einsum("mek,e->mk", V, self.mix)
            W = self.ahead(U)
            q_join.append(qj)
            q_balk.append(qb)
            joins.append(p)
        return U[0], np.array(q_join), np.array(q_balk), np.array(joins)

    def fixed(self, episode_events: int, tables: np.ndarray) -> np.ndarray:
        """The (team reward, idle time, waiting time) of an episode under each fixed
        policy of `tables` (P(Join) by [policy, event, n_q]), all at once: shape (P, 3)."""
        n = len(tables)
        p = tables.transpose(2, 0, 1)[self.n_q]  # (M, P, E)
        W = np.zeros((self.n_contents, n, 3))
        for _ in range(episode_events):
            qj, qb = self._q(W)  # (M, P, E, 3)
            V = p[..., None] * qj + (1 - p[..., None]) * qb
            U = np.einsum("mpek,e->mpk", V, self.mix)
            W = self.ahead(U.reshape(len(U), -1)).reshape(self.n_contents, n, 3)
        return U[0]

    def _q(self, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Q_join and Q_balk of every decision content and event type, given the values W
        of the post-decision contents (shape (n_contents, ..., 3)): shape (M, ..., E, 3)."""
        extra = (slice(None),) + (None,) * (W.ndim - 2)  # the policies' axis, if any
        r_join, r_fail, p_fail = self.r_join[extra], self.r_fail[extra], self.p_fail[extra]
        joined = W[self.join][..., None, :]
        failed = W[self.fail][..., None, :]
        stayed = W[: self.n_decision][..., None, :]
        qj = r_join + joined
        qb = p_fail * (r_fail + failed) + (1 - p_fail) * (self.r_ok + stayed)
        return qj, qb


@dataclass(frozen=True, eq=False)
class OptimalSolution:
    """The optimal policy of a queue-only scenario for `objective`, per (decisions left,
    content, event). Made by `solve`.

    Parameters
    ----------
    scenario : Scenario
        The queue-only scenario solved.
    objective : str
        The objective optimised, a key of `OBJECTIVES`.
    value, idle_time, wait_time : float
        Expected team reward, total idle time and total waiting time of an episode under
        the policy.
    q_join, q_balk : numpy.ndarray
        ``q_join[d - 1, c, e]`` and ``q_balk[d - 1, c, e]``: the expected objective (team
        reward, idle time or waiting time) of the d decisions left, taking that action now
        and the optimal ones after; shape (episode_events, contents, n_events).
    join : numpy.ndarray of bool
        The optimal action, True for Join (ties: Join); the same shape.
    contents : tuple of str
        The contents seen at a decision, head first ("", "S", "R", "SS", ...).
    n_q : numpy.ndarray
        N_q of each content.
    """

    scenario: Scenario
    objective: str
    """The objective optimised, a key of `OBJECTIVES`."""
    value: float
    """Expected team reward of an episode under the policy (empty system, first type ~
    event_mix): the optimum for "team_reward"."""
    idle_time: float
    """Expected total idle time of an episode under the policy."""
    wait_time: float
    """Expected total waiting time (service excluded) of an episode under the policy."""
    q_join: np.ndarray
    q_balk: np.ndarray
    join: np.ndarray
    contents: tuple[str, ...]
    """The contents c seen at a decision, head first, e.g. "SR" (a request in service, a
    repair waiting)."""
    n_q: np.ndarray
    """N_q of each content."""

    def policy_frame(self) -> pd.DataFrame:
        """The policy as a table.

        Returns
        -------
        pandas.DataFrame
            One row per (decisions_left, content, event), with the columns
            decisions_left, content, n_q, event, action ("join" or "balk"), q_join and
            q_balk.
        """
        D, M, E = self.join.shape
        d, c, e = np.meshgrid(np.arange(D), np.arange(M), np.arange(E), indexing="ij")
        d, c, e = d.ravel(), c.ravel(), e.ravel()
        return pd.DataFrame({
            "decisions_left": d + 1,
            "content": np.asarray(self.contents, dtype=object)[c],
            "n_q": self.n_q[c],
            "event": e,
            "action": np.where(self.join.ravel(), "join", "balk"),
            "q_join": self.q_join.ravel(),
            "q_balk": self.q_balk.ravel(),
        })


def solve(scenario: Scenario, objective: str = "team_reward") -> OptimalSolution:
    """The optimal policy of a queue-only scenario for `objective`, and its values.

    Parameters
    ----------
    scenario : Scenario
        A queue-only scenario (`queue_only`), with an event process of
        `SOLVED_PROCESSES`, at most 12 boats and one operator.
    objective : str, default "team_reward"
        "team_reward" (maximised), "idle_time" or "wait_time" (minimised).

    Returns
    -------
    OptimalSolution
        The policy by (decisions left, content, event type), its Q-values, and its
        expected team reward, idle time and waiting time of an episode.

    Raises
    ------
    TypeError
        If `scenario` is not a `Scenario`.
    ValueError
        If `scenario` is not queue-only, its event process is not solved, it has more
        than 12 boats or more than one operator, or the solution would need more than
        `balking.model.checks.MEMORY_LIMIT`; or `objective` is not one of `OBJECTIVES`.

    Examples
    --------
    >>> from balking import Scenario
    >>> solution = solve(queue_only(Scenario()))
    >>> round(solution.value, 3), round(solution.idle_time, 3)
    (-118.952, 123.758)
    >>> solution.join.shape, solution.contents[:4]
    ((20, 31, 3), ('', 'S', 'R', 'SS'))
    """
    _check(scenario)
    check_choice("objective", objective, tuple(OBJECTIVES))
    queue = _Queue(scenario)
    (value, idle, wait), qj, qb, join = queue.backward(scenario.episode_events, objective)
    column = list(OBJECTIVES).index(objective)
    return OptimalSolution(scenario, objective, float(value), float(idle), float(wait),
                           qj[..., column], qb[..., column], join.astype(bool),
                           tuple(queue.names()), queue.n_q)


def policy_value(scenario: Scenario, join_prob,
                 metrics: tuple[str, ...] = ("team_reward", "idle_time")) -> tuple[float, ...]:
    """Expected `metrics` of an episode under a fixed policy.

    Parameters
    ----------
    scenario : Scenario
        A queue-only scenario, as `solve` takes.
    join_prob : array_like
        ``join_prob[event, n_q]`` is P(Join), the simulator's table (e.g.
        ``AlwaysJoin().join_table(scenario)``), of shape (n_events, n_boats + 1).
    metrics : tuple of str, default ("team_reward", "idle_time")
        Names of `OBJECTIVES` ("wait_time" is the waiting time).

    Returns
    -------
    tuple of float
        The expected value of each metric, in the order of `metrics`.

    Raises
    ------
    TypeError, ValueError
        As `solve` for `scenario`; ValueError if `join_prob` is not probabilities of that
        shape or `metrics` is not a non-empty tuple of names of `OBJECTIVES`.

    Examples
    --------
    >>> from balking import AlwaysJoin, Scenario
    >>> s = queue_only(Scenario())
    >>> [round(v, 3) for v in policy_value(s, AlwaysJoin().join_table(s))]
    [-167.344, 187.344]
    """
    _check(scenario)
    columns = _columns(metrics)
    shape = (scenario.n_events, scenario.n_boats + 1)
    table = as_floats("join_prob", join_prob, f"an array of probabilities of shape {shape}")
    if table.shape != shape:
        raise ValueError(f"join_prob must have shape {shape} (n_events, n_boats + 1), "
                         f"got {table.shape}")
    check_probabilities("join_prob", table)
    values = _Queue(scenario).fixed(scenario.episode_events, table[None])[0]
    return tuple(float(values[c]) for c in columns)


BATCH_BYTES = 2**26
"""Working memory of `policies_value`: it evaluates as many policies at a time as fit."""


def policies_value(scenario: Scenario, join_probs,
                   metrics: tuple[str, ...] = ("team_reward", "idle_time")
                   ) -> tuple[np.ndarray, ...]:
    """`policy_value` of many fixed policies at once, in batches within `BATCH_BYTES`.

    Parameters
    ----------
    scenario : Scenario
        A queue-only scenario, as `solve` takes.
    join_probs : array_like
        ``join_probs[i]`` is the i-th policy's P(Join) by [event, n_q]: shape
        (n_policies, n_events, n_boats + 1), n_policies >= 1.
    metrics : tuple of str, default ("team_reward", "idle_time")
        Names of `OBJECTIVES`.

    Returns
    -------
    tuple of numpy.ndarray
        Per metric, in the order of `metrics`, the expected value of each policy
        (n_policies values), equal to what `policy_value` gives for each.

    Raises
    ------
    TypeError, ValueError
        As `policy_value`.
    """
    _check(scenario)
    columns = _columns(metrics)
    shape = (scenario.n_events, scenario.n_boats + 1)
    allowed = f"an array of probabilities of shape (n_policies, {shape[0]}, {shape[1]})"
    tables = as_floats("join_probs", join_probs, allowed)
    if tables.ndim != 3 or tables.shape[1:] != shape or len(tables) == 0:
        raise ValueError(f"join_probs must be {allowed} with n_policies >= 1, got shape "
                         f"{tables.shape}")
    check_probabilities("join_probs", tables)
    queue = _Queue(scenario)
    # Per policy: W and its three gathers, and Q_join, Q_balk, V of (M, E, 3) floats.
    per_policy = 8 * 3 * (4 * queue.n_contents + 3 * queue.n_decision * scenario.n_events)
    batch = max(1, BATCH_BYTES // per_policy)
    values = np.concatenate([queue.fixed(scenario.episode_events, tables[i:i + batch])
                             for i in range(0, len(tables), batch)])
    return tuple(values[:, c] for c in columns)


def _columns(metrics) -> list[int]:
    """The columns of `metrics` (a non-empty tuple of names of `OBJECTIVES`)."""
    if not (isinstance(metrics, tuple) and metrics):
        raise ValueError(f"metrics must be a non-empty tuple of names from "
                         f"{tuple(OBJECTIVES)}, got {metrics!r}")
    for i, metric in enumerate(metrics):
        check_choice(f"metrics[{i}]", metric, tuple(OBJECTIVES))
    return [list(OBJECTIVES).index(m) for m in metrics]


__all__ = ["OBJECTIVES", "OptimalSolution", "solve", "policy_value", "policies_value", "BATCH_BYTES",
           "queue_only", "SOLVED_PROCESSES"]
