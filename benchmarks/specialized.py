"""The model's dynamics for one configuration, its scalars in local variables.

Two loops, for FIFO, the events of the team's stream striking working boats
(`event_process="autonomy"`) and N_q counting the requests in the system, for episodes
whose decisions fit in their first page of draws: `always_join`, the test phase of
`balking.AlwaysJoin`, and `independent_learners`, the training of IL-O (or IL-U). Both
make the kernel's draws (`balking.model.kernel`) in the same order and keep the working
boats in the same heap, so that they give the same metrics, and IL-O the same Q-table, to
the last bit (`check` compares them). They differ from the kernel in being written for
these configurations, in keeping the clock, the queue's counters and the episode's sums
in local variables (the kernel keeps them in arrays that its one implementation of the
dynamics shares with the step-by-step environments), and, for IL-O, in an operator
without events of its own. Their speed shows what such loops gain over the kernel on the
same work."""

from __future__ import annotations

import numpy as np
import pandas as pd
from numba import njit

import balking as b
from balking.model import kernel as k
from balking.simulation.runners import as_schedule, environment
from balking.model.streams import streams

HEAP, HEAP_POS, ALIVE, ALIVE_POS, PENDING = k.HEAP, k.HEAP_POS, k.ALIVE, k.ALIVE_POS, k.PENDING
RETIRE, DONE, SINCE, TOTAL, CUM0 = k.RETIRE, k.DONE, k.SINCE, k.TOTAL, k.CUM0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _worked(clocks, bt, t, stop):
    return max(min(t, stop) - clocks[bt, SINCE], 0.0)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _leave_heap(boats, clocks, working, bt, t, stop):
    """Boat bt stops working at t; returns the working boats left."""
    clocks[bt, DONE] += _worked(clocks, bt, t, stop)
    i, last = boats[bt, HEAP_POS], working - 1
    boats[bt, HEAP_POS] = -1
    if i != last:
        boats[i, HEAP] = boats[last, HEAP]
        k._sift(boats, clocks, last, i)
    return last


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _join_heap(boats, clocks, working, bt, t):
    """Boat bt works from t on; returns the working boats."""
    clocks[bt, SINCE] = t
    clocks[bt, RETIRE] = t + (clocks[bt, TOTAL] - clocks[bt, DONE])
    boats[working, HEAP] = bt
    k._sift(boats, clocks, working + 1, working)
    return working + 1


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _draw(rng, draws, clocks, task_time):
    """An episode's draws, as the kernel's `start` makes them: its page, then each boat's
    task works."""
    for j in range(draws.shape[0]):
        draws[j, k.GAP] = rng.standard_exponential()
        draws[j, k.WHO] = rng.random()
        draws[j, k.TYPE] = rng.random()
        draws[j, k.FAIL] = rng.random()
        draws[j, k.LENGTH] = rng.standard_exponential()
    for bt in range(clocks.shape[0]):
        clocks[bt, CUM0] = 0.0
        for j in range(CUM0 + 1, clocks.shape[1]):
            clocks[bt, j] = (clocks[bt, j - 1] + rng.standard_exponential() * task_time
                             if task_time < np.inf else np.inf)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _retire(boats, clocks, tasks, working, alive, t, stop):
    """The working boat that finishes its last task first does so at t: it leaves the
    working boats and those with tasks left; returns how many of each are left."""
    bt = boats[0, HEAP]
    working = _leave_heap(boats, clocks, working, bt, t, stop)
    clocks[bt, DONE] = clocks[bt, TOTAL]
    boats[bt, k.TASK_NO] = tasks[bt]
    i, alive = boats[bt, ALIVE_POS], alive - 1
    other = boats[alive, ALIVE]
    boats[i, ALIVE] = other
    boats[other, ALIVE_POS] = i
    boats[bt, ALIVE_POS] = -1
    return working, alive


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _elapse(idle_time, gap, t, now, idle, rate):
    """The clock moved from t to now: the idle boats' idle time and the event clock's gap
    left (running at `rate`); returns them and now."""
    return idle_time + idle * (now - t), gap - rate * (now - t), now


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _metrics(metrics, tasks, boats, clocks, t, stop, reward, idle_time, wait, service, joins,
             balks, failures, decisions, sum_nq, max_system):
    """An ended episode's metrics, in the order of `METRICS`."""
    tasks_done = 0
    for bt in range(boats.shape[0]):
        work = clocks[bt, DONE] + (_worked(clocks, bt, t, stop)
                                   if boats[bt, HEAP_POS] >= 0 else 0.0)
        for j in range(1, tasks[bt] + 1):
            tasks_done += clocks[bt, CUM0 + j] <= work
    metrics[0], metrics[1], metrics[2], metrics[3] = reward, idle_time, wait, service
    metrics[4], metrics[5], metrics[6], metrics[7] = joins, balks, failures, decisions
    metrics[8] = sum_nq / decisions if decisions > 0 else np.nan
    metrics[9], metrics[10], metrics[11] = t, max_system, tasks_done


