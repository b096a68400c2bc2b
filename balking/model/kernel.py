"""The compiled simulator: the model's dynamics, the Q-tables and the loop built on them.

The dynamics are three steps: `start` begins an episode, `advance` runs it to the next
decision (services, task completions and events, in time order), `act` applies the
deciding boat's action. The loop (`run`, for a Q-learner learning or acting, or a fixed
policy as a table of its probabilities) and the step-by-step environments of
`balking.env` (through `reset` and `step`) are all built from these functions: there is
one implementation of the dynamics, and one loop, compiled once for every policy. All
compiled code is in this one module because numba's cache notices only changes to the
file that holds a function, and these inline each other. The functions of each decision
are inlined into the loop and the steps, which is what makes them fast and what their
compiling costs; those of an episode (`start`, `metrics`, a page of draws) are called.

State (`Sim`, arrays changed in place)
    Each boat is in autonomy (A), waiting (W: a request of its own is queued or in
    service) or failed (F: a repair of its own is queued or in service), with N_tasks
    tasks left; a boat with none left is done. A boat works through its tasks while in
    autonomy; its tasks left are counted from the work it has done when they are needed
    (`tasks_left`), and the working boats form a heap ordered by the time each would
    finish its last task. Each of the c operators serves one request at a time; the
    queued requests wait in a ring buffer, and a free operator takes the next, FIFO or
    SJF (shortest first, non-preemptive). N_q, what a deciding boat sees, counts the
    requests in the system, or only those queued behind the ones in service.
Event order
    The next happening is the earliest of: the end of the first service to end, a
    working boat's finishing its last task, the next event. Events come as a Poisson
    process of rate lam in the time during which the event process is on (`event_rate`:
    while some boat works, in the paper's reading); each strikes a boat drawn uniformly
    among those it can strike, with a type drawn from the event mix, and that boat
    decides at once. After `episode_events` decisions, or when no boat has tasks left, no
    more events come and the task clocks stop; the requests still in the system are
    served, so each idle time counts whole.
Actions and rewards (the paper's Problem Formulation)
    Join: a request of length Exp(mu) enters the queue and the boat waits until it is
    served; balk: with probability p_fail of the event type the boat fails and a repair
    of length Exp(mu / repair_factor) enters the queue, otherwise it carries on. The
    rewards are the scenario's own, tabulated by N_q (`Scenario.reward_join`,
    `Scenario.reward_fail` and R_T, in the blocks of `Env.par` that `columns` names;
    with c operators the join's depends on c).
Random numbers
    `start` draws an episode's randomness at once from the environment's generator, a
    fixed count per episode whatever the policy; decisions beyond the first `PAGE` draw
    theirs a page at a time (`turn_page`) from a second generator. What each draw is,
    and what runs on one seed share (common random numbers): docs/model.md, "Random
    streams and common random numbers".
Arrays
    The model is `Env` (cfg, par), filled from a scenario by `environment`, beside the
    column constants it fills; an episode's state is `Sim` (boats, clocks, queue, qtimes,
    draws, ints, floats), made by `new_sim`. Every array's size and
    every slot is named: the column constants and the sizes derived from them
    (`BOAT_COLUMNS` .. `N_FLOATS`, `M_*` for the metrics). The dynamics (`start`, `advance`, `act`,
    `page_done`, `turn_page`) and `observe` take the two structures; the functions of
    one decision's parts take the arrays they touch. Numba counts the references of
    every array handed from one compiled function to another, with atomic operations
    that cost more than the model itself; the loop and the steps therefore hand on
    `borrow(env, sim)`: the same structures of `borrowed` views, which hold no reference.
    The step-by-step entry points (`reset`, `step`, `resume`) take the state packed in
    two buffers (`step_buffers`, whose parts `unpack` gives as views): numba's dispatcher
    unboxes each array it is given, which costs more than a step of the model.

Q-tables
    A table (`Table`) holds Q(s, a) and the update counts n(s, a), one row per state. A
    learner observes some of the features (boat, event, tasks, queue) and maybe the
    team's joint state; their mixed-radix index is the row of a dense table. A table over
    the joint state is sparse: its rows are the states visited, found through an
    open-addressing hash table on the whole key (the index and every boat's status and
    tasks, packed a few cells to a word and compared exactly, so that no fleet is too
    large for its key). Each hash slot holds its key beside its row, so that finding a
    state reads one place of memory before its Q-values.
Learning
    A learner's update, the paper's Eq. 2 (`update`), is made when its decision's
    successor is known (the same boat's next decision, the team's, or at once when the
    successor is the state right after the action), and at the episode's end with a
    terminal successor. The environment's randomness comes from one generator, the
    agent's (exploration, ties, a random policy's draws) from another.
Reading the Q-learning code, in order
    1. `Rule` and its codes, `Spec`, `Table` (what a learner is, as the loop takes it;
       `balking.agents.learners` makes them from a learner's settings);
    2. `run`, the loop: per episode `start`, then per decision `advance`, `observe`, the
       row (`find`, `insert` for a sparse table), `choose` (epsilon-greedy), the update
       of the pending decision, `act`, and at the end the terminal updates and `metrics`;
    3. `observe` (the state key: the mixed-radix index and the team's cells), `_probe`
       and `_hash` (the sparse table's slots), `grown` (a sparse table's doubling);
    4. `choose`, `joining` (ties and fixed policies), `successor_value` (the target's
       V(s') for Q-learning, SARSA, expected SARSA) and `update` (Eq. 2, its step size);
    5. `balking.simulation.runners` (`train`, `evaluate`: streams, chunks, the table of
       results) around it.

References: the paper (Raeissi & Farinelli), and Naor (1969) for the queue.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit
from numba.core import cgutils
from numba.extending import intrinsic, overload

from .scenario import Scenario, Schedule, as_schedule

AUTONOMY, WAITING, FAILED = 0, 1, 2
"""Boat status codes; a request's kind is WAITING (a join's) or FAILED (a repair)."""
JOIN, BALK = 0, 1
"""Actions."""
N_ACTIONS = BALK + 1
"""Columns of a Q-table: one per action."""

AUTONOMY_ONLY, PER_BOAT, ANY_BOAT = 0, 1, 2
"""Event processes: events strike only working boats, at rate lam while some boat works;
each working boat has its own clock of rate lam / n_boats; events strike any boat with
tasks left, waiting or failed ones too, at rate lam while some boat has tasks left."""

Env = namedtuple("Env", "cfg par")
"""A scenario: cfg int64, the settings N_BOATS .. OPERATORS then each boat's tasks at
the start (from TASKS0); par (phases, columns), per phase of its schedule: LAM, MU,
TASK_TIME, REPAIR, R_T, then the cumulative event mix and p_fail (n_events each) and the
rewards of a join and of a failure by N_q (capacity + 1 each), from `columns(cfg)`."""
(N_BOATS, EPISODE_EVENTS, SJF, NQ_SYSTEM, PROCESS, CAPACITY, MAX_TASKS, N_EVENTS,
 OPERATORS) = range(9)
TASKS0 = OPERATORS + 1
LAM, MU, TASK_TIME, REPAIR, R_T = range(5)
MIX = R_T + 1

Sim = namedtuple("Sim", "boats clocks queue qtimes draws ints floats")
"""An episode's state.

