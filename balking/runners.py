"""Runners: experiments in, tidy tables out.

`train` runs the learning phase of a learner, `evaluate` the test phase of a trained
learner or a fixed policy. Both return one row per (seed, episode). Seed `s` drives two
independent streams, `SeedSequence(s).spawn(2)`: the first for training, the second for
testing, so a test never replays a training episode and the same seeds always give the
same frame, whatever else ran. Seeds run in threads (the compiled loop releases the GIL),
on every core.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
from numba import typed, types

from . import _kernel
from .learners import QLearner, QTable, _radices
from .policies import Policy
from .scenario import Scenario, Schedule, _is_int, _is_real, as_schedule

CHUNK = 500
"""Episodes a thread simulates between two progress updates (results do not depend on it)."""

COUNTS = ("joins", "balks", "failures", "decisions", "max_in_system", "tasks_done")


def _seeds(seeds) -> list[int]:
    if _is_int(seeds):
        if seeds < 1:
            raise ValueError(f"seeds must be a count >= 1 or a list of seeds, got {seeds}")
        return list(range(int(seeds)))
    out = list(seeds) if isinstance(seeds, Iterable) and not isinstance(seeds, str) else []
    if (not out or not all(_is_int(s) and s >= 0 for s in out)
            or len(set(out)) != len(out)):
        raise ValueError(f"seeds must be a count >= 1 or distinct non-negative integers, "
                         f"got {seeds!r}")
    return [int(s) for s in out]


def _episodes(episodes) -> int:
    if not _is_int(episodes) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    return int(episodes)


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


_NO_KEYS = typed.Dict.empty(types.int64, types.int64)
_NO_Q = np.zeros((1, 2))


def _simulate(rng, ep, scenario: Scenario, policy, table: QTable | None, learn: bool,
              tick) -> np.ndarray:
    """Metrics of the episodes of `ep` (one per row) under `policy`, run in chunks.

    `table` is the learner's Q-table (None for a fixed policy); `learn` updates it.
    """
    out = np.empty((ep.shape[0], len(_kernel.METRICS)))
    if table is None:
        q = dict(use_q=False, join_prob=policy.join_table(scenario), Q=_NO_Q, keys=_NO_KEYS,
                 strides=np.zeros(len(_kernel.FEATURES), np.int64), sparse=False,
                 team_successor=False, alpha=0.0, epsilon=0.0, gamma=0.0)
    else:
        q = dict(use_q=True, join_prob=np.zeros((1, 1)),
                 keys=table.keys if table.sparse else _NO_KEYS, strides=table.strides,
                 sparse=table.sparse, team_successor=policy.successor == "team",
                 alpha=policy.alpha, epsilon=policy.epsilon, gamma=policy.gamma)
    for start in range(0, ep.shape[0], CHUNK):
        stop = min(start + CHUNK, ep.shape[0])
        if table is not None:
            if learn:
                table.reserve((stop - start) * scenario.episode_events)
            q["Q"] = table.Q
        n_rows = _kernel.run_episodes(
            rng, ep[start:stop], np.asarray(scenario.tasks, np.int64), scenario.episode_events,
            scenario.discipline == "sjf", scenario.nq_counts == "system", q["use_q"],
            q["join_prob"], q["Q"], q["keys"], q["strides"], q["sparse"], q["team_successor"],
            learn, q["alpha"], q["epsilon"], q["gamma"],
            0 if table is None else table.n_rows, out[start:stop])
        if table is not None:
            table.n_rows = n_rows
        tick(stop - start)
    return out


def _frame(out, ep, first_episode: int, seed: int, name: str) -> pd.DataFrame:
    frame = pd.DataFrame(out, columns=_kernel.METRICS)
    frame[list(COUNTS)] = frame[list(COUNTS)].astype(np.int64)
    frame.insert(0, "mu", ep[:, _kernel.MU])
    frame.insert(0, "lam", ep[:, _kernel.LAM])
    frame.insert(0, "episode", np.arange(first_episode, first_episode + len(frame)))
    frame.insert(0, "seed", seed)
    frame.insert(0, "policy", name)
    return frame


def _parallel(one, seeds: list[int], total: int, progress: bool | None, desc: str):
    """`one(seed, tick)` for every seed, in threads on every core, in the seeds' order."""
    bar = None
    if _show_progress(progress):
        from tqdm.auto import tqdm
        bar = tqdm(total=total, desc=desc, leave=False)
    tick = bar.update if bar is not None else (lambda n: None)
    try:
        with ThreadPoolExecutor(max_workers=min(len(seeds), os.cpu_count() or 1)) as pool:
            return pd.concat(list(pool.map(lambda seed: one(seed, tick), seeds)),
                             ignore_index=True)
    finally:
        if bar is not None:
            bar.close()


