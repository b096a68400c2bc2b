"""Tests of the kept landscape study: every argument reaches the digest of its tables,
and the claims' panels are named from their claim and metric."""

import pandas as pd
import pytest

from balking.studies import landscape_tables
from balking.studies.landscape import Grid
from balking.studies.landscape_tables import landscape_study

ARGUMENTS = dict(readings=["literal"], event_processes=["autonomy"], repair_factors=[2.0],
                 nq_counts_values=["system"], metrics=["idle_time"], seeds=2, episodes=50,
                 test_episodes=2, search_seeds=1, search_episodes=2, choice_readings=["literal"],
                 noise=0.5)
CHANGED = dict(readings=["rates"], event_processes=["per-boat"], repair_factors=[4.0],
               nq_counts_values=["queue"], metrics=["wait_time"], seeds=3, episodes=60,
               test_episodes=3, search_seeds=2, search_episodes=3, choice_readings=["rates"],
               noise=0.4)


GRID_FIELDS = {"readings": "readings", "event_processes": "event_processes",
               "repair_factors": "repair_factors", "nq_counts_values": "nq_counts",
               "metrics": "metrics"}
"""The arguments of the kept tables' inputs that `landscape_study` takes in its Grid, and
the Grid's names of them."""


def study(arguments: dict):
    """`landscape_study` of `arguments` (the names of its kept inputs)."""
    grid = Grid(**{GRID_FIELDS[k]: v for k, v in arguments.items() if k in GRID_FIELDS})
    return landscape_study(grid, **{k: v for k, v in arguments.items() if k not in GRID_FIELDS})


@pytest.fixture
def kept(monkeypatch):
    """The inputs of every `cache.stored` call, which returns fixed tables."""
    calls = []

    def stored(name, inputs, compute):
        calls.append((name, inputs))
        claims = pd.DataFrame({"claim": ["C1", "C2", "C3"],
                               "metric": ["idle_time", "team_reward", "wait_time"]})
        return {"claims": claims, "exact": pd.DataFrame(), "choices": pd.DataFrame()}
    monkeypatch.setattr(landscape_tables.cache, "stored", stored)
    return calls


def test_every_argument_is_an_input_of_the_kept_tables(kept):
    assert set(CHANGED) == set(ARGUMENTS)
    study(ARGUMENTS)
    for name, value in CHANGED.items():
        study(ARGUMENTS | {name: value})
    names = {name for name, _ in kept}
    assert names == {"landscape"}
    inputs = [i for _, i in kept]
    assert all(inputs[0] != other for other in inputs[1:])
    assert inputs[0] == ARGUMENTS


def test_the_claims_panels_name_the_claim_and_its_time_metric(kept):
    claims = study(ARGUMENTS)["claims"]
    assert claims.panel.tolist() == ["C1 idle", "C2", "C3 wait"]


@pytest.mark.parametrize("search_seeds", [0, 1.5, "2"])
def test_a_bad_search_seeds_is_refused(kept, search_seeds):
    with pytest.raises(ValueError, match="search_seeds"):
        study(ARGUMENTS | {"search_seeds": search_seeds})