boats: int64 (n, BOAT_COLUMNS), by boat STATUS, TASK_NO (tasks done as of its last
update), PENDING and REPAIRS (its requests in the system), HEAP_POS and ALIVE_POS (its
places in HEAP and ALIVE, -1 if not there), and by position HEAP (the working boats, a
heap on RETIRE) and ALIVE (the boats with tasks left); clocks: (n, CUM0 + 1 + max
tasks), RETIRE (when it would finish its last task if it keeps working), DONE (its work
done until SINCE, when it last started working), TOTAL (the work of all its tasks), then
from CUM0 the work of its first k tasks, k = 0, 1, ... (task works are standard
exponentials times task_time); queue: int64 (capacity, QUEUE_COLUMNS) Q_BOAT, Q_KIND
and qtimes: (capacity, QTIME_COLUMNS) Q_ARRIVAL, Q_LENGTH of the queued requests, a
ring buffer; draws: (min(episode_events, PAGE), DRAW_COLUMNS)
GAP .. LENGTH of the decisions of the current page (row I_ROW for the next); ints,
floats: the N_INTS and N_FLOATS scalars I_*, F_* (I_BUSY: the operators busy; I_S_BOAT
and I_S_KIND: the request whose service ends first, at F_DEP; F_STOP: when the task
clocks stopped, inf until then), then, for each of the other I_BUSY - 1 requests in
service (in no order, at most operators - 1: none with one operator), its S_BOAT and
S_KIND in ints from I_BESIDE (`SERVER_COLUMNS` each) and when it ends in floats from
F_BESIDE."""
STATUS, TASK_NO, PENDING, REPAIRS, HEAP_POS, ALIVE_POS, HEAP, ALIVE = range(8)
BOAT_COLUMNS = ALIVE + 1
RETIRE, DONE, SINCE, TOTAL, CUM0 = range(5)
Q_BOAT, Q_KIND = range(2)
QUEUE_COLUMNS = Q_KIND + 1
Q_ARRIVAL, Q_LENGTH = range(2)
QTIME_COLUMNS = Q_LENGTH + 1
S_BOAT, S_KIND = range(2)
SERVER_COLUMNS = S_KIND + 1
GAP, WHO, TYPE, FAIL, LENGTH = range(5)
DRAW_COLUMNS = LENGTH + 1
(I_PHASE, I_WORKING, I_ALIVE, I_IDLE, I_HEAD, I_QUEUED, I_BUSY, I_S_BOAT, I_S_KIND,
 I_BOAT, I_EVENT, I_NQ, I_DECISIONS, I_ROW, I_JOINS, I_BALKS, I_FAILURES, I_SUM_NQ,
 I_MAX_SYSTEM) = range(19)
N_INTS = I_MAX_SYSTEM + 1
I_BESIDE = N_INTS
(F_T, F_DEP, F_GAP, F_LAM, F_MU, F_REWARD, F_IDLE, F_WAIT, F_SERVICE, F_STOP) = range(10)
N_FLOATS = F_STOP + 1
F_BESIDE = N_FLOATS

ARITY = 4
"""Children of a node of the heap of working boats."""

PAGE = 256
"""Decisions whose draws an episode makes at its start; later ones come a page at a time."""

METRICS = ("team_reward", "idle_time", "wait_time", "service_time", "joins", "balks",
           "failures", "decisions", "mean_queue", "mission_time", "max_in_system",
           "tasks_done")
"""Columns of an episode's metrics (`metrics`), in the order of the slots M_*."""
(M_TEAM_REWARD, M_IDLE_TIME, M_WAIT_TIME, M_SERVICE_TIME, M_JOINS, M_BALKS, M_FAILURES,
 M_DECISIONS, M_MEAN_QUEUE, M_MISSION_TIME, M_MAX_IN_SYSTEM, M_TASKS_DONE) = range(len(METRICS))


PROCESSES = {"autonomy": AUTONOMY_ONLY, "per-boat": PER_BOAT, "any-boat": ANY_BOAT}
"""The code of each of the scenario's event processes."""


def environment(schedule: Scenario | Schedule) -> Env:
    """The compiled model of a scenario or schedule: its settings packed into `Env`.

    Parameters
    ----------
    schedule : Scenario or Schedule
        The scenario, or a schedule of scenarios by episode.

    Returns
    -------
    Env
        `cfg` (the settings `N_BOATS` .. `OPERATORS` and each boat's tasks from `TASKS0`)
        and `par` (one row per phase, in the columns named by `columns`).

    Raises
    ------
    TypeError
        If `schedule` is neither a `Scenario` nor a `Schedule`.

    Examples
    --------
    >>> from balking import Scenario
    >>> env = environment(Scenario())
    >>> int(env.cfg[N_BOATS]), env.par.shape[0]
    (5, 1)
    """
    schedule = as_schedule(schedule)
    base = schedule.base
    cfg = np.zeros(TASKS0 + base.n_boats, np.int64)
    cfg[:TASKS0] = (base.n_boats, base.episode_events, base.discipline == "sjf",
                    base.nq_counts == "system", PROCESSES[base.event_process],
                    base.capacity, max(base.tasks), base.n_events, base.n_operators)
    cfg[TASKS0:] = base.tasks
    n_q = np.arange(base.capacity + 1)
    par = np.array([np.concatenate((
        [s.lam, s.mu, s.task_time, s.repair_factor, s.R_T], np.cumsum(s.event_mix),
        s.p_fail, s.reward_join(n_q), s.reward_fail(n_q))) for _, s in schedule.phases])
    par[:, MIX + base.n_events - 1] = 1.0
    return Env(cfg, par)


def columns(cfg) -> dict[str, int]:
    """The first column of each block of `Env.par`.

    Parameters
    ----------
    cfg : numpy.ndarray
        `Env.cfg`, the packed settings.

    Returns
    -------
    dict
        "mix" (the cumulative event mix), "p_fail" (n_events columns each), "r_join",
        "r_fail" (a join's and a failure's reward by N_q = 0 .. capacity) and "end" (one
        past the last column) to their first column.

    Examples
    --------
    >>> from balking import Scenario
    >>> columns(environment(Scenario()).cfg)
    {'mix': 5, 'p_fail': 8, 'r_join': 11, 'r_fail': 17, 'end': 23}
    """
    e, k = int(cfg[N_EVENTS]), int(cfg[CAPACITY]) + 1
    return {"mix": MIX, "p_fail": MIX + e, "r_join": MIX + 2 * e, "r_fail": MIX + 2 * e + k,
            "end": MIX + 2 * e + 2 * k}


def new_sim(env: Env) -> Sim:
    """Arrays for the episodes of `env` (filled by `start`).

    Parameters
    ----------
    env : Env
        The packed model (`environment`).

    Returns
    -------
    Sim
        Zeroed arrays of the shapes `Sim` describes; one `Sim` serves episode after
        episode.
    """
    n, capacity, operators, width, rows = _sizes(env.cfg)
    return Sim(np.zeros((n, BOAT_COLUMNS), np.int64), np.zeros((n, width)),
               np.zeros((capacity, QUEUE_COLUMNS), np.int64),
               np.zeros((capacity, QTIME_COLUMNS)), np.zeros((rows, DRAW_COLUMNS)),
               np.zeros(N_INTS + SERVER_COLUMNS * (operators - 1), np.int64),
               np.zeros(N_FLOATS + operators - 1))


