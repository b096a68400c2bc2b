"""The compiled event loop: boats, the operator's queue and the deciding policy.

State
    Each boat is in autonomy (A, working through its tasks), waiting (W: its request is
    queued or in service) or failed (F: its repair is queued or in service), with N_tasks
    tasks left; a boat with none left is done. The operator serves one request at a time,
    FIFO or SJF (shortest service first, non-preemptive). N_q, what a deciding boat sees,
    counts the requests in the system, or only those queued behind the one in service.
Event order
    All clocks are exponential, so the loop races them: the team's next event (rate lam,
    while some boat is in autonomy with tasks left; events are lost otherwise), the next
    task completion (rate 1/task_time for each such boat) and the end of the operator's
    current service, whose length was drawn when its request arrived. An event strikes a
    boat drawn uniformly among those working, with a type drawn from the event mix, and
    that boat decides at once.
Actions and rewards (Section 4 of the paper)
    Join: a request of length Exp(mu) enters the queue, the boat waits until it is served;
    reward R_S - (N_q mu_bar + t_serv). Balk: with probability p_fail of the event type
    the boat fails, a repair of length Exp(mu / repair_factor) enters the queue, reward
    R_F (mu_bar / lam_bar) + N_q; otherwise it carries on, reward R_T.
Learning
    A learner's state is a mixed-radix key of the features it observes; its Q-update is
    the paper's Eq. 2, made when the decision's successor (the same boat's next decision,
    or the team's) is known, and at the episode's end with a terminal successor.
Episode end
    After `episode_events` decisions, or when no boat has tasks left; the requests still
    in the system are then served, with no new events, so each idle time counts whole.

Every draw comes from the numpy Generator passed in, in a fixed order, so a seed fixes a
run. References: the paper (Raeissi & Farinelli), and Naor (1969) for the queue.
"""

import numpy as np
from numba import njit

# Boat status codes.
AUTONOMY, WAITING, FAILED = 0, 1, 2

# Columns of the per-episode parameter matrix; the event mix (cumulative) and the failure
# probabilities follow, one column per event type each.
LAM, MU, TASK_RATE, REPAIR, R_S, MU_BAR, T_SERV, FAIL0, R_T = range(9)
N_PARAMS = 9

# Columns of the per-episode metrics.
METRICS = ("team_reward", "idle_time", "wait_time", "service_time", "joins", "balks",
           "failures", "decisions", "mean_queue", "mission_time", "max_in_system",
           "tasks_done")
(TEAM_REWARD, IDLE, WAIT, SERVICE, JOINS, BALKS, FAILURES, DECISIONS, MEAN_QUEUE,
 MISSION, MAX_SYSTEM, TASKS_DONE) = range(len(METRICS))

# Features a learner can observe, in the order of its key's strides.
FEATURES = ("boat", "event", "tasks", "queue", "team")


@njit(cache=True, nogil=True)
def _row(key, keys, sparse, grow, n_rows):
    """Row of `key` in the Q-table: itself if dense, else looked up (added if `grow`)."""
    if not sparse:
        return key, n_rows
    row = -1
    if key in keys:
        row = keys[key]
    elif grow:
        row = n_rows
        keys[key] = row
        n_rows += 1
    return row, n_rows


@njit(cache=True, nogil=True)
def _greedy(rng, q0, q1):
    """Argmax over (join, balk) of the two Q-values, ties broken at random."""
    if q0 == q1:
        return rng.integers(0, 2)
    return 0 if q0 > q1 else 1


