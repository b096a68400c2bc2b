"""The deep-RL baseline: Stable-Baselines3's PPO and DQN over several training seeds,
scored on the test streams beside the package's policies (needs the `rl` extra).

Each run is one job (`balking.studies.jobs.run`, study "deep-rl"): an algorithm with its
default hyperparameters (`MlpPolicy`, one torch thread, on the CPU) learns `timesteps`
decisions on `balking/TeamFlat-v0` (the team's joint state with N_q and the decision's
index, each entry scaled to [0, 1]) on the training streams of its seed k, which also
seeds the learner; it is then run greedily (`predict(deterministic=True)`, through
`balking.simulation.external.ExternalPolicy`) on the test streams of the test seeds, the
episodes every reference meets. A finished run is kept (with `$BALKING_CACHE`), so that
a stopped baseline resumes at its next run.

`baseline` summarises the runs as IL-O is summarised: the mean over training seeds of
each run's mean over the test episodes, with a 95 % t interval over training seeds (IL-O
and TL: over their 30 seeds, each trained and tested on its own seed), and each run's
paired difference from each reference on the same test episodes. The references come
from `balking.studies.compare.reference_means`, a kept study: not trained again.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..model.checks import check_choice, check_int, require
from ..model.scenario import Scenario, check_scenario
from ..simulation.arguments import seed_list
from ..simulation.external import ExternalPolicy
from ..simulation.runners import evaluate
from . import jobs
from .compare import METRICS, reference_means
from .experiments import Budget
from .stats import standard_error, t_half_width

ALGORITHMS = ("PPO", "DQN")
"""The Stable-Baselines3 algorithms of the baseline, with their default hyperparameters."""

ENV_ID = "balking/TeamFlat-v0"
"""The environment the agents learn on (`balking.env.registration.IDS`)."""

FEATURES = ("n_q", "decision")
"""The team view's optional entries in `ENV_ID`."""

LEVEL = 0.95
"""The coverage of the t intervals over seeds."""

LIBRARIES = ("stable_baselines3", "torch", "gymnasium")
"""The libraries whose versions name a run (beside the package's own, which the kept
jobs' keys hold)."""


def rl_versions() -> dict[str, str]:
    """The versions of `LIBRARIES`.

    Returns
    -------
    dict of str to str
        Each library's `__version__`.

    Raises
    ------
    ImportError
        If one is missing: the message names the `rl` extra.
    """
    import importlib

    found = {}
    for name in LIBRARIES:
        try:
            found[name] = importlib.import_module(name).__version__
        except ImportError as error:
            raise ImportError(f"the deep-RL baseline needs the `rl` extra ({name} is "
                              f"missing): see docs/learning.md for a CPU-only torch") from error
    return found