def borrowed(array):
    """A view of `array` that holds no reference to its memory (a NULL meminfo), so that
    passing it on costs no reference counting.

    Valid only while `array` is alive: use it on arrays the calling function holds, and
    never return or store it.

    Parameters
    ----------
    array : numpy.ndarray
        An array the calling compiled function holds.

    Returns
    -------
    numpy.ndarray
        In compiled code, the unreferenced view; run as Python (numba's JIT off,
        NUMBA_DISABLE_JIT=1, or called from Python), `array` itself.
    """
    return array


@intrinsic
def _unreferenced_view(typingctx, array):
    """`borrowed` in compiled code: a copy of the array's struct with a NULL meminfo."""
    def codegen(context, builder, signature, args):
        original = context.make_array(array)(context, builder, value=args[0])
        view = context.make_array(array)(context, builder)
        cgutils.copy_struct(view, original)
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        return view._getvalue()
    return array(array), codegen


@overload(borrowed, inline="always")
def _borrowed_compiled(array):
    return lambda array: _unreferenced_view(array)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def borrow(env, sim):
    """`env` and `sim` of `borrowed` views: what the loop and the steps hand on."""
    cfg, par = env
    boats, clocks, queue, qtimes, draws, ints, floats = sim
    return (Env(borrowed(cfg), borrowed(par)),
            Sim(borrowed(boats), borrowed(clocks), borrowed(queue), borrowed(qtimes),
                borrowed(draws), borrowed(ints), borrowed(floats)))


# --- the working boats: a heap on the time each would finish its last task ---

@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _sift(boats, clocks, n, i):
    """Restore the order of the heap of n boats (each node has ARITY children) around
    position i, moving the boat there up or down to its place."""
    b = boats[i, HEAP]
    key = clocks[b, RETIRE]
    while i > 0:
        parent = (i - 1) // ARITY
        above = boats[parent, HEAP]
        if clocks[above, RETIRE] <= key:
            break
        boats[i, HEAP] = above
        boats[above, HEAP_POS] = i
        i = parent
    while True:
        first = ARITY * i + 1
        if first >= n:
            break
        best, best_key = first, clocks[boats[first, HEAP], RETIRE]
        for child in range(first + 1, min(first + ARITY, n)):
            child_key = clocks[boats[child, HEAP], RETIRE]
            if child_key < best_key:
                best, best_key = child, child_key
        if best_key >= key:
            break
        below = boats[best, HEAP]
        boats[i, HEAP] = below
        boats[below, HEAP_POS] = i
        i = best
    boats[i, HEAP] = b
    boats[b, HEAP_POS] = i


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _start_work(boats, clocks, ints, b, t):
    """Boat b works from time t on the work it has left."""
    clocks[b, SINCE] = t
    clocks[b, RETIRE] = t + (clocks[b, TOTAL] - clocks[b, DONE])
    i = ints[I_WORKING]
    boats[i, HEAP] = b
    ints[I_WORKING] = i + 1
    _sift(boats, clocks, i + 1, i)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _worked(clocks, floats, b, t):
    """Work boat b, working since SINCE, has done by time t (the task clocks stop at
    F_STOP, after the episode's last decision)."""
    return max(min(t, floats[F_STOP]) - clocks[b, SINCE], 0.0)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _stop_work(boats, clocks, ints, floats, b, t):
    """Boat b stops working at time t, keeping the work it has done."""
    clocks[b, DONE] += _worked(clocks, floats, b, t)
    i, last = boats[b, HEAP_POS], ints[I_WORKING] - 1
    ints[I_WORKING] = last
    boats[b, HEAP_POS] = -1
    if i != last:
        boats[i, HEAP] = boats[last, HEAP]
        _sift(boats, clocks, last, i)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def tasks_left(cfg, boats, clocks, floats, b):
    """Boat b's tasks left now, its tasks done brought up to date from its work."""
    worked = _worked(clocks, floats, b, floats[F_T])
    work = clocks[b, DONE] + (worked if boats[b, HEAP_POS] >= 0 else 0.0)
    total = cfg[TASKS0 + b]
    done = boats[b, TASK_NO]
    # The first step without a branch: whether a task ended since the last read is hard
    # to predict.
    done += (done < total) & (clocks[b, CUM0 + min(done + 1, total)] <= work)
    while done < total and clocks[b, CUM0 + done + 1] <= work:
        done += 1
    boats[b, TASK_NO] = done
    return total - done


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _retire(cfg, boats, clocks, ints, floats):
    """The working boat that finishes its last task first does so now: it is done."""
    b = boats[0, HEAP]
    _stop_work(boats, clocks, ints, floats, b, floats[F_T])
    clocks[b, DONE] = clocks[b, TOTAL]
    boats[b, TASK_NO] = cfg[TASKS0 + b]
    i, last = boats[b, ALIVE_POS], ints[I_ALIVE] - 1
    other = boats[last, ALIVE]
    boats[i, ALIVE] = other
    boats[other, ALIVE_POS] = i
    boats[b, ALIVE_POS] = -1
    ints[I_ALIVE] = last


# --- an episode ---

@njit(cache=True, nogil=True, error_model="numpy")
def _draw_page(draws, rng):
    for k in range(draws.shape[0]):
        draws[k, GAP] = rng.standard_exponential()
        draws[k, WHO] = rng.random()
        draws[k, TYPE] = rng.random()
        draws[k, FAIL] = rng.random()
        draws[k, LENGTH] = rng.standard_exponential()


