"""A study's sweep as a list of independent jobs, run here or through any executor.

A study (the learning study's grid, the landscape, the sensitivity grid, long training,
the searches' validations) is a list of jobs: calls `function(**job)` of one module-level
function, each job a dict of keyword arguments holding its own seeds, so that no job
depends on another's result or on where or in which order it runs. `run(study, function,
jobs, executor)` returns their results in the jobs' order:

- with no executor (and `BALKING_SCHEDULER` unset: `executor_from_environment`), the
  jobs run one after another in this process, exactly as a loop over them would;
- with an executor (any `concurrent.futures.Executor`: a process pool, or a
  dask.distributed `Client.get_executor()` spreading them over a cluster), every job is
  submitted at once and each result is put in its job's place as it comes back.

Every draw of a job comes from Generators seeded by the job's own seeds, so its result
is the same to the last bit whichever process or machine computes it; the executor is
never part of a study's inputs (`balking.store.cache.stored` keys tables by what they
hold, not by how they were computed). A worker refuses a job if its package's source
is not the caller's (`balking.store.cache.source_digest`): other code, other numbers.

Resuming: when `$BALKING_CACHE` is set (`make figures` sets it), each finished job's
result is kept in `jobs/` of the runs' folder of this source
(`balking.store.cache.memo_folder`), under the digest of the study's name, the function
and the job (`balking.store.cache.digest`: also the source and the libraries' versions).
A study killed half-way, run again, reads the jobs already done and computes only the
others; a job lost with a dask worker is run again by the scheduler. While it works, a
study leaves a mark in `jobs/` (`balking.store.cache.unfinished`), removed when all its
jobs are done, so that a run under another source sharing the cache never prunes the
jobs of a study that has not finished (`balking.store.cache.prunable`).

A job run by `run` that calls `run` itself (a landscape cell training its learners) runs
its own jobs in its process, one after another, neither kept nor counted: the job is
the unit of distribution and of resumption.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import json
import os
import threading
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ..store import cache

SCHEDULER = "BALKING_SCHEDULER"
"""The environment variable naming a dask scheduler (e.g. tcp://host:8786) to which the
studies send their jobs; unset or empty, they run in the calling process."""

PROTOCOLS = ("tcp://", "tls://", "inproc://", "ucx://", "ws://", "wss://")
"""The dask.distributed address schemes `executor_from_environment` accepts."""

CONNECT_SECONDS = 5
"""How long `executor_from_environment` waits for the scheduler to answer (distributed's
own default, 30 s with retries, left a typo in the address unnamed for a minute)."""


class SchedulerUnreachable(ConnectionError):
    """No dask scheduler answered at the address of `$BALKING_SCHEDULER`; the message
    names the variable and the address."""

_CLIENTS: dict = {}
"""One dask Client per scheduler address, made at the first study that uses it."""

_INSIDE = threading.local()
"""Set while this thread runs a job of `run` (its own `run` calls stay local)."""


def executor_from_environment() -> concurrent.futures.Executor | None:
    """The executor of the scheduler named by `$BALKING_SCHEDULER`, or None if unset.

    Returns
    -------
    concurrent.futures.Executor or None
        `distributed.Client(address).get_executor()` (one Client per address in this
        process), or None when the variable is unset or empty: the studies then run
        locally, as they do without dask.

    Raises
    ------
    ValueError
        If the variable is set but is not a dask address (tcp://host:port, ...).
    SchedulerUnreachable
        If no scheduler answers there within `CONNECT_SECONDS`.

    Examples
    --------
    In a shell: ``dask scheduler`` on one machine, ``dask worker tcp://host:8786`` from a
    checkout of the same commit on each, then
    ``BALKING_SCHEDULER=tcp://host:8786 make figures``.
    """
    address = os.environ.get(SCHEDULER, "").strip()
    if not address:
        return None
    if not address.startswith(PROTOCOLS) or len(address.split("://", 1)[1]) == 0:
        raise ValueError(f"{SCHEDULER} must be a dask scheduler address starting with one "
                         f"of {PROTOCOLS} (e.g. tcp://host:8786), got {address!r}")
    if address not in _CLIENTS:
        from distributed import Client
        try:
            _CLIENTS[address] = Client(address, timeout=CONNECT_SECONDS)
        except OSError as error:
            raise SchedulerUnreachable(
                f"{SCHEDULER}={address}: no dask scheduler answered there within "
                f"{CONNECT_SECONDS} s ({error}); start one (dask scheduler), correct the "
                f"address, or unset {SCHEDULER} to run the studies in this process") from None
    return _CLIENTS[address].get_executor()


def _plain(name: str, value) -> None:
    """Refuse a job argument that would not name the job wholly by its repr: only
    numbers, texts, None, numpy scalars, lists, tuples, dicts and dataclasses of them (a
    Scenario, a policy) may identify a job; never an object printed by its address, nor
    an array (numpy prints a large one in part)."""
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _plain(f"{name}[{i}]", v)
        return
    if isinstance(value, Mapping):
        for k, v in value.items():
            if not isinstance(k, str):  # JSON would name 1 and "1" alike
                raise TypeError(f"{name} must have texts as keys (a job is named by its "
                                f"JSON), got the key {k!r}")
            _plain(f"{name}[{k!r}]", v)
        return
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            _plain(f"{name}.{f.name}", getattr(value, f.name))
        return
    raise TypeError(f"{name} must be numbers, texts, lists, dicts or dataclasses of them (a "
                    f"job is named by their repr), got {type(value).__name__}")


def _name(function: Callable) -> str:
    module, qualified = getattr(function, "__module__", None), getattr(
        function, "__qualname__", "")
    if not callable(function) or not module or not qualified or "<" in qualified:
        raise TypeError(f"function must be a module-level function (a worker imports it by "
                        f"name), got {function!r}")
    return f"{module}.{qualified}"


def job_key(study: str, function: Callable, job: Mapping) -> str:
    """The digest under which a job's result is kept.

    Parameters
    ----------
    study : str
        The study's name.
    function : callable
        What the job calls, a module-level function of the package.
    job : mapping
        The job's keyword arguments.

    Returns
    -------
    str
        `balking.store.cache.digest` of the study's name and {function, job}, so also of
        the package's source and the libraries' versions.
    """
    return cache.digest(study, {"function": _name(function), "job": dict(job)})


def jobs_folder() -> Path | None:
    """Where finished jobs are kept.

    Returns
    -------
    pathlib.Path or None
        `jobs/` in the runs' folder of this source (`balking.store.cache.memo_folder`),
        or None when `$BALKING_CACHE` is unset.
    """
    folder = cache.memo_folder()
    return folder / "jobs" if folder is not None else None


def _what(study: str, name: str, job: Mapping) -> list:
    """What a kept job is (`balking.store.cache.keep_run`): the study, the function, the
    job, the source and the versions, as JSON reads them back."""
    return json.loads(json.dumps([study, name, dict(job), cache.source_digest(),
                                  cache.versions()], sort_keys=True, default=repr))


@contextlib.contextmanager
def _inside():
    """Within it this thread runs a job: its own `run` calls stay local."""
    _INSIDE.active = True
    try:
        yield
    finally:
        _INSIDE.active = False


def _perform(function: Callable, job: dict, source: str, versions: dict, studying: bool):
    """`function(**job)` where it runs: refused under another source or other versions of
    the computing libraries than the caller's (its results would be kept under the
    caller's key), inside a study (`cache.studying`) if the caller was in one."""
    here = cache.source_digest()
    if here != source:
        raise RuntimeError(f"this worker's balking source ({here[:16]}) is not the "
                           f"caller's ({source[:16]}): start the workers from a checkout "
                           f"of the same commit")
    if cache.versions() != versions:
        raise RuntimeError(f"this worker's libraries {cache.versions()} are not the "
                           f"caller's {versions}: build the workers' .venv from the same "
                           f"environment.txt")
    with _inside(), cache.studying() if studying else contextlib.nullcontext():
        return function(**job)


def executor_for(executor: concurrent.futures.Executor | None
                 ) -> concurrent.futures.Executor | None:
    """The executor `run` sends jobs to when given `executor`.

    Parameters
    ----------
    executor : concurrent.futures.Executor or None
        The executor asked for.

    Returns
    -------
    concurrent.futures.Executor or None
        `executor` itself, or if None that of `$BALKING_SCHEDULER`
        (`executor_from_environment`); None (this process) within a job.

    Raises
    ------
    TypeError
        If `executor` is neither None nor a `concurrent.futures.Executor`.
    """
    if executor is not None and not isinstance(executor, concurrent.futures.Executor):
        raise TypeError(f"executor must be None or a concurrent.futures.Executor (e.g. a "
                        f"dask Client's get_executor()), got {type(executor).__name__}")
    if getattr(_INSIDE, "active", False):
        return None
    return executor if executor is not None else executor_from_environment()


def _show(progress: bool | None, executor) -> bool:
    """The bar: `progress` when given; else with an executor, or with BALKING_PROGRESS=1
    (the runners' switch); never when tqdm's own TQDM_DISABLE is set."""
    if progress is not None and not isinstance(progress, bool):
        raise TypeError(f"progress must be None or a bool, got {progress!r}")
    if os.environ.get("TQDM_DISABLE"):
        return False
    if progress is None:
        return executor is not None or os.environ.get("BALKING_PROGRESS") == "1"
    return progress


def run(study: str, function: Callable, jobs: Sequence[Mapping],
        executor: concurrent.futures.Executor | None = None,
        progress: bool | None = None) -> list:
    """`function(**job)` for every job, in the jobs' order, here or through `executor`.

    Parameters
    ----------
    study : str
        The study's name (letters, digits and '-'), as `balking.store.cache.stored` names
        its tables; it names the kept jobs and the progress bar.
    function : callable
        A module-level function (workers import it by name).
    jobs : sequence of dict
        Each job's keyword arguments: numbers, texts, lists, dicts and dataclasses
        (Scenario, policies) of them, its seeds among them.
    executor : concurrent.futures.Executor, optional
        Where the jobs run: e.g. a dask `Client.get_executor()`. None: the executor of
        `$BALKING_SCHEDULER` (`executor_from_environment`), and if unset, this process,
        one job after another. Within a job, always this process.
    progress : bool, optional
        A tqdm bar counting finished jobs; by default shown with an executor (or with
        BALKING_PROGRESS=1).

    Returns
    -------
    list
        The jobs' results, `results[i]` that of `jobs[i]`, whatever ran them.

    Raises
    ------
    TypeError
        If `function` is not a module-level function, `jobs` not a sequence of dicts of
        plain values, or `executor` not an Executor.
    ValueError
        If `study` is not a name of letters, digits and '-'.

    Examples
    --------
    >>> from balking.studies.jobs import run
    >>> run("squares", pow, [{"base": 2, "exp": 3}, {"base": 3, "exp": 2}])
    [8, 9]
    """
    name = _name(function)
    if isinstance(jobs, (str, bytes, Mapping)) or not isinstance(jobs, Sequence):
        raise TypeError(f"jobs must be a sequence of dicts of keyword arguments, got "
                        f"{type(jobs).__name__}")
    jobs = list(jobs)
    for i, job in enumerate(jobs):
        if not isinstance(job, Mapping) or not all(isinstance(k, str) for k in job):
            raise TypeError(f"jobs[{i}] must be a dict of keyword arguments, got {job!r}")
        _plain(f"jobs[{i}]", dict(job))
    if getattr(_INSIDE, "active", False):
        return [function(**job) for job in jobs]
    executor = executor_for(executor)
    folder = jobs_folder()
    paths = ([folder / f"{study}-{job_key(study, function, job)}.pkl.z" for job in jobs]
             if folder is not None else [None] * len(jobs))
    if folder is None:
        cache.digest(study, {"function": name})  # checks the study's name
    results, todo = [None] * len(jobs), []
    whats = [_what(study, name, job) if folder is not None else None for job in jobs]
    for i, path in enumerate(paths):
        found, value = cache.recall(path, whats[i]) if path is not None else (False, None)
        if found:
            results[i] = value
        else:
            todo.append(i)

    def done(i, value):
        if paths[i] is not None:
            cache.keep_run(paths[i], value, what=whats[i])
        results[i] = value
        bar.update(1)

    from tqdm.auto import tqdm
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc=study, unit="job",
               disable=not _show(progress, executor), leave=False)
    working = (cache.unfinished(folder, study) if folder is not None and todo
               else contextlib.nullcontext())
    try:
        with working:
            _compute(function, jobs, todo, executor, done)
    finally:
        bar.close()
    return results


def _compute(function: Callable, jobs: list, todo: list[int], executor, done) -> None:
    """`done(i, function(**jobs[i]))` for each i of `todo`, here or through `executor`."""
    if executor is None:
        for i in todo:
            with _inside():
                value = function(**jobs[i])
            done(i, value)
        return
    source, studying = cache.source_digest(), cache.in_study()
    futures = {executor.submit(_perform, function, dict(jobs[i]), source,
                               cache.versions(), studying): i for i in todo}
    try:
        for future in concurrent.futures.as_completed(futures):
            done(futures[future], future.result())
    finally:
        for future in futures:
            future.cancel()


__all__ = ["SCHEDULER", "PROTOCOLS", "CONNECT_SECONDS", "SchedulerUnreachable",
           "executor_from_environment", "executor_for", "job_key",
           "jobs_folder", "run"]