def env_source() -> str:
    """A digest of the environments' source (`balking.env`, which the cache's source
    digest leaves out): a run is kept under it, since the agents learn through it.

    Returns
    -------
    str
        16 hex digits of a sha256 over the files of `balking/env`, by name.
    """
    folder = Path(__file__).resolve().parents[1] / "env"
    h = hashlib.sha256()
    for path in sorted(folder.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def train_agent(scenario: Scenario, algorithm: str, seed: int, timesteps: int):
    """One agent of the baseline, trained.

    Parameters
    ----------
    scenario : Scenario
        The model.
    algorithm : {"PPO", "DQN"}
        The Stable-Baselines3 algorithm, with its default hyperparameters.
    seed : int
        The learner's seed, and the seed whose training streams it learns on.
    timesteps : int
        Training decisions.

    Returns
    -------
    stable_baselines3.common.base_class.BaseAlgorithm
        The trained model.
    """
    import gymnasium
    import torch
    import stable_baselines3

    import balking.env  # noqa: F401  (registers ENV_ID)

    torch.set_num_threads(1)
    env = gymnasium.make(ENV_ID, scenario=scenario)
    model = getattr(stable_baselines3, algorithm)("MlpPolicy", env, seed=seed, device="cpu",
                                                  verbose=0)
    model.env.seed(seed)  # the model's seed also seeds its env's next reset: the streams'
    model.learn(total_timesteps=timesteps)
    return model


def greedy(model, scenario: Scenario, name: str) -> ExternalPolicy:
    """A trained model as a policy `evaluate` runs: its greedy action on the team's view.

    Parameters
    ----------
    model : stable_baselines3.common.base_class.BaseAlgorithm
        Trained on `ENV_ID`.
    scenario : Scenario
        The model it was trained on.
    name : str
        The policy's name.

    Returns
    -------
    ExternalPolicy
        It observes the team's integer view and shows the model that view as `ENV_ID`
        does (each entry scaled to [0, 1]).
    """
    from ..env.views import Observer
    from ..simulation.external import Stepper

    observe = Observer(Stepper(scenario, features=FEATURES).team_nvec(), "unit")
    act = lambda view: model.predict(observe(view), deterministic=True)[0]
    return ExternalPolicy(act, view="team", features=FEATURES, name=name)


def run_agent(scenario: Scenario, algorithm: str, seed: int, timesteps: int, episodes: int,
              test_seeds: list[int], metrics: list[str], made: dict) -> dict:
    """One job of the baseline: train an agent, then score it on the test streams.

    Parameters
    ----------
    scenario, algorithm, seed, timesteps
        As `train_agent`.
    episodes : int
        Test episodes per test seed.
    test_seeds : list of int
        The test seeds.
    metrics : list of str
        The metrics kept.
    made : dict
        "env" and "versions": `env_source()` and `rl_versions()` where the job was made;
        they name the kept job, and a worker with others refuses it.

    Returns
    -------
    dict
        "means": per test seed (index) the mean of each metric over its episodes;
        "train_seconds": the training's wall time.

    Raises
    ------
    RuntimeError
        If this process's environments' source or RL libraries differ from `made`'s.
    """
    env, versions = made["env"], made["versions"]
    if env != env_source() or versions != rl_versions():
        raise RuntimeError(f"this process's balking.env source ({env_source()}) or RL "
                           f"libraries ({rl_versions()}) are not the job's ({env}, "
                           f"{versions})")
    start = time.perf_counter()
    model = train_agent(scenario, algorithm, seed, timesteps)
    seconds = time.perf_counter() - start
    frame = evaluate(scenario, greedy(model, scenario, algorithm), episodes, seeds=test_seeds)
    return {"means": frame.groupby("seed")[metrics].mean().loc[test_seeds],
            "train_seconds": seconds}


def _interval(x: np.ndarray) -> tuple[float, float, float, float]:
    """Mean, standard error and the t interval's ends over the values `x`."""
    mean, half = float(np.mean(x)), t_half_width(x, LEVEL)
    return mean, standard_error(x), mean - half, mean + half


def baseline(scenario: Scenario = Scenario(), algorithms=ALGORITHMS, train_seeds=5,
             timesteps: int = 24_576, budget: Budget = Budget(), metrics=METRICS,
             executor=None, progress: bool | None = None) -> dict[str, pd.DataFrame]:
    """Deep-RL agents over training seeds against the references, on the test streams.

    Parameters
    ----------
    scenario : Scenario
        The model.
    algorithms : iterable of str
        Of `ALGORITHMS`.
    train_seeds : int or iterable of int
        The training seeds of each algorithm (a count n: 0 .. n-1), at least 2.
    timesteps : int
        Training decisions per run (the default: see docs/learning.md for its reason).
    budget : Budget
        The references' and the test phase's budget (`balking.studies.experiments.Budget`):
        `episodes`, the learning episodes per seed of the references IL-O and TL (the
        paper's 4000); `seeds`, the test seeds, at least 2; `test_episodes`, test episodes
        per test seed.
    metrics : iterable of str
        The metrics compared (of `balking.studies.compare.METRICS` by default).
    executor : concurrent.futures.Executor, optional
        Where the runs go (`balking.studies.jobs.run`).
    progress : bool, optional
        The runs' progress bar (`balking.studies.jobs.run`).

    Returns
    -------
    dict of str to pandas.DataFrame
        "summary": per (policy, metric, reference) the policy's `mean`, `sem`, `low`,
        `high` over its `seeds` (`over` "training seeds" or "test seeds"), and its paired
        `difference` from the reference with `difference_sem`, `difference_low` and
        `difference_high` over the same seeds (rows with no reference: the policy's own);
        "runs": per (algorithm, training seed, metric) the run's mean over the test
        episodes and its `train_seconds`.

    Raises
    ------
    ImportError
        Without the `rl` extra.
    ValueError
        If an argument is out of range.
    """
    scenario = check_scenario(scenario)
    algorithms = [check_choice("algorithms", a, ALGORITHMS) for a in algorithms]
    require(len(algorithms) > 0, "algorithms", "a non-empty sequence", algorithms)
    require(isinstance(budget, Budget), "budget", "a balking.studies.experiments.Budget",
            budget)
    train_seeds, test_seeds = seed_list(train_seeds), list(budget.seeds)
    episodes, train_episodes = budget.test_episodes, budget.episodes
    require(len(train_seeds) >= 2, "train_seeds", "at least 2 seeds (an interval)",
            train_seeds)
    timesteps = check_int("timesteps", timesteps, 1)
    metrics = list(metrics)
    references = reference_means(scenario, episodes, test_seeds, train_episodes, metrics)
    made = {"env": env_source(), "versions": rl_versions()}
    work = [dict(scenario=scenario, algorithm=a, seed=k, timesteps=timesteps,
                 episodes=episodes, test_seeds=test_seeds, metrics=metrics, made=made)
            for a in algorithms for k in train_seeds]
    results = jobs.run("deep-rl", run_agent, work, executor, progress)
    runs = pd.DataFrame([{"algorithm": job["algorithm"], "train_seed": job["seed"],
                          "metric": m, "mean": float(result["means"][m].mean()),
                          "train_seconds": result["train_seconds"]}
                         for job, result in zip(work, results) for m in metrics])
    per_seed = {name: table.set_index("seed")[metrics]
                for name, table in references.groupby("policy", sort=False)}
    rows = []
    for name in algorithms:  # intervals over training seeds
        done = [r["means"] for job, r in zip(work, results) if job["algorithm"] == name]
        for m in metrics:
            own = np.array([d[m].mean() for d in done])
            rows.append((name, m, *_interval(own), len(own), "training seeds", "", *[np.nan] * 4))
            for ref, table in per_seed.items():
                d = np.array([(x[m] - table[m]).mean() for x in done])
                rows.append((name, m, *_interval(own), len(own), "training seeds", ref,
                             *_interval(d)))
    for name, table in per_seed.items():  # intervals over the test seeds (IL-O, TL: each
        for m in metrics:                 # its own training seed too)
            own = table[m].to_numpy(float)
            rows.append((name, m, *_interval(own), len(own), "test seeds", "", *[np.nan] * 4))
            for ref, other in per_seed.items():
                if ref != name:
                    d = own - other[m].to_numpy(float)
                    rows.append((name, m, *_interval(own), len(own), "test seeds", ref,
                                 *_interval(d)))
    summary = pd.DataFrame(rows, columns=[
        "policy", "metric", "mean", "sem", "low", "high", "seeds", "over", "reference",
        "difference", "difference_sem", "difference_low", "difference_high"])
    return {"summary": summary, "runs": runs}


__all__ = ["ALGORITHMS", "ENV_ID", "FEATURES", "LEVEL", "LIBRARIES", "baseline", "env_source",
           "greedy", "rl_versions", "run_agent", "train_agent"]