@njit(cache=True, nogil=True, error_model="numpy")
def start(env, sim, rng, phase, lam_factor, mu_factor):
    """Begin an episode of `phase` with all boats in autonomy, drawing its randomness.

    The generating rates are the phase's lam and mu times the factors (noise); the
    rewards stay the phase's.
    """
    cfg, par = env
    boats, clocks, queue, qtimes, draws, ints, floats = sim
    task_time = par[phase, TASK_TIME]
    _draw_page(draws, rng)
    for b in range(boats.shape[0]):
        clocks[b, CUM0] = 0.0
        for k in range(CUM0 + 1, clocks.shape[1]):
            clocks[b, k] = (clocks[b, k - 1] + rng.standard_exponential() * task_time
                            if task_time < np.inf else np.inf)
    for j in range(ints.shape[0]):
        ints[j] = 0
    for j in range(floats.shape[0]):
        floats[j] = 0.0
    ints[I_PHASE] = phase
    floats[F_STOP] = np.inf
    floats[F_LAM] = par[phase, LAM] * lam_factor
    floats[F_MU] = par[phase, MU] * mu_factor
    floats[F_GAP] = draws[0, GAP] / floats[F_LAM]
    for b in range(boats.shape[0]):
        tasks = cfg[TASKS0 + b]
        for j in range(HEAP_POS):
            boats[b, j] = 0
        boats[b, HEAP_POS] = -1
        boats[b, ALIVE_POS] = -1
        clocks[b, DONE] = 0.0
        clocks[b, TOTAL] = clocks[b, CUM0 + tasks]
        if tasks > 0:
            boats[ints[I_ALIVE], ALIVE] = b
            boats[b, ALIVE_POS] = ints[I_ALIVE]
            ints[I_ALIVE] += 1
            _start_work(boats, clocks, ints, b, 0.0)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def event_rate(cfg, ints):
    """Speed of the event clock while events can come: they come at lam times this."""
    if cfg[PROCESS] == AUTONOMY_ONLY:
        return 1.0 if ints[I_WORKING] > 0 else 0.0
    if cfg[PROCESS] == PER_BOAT:
        return ints[I_WORKING] / cfg[N_BOATS]
    return 1.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _elapse(ints, floats, t, rate):
    """Move the clock to t: the idle boats idle, the event clock runs at `rate`."""
    dt = t - floats[F_T]
    floats[F_IDLE] += ints[I_IDLE] * dt
    floats[F_GAP] -= rate * dt
    floats[F_T] = t


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _wrap(i, capacity):
    """A place of the ring buffer: i modulo capacity, for 0 <= i < 2 capacity (without an
    integer division, which costs more than the rest of a service)."""
    return i - capacity if i >= capacity else i


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _earliest(floats, n):
    """The place of the earliest to end of the first n (> 0) services beside."""
    j = 0
    for m in range(1, n):
        if floats[F_BESIDE + m] < floats[F_BESIDE + j]:
            j = m
    return j


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _move_beside(ints, floats, j, boat, kind, end):
    """The service of `boat`'s request of `kind`, ending at `end`, to place j beside."""
    i = I_BESIDE + SERVER_COLUMNS * j
    ints[i + S_BOAT], ints[i + S_KIND], floats[F_BESIDE + j] = boat, kind, end


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _swap_first(ints, floats, j):
    """The service at place j beside and the one that ends first trade places."""
    i = I_BESIDE + SERVER_COLUMNS * j
    boat, kind, end = ints[i + S_BOAT], ints[i + S_KIND], floats[F_BESIDE + j]
    _move_beside(ints, floats, j, ints[I_S_BOAT], ints[I_S_KIND], floats[F_DEP])
    ints[I_S_BOAT], ints[I_S_KIND], floats[F_DEP] = boat, kind, end


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _serve_beside(ints, floats, b, kind, end):
    """Boat b's request of `kind`, ending at `end`, goes to a free operator while others
    are busy (only with several operators); it goes first if it ends first."""
    j = ints[I_BUSY] - 1
    _move_beside(ints, floats, j, b, kind, end)
    ints[I_BUSY] = j + 2
    if end < floats[F_DEP]:
        _swap_first(ints, floats, j)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _service_end(cfg, boats, clocks, queue, qtimes, ints, floats):
    """The service that ends first is done; its boat resumes if it has no other request;
    its operator takes the next queued request, if any, and the service that ends first
    is found among those in progress."""
    b = ints[I_S_BOAT]
    boats[b, PENDING] -= 1
    if ints[I_S_KIND] == FAILED:
        boats[b, REPAIRS] -= 1
    if boats[b, PENDING] == 0:
        boats[b, STATUS] = AUTONOMY
        ints[I_IDLE] -= 1
        if boats[b, ALIVE_POS] >= 0:
            _start_work(boats, clocks, ints, b, floats[F_T])
    elif boats[b, REPAIRS] == 0:
        boats[b, STATUS] = WAITING
    queued, others = ints[I_QUEUED], ints[I_BUSY] - 1
    if queued == 0:  # the operator is free
        ints[I_BUSY] = others
        if others > 0:  # the earliest beside goes first, the last beside to its place
            j, last = _earliest(floats, others), I_BESIDE + SERVER_COLUMNS * (others - 1)
            i = I_BESIDE + SERVER_COLUMNS * j
            ints[I_S_BOAT], ints[I_S_KIND] = ints[i + S_BOAT], ints[i + S_KIND]
            floats[F_DEP] = floats[F_BESIDE + j]
            _move_beside(ints, floats, j, ints[last + S_BOAT], ints[last + S_KIND],
                         floats[F_BESIDE + others - 1])
        return
    capacity, head = queue.shape[0], ints[I_HEAD]
    k = head
    if cfg[SJF]:
        for j in range(1, queued):
            m = _wrap(head + j, capacity)
            if qtimes[m, Q_LENGTH] < qtimes[k, Q_LENGTH]:
                k = m
    nb, kind = queue[k, Q_BOAT], queue[k, Q_KIND]
    arrival, length = qtimes[k, Q_ARRIVAL], qtimes[k, Q_LENGTH]
    if k != head:  # SJF: the head takes the chosen one's place
        queue[k, Q_BOAT], queue[k, Q_KIND] = queue[head, Q_BOAT], queue[head, Q_KIND]
        qtimes[k, Q_ARRIVAL], qtimes[k, Q_LENGTH] = qtimes[head, Q_ARRIVAL], qtimes[head, Q_LENGTH]
    ints[I_HEAD] = _wrap(head + 1, capacity)
    ints[I_QUEUED] = queued - 1
    ints[I_S_BOAT] = nb
    ints[I_S_KIND] = kind
    floats[F_DEP] = floats[F_T] + length
    floats[F_WAIT] += floats[F_T] - arrival
    if others > 0:  # the one begun goes beside if one there ends sooner
        j = _earliest(floats, others)
        if floats[F_BESIDE + j] < floats[F_DEP]:
            _swap_first(ints, floats, j)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _strike(cfg, par, boats, draws, ints):
    """The event now due strikes a boat: record who decides, on what, seeing which N_q.
    It strikes the boat at place j, drawn uniformly, of the list of those it can strike.
    Its type is the first whose cumulative mix exceeds the uniform u: the number of the
    others' cumulative mixes, nondecreasing, that do not."""
    k = ints[I_ROW]
    pool, size = ((ALIVE, ints[I_ALIVE]) if cfg[PROCESS] == ANY_BOAT
                  else (HEAP, ints[I_WORKING]))
    ints[I_BOAT] = boats[min(int(draws[k, WHO] * size), size - 1), pool]
    p, last = ints[I_PHASE], MIX + cfg[N_EVENTS] - 1
    u, event = draws[k, TYPE], 0
    for j in range(MIX, last):
        event += 0 if u < par[p, j] else 1
    ints[I_EVENT] = event
    ints[I_NQ] = ints[I_QUEUED] + (ints[I_BUSY] if cfg[NQ_SYSTEM] else 0)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def advance(env, sim):
    """Run the episode to its next decision (True) or to its end, drained (False)."""
    cfg, par = env
    boats, clocks, queue, qtimes, draws, ints, floats = sim
    while True:
        # Events come, and tasks progress, until the last decision or the last task
        # done; a boat's task ends are counted when its tasks left are needed, only the
        # end of its last task is an event of the loop.
        taking = ints[I_DECISIONS] < cfg[EPISODE_EVENTS] and ints[I_ALIVE] > 0
        rate = event_rate(cfg, ints) if taking else 0.0
        if rate == 1.0:
            t_event = floats[F_T] + floats[F_GAP]
        else:
            t_event = floats[F_T] + floats[F_GAP] / rate if rate > 0.0 else np.inf
        t_retire = (clocks[boats[0, HEAP], RETIRE] if taking and ints[I_WORKING] > 0
                    else np.inf)
        t_dep = floats[F_DEP] if ints[I_BUSY] else np.inf
        if t_dep <= t_retire and t_dep <= t_event:
            if t_dep == np.inf:
                return False
            _elapse(ints, floats, t_dep, rate)
            _service_end(cfg, boats, clocks, queue, qtimes, ints, floats)
        elif t_retire <= t_event:
            _elapse(ints, floats, t_retire, rate)
            _retire(cfg, boats, clocks, ints, floats)
        else:
            _elapse(ints, floats, t_event, rate)
            _strike(cfg, par, boats, draws, ints)
            return True


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _request(boats, clocks, queue, qtimes, ints, floats, b, kind, length):
    """Boat b's request of `kind` and `length` enters the system."""
    if boats[b, PENDING] == 0:
        ints[I_IDLE] += 1
        if boats[b, HEAP_POS] >= 0:
            _stop_work(boats, clocks, ints, floats, b, floats[F_T])
    boats[b, PENDING] += 1
    if kind == FAILED:
        boats[b, REPAIRS] += 1
    boats[b, STATUS] = FAILED if boats[b, REPAIRS] > 0 else WAITING
    floats[F_SERVICE] += length
    in_system = ints[I_QUEUED] + ints[I_BUSY] + 1
    if in_system > ints[I_MAX_SYSTEM]:
        ints[I_MAX_SYSTEM] = in_system
    busy = ints[I_BUSY]
    if 0 < busy <= floats.shape[0] - F_BESIDE:  # one of several operators free
        _serve_beside(ints, floats, b, kind, floats[F_T] + length)
        return
    # Without a branch: the request takes the queue's next place, or, if every operator
    # is free, goes into service at once (a wait of 0) and leaves that place free.
    k = _wrap(ints[I_HEAD] + ints[I_QUEUED], queue.shape[0])
    queue[k, Q_BOAT] = b
    queue[k, Q_KIND] = kind
    qtimes[k, Q_ARRIVAL] = floats[F_T]
    qtimes[k, Q_LENGTH] = length
    ints[I_QUEUED] += busy > 0
    ints[I_BUSY] = max(busy, 1)
    ints[I_S_BOAT] = ints[I_S_BOAT] if busy else b
    ints[I_S_KIND] = ints[I_S_KIND] if busy else kind
    floats[F_DEP] = floats[F_DEP] if busy else floats[F_T] + length


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def act(env, sim, action):
    """The deciding boat joins (0) or balks (1); returns the decision's reward."""
    cfg, par = env
    boats, clocks, queue, qtimes, draws, ints, floats = sim
    k, p, b, nq = ints[I_ROW], ints[I_PHASE], ints[I_BOAT], ints[I_NQ]
    blocks = MIX + 2 * cfg[N_EVENTS]
    length = draws[k, LENGTH] / floats[F_MU]
    # Selections rather than branches: join or balk, and a balk's failure, are hard to
    # predict.
    joins = action == JOIN
    fails = (not joins) & (draws[k, FAIL] < par[p, MIX + cfg[N_EVENTS] + ints[I_EVENT]])
    r_join, r_fail, r_carry = (par[p, blocks + nq], par[p, blocks + cfg[CAPACITY] + 1 + nq],
                               par[p, R_T])
    reward = r_join if joins else (r_fail if fails else r_carry)
    ints[I_JOINS] += joins
    ints[I_BALKS] += not joins
    ints[I_FAILURES] += fails
    if joins | fails:
        repair = length * par[p, REPAIR]
        _request(boats, clocks, queue, qtimes, ints, floats, b, WAITING if joins else FAILED,
                 length if joins else repair)
    floats[F_REWARD] += reward
    ints[I_SUM_NQ] += nq
    ints[I_DECISIONS] += 1
    ints[I_ROW] = k + 1
    if ints[I_DECISIONS] == cfg[EPISODE_EVENTS]:
        floats[F_STOP] = floats[F_T]
    elif k + 1 < draws.shape[0]:
        floats[F_GAP] = draws[k + 1, GAP] / floats[F_LAM]
    return reward


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def page_done(env, sim):
    """Whether the episode's next decision needs a new page of draws (`turn_page`)."""
    ints = sim.ints
    return ints[I_ROW] == sim.draws.shape[0] and ints[I_DECISIONS] < env.cfg[EPISODE_EVENTS]


