"""Runners: experiments in, tidy tables out.

`train` runs the learning phase of a learner, `evaluate` the test phase of a trained
learner or a fixed policy. Both return one row per (seed, episode). Seed `s` drives the
streams of `balking.model.streams`: one set for training, one for testing, the environment's
apart from the agent's, so that on one seed every policy meets the same environment.
Seeds run in threads (the compiled loops release the GIL), on every core.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from dataclasses import fields
from typing import NamedTuple
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd

from ..model import kernel
from ..model.kernel import environment
from ..store import cache
from ..agents.learners import KeptArrays, QLearner, state_radices
from ..agents.policies import Policy
from ..model.scenario import SCHEDULABLE, Scenario, Schedule, as_schedule
from ..model.checks import check_memory
from ..model.streams import streams
from .arguments import COUNTS, episode_count, noise_half_width, seed_list
from .external import ExternalPolicy, evaluate_external

CHUNK = 50_000
"""Decisions (episodes times `episode_events`) a thread simulates at most, but for one
episode, in a call of the compiled loop, between two progress updates, when a progress
bar is shown (results do not depend on it). Without a bar a seed's episodes are one
call: each call costs some 30 microseconds of the arguments' checks, and the loop runs
some 0.1 ms slower after each return to Python (80 calls of 250 episodes of the paper's
scenario take 15 % longer than one)."""

MEMO_TABLE_BYTES = 2**23
"""A training run is kept by `balking.store.cache.remembered` only if its table, as kept
(`KeptArrays`: a sparse table's rows in use), is no larger: the independent learners'
are, and the team learner's up to some 16 000 episodes (about 1.5 MiB after 4000)."""

def _show_progress(progress: bool | None) -> bool:
    """Whether to draw a progress bar: `progress` when given, else only with
    BALKING_PROGRESS=1; never when tqdm's own TQDM_DISABLE is set."""
    if progress is not None and not isinstance(progress, bool):
        raise TypeError(f"progress must be None or a bool, got {progress!r}")
    if os.environ.get("TQDM_DISABLE"):
        return False
    if progress is None:
        return os.environ.get("BALKING_PROGRESS") == "1"
    return progress


def _phase_of(schedule: Schedule, first: int, n: int) -> np.ndarray:
    """The phase in force at each of the episodes first .. first + n - 1."""
    starts = np.array([start for start, _ in schedule.phases])
    return np.searchsorted(starts, np.arange(first, first + n), side="right") - 1


def _check_horizon(schedule: Schedule, last: int) -> None:
    late = [start for start, _ in schedule.phases if start > last]
    if late:
        raise ValueError(f"scenario: the schedule's change at episode {late[0]} lies beyond "
                         f"this run's last episode ({last}) and would never apply")


def _frame(out, env, phase, factors, first: int, seed: int, name: str) -> pd.DataFrame:
    """The table of episodes `first` .. `first + len(out) - 1`: one row each, their
    metrics `out` (one row per episode, as the compiled loop writes them) beside the
    policy's name, the seed, the episode and its generating rates."""
    columns = {"policy": name, "seed": seed, "episode": np.arange(first, first + len(out)),
               "lam": env.par[phase, kernel.LAM] * factors[:, 0],
               "mu": env.par[phase, kernel.MU] * factors[:, 1]}
    for j, metric in enumerate(kernel.METRICS):
        columns[metric] = out[:, j].astype(np.int64) if metric in COUNTS else out[:, j]
    # Columns as they are (views of `out`), not copied into blocks: a run of several
    # seeds copies them once, when its frames are concatenated.
    return pd.DataFrame(columns, copy=False)


def _parallel(one, seeds: list[int], total: int, progress: bool | None, desc: str):
    """`one(seed, tick)` for every seed, in threads on every core, in the seeds' order."""
    bar = None
    if _show_progress(progress):
        from tqdm.auto import tqdm
        bar = tqdm(total=total, desc=desc, leave=False)
    tick = bar.update if bar is not None else None
    workers = min(len(seeds), os.cpu_count() or 1)
    try:
        if workers == 1:  # no thread to start and join (most of a short call's cost)
            frames = [one(seed, tick) for seed in seeds]
        else:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                frames = list(pool.map(lambda seed: one(seed, tick), seeds))
        return frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    finally:
        if bar is not None:
            bar.close()


def _chunks(n: int, env, tick):
    """The episodes' ranges, one call each: of `CHUNK` decisions, `tick`ing after each,
    or all in one if `tick` is None (no progress to show)."""
    size = n if tick is None else max(1, CHUNK // int(env.cfg[kernel.EPISODE_EVENTS]))
    for start in range(0, n, size):
        stop = min(start + size, n)
        yield start, stop
        if tick is not None:
            tick(stop - start)


class _Decider(NamedTuple):
    """What decides in `_run`: a table of `kernel.run`, the spec of its states, the rule,
    whether it learns, and the learner's number of the first episode (0 for a fixed
    policy)."""

    table: object
    spec: object
    rule: object
    learn: bool
    first: int


def _run(env, decider: _Decider, phase, factors, rngs, tick):
    """Episodes of a policy (see `kernel.run`), in chunks; returns their metrics and the
    table (a new one if a sparse table grew)."""
    table, spec, rule, learn, first = decider
    sim = kernel.new_sim(env)
    out = np.empty((len(phase), len(kernel.METRICS)))
    key = np.zeros(table.keys.shape[1], np.int64)
    for start, stop in _chunks(len(phase), env, tick):
        table = kernel.run(env, sim, phase[start:stop], factors[start:stop], *rngs[:3], table,
                            spec, rule, learn, first + start, key, out[start:stop])
    return out, table


def _run_learner(env, learner: QLearner, table, phase, factors, rngs, learn: bool, tick):
    """A learner's episodes; the table grows in place of the old one."""
    decider = _Decider(table.arrays, table.spec, learner.rule, learn, table.episodes)
    out, table.arrays = _run(env, decider, phase, factors, rngs, tick)
    return out


def run_fixed(env, join, phase, factors, rngs, tick=None):
    """A fixed policy's episodes through the compiled loop (`kernel.run`).

    The policy is a dense table of the states (event, tasks left, N_q) with P(Join) in
    its Join column, run under the rule `kernel.FIXED`; the table of a policy that ignores
    the tasks left has no tasks, so that the loop does not count them.

    Parameters
    ----------
    env : kernel.Env
        The packed model (`kernel.environment`).
    join : numpy.ndarray
        P(Join) by [event, tasks left, N_q] (`policy_array`).
    phase : numpy.ndarray of int
        The phase of the schedule in force at each episode.
    factors : numpy.ndarray
        Shape (episodes, 2): the factors of lam and mu at each episode (noise).
    rngs : balking.model.streams.Streams
        The seed's test streams; the first three are used (environment, overflow, agent).
    tick : callable, optional
        ``tick(n)`` after each chunk of n episodes (a progress bar's update), or None: all
        episodes in one call.

    Returns
    -------
    numpy.ndarray
        Shape (episodes, len(kernel.METRICS)): each episode's metrics.
    """
    _, T, K = join.shape
    by_tasks = not (join == join[:, :1]).all()
    join = join if by_tasks else join[:, :1]
    table = kernel.dense_table(join.size, 1, 0.0)
    table.Q[:, kernel.JOIN] = join.reshape(-1)
    spec = kernel.Spec(np.array([0, join.shape[1] * K, K * by_tasks, 1], np.int64), 0, T, 0)
    return _run(env, _Decider(table, spec, kernel.FIXED, False, 0), phase, factors, rngs,
                tick)[0]


def train(scenario: Scenario | Schedule, learner: QLearner, episodes: int,
          seeds: int | Iterable[int] = 30, progress: bool | None = None) -> pd.DataFrame:
    """Learning phase: `episodes` episodes of epsilon-greedy learning per seed.

    A run is read back from the run cache when it was kept
    (`balking.store.cache.remembered`; a table up to `MEMO_TABLE_BYTES`).

    Parameters
    ----------
    scenario : Scenario or Schedule
        The scenario, or scenarios in force from given episodes on (counted from the
        learner's first episode on each seed).
    learner : QLearner
        The learner. It keeps one table per seed (`learner.tables`), updated in place:
        training a seed again continues from its table and its streams.
    episodes : int
        Episodes per seed, >= 1.
    seeds : int or iterable of int, default 30
        A count (seeds 0 .. seeds - 1) or distinct non-negative seeds (`seed_list`).
    progress : bool, optional
        Show a progress bar; by default only with BALKING_PROGRESS=1 (never with
        TQDM_DISABLE set).

    Returns
    -------
    pandas.DataFrame
        One row per (seed, episode), in the seeds' order: the columns policy (the
        learner's name), seed, episode (counted over every call on that seed), lam and mu
        (the episode's generating rates), then `balking.METRICS`.

    Raises
    ------
    TypeError
        If `learner` is not a `QLearner`, or `progress` not None or a bool.
    ValueError
        If `episodes` or `seeds` is not valid, the run would need too much memory, a
        schedule's change lies beyond the run's last episode, or the learner's tables
        were trained on a scenario of another shape, or with other fields than those a
        schedule may change (`balking.model.scenario.SCHEDULABLE`).
    """
    if not isinstance(learner, QLearner):
        raise TypeError(f"learner must be a QLearner, got {type(learner).__name__}")
    schedule = as_schedule(scenario)
    episodes = episode_count(episodes)
    seeds = seed_list(seeds, episodes)
    _check_tables(learner, schedule.base, training=True)
    tables = {seed: learner.table(seed, schedule.base) for seed in seeds}
    for table in tables.values():
        if table.sparse:
            check_memory((table.n_rows + schedule.base.episode_events) * table.row_bytes,
                          f"{learner.name}'s table, with room for an episode of "
                          f"{schedule.base.episode_events} decisions,")
    _check_horizon(schedule, max(t.episodes for t in tables.values()) + episodes - 1)
    env = environment(schedule)
    factors = np.ones((episodes, 2))

    def one(seed, tick):
        table = tables[seed]
        fresh = table.episodes == 0 and table.streams is None

        def compute():
            if table.streams is None:
                table.streams = streams(seed, "train")[:3]
            first = table.episodes
            phase = _phase_of(schedule, first, episodes)
            out = _run_learner(env, learner, table, phase, factors, table.streams, True, tick)
            table.episodes += episodes
            return (_frame(out, env, phase, factors, first, seed, learner.name),
                    (KeptArrays(table.arrays), table.streams, table.episodes))

        def call():  # before compute: the table as training finds it
            return ("train", repr(schedule), _learner_key(learner), episodes, seed,
                    _table_digest(table))

        spec = (dict(kind="train", scenario=schedule, learner=learner.untrained(),
                     episodes=episodes, seed=seed) if fresh else None)
        frame, (kept, table.streams, table.episodes) = cache.remembered(
            call, compute, keep=lambda value: value[1][0].nbytes <= MEMO_TABLE_BYTES,
            spec=spec)
        table.arrays = kept.arrays
        return frame

    return _parallel(one, seeds, episodes * len(seeds), progress, f"train {learner.name}")


def evaluate(scenario: Scenario | Schedule, policy: Policy | QLearner, episodes: int = 30,
             seeds: int | Iterable[int] | None = None, noise: float = 0.0,
             noise_scale: str = "half-width", progress: bool | None = None) -> pd.DataFrame:
    """Test phase: `episodes` episodes per seed of a fixed policy or a trained learner.

    A learner acts greedily on the table of each seed, without exploring or learning; a
    policy written outside the package, a plain callable (the deciding boat's observation
    -> action) or an `ExternalPolicy`, is stepped on the same streams
    (`balking.simulation.external.evaluate_external`). On one seed every policy meets the
    same test streams (docs/model.md, sections "Test
    phase", "Noise" and "Random streams and common random numbers"). A run is read back
    from the run cache when it was kept (`balking.store.cache.remembered`).

    Parameters
    ----------
    scenario : Scenario or Schedule
        The scenario, or scenarios in force from given episodes on.
    policy : Policy, QLearner, ExternalPolicy or callable
        A fixed policy, a trained learner, or a policy from outside.
    episodes : int, default 30
        Episodes per seed, >= 1.
    seeds : int or iterable of int, optional
        A count or distinct non-negative seeds (`balking.simulation.arguments.seed_list`); by default the seeds a
        learner was trained on, 30 for a fixed policy.
    noise : float, default 0.0
        The noise level a: each episode's generating rates are lam (1 + U(-h, h)) and
        mu (1 + U(-h, h)), drawn from the noise stream, while the reward keeps the
        nominal values; in [0, 1) for "half-width", [0, 1/sqrt(3)) for "stdev".
    noise_scale : str, default "half-width"
        What a means (`balking.simulation.arguments.NOISE_SCALES`): h = a ("half-width") or h = a sqrt(3) ("stdev":
        a is the factor's standard deviation).
    progress : bool, optional
        Show a progress bar; by default only with BALKING_PROGRESS=1 (never with
        TQDM_DISABLE set).

    Returns
    -------
    pandas.DataFrame
        One row per (seed, episode), in the seeds' order: the columns policy (its name),
        seed, episode, lam and mu (the episode's generating rates), then
        `balking.METRICS`.

    Raises
    ------
    TypeError
        If `policy` is none of these, or `progress` not None or a bool.
    ValueError
        If `noise`, `noise_scale`, `episodes` or `seeds` is not valid, the learner has not
        been trained (on every seed asked for, or on a scenario of this shape), the
        policy's `join_table` is not valid (`policy_array`), the run would need too much
        memory, or a schedule's change lies beyond the run's last episode.
    """
    if isinstance(policy, ExternalPolicy) or (
            callable(policy) and not isinstance(policy, (Policy, QLearner))):
        return evaluate_external(scenario, policy, episodes, 30 if seeds is None else seeds,
                                 noise, noise_scale)
    half_width = noise_half_width(noise, noise_scale)
    schedule = as_schedule(scenario)
    episodes = episode_count(episodes)
    if isinstance(policy, QLearner):
        if not policy.tables:
            raise ValueError(f"{policy.name} has not been trained: call train() first")
        seeds = seed_list(sorted(policy.tables) if seeds is None else seeds, episodes)
        missing = [s for s in seeds if s not in policy.tables]
        if missing:
            raise ValueError(f"seeds {missing} were not trained; trained seeds are "
                             f"{sorted(policy.tables)}")
        _check_tables(policy, schedule.base)
    elif isinstance(policy, Policy):
        seeds = seed_list(30 if seeds is None else seeds, episodes)
        join = policy_array(policy, schedule)
    else:
        raise TypeError(f"policy must be a Policy, a QLearner or a callable, got "
                        f"{type(policy).__name__}")
    _check_horizon(schedule, episodes - 1)
    env = environment(schedule)
    phase = _phase_of(schedule, 0, episodes)
    name = getattr(policy, "name", type(policy).__name__)

    def one(seed, tick):
        def compute():
            rngs = streams(seed, "test")
            factors = np.ones((episodes, 2))
            if noise > 0:
                factors += half_width * (2.0 * rngs.noise.random((episodes, 2)) - 1.0)
            if isinstance(policy, QLearner):
                out = _run_learner(env, policy, policy.tables[seed], phase, factors, rngs,
                                   False, tick)
            else:
                out = run_fixed(env, join, phase, factors, rngs, tick)
            return _frame(out, env, phase, factors, 0, seed, name)

        def call():
            acting = ((_learner_key(policy), _table_digest(policy.tables[seed]))
                      if isinstance(policy, QLearner)
                      else (name, hashlib.sha256(join.tobytes()).hexdigest()))
            return ("evaluate", repr(schedule), acting, episodes, seed, noise, noise_scale)

        spec = (None if isinstance(policy, QLearner) else dict(
            kind="evaluate", scenario=schedule, policy=policy, episodes=episodes, seed=seed,
            noise=noise, noise_scale=noise_scale))
        return cache.remembered(call, compute, keep=lambda frame: True, spec=spec)

    return _parallel(one, seeds, episodes * len(seeds), progress, f"evaluate {name}")


def _learner_key(learner: QLearner) -> tuple:
    """What a learner's runs depend on besides its tables: its class and rule."""
    return (type(learner).__qualname__, learner.name, learner.features, learner.rule)


def _table_digest(table) -> str:
    """A digest of a table's state: its rows in use (Q-values, updates and keys, from which
    a sparse table's hash slots are made; its free rows change nothing), episodes and
    training streams."""
    n, arrays = table.n_rows, table.arrays
    h = hashlib.sha256(repr((table.episodes, table.features, n, arrays.keys.shape[1])).encode())
    for array in (arrays.Q, arrays.N, arrays.keys):
        h.update(np.ascontiguousarray(array[:n]).data)
    for g in table.streams or ():
        h.update(repr(g.bit_generator.state).encode())
    return h.hexdigest()


def policy_array(policy: Policy, scenario: Scenario | Schedule) -> np.ndarray:
    """A fixed policy's P(Join) as the compiled loop reads it: [event, tasks, N_q].

    Parameters
    ----------
    policy : Policy
        The policy. Its `join_table` of the schedule's first scenario has shape
        (n_events, capacity + 1), by event and N_q, or (n_events, max tasks + 1,
        capacity + 1), by event, tasks left and N_q.
    scenario : Scenario or Schedule
        The scenario, or a schedule (its first scenario fixes the shape).

    Returns
    -------
    numpy.ndarray
        C-contiguous floats of shape (n_events, max tasks + 1, capacity + 1): a table by
        event and N_q repeated over the tasks left.

    Raises
    ------
    ValueError
        If the table has another shape, or values outside [0, 1] (NaN included).

    Examples
    --------
    >>> from balking import AlwaysJoin, Scenario
    >>> policy_array(AlwaysJoin(), Scenario()).shape
    (3, 7, 6)
    """
    base = as_schedule(scenario).base
    table = np.asarray(policy.join_table(base), dtype=float)
    E, T, K = base.n_events, max(base.tasks) + 1, base.capacity + 1
    if table.shape == (E, K):
        table = np.broadcast_to(table[:, None, :], (E, T, K))
    if table.shape != (E, T, K):
        raise ValueError(f"{policy.name}'s join_table must have shape {(E, K)} (event, N_q) "
                         f"or {(E, T, K)} (event, tasks, N_q) for this scenario, got "
                         f"{table.shape}")
    if not np.all((table >= 0.0) & (table <= 1.0)):
        raise ValueError(f"{policy.name}'s join_table must hold probabilities in [0, 1] "
                         f"(no NaN)")
    return np.ascontiguousarray(table)


def _check_tables(learner: QLearner, scenario: Scenario, training: bool = False) -> None:
    """The learner's tables fit `scenario`; to train them further, it must also be the
    scenario they were trained on, but for the fields a schedule may change."""
    radices = state_radices(scenario)
    for table in learner.tables.values():
        if table.radices != radices:
            raise ValueError(f"{learner.name} was trained on a scenario of another shape "
                             f"({table.radices}); this one has {radices}")
        if training and table.scenario is not None:
            changed = [f.name for f in fields(Scenario) if f.name not in SCHEDULABLE
                       and getattr(table.scenario, f.name) != getattr(scenario, f.name)]
            if changed:
                raise ValueError(f"scenario: {learner.name} was trained with other "
                                 f"{', '.join(changed)}; only {sorted(SCHEDULABLE)} may "
                                 f"change between training calls (a new learner learns "
                                 f"another scenario)")
