"""Tests of the learning study run whole: every argument reaches the digest its tables are
kept under, and the derived tables agree with the functions they come from, on a study
small enough to run (`tiny_study`)."""

import numpy as np
import pandas as pd
import pytest
from tiny_study import ARGUMENTS, study_of, tiny_study

from balking import AlwaysBalk, Scenario
from balking.exact.optimal import queue_only, solve
from balking.studies import learning as study
from balking.studies import learning_tables
from balking.studies.learning_tables import references, stored_jobs


@pytest.fixture
def kept(monkeypatch):
    """The (name, inputs) of every `cache.stored` call, which computes nothing."""
    calls = []

    def stored(name, inputs, compute):
        calls.append((name, inputs))
        return {}
    monkeypatch.setattr(learning_tables.cache, "stored", stored)
    return calls


JOBS = study.grid_jobs(["IL-O"], ["paper"], [10, 20])
RUN = dict(scenario=Scenario(), jobs=JOBS, settings={"paper": {}}, seeds=2, test_episodes=3,
           per_decade=10)
CHANGED = dict(scenario=Scenario(reading="rates"), jobs=study.grid_jobs(["IL-O"], ["paper"], [10]),
               settings={"paper": {"alpha": 0.01}}, seeds=3, test_episodes=4, per_decade=5)


@pytest.mark.parametrize("argument", list(CHANGED))
def test_stored_jobs_keeps_its_tables_under_every_argument(kept, argument):
    stored_jobs("grid", **RUN)
    stored_jobs("grid", **(RUN | {argument: CHANGED[argument]}))
    (name, before), (_, after) = kept
    assert name == "grid" and before != after


REFERENCES = dict(scenario=Scenario(), search_seeds=2, search_episodes=3,
                  validation_seeds=[1000, 1001], validation_episodes=3, fixed=None)
OTHER_REFERENCES = dict(scenario=Scenario(repair_factor=4.0), search_seeds=3, search_episodes=4,
                        validation_seeds=[1000, 1002], validation_episodes=4,
                        fixed={"always-balk": AlwaysBalk()})


@pytest.mark.parametrize("argument", list(OTHER_REFERENCES))
def test_references_keeps_its_tables_under_every_argument(kept, argument):
    references(**REFERENCES)
    references(**(REFERENCES | {argument: OTHER_REFERENCES[argument]}))
    (name, before), (_, after) = kept
    assert name == "learning-study-references" and before != after


@pytest.mark.slow
def test_the_references_are_the_exact_optimum_and_the_best_known_policy():
    s = tiny_study()
    optimum = solve(queue_only(Scenario()))
    assert s.reference["queue-only"] == (optimum.value, optimum.idle_time)
    assert s.reference["full"] == (s.best_known["reward"], s.best_known["idle_time"])
    assert s.naor_value["queue-only"] == s.exact.set_index("policy").loc["Naor", "value"]
    assert s.naor_value["full"] == s.search.set_index("policy").loc["Naor", "reward"]


def test_the_table_summarises_the_grid_and_the_long_runs():
    s = tiny_study()
    tests = study.merge(s.grid["tests"], s.long["tests"])
    pd.testing.assert_frame_equal(s.tests, tests)
    grid_settings = {n: study.SETTINGS[n] for n in ARGUMENTS["settings"]}
    pd.testing.assert_frame_equal(s.table, study.summary(tests, s.reference, grid_settings))
    assert s.best == study.best_settings(study.summary(s.grid["tests"], s.reference))
    # TL on the full problem stops at tl_full_max, the others go on to 5000 episodes.
    longest = s.table.groupby(["problem", "learner"]).episodes.max()
    assert longest[("full", "TL")] == 4000 and longest[("queue-only", "TL")] == 5000
    assert set(map(tuple, s.long_table[["problem", "learner", "setting"]].to_numpy())) == {
        (j.problem, j.learner, j.setting) for j in s.long_jobs}


def test_the_gaps_split_the_chosen_rows():
    s = tiny_study()
    chosen = s.chosen("queue-only")
    assert chosen[:3] == [(n, "paper", study.PAPER_EPISODES) for n in ("TL", "IL-U", "IL-O")]
    assert [tuple(k) for k in s.split[["learner", "setting", "episodes"]].to_numpy()] == chosen
    split = s.split
    np.testing.assert_allclose(split.representation_gap + split.learning_gap,
                               split.optimum - split.reward, rtol=1e-12)
    full = s.full_split
    np.testing.assert_allclose(full.gap, s.reference["full"][0] - full.reward, rtol=1e-12)
    assert s.key("full", "IL-O") == ("full", "IL-O", *s.well.loc[("full", "IL-O"),
                                                                ["setting", "episodes"]])


@pytest.mark.parametrize("changes, match", [
    ({"settings": ["visits-0.8"]}, "settings"),
    ({"settings": ["paper", "no-such-setting"]}, r"settings\[1\]"),
    ({"checkpoints": [1000, 2000]}, "checkpoints"),
    ({"checkpoints": [4000, 1000]}, "checkpoints"),
    ({"long_checkpoints": [4000]}, "long_checkpoints"),
    ({"tl_full_max": 3999}, "tl_full_max"),
    ({"validation_seeds": 1}, "validation_seeds")])
def test_learning_study_refuses_bad_arguments_before_running(kept, changes, match):
    with pytest.raises(ValueError, match=match):
        study_of(Scenario(), ARGUMENTS | changes)
    assert kept == []


def test_learning_study_refuses_a_schedule():
    with pytest.raises(TypeError, match="scenario"):
        study_of(Scenario().changed(10, mu=0.2), ARGUMENTS)