def train(scenario: Scenario | Schedule, learner: QLearner, episodes: int,
          seeds: int | Iterable[int] = 30, progress: bool | None = None) -> pd.DataFrame:
    """Learning phase: `episodes` episodes of epsilon-greedy Q-learning per seed.

    `learner` keeps one table per seed (`learner.tables`) and training a seed again
    continues from its table. Returns one row per (seed, episode) with the episode's
    metrics (see `balking.METRICS`) and its generating `lam` and `mu`. `progress` shows a
    bar (default: in a Jupyter kernel unless BALKING_PROGRESS=0).
    """
    if not isinstance(learner, QLearner):
        raise TypeError(f"learner must be a QLearner, got {type(learner).__name__}")
    schedule = as_schedule(scenario)
    episodes, seeds = _episodes(episodes), _seeds(seeds)
    _check_tables(learner, schedule.base)
    tables = {seed: learner.table(seed, schedule.base) for seed in seeds}

    def one(seed, tick):
        table = tables[seed]
        if table.rng is None:
            table.rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[0])
        first = table.episodes
        ep = _kernel.episode_matrix([schedule.at(e) for e in range(first, first + episodes)])
        out = _simulate(table.rng, ep, schedule.base, learner, table, True, tick)
        table.episodes += episodes
        return _frame(out, ep, first, seed, learner.name)

    return _parallel(one, seeds, episodes * len(seeds), progress, f"train {learner.name}")


def evaluate(scenario: Scenario | Schedule, policy: Policy | QLearner, episodes: int = 30,
             seeds: int | Iterable[int] | None = None, noise: float = 0.0,
             progress: bool | None = None) -> pd.DataFrame:
    """Test phase: `episodes` episodes per seed of a fixed policy or a trained learner.

    A learner acts greedily on the table of each seed, without exploring or learning;
    `seeds` defaults to the seeds it was trained on (30 for a fixed policy). `noise` = a
    draws, per episode, the generating rates lam (1 + U(-a, a)) and mu (1 + U(-a, a))
    while the reward keeps the nominal values the boats estimated.
    """
    if not (_is_real(noise) and 0.0 <= noise < 1.0):
        raise ValueError(f"noise must be in [0, 1), got {noise!r}")
    schedule = as_schedule(scenario)
    episodes = _episodes(episodes)
    if isinstance(policy, QLearner):
        if not policy.tables:
            raise ValueError(f"{policy.name} has not been trained: call train() first")
        seeds = _seeds(sorted(policy.tables) if seeds is None else seeds)
        missing = [s for s in seeds if s not in policy.tables]
        if missing:
            raise ValueError(f"seeds {missing} were not trained; trained seeds are "
                             f"{sorted(policy.tables)}")
        _check_tables(policy, schedule.base)
    elif isinstance(policy, Policy):
        seeds = _seeds(30 if seeds is None else seeds)
    else:
        raise TypeError(f"policy must be a Policy or a QLearner, got {type(policy).__name__}")
    nominal = _kernel.episode_matrix([schedule.at(e) for e in range(episodes)])
    name = getattr(policy, "name", type(policy).__name__)

    def one(seed, tick):
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
        ep = nominal
        if noise > 0:
            factors = 1.0 + rng.uniform(-noise, noise, size=(episodes, 2))
            ep = nominal.copy()
            ep[:, _kernel.LAM] *= factors[:, 0]
            ep[:, _kernel.MU] *= factors[:, 1]
        table = policy.tables[seed] if isinstance(policy, QLearner) else None
        return _frame(_simulate(rng, ep, schedule.base, policy, table, False, tick), ep, 0,
                      seed, name)

    return _parallel(one, seeds, episodes * len(seeds), progress, f"evaluate {name}")


def _check_tables(learner: QLearner, scenario: Scenario) -> None:
    radices = _radices(scenario)
    for table in learner.tables.values():
        if any(table.radices[f] != radices[f] for f in table.features):
            raise ValueError(f"{learner.name} was trained on a scenario of another shape "
                             f"({table.radices}); this one has {radices}")
