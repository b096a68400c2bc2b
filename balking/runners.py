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

from . import _kernel
from .learners import QLearner, _radices
from .policies import Policy
from .scenario import Scenario, Schedule, as_schedule

CHUNK = 500
"""Episodes a thread simulates between two progress updates (results do not depend on it)."""

COUNTS = ("joins", "balks", "failures", "decisions", "max_in_system", "tasks_done")


def _seeds(seeds) -> list[int]:
    if isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise ValueError(f"seeds must be a count >= 1 or a list of seeds, got {seeds}")
        return list(range(int(seeds)))
    out = [int(s) for s in seeds] if isinstance(seeds, Iterable) else None
    if not out or any(s < 0 for s in out) or len(set(out)) != len(out):
        raise ValueError(f"seeds must be a count >= 1 or distinct non-negative integers, "
                         f"got {seeds!r}")
    return out


def _episodes(episodes) -> int:
    if not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    return int(episodes)


def _show_progress(progress: bool | None) -> bool:
    if progress is not None:
        return bool(progress)
    if os.environ.get("BALKING_PROGRESS", "1") == "0":
        return False
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and shell.__class__.__name__ == "ZMQInteractiveShell"


def _run(schedule: Schedule, episodes: int, seeds: list[int], stream: int, policy,
         noise: float, progress: bool | None, desc: str) -> pd.DataFrame:
    base = schedule.base
    scenarios = [schedule.at(e) for e in range(episodes)]
    ep_nominal = _kernel.episode_matrix(scenarios)
    tasks0 = np.asarray(base.tasks, np.int64)
    learning = isinstance(policy, QLearner)
    bar = None
    if _show_progress(progress):
        from tqdm.auto import tqdm
        bar = tqdm(total=episodes * len(seeds), desc=desc, leave=False)

    def one(seed: int) -> pd.DataFrame:
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[stream])
        ep = ep_nominal
        if noise > 0:
            factors = 1.0 + rng.uniform(-noise, noise, size=(episodes, 2))
            ep = _kernel.episode_matrix(scenarios, lam=ep_nominal[:, _kernel.LAM] * factors[:, 0],
                                        mu=ep_nominal[:, _kernel.MU] * factors[:, 1])
        out = np.empty((episodes, len(_kernel.METRICS)))
        if isinstance(policy, QLearner):
            table = policy.table(seed, base) if stream == 0 else policy.tables[seed]
            q_args = (True, np.zeros((1, 1)), table.strides, table.sparse,
                      policy.successor == "team", stream == 0,
                      policy.alpha, policy.epsilon, policy.gamma)
        else:
            table = None
            q_args = (False, policy.join_table(base), np.zeros(len(_kernel.FEATURES), np.int64),
                      False, False, False, 0.0, 0.0, 0.0)
        for start in range(0, episodes, CHUNK):
            stop = min(start + CHUNK, episodes)
            if table is not None:
                if stream == 0:
                    table.reserve((stop - start) * base.episode_events)
                Q, keys, n_rows = table.Q, table.keys, table.n_rows
            else:
                Q, keys, n_rows = np.zeros((1, 2)), None, 0
            use_q, join_prob, strides, sparse, team, learn, alpha, eps, gamma = q_args
            n_rows = _kernel.run_episodes(
                rng, ep[start:stop], tasks0, base.episode_events, base.discipline == "sjf",
                base.nq_counts == "system", use_q, join_prob, Q,
                keys if keys is not None else _EMPTY_KEYS, strides, sparse, team, learn,
                alpha, eps, gamma, n_rows, out[start:stop])
            if table is not None:
                table.n_rows = n_rows
            if bar is not None:
                bar.update(stop - start)
        frame = pd.DataFrame(out, columns=_kernel.METRICS)
        frame[list(COUNTS)] = frame[list(COUNTS)].astype(np.int64)
        frame.insert(0, "mu", ep[:, _kernel.MU])
        frame.insert(0, "lam", ep[:, _kernel.LAM])
        frame.insert(0, "episode", np.arange(episodes))
        frame.insert(0, "seed", seed)
        frame.insert(0, "policy", getattr(policy, "name", type(policy).__name__))
        return frame

    if learning:
        for seed in seeds:
            policy.table(seed, base)
    try:
        with ThreadPoolExecutor(max_workers=min(len(seeds), os.cpu_count() or 1)) as pool:
            frames = list(pool.map(one, seeds))
    finally:
        if bar is not None:
            bar.close()
    return pd.concat(frames, ignore_index=True)


def _empty_keys():
    from numba import typed, types
    return typed.Dict.empty(types.int64, types.int64)


_EMPTY_KEYS = _empty_keys()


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
    _check_table(learner, schedule.base)
    return _run(schedule, _episodes(episodes), _seeds(seeds), 0, learner, 0.0, progress,
                f"train {learner.name}")


def evaluate(scenario: Scenario | Schedule, policy: Policy | QLearner, episodes: int = 30,
             seeds: int | Iterable[int] | None = None, noise: float = 0.0,
             progress: bool | None = None) -> pd.DataFrame:
    """Test phase: `episodes` episodes per seed of a fixed policy or a trained learner.

    A learner acts greedily on the table of each seed, without exploring or learning;
    `seeds` defaults to the seeds it was trained on (30 for a fixed policy). `noise` = a
    draws, per episode, the generating rates lam (1 + U(-a, a)) and mu (1 + U(-a, a))
    while the reward keeps the nominal values the boats estimated.
    """
    if not 0.0 <= noise < 1.0:
        raise ValueError(f"noise must be in [0, 1), got {noise!r}")
    schedule = as_schedule(scenario)
    if isinstance(policy, QLearner):
        if not policy.tables:
            raise ValueError(f"{policy.name} has not been trained: call train() first")
        seeds = _seeds(sorted(policy.tables) if seeds is None else seeds)
        missing = [s for s in seeds if s not in policy.tables]
        if missing:
            raise ValueError(f"seeds {missing} were not trained; trained seeds are "
                             f"{sorted(policy.tables)}")
        _check_table(policy, schedule.base)
    elif isinstance(policy, Policy):
        seeds = _seeds(30 if seeds is None else seeds)
    else:
        raise TypeError(f"policy must be a Policy or a QLearner, got {type(policy).__name__}")
    return _run(schedule, _episodes(episodes), seeds, 1, policy, float(noise), progress,
                f"evaluate {getattr(policy, 'name', '')}")


def _check_table(learner: QLearner, scenario: Scenario) -> None:
    radices = _radices(scenario)
    for table in learner.tables.values():
        if any(table.radices[f] != radices[f] for f in table.features):
            raise ValueError(f"{learner.name} was trained on a scenario of another shape "
                             f"({table.radices}); this one has {radices}")