@njit(cache=True, nogil=True, error_model="numpy")
def always_join(lam, mu, task_time, r_join, tasks, rng, out, draws, boats, clocks,
                queue_boat, queue_length, queue_arrival):
    """len(out) episodes; each one's metrics, in the order of `METRICS`, into out."""
    n, events, capacity = boats.shape[0], draws.shape[0], queue_boat.shape[0]
    for e in range(out.shape[0]):
        _draw(rng, draws, clocks, task_time)
        working = alive = 0
        for bt in range(n):
            boats[bt, PENDING] = 0
            boats[bt, HEAP_POS] = -1
            clocks[bt, DONE] = 0.0
            clocks[bt, TOTAL] = clocks[bt, CUM0 + tasks[bt]]
            boats[alive, ALIVE] = bt
            boats[bt, ALIVE_POS] = alive
            alive += 1
            working = _join_heap(boats, clocks, working, bt, 0.0)
        t, gap, departure, stop = 0.0, draws[0, k.GAP] / lam, np.inf, np.inf
        busy = queued = head = served = idle = decisions = sum_nq = max_system = 0
        reward = idle_time = wait = service = 0.0
        while True:
            taking = decisions < events and alive > 0 and working > 0
            t_event = t + gap if taking else np.inf
            t_retire = clocks[boats[0, HEAP], RETIRE] if taking else np.inf
            t_dep = departure if busy else np.inf
            rate = 1.0 if taking else 0.0
            if t_dep <= t_retire and t_dep <= t_event:
                if t_dep == np.inf:
                    break
                idle_time, gap, t = _elapse(idle_time, gap, t, t_dep, idle, rate)
                boats[served, PENDING] -= 1
                if boats[served, PENDING] == 0:
                    idle -= 1
                    if boats[served, ALIVE_POS] >= 0:
                        working = _join_heap(boats, clocks, working, served, t)
                if queued == 0:
                    busy = 0
                else:
                    served, departure = queue_boat[head], t + queue_length[head]
                    wait += t - queue_arrival[head]
                    head = head + 1 - capacity if head + 1 >= capacity else head + 1
                    queued -= 1
            elif t_retire <= t_event:
                idle_time, gap, t = _elapse(idle_time, gap, t, t_retire, idle, rate)
                working, alive = _retire(boats, clocks, tasks, working, alive, t, stop)
            else:
                idle_time += idle * (t_event - t)
                t = t_event
                row = decisions
                bt = boats[min(int(draws[row, k.WHO] * working), working - 1), HEAP]
                nq = queued + busy
                length = draws[row, k.LENGTH] / mu
                reward += r_join[nq]
                if boats[bt, PENDING] == 0:
                    idle += 1
                    working = _leave_heap(boats, clocks, working, bt, t, stop)
                boats[bt, PENDING] += 1
                service += length
                max_system = max(max_system, nq + 1)
                if busy:
                    place = head + queued
                    place = place - capacity if place >= capacity else place
                    queue_boat[place], queue_length[place] = bt, length
                    queue_arrival[place] = t
                    queued += 1
                else:
                    busy, served, departure = 1, bt, t + length
                sum_nq += nq
                decisions += 1
                if decisions == events:
                    stop = t
                else:
                    gap = draws[row + 1, k.GAP] / lam
        _metrics(out[e], tasks, boats, clocks, t, stop, reward, idle_time, wait, service,
                 decisions, 0, 0, decisions, sum_nq, max_system)

