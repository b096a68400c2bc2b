"""balking.studies.landscape on small runs: its rows, its bounds and its refusals."""

import numpy as np
import pytest

from balking import Scenario
from balking.studies.claims import VERDICTS
from balking.studies.landscape import Grid, learner_choices, learner_runs, landscape

SMALL = dict(episodes=100, seeds=3, test_episodes=4, search_seeds=[50, 51], search_episodes=4)


@pytest.fixture(scope="module")
def small():
    return landscape(Grid(readings=["literal", "times"], event_processes=["autonomy", "any-boat"],
                          repair_factors=[1.0], nq_counts=["queue"]), **SMALL)


@pytest.mark.slow
def test_one_row_per_combination_and_claim(small):
    claims = small["claims"]
    assert len(claims) == 2 * 2 * 1 * 1 * 2 * 3
    keys = ["reading", "event_process", "repair_factor", "nq_counts", "metric", "claim"]
    assert not claims.duplicated(keys).any()
    assert set(claims.verdict) <= set(VERDICTS)
    assert (claims.measured <= claims.ceiling + 1e-9).all()
    assert (claims.ceiling_low <= claims.ceiling).all()


@pytest.mark.slow
def test_upper_bounds_and_reading_free_time_ceilings(small):
    """Every size claim has an upper bound, exact where the full model is solved and
    decision-wise under "any-boat", not below the best found's interval; C1's ceiling, a
    time against FIFO, is one number for both readings of each combination."""
    claims = small["claims"]
    assert claims.upper_bound.notna().all()
    assert (claims.upper_bound_low <= claims.upper_bound).all()
    assert (claims.upper_bound >= claims.ceiling_low).all()
    methods = claims.groupby("event_process").bound_method.unique()
    assert list(methods["autonomy"]) == ["exact optimum"]
    assert list(methods["any-boat"]) == ["decision-wise"]
    c1 = claims[claims.claim == "C1"].pivot_table(
        index=["event_process", "metric"], columns="reading", values="ceiling")
    np.testing.assert_array_equal(c1["literal"], c1["times"])
    out = claims.verdict == "out of reach"
    assert (claims[out].paper > claims[out].upper_bound_high).all()


@pytest.mark.slow
def test_c2_does_not_depend_on_the_time_metric(small):
    c2 = small["claims"][small["claims"].claim == "C2"]
    by_metric = c2.pivot_table(index=["reading", "event_process"], columns="metric",
                               values="measured")
    np.testing.assert_array_equal(by_metric.idle_time, by_metric.wait_time)


@pytest.mark.slow
def test_the_gap_to_the_optimum_is_known_where_the_problem_is_solved(small):
    """With repairs as long as a service never joining is optimal for idle time, and a
    threshold rule: no gap for C1 and C3; any-boat is not solved (NaN)."""
    claims = small["claims"].set_index(["event_process", "claim"]).sort_index()
    assert claims.loc[("any-boat", "C1"), "ceiling_gap"].isna().all()
    assert (claims.loc[("autonomy", "C1"), "ceiling_gap"] == 0).all()
    assert (claims.loc[("autonomy", "C2"), "ceiling_gap"] >= 0).all()
    exact = small["exact"]
    assert set(exact.event_process) == {"autonomy"} and set(exact.reading) == {"literal", "times"}


def test_learner_runs_pass_the_settings_on():
    runs = learner_runs(Scenario(), 50, 2, 3, ties="balk", successor="after-action")
    assert runs.learners["IL-O"].ties == "balk"
    assert runs.learners["IL-U"].successor == "after-action"
    assert sorted(runs.test.model.unique()) == ["FIFO", "IL-O", "IL-U"]


@pytest.mark.slow
def test_learner_choices_rows():
    table = learner_choices(readings=["rates"], **SMALL)
    assert len(table) == (3 + 2) * 3 + 2
    assert set(table[table.choice == "noise_scale"].claim) == {"C10"}
    default = table[(table.value == "random") | (table.value == "own")]
    np.testing.assert_array_equal(default[default.choice == "ties"].measured,
                                  default[default.choice == "successor"].measured)


@pytest.mark.parametrize("kwargs, match", [
    (dict(readings=["literally"]), r"readings\[0\] must be one of"),
    (dict(event_processes=[]), "event_processes must be a non-empty sequence"),
    (dict(repair_factors=[0.0]), r"repair_factors\[0\] must be a repair factor"),
    (dict(metrics=["team_reward"]), r"metrics\[0\] must be one of"),
    (dict(seeds=[0, 1050], search_seeds=range(1050, 1052)), "search_seeds must differ"),
    (dict(search_episodes=0), "search_episodes must be"),
])
def test_bad_input_is_named(kwargs, match):
    fields = {"readings", "event_processes", "repair_factors", "metrics"}
    grid = Grid(**{k: v for k, v in kwargs.items() if k in fields})
    with pytest.raises(ValueError, match=match):
        landscape(grid, **{k: v for k, v in kwargs.items() if k not in fields})
    if "readings" in kwargs:
        with pytest.raises(ValueError, match=match):
            learner_choices(**kwargs)


def test_learner_choices_noise_must_suit_both_scales():
    with pytest.raises(ValueError, match=r"noise must be a noise level in \(0, 0\.577"):
        learner_choices(noise=0.6)
