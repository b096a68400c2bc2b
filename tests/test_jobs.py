"""balking.studies.jobs: a study's jobs give the same tables here, through a 2-worker dask
cluster or a thread pool; a study stopped half-way resumes with the jobs not yet done."""

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import distributed
import numpy as np
import pandas as pd
import pytest

from balking import Scenario
from balking.store import cache
from balking.studies import jobs, learning
from balking.studies.experiments import long_training
from balking.studies.landscape import landscape

TINY = dict(seeds=2, test_episodes=3)
GRID = dict(names=["IL-U", "TL"], settings=["paper", "sarsa"], checkpoints=[20, 40])
LANDSCAPE = dict(readings=["literal"], event_processes=["autonomy"], repair_factors=[2.0],
                 nq_counts=["queue"], metrics=["idle_time"], episodes=30, seeds=2,
                 test_episodes=3, search_seeds=[1000, 1001], search_episodes=3)


@pytest.fixture(autouse=True)
def no_scheduler(monkeypatch):
    """Every test starts without a scheduler named in the environment."""
    monkeypatch.delenv(jobs.SCHEDULER, raising=False)


@pytest.fixture(scope="module")
def cluster():
    """A dask cluster of two worker processes on this machine (loopback only)."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as c:
        with distributed.Client(c) as client:
            yield client


def grid(executor=None):
    return learning.run_jobs(Scenario(), learning.grid_jobs(**GRID), learning.SETTINGS,
                             executor=executor, **TINY)


def without_wall_times(tables):
    """The tables without `seconds` (the wall time of training: the one column that is
    not a result)."""
    return {k: t.drop(columns=["seconds"], errors="ignore") for k, t in tables.items()}


def assert_identical(a: dict, b: dict):
    """Same tables, same columns and dtypes, every value equal to the last bit."""
    assert a.keys() == b.keys()
    for k in a:
        pd.testing.assert_frame_equal(a[k], b[k], check_exact=True)


@pytest.fixture(scope="module")
def local_grid():
    return without_wall_times(grid())


@pytest.mark.slow
def test_a_cluster_gives_the_local_tables(cluster, local_grid):
    far = without_wall_times(grid(cluster.get_executor()))
    assert_identical(far, local_grid)
    assert len(local_grid["tests"]) == 2 * 2 * 2 * 2 * 2  # problems x learners x settings x checkpoints x seeds
    prefixes = cluster.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.task_prefixes))
    assert "perform" in prefixes  # the jobs went through the scheduler (jobs._perform)


@pytest.mark.slow
def test_a_cluster_runs_nested_studies_the_same(cluster):
    """A landscape cell is a job that trains learners (jobs of `learner_runs`) where it runs."""
    assert_identical(landscape(**LANDSCAPE, executor=cluster.get_executor()),
                     landscape(**LANDSCAPE))


@pytest.mark.slow
def test_the_scheduler_variable_sends_studies_to_the_cluster(cluster, monkeypatch, local_grid):
    monkeypatch.setenv(jobs.SCHEDULER, cluster.scheduler.address)
    try:
        executor = jobs.executor_from_environment()
        assert type(executor).__module__.startswith("distributed")
        workers = set(cluster.run(os.getpid).values())
        assert set(jobs.run("pids", os.getpid, [{}, {}])) <= workers  # not this process
        assert_identical(without_wall_times(grid()), local_grid)
    finally:
        jobs._CLIENTS.pop(cluster.scheduler.address).close()


def test_a_jobs_key_names_the_operators():
    """A job is named by its Scenario's every field, the operators too."""
    keys = {jobs.job_key("study", long_training, {"scenario": Scenario(n_operators=c)})
            for c in (1, 2, 3)}
    assert len(keys) == 3


