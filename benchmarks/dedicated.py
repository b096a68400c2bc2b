"""IL-O training on the paper's scenario in a loop written for that one configuration.

`train_ilo` is a second implementation of the model of `docs/model.md`, sharing none of
the kernel's code (it reads only the scenario's numbers as the kernel packs them): the team's event stream (Poisson of rate lam while some boat works, each
event striking a working boat drawn uniformly, its type from the event mix), the struck
boat's tasks left counted from its work, its decision by epsilon-greedy on its own table
over (boat, event, tasks left, N_q), the join's request or the balk's failure and
repair, FIFO service, the rewards by N_q, and the paper's Q-update on the boat's next
decision (and a terminal one at the episode's end). It is written for speed: the
episode's scalars are local variables; the working boats a swap-remove list whose
earliest finish is a linear minimum; and the operator has no events of its own, since
under FIFO, with events striking only working boats, a boat has at most one request in
the system, which ends at a release time known when it arrives (D = max(t, D_last) + L;
its wait and its idle time are added then). It makes its own draws, as many as it
needs, so that it gives the kernel's statistics, not its numbers: `check` compares them.
`bench.py` runs it beside the kernel.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numba import njit

import balking as b
from balking.model import kernel as k


@njit(cache=True, nogil=True, error_model="numpy")
def train_ilo(par, tasks, capacity, episodes, events, alpha, gamma, epsilon, rng_env,
              rng_agent, Q, out):
    """`episodes` episodes of IL-O training; each one's team reward, idle time, wait,
    service and decisions into out. Q (n boats x 3 events x (max tasks + 1) x capacity,
    2) holds the boats' tables, a state's row its (boat, event, tasks left, N_q) in mixed
    radix; `par` is the scenario's row of `balking.model.kernel.environment`."""
    n, max_tasks = tasks.shape[0], 0
    for bt in range(n):
        max_tasks = max(max_tasks, tasks[bt])
    n_events = 3
    lam, mu, task_time, repair, r_carry = par[0], par[1], par[2], par[3], par[4]
    mix0, mix1 = par[k.MIX], par[k.MIX + 1]
    p_fail = par[k.MIX + n_events:k.MIX + 2 * n_events]
    r_join = par[k.MIX + 2 * n_events:k.MIX + 2 * n_events + capacity + 1]
    r_fail = par[k.MIX + 2 * n_events + capacity + 1:]
    s_tasks = capacity
    s_event = (max_tasks + 1) * s_tasks
    s_boat = n_events * s_event
    cum = np.zeros((n, max_tasks + 1))
    work, since = np.zeros(n), np.zeros(n)
    task_no, working, place = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64)
    rel_time, rel_boat = np.zeros(n), np.zeros(n, np.int64)
    pend_row, pend_action, pend_reward = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n)
    for e in range(episodes):
        nw = 0
        for bt in range(n):
            for j in range(1, tasks[bt] + 1):
                cum[bt, j] = cum[bt, j - 1] + rng_env.standard_exponential() * task_time
            work[bt], since[bt], task_no[bt], pend_row[bt] = 0.0, 0.0, 0, -1
            if tasks[bt] > 0:
                working[nw], place[bt] = bt, nw
                nw += 1
        alive, t, gap, d_last, stop = nw, 0.0, rng_env.standard_exponential() / lam, 0.0, False
        head = pending = decisions = 0
        reward = idle = wait = service = 0.0
        while True:
            taking = not stop and alive > 0
            t_event = t + gap if taking and nw > 0 else np.inf
            t_retire, first = np.inf, -1
            if taking:
                for i in range(nw):
                    bt = working[i]
                    end = since[bt] + (cum[bt, tasks[bt]] - work[bt])
                    if end < t_retire:
                        t_retire, first = end, i
            t_rel = rel_time[head] if pending > 0 else np.inf
            on = 1.0 if taking and nw > 0 else 0.0
            if t_rel <= t_retire and t_rel <= t_event:
                if t_rel == np.inf:
                    break
                gap -= on * (t_rel - t)
                t = t_rel
                bt = rel_boat[head]
                head = head + 1 if head + 1 < n else 0
                pending -= 1
                if not stop:
                    since[bt] = t
                    working[nw], place[bt] = bt, nw
                    nw += 1
            elif t_retire <= t_event:
                gap -= on * (t_retire - t)
                t = t_retire
                bt = working[first]
                nw -= 1
                working[first] = working[nw]
                place[working[first]] = first
                alive -= 1
            else:
                t = t_event
                bt = working[min(int(rng_env.random() * nw), nw - 1)]
                u = rng_env.random()
                event = 0 if u < mix0 else (1 if u < mix1 else 2)
                nq = pending
                done, now = task_no[bt], work[bt] + (t - since[bt])
                while done < tasks[bt] and cum[bt, done + 1] <= now:
                    done += 1
                task_no[bt] = done
                row = bt * s_boat + event * s_event + (tasks[bt] - done) * s_tasks + nq
                q_join, q_balk = Q[row, 0], Q[row, 1]
                x = rng_agent.random()
                if x < epsilon:
                    action = 0 if x < 0.5 * epsilon else 1
                elif q_join != q_balk:
                    action = 0 if q_join > q_balk else 1
                else:
                    action = 0 if rng_agent.random() < 0.5 else 1
                if pend_row[bt] >= 0:
                    p, a = pend_row[bt], pend_action[bt]
                    Q[p, a] += alpha * (pend_reward[bt] + gamma * max(q_join, q_balk) - Q[p, a])
                length = 0.0
                if action == 0:
                    r, length = r_join[nq], rng_env.standard_exponential() / mu
                elif rng_env.random() < p_fail[event]:
                    r, length = r_fail[nq], rng_env.standard_exponential() / mu * repair
                else:
                    r = r_carry
                if length > 0.0:
                    begin = max(t, d_last)
                    d_last = begin + length
                    wait += begin - t
                    idle += d_last - t
                    service += length
                    work[bt] = now
                    i = place[bt]
                    nw -= 1
                    working[i] = working[nw]
                    place[working[i]] = i
                    tail = head + pending
                    tail = tail - n if tail >= n else tail
                    rel_time[tail], rel_boat[tail] = d_last, bt
                    pending += 1
                pend_row[bt], pend_action[bt], pend_reward[bt] = row, action, r
                reward += r
                decisions += 1
                if decisions == events:
                    stop = True
                else:
                    gap = rng_env.standard_exponential() / lam
        for bt in range(n):
            if pend_row[bt] >= 0:
                p, a = pend_row[bt], pend_action[bt]
                Q[p, a] += alpha * (pend_reward[bt] - Q[p, a])
        out[e, 0], out[e, 1], out[e, 2], out[e, 3], out[e, 4] = (reward, idle, wait, service,
                                                                 decisions)