@njit(cache=True, nogil=True, error_model="numpy")
def independent_learners(par, tasks, n_events, capacity, rng, rng_agent, out, draws, boats,
                         clocks, release_time, release_boat, Q, N, strides, alpha, gamma,
                         epsilon, decay):
    """len(out) training episodes of independent Q-learners (Q-learning, a constant
    step, ties at random, each boat's update on its own next decision), each one's
    metrics into out and the learning into Q and N, as the kernel does them. The
    operator is a ring of release times: under FIFO a boat (struck only while it works)
    has at most one request in the system, whose release max(t, last release) + length
    is known when it arrives, so that the operator needs no state of its own."""
    n, events, ring = boats.shape[0], draws.shape[0], release_time.shape[0]
    lam, mu, task_time, repair, r_carry = (par[k.LAM], par[k.MU], par[k.TASK_TIME],
                                           par[k.REPAIR], par[k.R_T])
    mix = par[k.MIX:k.MIX + n_events - 1]
    p_fail = par[k.MIX + n_events:k.MIX + 2 * n_events]
    r_join = par[k.MIX + 2 * n_events:k.MIX + 2 * n_events + capacity + 1]
    r_fail = par[k.MIX + 2 * n_events + capacity + 1:]
    pend_row, pend_action = np.full(n, -1, np.int64), np.zeros(n, np.int64)
    pend_reward = np.zeros(n)
    for e in range(out.shape[0]):
        eps = epsilon / (1.0 + decay * e)
        _draw(rng, draws, clocks, task_time)
        working = alive = 0
        for bt in range(n):
            pend_row[bt] = -1
            boats[bt, PENDING] = boats[bt, k.TASK_NO] = 0
            boats[bt, HEAP_POS] = boats[bt, ALIVE_POS] = -1
            clocks[bt, DONE] = 0.0
            clocks[bt, TOTAL] = clocks[bt, CUM0 + tasks[bt]]
            if tasks[bt] > 0:
                boats[alive, ALIVE] = bt
                boats[bt, ALIVE_POS] = alive
                alive += 1
                working = _join_heap(boats, clocks, working, bt, 0.0)
        t, gap, stop, last_release = 0.0, draws[0, k.GAP] / lam, np.inf, 0.0
        idle = head = pending = decisions = sum_nq = max_system = joins = balks = failures = 0
        reward = idle_time = wait = service = 0.0
        while True:
            taking = decisions < events and alive > 0 and working > 0
            rate = 1.0 if taking else 0.0
            t_event = t + gap if taking else np.inf
            t_retire = clocks[boats[0, HEAP], RETIRE] if taking else np.inf
            t_release = release_time[head] if pending > 0 else np.inf
            if t_release <= t_retire and t_release <= t_event:
                if t_release == np.inf:
                    break
                idle_time, gap, t = _elapse(idle_time, gap, t, t_release, idle, rate)
                bt = release_boat[head]
                head = head + 1 - ring if head + 1 >= ring else head + 1
                pending -= 1
                idle -= 1
                boats[bt, PENDING] = 0
                if boats[bt, ALIVE_POS] >= 0:
                    working = _join_heap(boats, clocks, working, bt, t)
            elif t_retire <= t_event:
                idle_time, gap, t = _elapse(idle_time, gap, t, t_retire, idle, rate)
                working, alive = _retire(boats, clocks, tasks, working, alive, t, stop)
            else:
                idle_time, gap, t = _elapse(idle_time, gap, t, t_event, idle, rate)
                d = decisions
                bt = boats[min(int(draws[d, k.WHO] * working), working - 1), HEAP]
                u, event = draws[d, k.TYPE], 0
                for j in range(mix.shape[0]):
                    event += 0 if u < mix[j] else 1
                nq = pending
                work, total, done = clocks[bt, DONE] + _worked(clocks, bt, t, stop), tasks[bt], \
                    boats[bt, k.TASK_NO]
                while done < total and clocks[bt, CUM0 + done + 1] <= work:
                    done += 1
                boats[bt, k.TASK_NO] = done
                row = (bt * strides[0] + event * strides[1] + (total - done) * strides[2]
                       + nq * strides[3])
                action = k.choose(Q, row, eps, k.RANDOM, rng_agent.random() if eps > 0.0
                                  else 1.0)
                if action == k.TIE:
                    action = k.joining(0.5, rng_agent)
                if pend_row[bt] >= 0:
                    p, a = pend_row[bt], pend_action[bt]
                    N[p, a] += 1
                    Q[p, a] += alpha * (pend_reward[bt] + gamma * max(Q[row, 0], Q[row, 1])
                                        - Q[p, a])
                joined = action == k.JOIN
                failed = (not joined) & (draws[d, k.FAIL] < p_fail[event])
                r = r_join[nq] if joined else (r_fail[nq] if failed else r_carry)
                joins += joined
                balks += not joined
                failures += failed
                if joined | failed:
                    length = draws[d, k.LENGTH] / mu * (1.0 if joined else repair)
                    idle += 1
                    working = _leave_heap(boats, clocks, working, bt, t, stop)
                    boats[bt, PENDING] = 1
                    service += length
                    max_system = max(max_system, nq + 1)
                    begin = max(t, last_release)
                    wait += begin - t
                    last_release = begin + length
                    tail = head + pending
                    tail = tail - ring if tail >= ring else tail
                    release_time[tail], release_boat[tail] = last_release, bt
                    pending += 1
                pend_row[bt], pend_action[bt], pend_reward[bt] = row, action, r
                reward += r
                sum_nq += nq
                decisions += 1
                if decisions == events:
                    stop = t
                else:
                    gap = draws[decisions, k.GAP] / lam
        for bt in range(n):
            if pend_row[bt] >= 0:
                p, a = pend_row[bt], pend_action[bt]
                N[p, a] += 1
                Q[p, a] += alpha * (pend_reward[bt] - Q[p, a])
        _metrics(out[e], tasks, boats, clocks, t, stop, reward, idle_time, wait, service,
                 joins, balks, failures, decisions, sum_nq, max_system)