@njit(cache=True, nogil=True)
def run_episodes(rng, ep, tasks0, episode_events, sjf, nq_system,
                 use_q, join_prob, Q, keys, strides, sparse, team_successor, learn,
                 alpha, epsilon, gamma, n_rows, out):
    """Simulate `ep.shape[0]` episodes, writing their metrics into `out`.

    Returns the number of rows of `Q` in use (it grows only for a sparse table).
    Action 0 is Join, 1 is Balk.
    """
    n_boats = tasks0.shape[0]
    n_events = (ep.shape[1] - N_PARAMS) // 2
    radix_t = tasks0.max() + 1
    radix_tb = 3 * radix_t
    status = np.empty(n_boats, np.int64)
    tasks = np.empty(n_boats, np.int64)
    q_boat = np.empty(n_boats, np.int64)
    q_arrival = np.empty(n_boats)
    q_service = np.empty(n_boats)
    pend_row = np.empty(n_boats, np.int64)
    pend_action = np.empty(n_boats, np.int64)
    pend_reward = np.empty(n_boats)
    for e in range(ep.shape[0]):
        lam = ep[e, LAM]
        mu = ep[e, MU]
        task_rate = ep[e, TASK_RATE]
        status[:] = AUTONOMY
        tasks[:] = tasks0
        n_left = 0
        for b in range(n_boats):
            if tasks[b] > 0:
                n_left += 1
        pend_row[:] = -1
        t = 0.0
        busy = False
        t_dep = np.inf
        s_boat = -1
        s_arrival = 0.0
        q_len = 0
        reward = 0.0
        idle = 0.0
        service = 0.0
        joins = 0
        balks = 0
        failures = 0
        decisions = 0
        sum_nq = 0.0
        max_system = 0
        tasks_done = 0
        while True:
            working = 0
            if decisions < episode_events and n_left > 0:
                for b in range(n_boats):
                    if status[b] == AUTONOMY and tasks[b] > 0:
                        working += 1
            rate = 0.0
            if working > 0:
                rate = lam + working * task_rate
            t_next = t + rng.exponential(1.0 / rate) if rate > 0.0 else np.inf
            if busy and t_dep <= t_next:
                # The operator finishes the request in service; the boat resumes.
                t = t_dep
                idle += t - s_arrival
                status[s_boat] = AUTONOMY
                if q_len > 0:
                    k = 0
                    if sjf:
                        for j in range(1, q_len):
                            if q_service[j] < q_service[k]:
                                k = j
                    s_boat = q_boat[k]
                    s_arrival = q_arrival[k]
                    t_dep = t + q_service[k]
                    for j in range(k, q_len - 1):
                        q_boat[j] = q_boat[j + 1]
                        q_arrival[j] = q_arrival[j + 1]
                        q_service[j] = q_service[j + 1]
                    q_len -= 1
                else:
                    busy = False
                    t_dep = np.inf
                continue
            if t_next == np.inf:
                break
            t = t_next
            # Which working boat is struck, and by what: a task's end or an event.
            # One uniform picks both, the boat being uniform within either kind.
            u = rng.random() * rate
            is_event = u >= working * task_rate
            if is_event:
                j = int((u - working * task_rate) / lam * working)
            else:
                j = int(u / task_rate)
            j = min(j, working - 1)
            boat = 0
            for b in range(n_boats):
                if status[b] == AUTONOMY and tasks[b] > 0:
                    if j == 0:
                        boat = b
                        break
                    j -= 1
            if not is_event:
                tasks[boat] -= 1
                tasks_done += 1
                if tasks[boat] == 0:
                    n_left -= 1
                continue
            x = rng.random()
            event = n_events - 1
            for k in range(n_events):
                if x < ep[e, N_PARAMS + k]:
                    event = k
                    break
            in_system = q_len + (1 if busy else 0)
            nq = in_system if nq_system else q_len
            row = -1
            slot = 0
            if use_q:
                key = (boat * strides[0] + event * strides[1] + tasks[boat] * strides[2]
                       + nq * strides[3])
                if strides[4] != 0:
                    code = 0
                    for b in range(n_boats - 1, -1, -1):
                        code = code * radix_tb + status[b] * radix_t + tasks[b]
                    key += code * strides[4]
                row, n_rows = _row(key, keys, sparse, learn, n_rows)
                if learn and rng.random() < epsilon:
                    action = rng.integers(0, 2)
                elif row >= 0:
                    action = _greedy(rng, Q[row, 0], Q[row, 1])
                else:
                    action = rng.integers(0, 2)
                slot = 0 if team_successor else boat
                if learn and pend_row[slot] >= 0:
                    p = pend_row[slot]
                    a = pend_action[slot]
                    target = pend_reward[slot] + gamma * max(Q[row, 0], Q[row, 1])
                    Q[p, a] += alpha * (target - Q[p, a])
            else:
                action = 0 if rng.random() < join_prob[event, nq] else 1
            # The decision's outcome: a request in the queue, or a balk.
            enqueue = True
            if action == 0:
                r = ep[e, R_S] - (nq * ep[e, MU_BAR] + ep[e, T_SERV])
                joins += 1
                status[boat] = WAITING
                length = rng.exponential(1.0 / mu)
            else:
                balks += 1
                if rng.random() < ep[e, N_PARAMS + n_events + event]:
                    r = ep[e, FAIL0] + nq
                    failures += 1
                    status[boat] = FAILED
                    length = rng.exponential(ep[e, REPAIR] / mu)
                else:
                    r = ep[e, R_T]
                    enqueue = False
            if use_q and learn:
                pend_row[slot] = row
                pend_action[slot] = action
                pend_reward[slot] = r
            if enqueue:
                service += length
                if busy:
                    q_boat[q_len] = boat
                    q_arrival[q_len] = t
                    q_service[q_len] = length
                    q_len += 1
                else:
                    busy = True
                    s_boat = boat
                    s_arrival = t
                    t_dep = t + length
                if in_system + 1 > max_system:
                    max_system = in_system + 1
            reward += r
            sum_nq += nq
            decisions += 1
        if use_q and learn:
            for slot in range(n_boats):
                p = pend_row[slot]
                if p >= 0:
                    a = pend_action[slot]
                    Q[p, a] += alpha * (pend_reward[slot] - Q[p, a])
        out[e, TEAM_REWARD] = reward
        out[e, IDLE] = idle
        out[e, WAIT] = idle - service
        out[e, SERVICE] = service
        out[e, JOINS] = joins
        out[e, BALKS] = balks
        out[e, FAILURES] = failures
        out[e, DECISIONS] = decisions
        out[e, MEAN_QUEUE] = sum_nq / decisions if decisions > 0 else np.nan
        out[e, MISSION] = t
        out[e, MAX_SYSTEM] = max_system
        out[e, TASKS_DONE] = tasks_done
    return n_rows


def episode_matrix(scenarios):
    """The per-episode parameter matrix of a list of scenarios (one per episode)."""
    n = len(scenarios)
    n_events = scenarios[0].n_events
    ep = np.empty((n, N_PARAMS + 2 * n_events))
    cache = {}
    for i, s in enumerate(scenarios):
        if id(s) not in cache:
            terms = s.reward_terms
            cache[id(s)] = np.concatenate((
                [s.lam, s.mu, 1.0 / s.task_time, s.repair_factor, s.R_S, terms["mu_bar"],
                 terms["t_serv"], s.reward_fail(0), s.R_T],
                np.cumsum(s.event_mix), s.p_fail))
        ep[i] = cache[id(s)]
    ep[:, N_PARAMS + n_events - 1] = 1.0
    return ep