@pytest.mark.slow
def test_a_cluster_trains_several_operators_as_here(cluster, tmp_path, monkeypatch):
    """A Scenario with two operators pickled to the workers trains there as here."""
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    s = Scenario(n_operators=2)
    far = long_training(s, "IL-O", [20, 50], 3, 3, 10, executor=cluster.get_executor())
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "here"))
    for a, b in zip(far, long_training(s, "IL-O", [20, 50], 3, 3, 10)):
        pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_a_thread_pool_gives_the_local_tables(local_grid, tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    with ThreadPoolExecutor(max_workers=3) as pool:
        assert_identical(without_wall_times(grid(pool)), local_grid)
        curve, tests = long_training(Scenario(), "IL-O", [20, 50], 3, 3, 10, executor=pool)
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "again"))
    curve_here, tests_here = long_training(Scenario(), "IL-O", [20, 50], 3, 3, 10)
    pd.testing.assert_frame_equal(curve, curve_here, check_exact=True)
    pd.testing.assert_frame_equal(tests, tests_here, check_exact=True)


def test_no_executor_is_the_loop_over_the_jobs(local_grid):
    """Without an executor, run_jobs is train_to job after job, in order, as before."""
    by_problem, curves, tests = learning.problems(Scenario()), [], []
    for j in learning.grid_jobs(**GRID):
        curve, test = learning.train_to(by_problem[j.problem], j.learner,
                                        learning.SETTINGS[j.setting], j.checkpoints, **TINY)
        tags = {"problem": j.problem, "learner": j.learner, "setting": j.setting}
        curves.append(curve.assign(**tags))
        tests.append(test.assign(**tags))
    looped = {"curves": pd.concat(curves, ignore_index=True),
              "tests": pd.concat(tests, ignore_index=True)}
    assert_identical(without_wall_times(looped), local_grid)


def record(order, i):
    order.append((i, threading.get_ident()))
    return i * i


def test_no_executor_runs_here_in_order_and_keeps_nothing(tmp_path, monkeypatch):
    monkeypatch.delenv("BALKING_CACHE", raising=False)
    order = []
    assert jobs.run("squares", record, [{"order": order, "i": i} for i in range(5)]) \
        == [0, 1, 4, 9, 16]
    assert order == [(i, threading.get_ident()) for i in range(5)]
    assert jobs.jobs_folder() is None


def test_results_are_in_the_jobs_order_whatever_finishes_first():
    with ThreadPoolExecutor(max_workers=4) as pool:
        out = jobs.run("sleeps", slow_identity, [{"i": i} for i in range(8)], pool)
    assert out == list(range(8))


def slow_identity(i):
    time.sleep(0.02 * (8 - i))  # the last jobs finish first
    return i


class Stop(Exception):
    pass


def test_a_study_stopped_half_way_resumes_with_the_jobs_not_done(tmp_path, monkeypatch,
                                                                local_grid):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    real, calls = learning.train_to, []

    def stopping_after(k):
        def counted(*args, **kwargs):
            if len(calls) == k:
                raise Stop(f"stopped after {k} jobs")
            calls.append(args[1:3])
            return real(*args, **kwargs)
        return counted

    monkeypatch.setattr(learning, "train_to", stopping_after(3))
    with pytest.raises(Stop):
        grid()
    assert len(calls) == 3
    assert len(list(jobs.jobs_folder().glob("learning-study-*.pkl.z"))) == 3
    monkeypatch.setattr(learning, "train_to", stopping_after(100))
    calls.clear()
    resumed = grid()
    total = len(learning.grid_jobs(**GRID))
    assert len(calls) == total - 3  # only the jobs not yet done were computed
    assert_identical(without_wall_times(resumed), local_grid)
    calls.clear()
    grid()
    assert calls == []  # all kept now
    learning.run_jobs(Scenario(), learning.grid_jobs(**GRID), learning.SETTINGS, seeds=3,
                      test_episodes=3)
    assert len(calls) == total  # other seeds: other jobs


@pytest.mark.slow
def test_jobs_done_on_a_cluster_are_kept_here_and_read_back(cluster, tmp_path, monkeypatch,
                                                           local_grid):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    grid(cluster.get_executor())
    kept = sorted(jobs.jobs_folder().glob("learning-study-*.pkl.z"))
    assert len(kept) == len(learning.grid_jobs(**GRID))

    def refuse(*args, **kwargs):
        raise AssertionError("a kept job was computed again")

    monkeypatch.setattr(learning, "train_to", refuse)
    assert_identical(without_wall_times(grid()), local_grid)


