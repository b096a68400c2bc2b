"""balking.store.cache.remembered: runs read back from $BALKING_CACHE are the runs computed."""

import copy
import dataclasses
import functools
import os
import pickle
import random
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from balking import (AlwaysJoin, IndependentLearners, NaorPolicy, Scenario, TeamLearner,
                     evaluate, train)
from balking.model import kernel as _kernel
from balking.store import cache
from balking.store.cache import read_kept
from balking.store.paths import ROOT
from balking.agents.learners import KeptArrays
from balking.studies import jobs
from balking.studies.search import coordinate_ascent, exhaustive

assert_same = functools.partial(pd.testing.assert_frame_equal, check_exact=True)


@pytest.fixture
def memo(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path))
    return tmp_path


def kept_runs(folder) -> list:
    """The runs kept in a cache folder (`cache.remembered`'s files), in order."""
    return sorted(folder.glob("*/*.pkl.z"))


def runs(learner_factory):
    s = Scenario()
    learner = learner_factory()
    trained = train(s, learner, 60, seeds=[0, 1])
    more = train(s, learner, 40, seeds=[0, 1])
    tested = evaluate(s, learner, 10)
    fixed = evaluate(s, NaorPolicy(), 10, seeds=[2], noise=0.2)
    return learner, [trained, more, tested, fixed]


@pytest.mark.parametrize("factory", [lambda: IndependentLearners(observe_queue=True),
                                     TeamLearner], ids=["IL-O", "TL"])
def test_a_remembered_run_is_the_run(memo, monkeypatch, factory):
    monkeypatch.delenv("BALKING_CACHE")
    plain_learner, plain = runs(factory)
    monkeypatch.setenv("BALKING_CACHE", str(memo))
    first_learner, first = runs(factory)
    kept = kept_runs(memo)
    assert len(kept) == 4 + 2 + 1  # per seed: two trainings, a test; Naor's test
    again_learner, again = runs(factory)
    assert kept_runs(memo) == kept
    for a, b, c in zip(plain, first, again):
        assert_same(a, b)
        assert_same(a, c)
    for seed in (0, 1):
        for learner in (first_learner, again_learner):
            for x, y in zip(plain_learner.tables[seed].arrays, learner.tables[seed].arrays):
                np.testing.assert_array_equal(x, y)
            assert learner.tables[seed].episodes == 100


SEARCH = dict(objective="idle_time", seeds=[3], episodes=4, levels=[-1, 4])
"""A small search: 4 rules on 4 episodes of one seed."""


def test_a_remembered_search_is_the_search(memo, monkeypatch):
    s = Scenario()
    monkeypatch.delenv("BALKING_CACHE")
    plain = exhaustive(s, **SEARCH)
    plain_ascent = coordinate_ascent(s, plain.policy, max_sweeps=1, **SEARCH)
    monkeypatch.setenv("BALKING_CACHE", str(memo))
    for _ in range(2):
        found = exhaustive(s, **SEARCH)
        ascent = coordinate_ascent(s, found.policy, max_sweeps=1, **SEARCH)
        for a, b in ((plain, found), (plain_ascent, ascent)):
            assert (a.policy, a.value) == (b.policy, b.value)
            assert_same(a.evaluated, b.evaluated)
        assert len(kept_runs(memo)) == 2
    exhaustive(s, **{**SEARCH, "levels": [-1, 3]})
    assert len(kept_runs(memo)) == 3


def test_a_team_table_is_kept_as_its_rows_in_use_and_read_back_the_same():
    """A sparse table is pickled without its free rows and hash slots and rebuilt with the
    same arrays (dtypes, capacity, slots), from which training goes on the same."""
    s, learner = Scenario(), TeamLearner()
    train(s, learner, 300, seeds=[0])
    table = learner.tables[0]
    data = pickle.dumps(KeptArrays(table.arrays))
    assert table.arrays.Q.shape[0] > 2 * _kernel.FIRST_ROWS, "the table never grew"
    assert len(data) < table.nbytes / 4
    again = learner.untrained()
    again.tables[0] = dataclasses.replace(table, arrays=pickle.loads(data).arrays,
                                          streams=copy.deepcopy(table.streams))
    for x, y in zip(table.arrays, again.tables[0].arrays):
        assert x.dtype == y.dtype and x.shape == y.shape
        np.testing.assert_array_equal(x, y)
    assert_same(train(s, learner, 200, seeds=[0]), train(s, again, 200, seeds=[0]))
    for x, y in zip(table.arrays, again.tables[0].arrays):
        np.testing.assert_array_equal(x, y)


def test_the_runs_of_a_study_computing_its_tables_are_not_kept(memo, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(memo / "out"))

    def compute():
        return {"fifo": evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])}

    cache.stored("memo-study", {}, compute)
    assert not kept_runs(memo)
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    assert len(kept_runs(memo)) == 1


def test_a_training_with_a_large_table_is_not_kept(memo, monkeypatch):
    monkeypatch.setattr("balking.simulation.runners.MEMO_TABLE_BYTES", 0)
    train(Scenario(), TeamLearner(), 20, seeds=[0])
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    assert len(kept_runs(memo)) == 1


def age(folder, days):
    """Date every file below `folder` `days` days back."""
    for path in folder.rglob("*"):
        then = time.time() - days * 86400
        os.utime(path, (then, then))


def test_runs_of_another_source_are_dropped_once_a_week_old(memo, monkeypatch):
    """Runs kept under another source go when the first run of a new source is kept, if
    none of them changed for `PRUNE_AGE_DAYS`; younger ones stay (another checkout on
    another commit may share the cache)."""
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    [old] = memo.iterdir()
    age(old, cache.PRUNE_AGE_DAYS - 1)
    monkeypatch.setattr("balking.store.cache.source_digest", lambda: "e" * 64)
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    assert sorted(p.name for p in memo.iterdir()) == sorted([old.name, "e" * 16])
    age(old, cache.PRUNE_AGE_DAYS + 1)
    monkeypatch.setattr("balking.store.cache.source_digest", lambda: "f" * 64)
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    assert sorted(p.name for p in memo.iterdir()) == ["e" * 16, "f" * 16]


