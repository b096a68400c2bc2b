"""The model's dynamics for one configuration, its scalars in local variables.

`always_join` simulates the test phase of `balking.AlwaysJoin` under FIFO, the events of
the team's stream striking working boats (`event_process="autonomy"`) and N_q counting
the requests in the system, for episodes whose decisions fit in their first page of
draws. It makes the kernel's draws (`balking.model.kernel`) in the same order and keeps the
working boats in the same heap, so that it gives the same metrics to the last bit
(`check` compares them). It differs in being written for this one configuration, and in
keeping the clock, the queue's counters and the episode's sums in local variables, where
the kernel keeps them in arrays that its one implementation of the dynamics shares with
the step-by-step environments. It neither observes a state nor learns: its speed shows
what such a loop gains on the dynamics alone."""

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


@njit(cache=True, nogil=True, error_model="numpy")
def always_join(lam, mu, task_time, r_join, tasks, rng, out, draws, boats, clocks,
                queue_boat, queue_length, queue_arrival):
    """len(out) episodes; each one's metrics, in the order of `METRICS`, into out."""
    n, events, capacity = boats.shape[0], draws.shape[0], queue_boat.shape[0]
    for e in range(out.shape[0]):
        for j in range(events):
            draws[j, k.GAP] = rng.standard_exponential()
            draws[j, k.WHO] = rng.random()
            draws[j, k.TYPE] = rng.random()
            draws[j, k.FAIL] = rng.random()
            draws[j, k.LENGTH] = rng.standard_exponential()
        for bt in range(n):
            clocks[bt, CUM0] = 0.0
            for j in range(CUM0 + 1, clocks.shape[1]):
                clocks[bt, j] = (clocks[bt, j - 1] + rng.standard_exponential() * task_time
                                 if task_time < np.inf else np.inf)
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
                idle_time += idle * (t_dep - t)
                gap -= rate * (t_dep - t)
                t = t_dep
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
                idle_time += idle * (t_retire - t)
                gap -= rate * (t_retire - t)
                t = t_retire
                bt = boats[0, HEAP]
                working = _leave_heap(boats, clocks, working, bt, t, stop)
                clocks[bt, DONE] = clocks[bt, TOTAL]
                i, alive = boats[bt, ALIVE_POS], alive - 1
                other = boats[alive, ALIVE]
                boats[i, ALIVE] = other
                boats[other, ALIVE_POS] = i
                boats[bt, ALIVE_POS] = -1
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
        tasks_done = 0
        for bt in range(n):
            work = clocks[bt, DONE] + (_worked(clocks, bt, t, stop)
                                       if boats[bt, HEAP_POS] >= 0 else 0.0)
            for j in range(1, tasks[bt] + 1):
                tasks_done += clocks[bt, CUM0 + j] <= work
        metrics = out[e]
        metrics[0], metrics[1], metrics[2], metrics[3] = reward, idle_time, wait, service
        metrics[4], metrics[5], metrics[6], metrics[7] = decisions, 0, 0, decisions
        metrics[8] = sum_nq / decisions if decisions > 0 else np.nan
        metrics[9], metrics[10], metrics[11] = t, max_system, tasks_done


def run(scenario: b.Scenario, episodes: int, seed: int) -> pd.DataFrame:
    """The metrics of `episodes` test episodes of seed `seed`, one row each."""
    if (scenario.discipline, scenario.event_process, scenario.nq_counts) != (
            "fifo", "autonomy", "system") or scenario.episode_events > k.PAGE:
        raise ValueError("scenario: the specialized loop simulates FIFO, events striking "
                         "working boats, N_q of the system and at most "
                         f"{k.PAGE} decisions an episode; got {scenario}")
    env = environment(as_schedule(scenario))
    par, at = env.par[0], k.columns(env.cfg)
    sim = k.new_sim(env)
    out = np.empty((episodes, len(k.METRICS)))
    always_join(par[k.LAM], par[k.MU], par[k.TASK_TIME], par[at["r_join"]:at["r_fail"]],
                env.cfg[k.TASKS0:], streams(seed, "test").environment, out, sim.draws,
                sim.boats, sim.clocks, sim.queue[:, k.Q_BOAT].copy(),
                sim.qtimes[:, k.Q_LENGTH].copy(), sim.qtimes[:, k.Q_ARRIVAL].copy())
    return pd.DataFrame(out, columns=k.METRICS)


def check(scenario: b.Scenario, episodes: int, seed: int) -> None:
    """Raise unless `run` gives exactly the metrics of `balking.evaluate`."""
    kernel = b.evaluate(scenario, b.AlwaysJoin(), episodes, seeds=[seed])[list(k.METRICS)]
    if not np.array_equal(run(scenario, episodes, seed).to_numpy(), kernel.to_numpy(float)):
        raise AssertionError("the specialized loop and the kernel disagree")
