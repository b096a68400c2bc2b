"""Speed of a study through dask.distributed workers on this machine, against the local run.

Run with `.venv/bin/python benchmarks/cluster.py` (options: --workers 1 2, --episodes,
--seeds, --repeat). The study is the learning study's grid (`balking.studies.learning.
run_jobs`: every problem x learner x setting a job) at a reduced budget: the paper's
three learners under two settings on both problems, 12 jobs. It runs

- locally (no executor: the jobs one after another in this process, each spreading its
  seeds over the cores in threads, as the studies always have);
- through a `distributed.LocalCluster` of n worker processes of one thread each, for
  each n of --workers: the cluster is started and warmed up (each worker loads the
  compiled kernel) before the clock starts, and its start-up is reported apart.

Each configuration's best wall time over --repeat runs is kept; every run's tables are
checked equal to the local run's (but for `seconds`, the wall time of training). The
jobs' own times (the `seconds` of their largest checkpoint, from the local run) give the
bound of any number N of workers: no run is shorter than the longest job, nor than the
sum of the jobs over N; the script prints both, and, for scale, the speed-up this
machine gives a pure-Python loop from 1 to 2 processes without dask (on cores shared
with other work, far below 2).

`--job-times` times instead single jobs of the notebooks' other studies at their full
budget (the notebooks' defaults): the landscape's two rule searches and one cell, under
the event processes "autonomy" and "any-boat", and the sensitivity grid's longest
setting (16 000 training episodes).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor

import pandas as pd

os.environ.pop("BALKING_CACHE", None)  # every run computes its jobs
os.environ.pop("BALKING_SCHEDULER", None)
os.environ["TQDM_DISABLE"] = "1"  # no progress bar among the figures

from balking import Scenario  # noqa: E402
from balking.studies import ceilings, experiments, landscape, learning, sensitivity  # noqa: E402


def study(episodes: int, seeds: int, executor=None) -> dict[str, pd.DataFrame]:
    jobs = learning.grid_jobs(["TL", "IL-U", "IL-O"], ["paper", "sarsa"], [episodes])
    return learning.run_jobs(Scenario(), jobs, learning.SETTINGS, seeds, 30,
                             executor=executor)


def results(tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    return {k: t.drop(columns=["seconds"], errors="ignore") for k, t in tables.items()}


def timed(run, repeat: int) -> tuple[float, dict]:
    best, out = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        out = run()
        best = min(best, time.perf_counter() - start)
    return best, out


def spin(n: int) -> int:
    """A CPU-bound loop of `n` steps in pure Python (no library, no shared state)."""
    total = 0
    for i in range(n):
        total += i * i
    return total


def machine_speedup(steps: int = 10_000_000, tasks: int = 4) -> float:
    """This machine's own speed-up from 1 to 2 processes, without dask: `tasks` loops of
    `steps` steps on a `ProcessPoolExecutor` of 1, then 2 processes (what a second
    worker can gain at best while other work shares the cores)."""
    walls = []
    for n in (1, 2):
        with ProcessPoolExecutor(n) as pool:
            list(pool.map(spin, [1] * n))  # processes started
            start = time.perf_counter()
            list(pool.map(spin, [steps] * tasks))
            walls.append(time.perf_counter() - start)
    return walls[0] / walls[1]


def job_times() -> None:
    """Single full-budget jobs of the landscape and the sensitivity grid, timed."""
    seeds = list(range(30))
    search = dict(seeds=list(ceilings.SEARCH_SEEDS), episodes=ceilings.SEARCH_EPISODES)
    landscape.learner_runs(Scenario(), 20, 2, 2)  # warm-up
    for process in ("autonomy", "any-boat"):
        base = Scenario(event_process=process, repair_factor=4.0, nq_counts="system")
        start = time.perf_counter()
        for metric in ("idle_time", "wait_time"):
            ceilings.best_rules(base, metric, **search)
        searched = time.perf_counter() - start
        start = time.perf_counter()
        # the 3 jobs
        landscape.landscape(landscape.Grid(["literal"], [process], [4.0], ["system"]))
        cell = time.perf_counter() - start - searched
        print(f"landscape, {process}: two rule-search jobs {searched:.1f} s, one cell "
              f"{cell:.1f} s")
    start = time.perf_counter()
    sensitivity.headline(experiments.test_phase(Scenario(), 16000, seeds, 30))
    print(f"sensitivity, 16 000 episodes: {time.perf_counter() - start:.1f} s; load average "
          f"{os.getloadavg()[0]:.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--episodes", type=int, default=50000)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--job-times", action="store_true")
    args = parser.parse_args()
    if args.job_times:
        os.environ["BALKING_OUTPUT"] = tempfile.mkdtemp()  # the landscape's table goes there
        return job_times()
    from distributed import Client, LocalCluster

    study(20, 2)  # warm-up: compiles or loads the kernel here
    local_time, local = timed(lambda: study(args.episodes, args.seeds), args.repeat)
    reference = results(local)
    seconds = local["tests"].groupby(["problem", "learner", "setting"])["seconds"].max()
    print(f"study: learning-study grid, {len(seconds)} jobs, {args.episodes} episodes, "
          f"{args.seeds} seeds; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f} before the runs")
    print(f"local (no executor)   {local_time:7.1f} s")
    rows = []
    for n in args.workers:
        start = time.perf_counter()
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            study(20, 2, client.get_executor())  # warm-up: each worker loads the kernel
            started = time.perf_counter() - start
            wall, far = timed(lambda: study(args.episodes, args.seeds, client.get_executor()),
                              args.repeat)
        for k, table in results(far).items():
            pd.testing.assert_frame_equal(table, reference[k], check_exact=True)
        rows.append((n, wall))
        print(f"{n} worker(s)           {wall:7.1f} s   (cluster start and warm-up "
              f"{started:.1f} s; tables equal to the local run's)")
    one = dict(rows).get(1)
    if one is not None:
        for n, wall in rows:
            print(f"speed-up 1 -> {n} worker(s): {one / wall:.2f}")
    print(f"this machine's own speed-up 1 -> 2 processes (a pure-Python loop, no dask): "
          f"{machine_speedup():.2f}")
    print(f"load average {os.getloadavg()[0]:.1f} after the runs")
    print(f"jobs' own times: sum {seconds.sum():.1f} s, longest {seconds.max():.1f} s "
          f"({seconds.idxmax()}); on N workers no run is shorter than "
          f"max(longest, sum / N): N = 2: {max(seconds.max(), seconds.sum() / 2):.1f} s, "
          f"N = 12: {max(seconds.max(), seconds.sum() / 12):.1f} s")


if __name__ == "__main__":
    main()