@njit(cache=True, nogil=True, error_model="numpy")
def turn_page(sim, rng):
    """The draws of the next PAGE decisions, from `rng` (the environment's second)."""
    _draw_page(sim.draws, rng)
    sim.ints[I_ROW] = 0
    sim.floats[F_GAP] = sim.draws[0, GAP] / sim.floats[F_LAM]


@njit(cache=True, nogil=True, error_model="numpy")
def metrics(cfg, boats, clocks, ints, floats, out):
    """Write the ended episode's metrics, in the order of `METRICS`, into `out`."""
    decisions = ints[I_DECISIONS]
    tasks_done = 0
    for b in range(boats.shape[0]):
        tasks_done += cfg[TASKS0 + b] - tasks_left(cfg, boats, clocks, floats, b)
    out[M_TEAM_REWARD] = floats[F_REWARD]
    out[M_IDLE_TIME] = floats[F_IDLE]
    out[M_WAIT_TIME] = floats[F_WAIT]
    out[M_SERVICE_TIME] = floats[F_SERVICE]
    out[M_JOINS] = ints[I_JOINS]
    out[M_BALKS] = ints[I_BALKS]
    out[M_FAILURES] = ints[I_FAILURES]
    out[M_DECISIONS] = decisions
    out[M_MEAN_QUEUE] = ints[I_SUM_NQ] / decisions if decisions > 0 else np.nan
    out[M_MISSION_TIME] = floats[F_T]
    out[M_MAX_IN_SYSTEM] = ints[I_MAX_SYSTEM]
    out[M_TASKS_DONE] = tasks_done


def step_buffers(env: Env) -> tuple[np.ndarray, np.ndarray]:
    """Room for an episode of `env` in two buffers, as the step-by-step entry points
    (`reset`, `step`, `resume`) take it.

    Parameters
    ----------
    env : Env
        The packed model (`environment`).

    Returns
    -------
    tuple of numpy.ndarray
        An int64 and a float64 buffer, zeroed; `unpack` gives their parts.
    """
    ints_ends, floats_ends = _offsets(env.cfg)
    return np.zeros(ints_ends[-1], np.int64), np.zeros(floats_ends[-1])


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _sizes(cfg):
    """Boats, queue places, operators, columns of `Sim.clocks` and rows of `Sim.draws`."""
    return (cfg[N_BOATS], cfg[CAPACITY], cfg[OPERATORS], CUM0 + 1 + cfg[MAX_TASKS],
            min(cfg[EPISODE_EVENTS], PAGE))