STATISTICS = ("team_reward", "idle_time", "wait_time", "service_time", "decisions")
"""The columns of `train_ilo`'s out."""


def run(episodes: int, seed: int) -> pd.DataFrame:
    """`episodes` episodes of IL-O training on the paper's scenario, seed `seed`: the
    columns `STATISTICS`, one row per episode."""
    s = b.Scenario()
    learner = b.IndependentLearners(observe_queue=True)
    env = k.environment(s)
    Q = np.zeros((s.n_boats * s.n_events * (max(s.tasks) + 1) * s.capacity, 2))
    out = np.empty((episodes, len(STATISTICS)))
    rng_env, rng_agent = (np.random.default_rng(g) for g in
                          np.random.SeedSequence([seed, 24]).spawn(2))
    train_ilo(env.par[0], env.cfg[k.TASKS0:], s.capacity, episodes, s.episode_events,
              learner.alpha, learner.gamma, learner.epsilon, rng_env, rng_agent, Q, out)
    return pd.DataFrame(out, columns=STATISTICS)


def check(seeds: int = 16, episodes: int = 2000, z: float = 4.0) -> pd.DataFrame:
    """Raise unless `run` and `balking.train` give the same mean of every statistic over
    `seeds` seeds of `episodes` episodes, within z standard errors (of the difference of
    the two means of the seeds' means); return the comparison."""
    ours = pd.concat([run(episodes, seed).assign(seed=seed) for seed in range(seeds)])
    kernel = b.train(b.Scenario(), b.IndependentLearners(observe_queue=True), episodes,
                     seeds=seeds)
    rows = []
    for stat in STATISTICS:
        a, c = ours.groupby("seed")[stat].mean(), kernel.groupby("seed")[stat].mean()
        se = np.sqrt(a.var() / seeds + c.var() / seeds)
        rows.append((stat, a.mean(), c.mean(), se, abs(a.mean() - c.mean()) <= z * se))
    table = pd.DataFrame(rows, columns=["statistic", "dedicated", "kernel", "se", "agree"])
    if not table.agree.all():
        raise AssertionError(f"the dedicated loop and the kernel disagree:\n{table}")
    return table