def _check_scenario(scenario: b.Scenario) -> None:
    if (scenario.discipline, scenario.event_process, scenario.nq_counts,
            scenario.n_operators) != ("fifo", "autonomy", "system", 1) or (
            scenario.episode_events > k.PAGE):
        raise ValueError("scenario: the specialized loop simulates FIFO, one operator, "
                         "events striking working boats, N_q of the system and at most "
                         f"{k.PAGE} decisions an episode; got {scenario}")


def run(scenario: b.Scenario, episodes: int, seed: int) -> pd.DataFrame:
    """The metrics of `episodes` test episodes of `balking.AlwaysJoin` on seed `seed`, one
    row each."""
    _check_scenario(scenario)
    env = environment(as_schedule(scenario))
    par, at = env.par[0], k.columns(env.cfg)
    sim = k.new_sim(env)
    out = np.empty((episodes, len(k.METRICS)))
    always_join(par[k.LAM], par[k.MU], par[k.TASK_TIME], par[at["r_join"]:at["r_fail"]],
                env.cfg[k.TASKS0:], streams(seed, "test").environment, out, sim.draws,
                sim.boats, sim.clocks, sim.queue[:, k.Q_BOAT].copy(),
                sim.qtimes[:, k.Q_LENGTH].copy(), sim.qtimes[:, k.Q_ARRIVAL].copy())
    return pd.DataFrame(out, columns=k.METRICS)


def train(scenario: b.Scenario, learner: b.IndependentLearners, episodes: int,
          seed: int) -> pd.DataFrame:
    """`episodes` training episodes of `learner` (untrained; its table trained in place)
    on seed `seed`: their metrics, one row each."""
    _check_scenario(scenario)
    rule = learner.rule
    if (rule.target, rule.step, rule.ties, rule.successor) != (
            k.Q_LEARNING, k.CONSTANT, k.RANDOM, k.OWN) or learner.tables:
        raise ValueError("learner: the specialized loop trains untrained independent "
                         "Q-learners with a constant step and ties at random")
    table = learner.table(seed, scenario)
    env = environment(as_schedule(scenario))
    sim = k.new_sim(env)
    out = np.empty((episodes, len(k.METRICS)))
    rngs = streams(seed, "train")
    n = scenario.n_boats
    independent_learners(env.par[0], env.cfg[k.TASKS0:], scenario.n_events,
                         scenario.capacity, rngs.environment, rngs.agent, out, sim.draws,
                         sim.boats, sim.clocks, np.zeros(n), np.zeros(n, np.int64),
                         table.arrays.Q, table.arrays.N, table.spec.strides, rule.alpha,
                         rule.gamma, rule.epsilon, rule.decay)
    return pd.DataFrame(out, columns=k.METRICS)


def check(scenario: b.Scenario, episodes: int, seed: int) -> None:
    """Raise unless `run` gives exactly the metrics of `balking.evaluate`, and `train`
    exactly the metrics and the Q-table of `balking.train` (IL-O)."""
    kernel = b.evaluate(scenario, b.AlwaysJoin(), episodes, seeds=[seed])[list(k.METRICS)]
    if not np.array_equal(run(scenario, episodes, seed).to_numpy(), kernel.to_numpy(float)):
        raise AssertionError("the specialized FIFO loop and the kernel disagree")
    ours, theirs = (b.IndependentLearners(observe_queue=True) for _ in range(2))
    mine = train(scenario, ours, episodes, seed).to_numpy()
    kernel = b.train(scenario, theirs, episodes, seeds=[seed])[list(k.METRICS)]
    if not (np.array_equal(mine, kernel.to_numpy(float))
            and np.array_equal(ours.tables[seed].arrays.Q, theirs.tables[seed].arrays.Q)):
        raise AssertionError("the specialized IL loop and the kernel disagree")