def test_a_worker_of_another_source_refuses_the_job():
    with pytest.raises(RuntimeError, match="source"):
        jobs._perform(record, {"order": [], "i": 1}, "0" * 64, cache.versions(), False)


def test_a_worker_with_other_library_versions_refuses_the_job():
    other = {**cache.versions(), "numpy": "0.0"}
    with pytest.raises(RuntimeError, match="libraries"):
        jobs._perform(record, {"order": [], "i": 1}, cache.source_digest(), other, False)
    assert jobs._perform(record, {"order": [], "i": 3}, cache.source_digest(),
                         cache.versions(), False) == 9


def test_jobs_that_json_would_name_alike_are_refused():
    """{1: 2} and {"1": 2} have the same JSON: a job with a key that is not a text is
    refused rather than read back as the other's result."""
    with pytest.raises(TypeError, match="texts as keys"):
        jobs.run("keys", identity_of, [{"x": {1: 2}}])
    assert jobs.run("keys", identity_of, [{"x": {"1": 2}}]) == [{"1": 2}]


def identity_of(x):
    return x


def test_a_corrupt_kept_job_is_computed_again_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    assert jobs.run("kept", identity_of, [{"x": 4}, {"x": 5}]) == [4, 5]
    kept = sorted(jobs.jobs_folder().glob("kept-*.pkl.z"))
    assert len(kept) == 2
    kept[0].write_bytes(kept[0].read_bytes()[:7])  # truncated
    with pytest.warns(cache.CorruptRunWarning, match="removed"):
        assert jobs.run("kept", identity_of, [{"x": 4}, {"x": 5}]) == [4, 5]
    assert all(cache.recall(path)[0] for path in kept)  # kept anew


def test_progress_bar_counts_jobs(capfd, monkeypatch):
    monkeypatch.delenv("BALKING_PROGRESS", raising=False)
    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    jobs.run("quiet", slow_identity, [{"i": 7}])
    assert capfd.readouterr().err == ""
    with ThreadPoolExecutor(max_workers=1) as pool:  # a job every 0.12 s, a bar refresh
        jobs.run("counted", slow_identity, [{"i": 2}, {"i": 2}, {"i": 2}], pool)
    err = capfd.readouterr().err
    assert "counted" in err and "1/3" in err and "2/3" in err
    monkeypatch.setenv("TQDM_DISABLE", "1")
    with ThreadPoolExecutor(max_workers=1) as pool:
        jobs.run("hidden", slow_identity, [{"i": 2}, {"i": 2}], pool)
    assert capfd.readouterr().err == ""


@pytest.mark.parametrize("value", ["localhost:8786", "http://host:8786", "tcp://"])
def test_a_scheduler_that_is_no_address_is_refused(monkeypatch, value):
    monkeypatch.setenv(jobs.SCHEDULER, value)
    with pytest.raises(ValueError, match="BALKING_SCHEDULER must be a dask scheduler address"):
        jobs.executor_from_environment()


def test_unset_or_empty_scheduler_means_local(monkeypatch):
    assert jobs.executor_from_environment() is None
    monkeypatch.setenv(jobs.SCHEDULER, "")
    assert jobs.executor_from_environment() is None


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(function=lambda i: i), TypeError, "module-level function"),
    (dict(jobs={"i": 1}), TypeError, "sequence of dicts"),
    (dict(jobs=[1]), TypeError, r"jobs\[0\] must be a dict"),
    (dict(jobs=[{"i": object()}]), TypeError, r"jobs\[0\]\['i'\] must be numbers"),
    (dict(jobs=[{"i": np.arange(2000)}]), TypeError, r"jobs\[0\]\['i'\] must be numbers"),
    (dict(executor="pool"), TypeError, "executor must be None or a concurrent.futures"),
    (dict(study="no spaces"), ValueError, "name must be a non-empty string"),
    (dict(progress=1), TypeError, "progress must be None or a bool"),
])
def test_bad_input_is_refused(kwargs, error, match):
    arguments = dict(study="squares", function=slow_identity, jobs=[{"i": 7}]) | kwargs
    with pytest.raises(error, match=match):
        jobs.run(**arguments)