CALLS = []
"""The arguments `killed_at_its_fourth_job` was called with; its first is its kill."""


def killed_at_its_fourth_job(i):
    """i * i, but the call with i = 3 while CALLS is [0, 1, 2] stops as a kill would."""
    if i == 3 and CALLS == [0, 1, 2]:
        CALLS.append(i)
        raise KeyboardInterrupt
    CALLS.append(i)
    return i * i


def test_the_jobs_of_an_unfinished_study_are_never_pruned(memo, monkeypatch):
    """A study killed half-way under one source (its mark left in jobs/), its files a
    year old: a run under another source keeps them, and the study, run again under its
    own source, resumes from them (only the jobs not done are computed) and removes its
    mark once done; then the folder may go."""
    calls, work = CALLS, [{"i": i} for i in range(6)]
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        jobs.run("killed-study", killed_at_its_fourth_job, work)
    [folder] = memo.iterdir()
    assert [p.name for p in (folder / "jobs").glob(f"*{cache.UNFINISHED}")] == [
        f"killed-study-{os.getpid()}{cache.UNFINISHED}"]
    age(folder, 365)
    real = cache.source_digest()
    monkeypatch.setattr("balking.store.cache.source_digest", lambda: "f" * 64)
    evaluate(Scenario(), AlwaysJoin(), 5, seeds=[0])
    assert folder.is_dir() and len(list((folder / "jobs").glob("*.pkl.z"))) == 3
    monkeypatch.setattr("balking.store.cache.source_digest", lambda: real)
    calls.clear()
    assert jobs.run("killed-study", killed_at_its_fourth_job, work) == [i * i for i in range(6)]
    assert calls == [3, 4, 5]
    assert not list((folder / "jobs").glob(f"*{cache.UNFINISHED}"))
    age(folder, cache.PRUNE_AGE_DAYS + 1)
    assert cache.prunable(folder, time.time())


def test_another_argument_is_another_run(memo):
    s = Scenario()
    evaluate(s, AlwaysJoin(), 10, seeds=[0])
    evaluate(s, AlwaysJoin(), 11, seeds=[0])
    evaluate(s, AlwaysJoin(), 10, seeds=[1])
    evaluate(Scenario(mu=0.3), AlwaysJoin(), 10, seeds=[0])
    train(s, IndependentLearners(alpha=0.2), 10, seeds=[0])
    train(s, IndependentLearners(alpha=0.3), 10, seeds=[0])
    assert len(kept_runs(memo)) == 6



def test_other_versions_of_the_computing_libraries_are_another_run(memo, monkeypatch):
    """A run kept under other versions of numpy, numba, scipy or pandas is not read back:
    another numpy may draw or round otherwise. The same run under the same versions is."""
    s = Scenario()
    evaluate(s, AlwaysJoin(), 5, seeds=[0])
    evaluate(s, AlwaysJoin(), 5, seeds=[0])
    assert len(kept_runs(memo)) == 1
    for library in cache.LIBRARIES:
        other = {**cache.versions(), library: "0.0"}
        monkeypatch.setattr(cache, "versions", lambda other=other: other)
        evaluate(s, AlwaysJoin(), 5, seeds=[0])
    assert len(kept_runs(memo)) == 1 + len(cache.LIBRARIES)

RECOMPUTE = """
import sys
import pandas as pd
from balking.store.cache import read_kept
from balking.studies.rerun import run_again
kept = read_kept(sys.argv[1])
fresh, kind = run_again(kept["spec"]), kept["spec"]["kind"]
value = kept["value"][0] if kind == "train" else kept["value"]
if kind == "search":
    assert (fresh.policy, fresh.value) == (value.policy, value.value)
    fresh, value = fresh.evaluated, value.evaluated
pd.testing.assert_frame_equal(fresh, value, check_exact=True)
print("same")
"""


SMALL_RUN = 2**17
"""Largest kept run (bytes of its compressed file) the sampling test recomputes: a few
seconds' run."""


def sampled(folder, k: int) -> list:
    """Up to `k` runs kept in `folder` with how to run them again (a spec) and no larger
    than `SMALL_RUN`, drawn at random (seeded)."""
    entries = [p for p in kept_runs(folder) if p.stat().st_size <= SMALL_RUN]
    out = []
    for path in random.Random(0).sample(entries, len(entries)):
        if len(out) == k:
            break
        if read_kept(path)["spec"] is not None:
            out.append(path)
    return out


@pytest.mark.slow
def test_a_sampled_kept_run_is_computed_again_the_same_in_a_fresh_process(memo):
    """Runs kept by this test's own calls (a training, a test phase and a search), and
    (when `make test` runs after `make figures`) two of the notebooks' runs in
    .cache/runs, sampled."""
    s = Scenario()
    train(s, IndependentLearners(observe_queue=True), 30, seeds=[4])
    evaluate(s, NaorPolicy(), 12, seeds=[5])
    exhaustive(s, **SEARCH)
    sample = sampled(memo, 3) + sampled(ROOT / ".cache" / "runs", 2)
    assert len(sample) >= 3
    for path in sample:
        out = subprocess.run([sys.executable, "-c", RECOMPUTE, str(path)], capture_output=True,
                             text=True, env={"PATH": "", "PYTHONHASHSEED": "0"}, cwd=ROOT)
        assert out.returncode == 0 and out.stdout.strip() == "same", out.stderr