V_EVENT, V_TASKS, V_NQ = range(3)
VIEW_SIZE = V_NQ + 1
"""Entries of the deciding boat's view that `unpack` gives: event, tasks left, N_q."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _offsets(cfg):
    """Where each part of `step_buffers`' buffers ends: in the int buffer boats, queue,
    ints, tasks and view; in the float buffer clocks, qtimes, draws and floats."""
    n, capacity, operators, width, rows = _sizes(cfg)
    boats = n * BOAT_COLUMNS
    queue = boats + capacity * QUEUE_COLUMNS
    ints = queue + N_INTS + SERVER_COLUMNS * (operators - 1)
    tasks = ints + n
    clocks = n * width
    qtimes = clocks + capacity * QTIME_COLUMNS
    draws = qtimes + rows * DRAW_COLUMNS
    return ((boats, queue, ints, tasks, tasks + VIEW_SIZE),
            (clocks, qtimes, draws, draws + N_FLOATS + operators - 1))


def in_service(ints) -> list[tuple[int, int]]:
    """The requests in service, read off an episode's int state.

    Parameters
    ----------
    ints : numpy.ndarray
        `Sim.ints`: the scalars I_* and the services beside the first.

    Returns
    -------
    list of (int, int)
        (boat, kind) of each of the I_BUSY requests in service: the one that ends first,
        then the others in their places beside it.
    """
    busy = int(ints[I_BUSY])
    beside = [I_BESIDE + SERVER_COLUMNS * j for j in range(busy - 1)]
    first = [(int(ints[I_S_BOAT]), int(ints[I_S_KIND]))] if busy else []
    return first + [(int(ints[i + S_BOAT]), int(ints[i + S_KIND])) for i in beside]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def unpack(cfg, ints_buffer, floats_buffer):
    """The parts of `step_buffers`' two buffers, as views of them.

    Parameters
    ----------
    cfg : numpy.ndarray
        `Env.cfg`.
    ints_buffer, floats_buffer : numpy.ndarray
        The buffers of `step_buffers`.

    Returns
    -------
    sim : Sim
        The episode's state (as `new_sim` makes it, but in the buffers).
    tasks : numpy.ndarray
        int64, each boat's tasks left, as of the entry points' last return.
    view : numpy.ndarray
        int64 [event, tasks left, N_q] of the deciding boat (event n_events once the
        episode is over), as of the entry points' last return.
    """
    n, capacity, operators, width, rows = _sizes(cfg)
    (a, b, c, d, e), (x, y, z, w) = _offsets(cfg)
    i, f = ints_buffer, floats_buffer
    sim = Sim(i[:a].reshape((n, BOAT_COLUMNS)), f[:x].reshape((n, width)),
              i[a:b].reshape((capacity, QUEUE_COLUMNS)),
              f[x:y].reshape((capacity, QTIME_COLUMNS)),
              f[y:z].reshape((rows, DRAW_COLUMNS)), i[b:c], f[z:w])
    return sim, i[c:d], i[d:e]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _observed(cfg, sim, tasks, view, more):
    """Each boat's tasks left and the deciding boat's view, into `tasks` and `view`."""
    for b in range(tasks.shape[0]):
        tasks[b] = tasks_left(cfg, sim.boats, sim.clocks, sim.floats, b)
    ints = sim.ints
    view[V_EVENT] = ints[I_EVENT] if more else cfg[N_EVENTS]
    view[V_TASKS] = tasks[ints[I_BOAT]]
    view[V_NQ] = ints[I_QUEUED] + (ints[I_BUSY] if cfg[NQ_SYSTEM] else 0)


@njit(cache=True, error_model="numpy")
def reset(cfg, par, ints_buffer, floats_buffer, rng, phase, lam_factor, mu_factor):
    """`start` then `advance`, for a step-by-step driver (`balking.env`) on the buffers of
    `step_buffers`: False if the episode has no decision. Writes the tasks and view of
    `unpack`."""
    sim, tasks, view = unpack(cfg, ints_buffer, floats_buffer)
    env, sim = borrow(Env(cfg, par), sim)
    start(env, sim, rng, phase, lam_factor, mu_factor)
    more = advance(env, sim)
    _observed(cfg, sim, borrowed(tasks), borrowed(view), more)
    return more


NEW_PAGE = -1
"""What `step` returns instead of advancing when the next decision needs a new page."""

OUTCOME_JOIN, OUTCOME_BALK, OUTCOME_FAIL = range(3)
"""What a decision led to, as `step` returns it: the boat joined, balked and carried on,
or balked and failed."""


@njit(cache=True, error_model="numpy")
def step(cfg, par, ints_buffer, floats_buffer, action):
    """`act` then `advance`, for a step-by-step driver on the buffers of `step_buffers`:
    the reward; 1 if another decision follows, 0 if the episode is over, or NEW_PAGE
    (call `resume` with the overflow stream); the decided event type and N_q; the
    outcome (OUTCOME_*). Writes the tasks and view of `unpack` unless NEW_PAGE. (The
    state comes in two buffers and the generator only when needed: numba's dispatcher
    unboxes each array it is given, and a generator slowly.)"""
    sim, tasks, view = unpack(cfg, ints_buffer, floats_buffer)
    env, sim = borrow(Env(cfg, par), sim)
    ints = sim.ints
    event, nq, failures = ints[I_EVENT], ints[I_NQ], ints[I_FAILURES]
    reward = act(env, sim, action)
    outcome = (OUTCOME_JOIN if action == JOIN else
               OUTCOME_FAIL if ints[I_FAILURES] != failures else OUTCOME_BALK)
    if page_done(env, sim):
        return reward, NEW_PAGE, event, nq, outcome
    more = advance(env, sim)
    _observed(cfg, sim, borrowed(tasks), borrowed(view), more)
    return reward, int(more), event, nq, outcome


@njit(cache=True, error_model="numpy")
def resume(cfg, par, ints_buffer, floats_buffer, rng_overflow):
    """After `step` said NEW_PAGE: `turn_page`, then `advance`; writes the tasks and view
    of `unpack`."""
    sim, tasks, view = unpack(cfg, ints_buffer, floats_buffer)
    env, sim = borrow(Env(cfg, par), sim)
    turn_page(sim, rng_overflow)
    more = advance(env, sim)
    _observed(cfg, sim, borrowed(tasks), borrowed(view), more)
    return more


# --- Q-tables ---

Table = namedtuple("Table", "Q N keys slots size")
"""Q: (R, N_ACTIONS) Q-values (join, balk); N: int64 (R, N_ACTIONS) updates; keys: int64 (R, width) the
key of each row (sparse) or (0, width) (dense); slots: int64 (C, width + 1) the key and,
in its last column, the row of each hash slot, -1 if empty (sparse), or (0, width + 1)
(dense); size: int64 (1,) rows in use."""

Spec = namedtuple("Spec", "strides team tasks_radix cell_bits")
"""What a learner observes: strides int64 (4,) of boat, event, tasks, queue in the row
index (0: not observed); team: 1 if the key also holds every boat's status and tasks;
tasks_radix: max tasks + 1, the radix of a boat's tasks in its status-and-tasks cell
(status * tasks_radix + tasks); cell_bits: the bits of a cell in the key's words, which
hold `cells_per_word(cell_bits)` cells each, boat 0 in the lowest bits of key[1]."""

Rule = namedtuple("Rule", "target step alpha omega epsilon decay gamma ties successor q_init")
"""The learning rule, with codes below: target (Q_LEARNING, SARSA, EXPECTED_SARSA); step
(CONSTANT: alpha, VISITS: n(s, a)^-omega); epsilon at episode e = epsilon / (1 + decay e);
gamma; ties (RANDOM, TO_JOIN, TO_BALK; BY_VALUE: a fixed policy, which joins with
probability Q(s, Join)); successor (OWN: the boat's next decision, TEAM:
the team's, AFTER_ACTION: the state right after the action, which has no action); q_init
the initial Q-value."""
Q_LEARNING, SARSA, EXPECTED_SARSA = range(3)
CONSTANT, VISITS = range(2)
RANDOM, TO_JOIN, TO_BALK, BY_VALUE = range(4)
OWN, TEAM, AFTER_ACTION = range(3)

FIXED = Rule(Q_LEARNING, CONSTANT, 0.0, 0.0, 0.0, 0.0, 0.0, BY_VALUE, AFTER_ACTION, 0.0)
"""The rule of a fixed policy: it learns nothing and joins with the probability its
table holds, by state, in the Join column."""

FIRST_ROWS = 1024
"""Rows a sparse table starts with; it doubles as needed before each episode."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def cells_per_word(cell_bits):
    """Boats' cells in a word of a team key (63 bits, so that a word is never negative).

    Parameters
    ----------
    cell_bits : int
        The bits of one boat's cell (`Spec.cell_bits`), 1 .. 63.

    Returns
    -------
    int
        ``63 // cell_bits``.
    """
    return 63 // cell_bits


def dense_table(n_states: int, width: int, q_init: float) -> Table:
    """A dense Q-table: one row per state index, no keys, no hash slots.

    Parameters
    ----------
    n_states : int
        Rows: the states of the learner's mixed-radix index.
    width : int
        The width of a state's key (1: the index alone).
    q_init : float
        The initial Q-value of every state and action.

    Returns
    -------
    Table
        Q filled with `q_init`, N zero, `keys` of shape (0, width), `slots` of shape
        (0, width + 1) and `size` [n_states].

    Examples
    --------
    >>> t = dense_table(3, 1, 0.5)
    >>> t.Q.shape, t.keys.shape, int(t.size[0])
    ((3, 2), (0, 1), 3)
    """
    return Table(np.full((n_states, N_ACTIONS), float(q_init)),
                 np.zeros((n_states, N_ACTIONS), np.int64),
                 np.zeros((0, width), np.int64), np.zeros((0, width + 1), np.int64),
                 np.array([n_states], np.int64))


def sparse_table(width: int, q_init: float) -> Table:
    """An empty sparse Q-table, with room for `FIRST_ROWS` states (`grown` makes more).

    Parameters
    ----------
    width : int
        The width of a state's key: the index, then the words of the team's cells.
    q_init : float
        The initial Q-value of every state and action.

    Returns
    -------
    Table
        `FIRST_ROWS` rows of Q filled with `q_init`, N and keys zero, 2 `FIRST_ROWS`
        empty hash slots (-1) and `size` [0].

    Examples
    --------
    >>> t = sparse_table(2, 0.0)
    >>> t.Q.shape, t.slots.shape, int(t.size[0])
    ((1024, 2), (2048, 3), 0)
    """
    return Table(np.full((FIRST_ROWS, N_ACTIONS), float(q_init)),
                 np.zeros((FIRST_ROWS, N_ACTIONS), np.int64),
                 np.zeros((FIRST_ROWS, width), np.int64),
                 np.full((2 * FIRST_ROWS, width + 1), -1, np.int64), np.zeros(1, np.int64))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def observe(spec, env, sim, key):
    """The deciding boat's state key, as `spec` says, into `key` (the index, then the
    team's cells)."""
    strides, team, tasks_radix, cell_bits = spec
    cfg, boats, clocks, ints, floats = env.cfg, sim.boats, sim.clocks, sim.ints, sim.floats
    b, tasks = ints[I_BOAT], 0
    if team:
        per_word, last = cells_per_word(cell_bits), boats.shape[0] - 1
        w, word, filled = 1, 0, 0
        for j in range(last + 1):
            left = tasks_left(cfg, boats, clocks, floats, j)
            word |= (boats[j, STATUS] * tasks_radix + left) << (filled * cell_bits)
            filled += 1
            if j == b:
                tasks = left
            if filled == per_word or j == last:
                key[w] = word
                w, word, filled = w + 1, 0, 0
    elif strides[2] != 0:  # a policy blind to the tasks left does not count them
        tasks = tasks_left(cfg, boats, clocks, floats, b)
    key[0] = (b * strides[0] + ints[I_EVENT] * strides[1] + tasks * strides[2]
              + ints[I_NQ] * strides[3])


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _hash(key):
    """A 64-bit hash of a key, its multiplications wrapping around (run as Python, numpy
    warns of their overflow, which is intended)."""
    h = np.uint64(0x9E3779B97F4A7C15)
    for v in key:
        h ^= np.uint64(v)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(31)
    return h


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _probe(slots, key):
    """The slot of `key`: where it is, or the empty one it would take."""
    mask, width = slots.shape[0] - 1, key.shape[0]
    i = np.int64(_hash(key) & np.uint64(mask))
    while True:
        if slots[i, width] < 0:
            return i
        same = True
        for j in range(width):
            if slots[i, j] != key[j]:
                same = False
                break
        if same:
            return i
        i = (i + 1) & mask


@njit(cache=True, nogil=True, error_model="numpy")
def grown(table, q_init, rows):
    """A sparse table like `table` with room for `rows` rows (doubling its size as often
    as needed), its keys rehashed.

    Parameters
    ----------
    table : Table
        A sparse table: the table itself, not views of its arrays, so that the old table
        lives until it is copied.
    q_init : float
        The initial Q-value of the new rows.
    rows : int
        The rows the new table must have room for.

    Returns
    -------
    Table
        New arrays: the rows in use and their counts copied, the new rows at `q_init`,
        twice as many hash slots as rows.
    """
    Q, N, keys, slots, size = table
    old, new = Q.shape[0], Q.shape[0]
    while new < rows:
        new *= 2
    width = keys.shape[1]
    Q2 = np.full((new, N_ACTIONS), q_init)
    N2 = np.zeros((new, N_ACTIONS), np.int64)
    keys2 = np.zeros((new, width), np.int64)
    slots2 = np.full((2 * new, width + 1), -1, np.int64)
    # Loops rather than slice assignments, whose broadcast checks take seconds to compile.
    for r in range(old):
        for a in range(N_ACTIONS):
            Q2[r, a] = Q[r, a]
            N2[r, a] = N[r, a]
        for j in range(width):
            keys2[r, j] = keys[r, j]
    for r in range(size[0]):
        _put(slots2, _probe(slots2, keys2[r]), keys2[r], r)
    return Table(Q2, N2, keys2, slots2, size.copy())


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _put(slots, i, key, row):
    for j in range(key.shape[0]):
        slots[i, j] = key[j]
    slots[i, key.shape[0]] = row


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def find(slots, key):
    """The slot of `key` in a sparse table and its row there, -1 if it has none."""
    i = _probe(slots, key)
    return i, slots[i, key.shape[0]]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def insert(keys, slots, size, i, key):
    """A new row for `key` (absent) at slot i (from `find`) of a sparse table with room
    for it (see `grown`); returns it."""
    row = size[0]
    for j in range(key.shape[0]):
        keys[row, j] = key[j]
    _put(slots, i, key, row)
    size[0] = row + 1
    return row


TIE = -1
"""What `choose` returns for a tie to be broken at random."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def choose(Q, row, epsilon, ties, u):
    """Epsilon-greedy with the uniform u: explore if u < epsilon (u also picks the
    action), else the larger Q-value, a tie going as `ties` says (TIE: at random, drawn
    by the caller; row -1, a state never visited, is all ties)."""
    tie = JOIN if ties == TO_JOIN else (BALK if ties == TO_BALK else TIE)
    # Selections rather than branches (which Q-value is larger is hard to predict); row
    # -1 reads row 0 and keeps the tie.
    r = max(row, 0)
    q_join, q_balk = Q[r, JOIN], Q[r, BALK]
    greedy = JOIN if q_join > q_balk else (BALK if q_balk > q_join else tie)
    greedy = greedy if row >= 0 else tie
    explored = JOIN if u < 0.5 * epsilon else BALK
    return explored if u < epsilon else greedy


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def joining(p, rng):
    """Join with probability p, drawing from `rng` only if 0 < p < 1."""
    if p >= 1.0:
        return JOIN
    if p <= 0.0:
        return BALK
    return JOIN if rng.random() < p else BALK


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def successor_value(Q, row, action, rule, epsilon):
    """V(s') in the target: max_a' Q(s', a') (Q-learning), Q(s', a') of the action taken
    (SARSA), or its expectation under the epsilon-greedy policy (expected SARSA)."""
    if rule.target == SARSA:
        return Q[row, action]
    best, worst = max(Q[row, JOIN], Q[row, BALK]), min(Q[row, JOIN], Q[row, BALK])
    if rule.target == EXPECTED_SARSA:
        return (1.0 - 0.5 * epsilon) * best + 0.5 * epsilon * worst
    return best


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def update(Q, N, row, action, target, rule):
    """The paper's Eq. 2: Q(s, a) <- Q(s, a) + alpha (target - Q(s, a)), where target is
    r + gamma V(s') (r at the end); alpha the constant step or n(s, a)^-omega."""
    N[row, action] += 1
    alpha = rule.alpha if rule.step == CONSTANT else N[row, action] ** -rule.omega
    Q[row, action] += alpha * (target - Q[row, action])


# --- the loop ---

@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _borrowed_table(table):
    Q, N, keys, slots, size = table
    return borrowed(Q), borrowed(N), borrowed(keys), borrowed(slots), borrowed(size)


@njit(cache=True, nogil=True, error_model="numpy")
def run(env, sim, phase, factors, rng_env, rng_overflow, rng_agent, table, spec, rule, learn,
        first, key, out):
    """Episodes e = 0 .. len(phase) - 1 under a Q-learner acting on `table`
    (epsilon-greedy and learning if `learn`, else greedy) or a fixed policy.

    Per episode `start`, then per decision `advance`, `observe`, the table's row,
    `choose` (or `joining` for a fixed policy), the update of the pending decision and
    `act`; at the episode's end the terminal updates and `metrics`.

    Parameters
    ----------
    env : Env
        The packed model (`environment`).
    sim : Sim
        The episode's arrays (`new_sim`), reused from episode to episode.
    phase : numpy.ndarray of int64
        The phase (row of `Env.par`) in force at each episode.
    factors : numpy.ndarray
        Shape (len(phase), 2): the factors of lam and mu at each episode (noise); the
        rewards stay the phase's.
    rng_env, rng_overflow, rng_agent : numpy.random.Generator
        The environment's generator, the draws beyond an episode's first page, and the
        agent's (exploration, ties, a fixed policy's draws) (`balking.model.streams`).
    table : Table
        The Q-table (`dense_table`, `sparse_table`), updated in place; for a fixed
        policy, P(Join) by state in its Join column.
    spec : Spec
        How the deciding boat's state key is read.
    rule : Rule
        The learning rule; `FIXED` for a fixed policy.
    learn : bool
        Whether to explore and learn (the learning phase) or act greedily.
    first : int
        The number of the first episode, for the exploration schedule.
    key : numpy.ndarray of int64
        Room for one state's key, of the table's key width.
    out : numpy.ndarray
        Shape (len(phase), len(METRICS)): each episode's metrics, written in place.

    Returns
    -------
    Table
        The table: `table` itself, or a new one if a sparse table grew.
    """
    env, sim = borrow(env, sim)
    cfg = env.cfg
    spec = Spec(borrowed(spec.strides), spec.team, spec.tasks_radix, spec.cell_bits)
    Q, N, keys, slots, size = _borrowed_table(table)
    sparse = slots.shape[0] > 0
    n_slots = cfg[N_BOATS] if rule.successor == OWN else 1
    pend_row = np.full(n_slots, -1, np.int64)
    pend_action = np.zeros(n_slots, np.int64)
    pend_reward = np.zeros(n_slots)
    key = borrowed(key)
    for e in range(phase.shape[0]):
        epsilon = rule.epsilon / (1.0 + rule.decay * (first + e)) if learn else 0.0
        if sparse and learn and size[0] + cfg[EPISODE_EVENTS] > Q.shape[0]:
            # Room for every state the episode may add, so that no decision waits.
            table = grown(table, rule.q_init, size[0] + cfg[EPISODE_EVENTS])
            Q, N, keys, slots, size = _borrowed_table(table)
        start(env, sim, rng_env, phase[e], factors[e, 0], factors[e, 1])
        for slot in range(n_slots):
            pend_row[slot] = -1
        while True:  # not `while advance(...)`, which Python compiles into two calls
            if not advance(env, sim):
                break
            observe(spec, env, sim, key)
            row = key[0]
            if rule.ties == BY_VALUE:  # a fixed policy
                action = joining(Q[row, JOIN], rng_agent)
            else:
                if sparse:
                    i, row = find(slots, key)
                    if row < 0 and learn:
                        row = insert(keys, slots, size, i, key)
                u = rng_agent.random() if epsilon > 0.0 else 1.0
                action = choose(Q, row, epsilon, rule.ties, u)
                if action == TIE:
                    action = joining(0.5, rng_agent)
            slot = sim.ints[I_BOAT] if rule.successor == OWN else 0
            if learn and pend_row[slot] >= 0:
                target = pend_reward[slot] + rule.gamma * successor_value(
                    Q, row, action, rule, epsilon)
                update(Q, N, pend_row[slot], pend_action[slot], target, rule)
            reward = act(env, sim, action)
            if page_done(env, sim):
                turn_page(sim, rng_overflow)
            if learn:
                if rule.successor == AFTER_ACTION:
                    update(Q, N, row, action, reward, rule)
                else:
                    pend_row[slot] = row
                    pend_action[slot] = action
                    pend_reward[slot] = reward
        if learn:
            for slot in range(n_slots):
                if pend_row[slot] >= 0:
                    update(Q, N, pend_row[slot], pend_action[slot], pend_reward[slot], rule)
        metrics(cfg, sim.boats, sim.clocks, sim.ints, sim.floats, out[e])
    return table
