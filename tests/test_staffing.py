"""The staffing study: fleets scaled boat for boat, and the readings of the staffing curve
and of a balking policy's worth in operators, on tables with known answers; then the
study itself on a tiny budget."""

import math

import numpy as np
import pandas as pd
import pytest

from balking import AlwaysJoin, NaorPolicy, Scenario
from balking.exact.bounds import full_policy_value
from balking.report.staffing_text import curve_text, idle_text, worth_text
from balking.studies import staffing
from balking.studies.experiments import Budget
from balking.studies.staffing import (BASE, fifo_equivalent, fixed_operators, fleet,
                                      operators_worth, own_service, staffing_curve,
                                      staffing_jobs, summary)

SEEDS = 10
NOISE = np.linspace(-1.0, 1.0, SEEDS)
"""A seed's deviation, shared by every model and staffing of the seed (as common random
numbers make it), of mean 0."""


def runs_of(curves: dict, n_boats: int = 5) -> pd.DataFrame:
    """Per-seed runs whose idle time per boat is `curves[model][c - 1]` plus the seed's
    deviation."""
    rows = [{"n_boats": n_boats, "n_operators": c, "model": model, "seed": s,
             "idle_time": n_boats * (idle + NOISE[s]), "team_reward": -float(c)}
            for model, curve in curves.items() for c, idle in enumerate(curve, start=1)
            for s in range(SEEDS)]
    return pd.DataFrame(rows)


# --- the fleets ---

@pytest.mark.parametrize("n", [1, 5, 10, 20, 50])
def test_a_fleet_keeps_each_boat_s_share(n):
    s = fleet(n, 2)
    assert (s.n_boats, s.n_operators) == (n, 2)
    assert s.lam / s.n_boats == pytest.approx(Scenario().lam / 5, rel=1e-15)
    assert s.n_locations / s.n_boats == 6 and s.episode_events / s.n_boats == 4
    assert s.tasks == (6,) * n


def test_the_paper_s_fleet_is_the_paper_s_scenario():
    assert fleet(5, base=Scenario()) == Scenario()
    assert fleet(5) == BASE and BASE.event_process == "per-boat"


def test_a_fleet_refuses_a_team_that_does_not_split_evenly():
    with pytest.raises(ValueError, match="base must be a scenario whose n_locations"):
        fleet(10, base=Scenario(n_locations=31))
    with pytest.raises(ValueError, match="base must be a scenario whose episode_events"):
        fleet(10, base=Scenario(episode_events=21))
    with pytest.raises(ValueError, match="n_boats must be an integer"):
        fleet(0)


def test_own_service_is_the_decisions_per_boat_times_the_mean_service():
    assert own_service(fleet(50)) == pytest.approx(4 / 0.27, rel=1e-15)


def test_fixed_policies_never_get_more_operators_than_boats():
    assert fixed_operators(5, 16) == [1, 2, 3, 4, 5]
    assert fixed_operators(50, 16) == list(range(1, 17))


def test_the_jobs_follow_the_fleets_and_staffings():
    cells, bounds = staffing_jobs(fleets=[2, 5], operators=[1, 2, 3], most_fixed=4,
                                  tl_fleets=[2], budget=Budget(seeds=2))
    got = [(j["scenario"].n_boats, j["model"], j["scenario"].n_operators) for j in cells]
    assert got == [(2, "FIFO", 1), (2, "FIFO", 2), (2, "Naor", 1), (2, "Naor", 2),
                   (2, "IL-O", 1), (2, "IL-O", 2), (2, "TL", 1), (2, "TL", 2),
                   *[(5, "FIFO", c) for c in range(1, 5)], *[(5, "Naor", c) for c in range(1, 5)],
                   (5, "IL-O", 1), (5, "IL-O", 2), (5, "IL-O", 3)]
    assert [(j["scenario"].n_boats, j["scenario"].n_operators) for j in bounds] == [
        (2, 1), (2, 2), (5, 1), (5, 2), (5, 3)]


@pytest.mark.parametrize("changes, match", [
    ({"fleets": [10, 5]}, "fleets must be distinct values in increasing order"),
    ({"operators": [2, 3]}, "operators must be staffings starting at 1"),
    ({"tl_fleets": [7]}, r"tl_fleets\[0\] must be one of the fleets"),
    ({"most_fixed": 2}, "most_fixed must be an integer"),
    ({"seeds": 1}, "seeds must be at least 2 seeds"),
    ({"episodes": 0}, "episodes must be an integer"),
])
def test_bad_arguments_are_named(changes, match):
    changes = dict(changes)
    with pytest.raises(ValueError, match=match):
        budget = Budget(**{k: changes.pop(k) for k in ("seeds", "episodes") if k in changes})
        staffing_jobs(**{"fleets": [5, 10], "operators": [1, 2, 3], "tl_fleets": [5],
                         **changes}, budget=budget)


# --- reading the curves ---

def test_fifo_s_equivalent_is_read_linearly_between_whole_operators():
    curve = [40.0, 20.0, 16.0, 15.0]
    assert fifo_equivalent(curve, 20.0) == 2.0
    assert fifo_equivalent(curve, 17.0) == pytest.approx(2.75, rel=1e-15)
    assert fifo_equivalent(curve, 40.0) == 1.0
    assert fifo_equivalent(curve, 50.0) == -math.inf
    assert fifo_equivalent(curve, 14.0) == math.inf
    assert fifo_equivalent([40.0, 41.0, 30.0], 35.0) == pytest.approx(2.5454545, rel=1e-6)


def test_the_staffing_curve_takes_the_least_staffing_under_the_target():
    table = summary(runs_of({"FIFO": [40.0, 20.0, 16.0, 15.0], "IL-O": [22.0, 17.5]}))
    curve = staffing_curve(table, {"1.25": 18.0, "tight": 15.8}).set_index(["factor", "model"])
    assert curve.loc[("1.25", "FIFO"), ["operators", "most"]].tolist() == [3, 4]
    assert curve.loc[("1.25", "IL-O"), "operators"] == 2
    assert math.isnan(curve.loc[("tight", "IL-O"), "operators"])
    # the seed's deviations span +-1, so the interval's ends are about +-0.44 away
    assert curve.loc[("tight", "FIFO"), ["operators_low", "operators", "operators_high"]
                     ].tolist() == [3, 4, 4]
    assert list(curve.index.get_level_values("model")[:2]) == ["FIFO", "IL-O"]


def test_a_policy_s_worth_is_the_operators_fifo_needs_beyond_its_own():
    runs = runs_of({"FIFO": [40.0, 20.0, 16.0, 15.0], "Naor": [28.0, 19.0],
                    "IL-O": [20.0, 17.0]})
    bounds = pd.DataFrame([{"n_boats": 5, "n_operators": 1, "objective": "idle_time",
                            "method": "exact optimum", "value": 5 * 16.0}])
    worth = operators_worth(runs, bounds).set_index(["n_operators", "policy"])
    assert worth.index.tolist() == [(1, "IL-O"), (1, "exact optimum"), (2, "IL-O")]
    one = worth.loc[(1, "IL-O")]
    assert (one.fifo_operators, one.fifo_needs, one.worth) == (2.0, 2, 1.0)
    # every model of a seed shares its deviation: each resample gives c* = 2 exactly
    assert (one.ci_low, one.ci_high) == (1.0, 1.0)
    assert worth.loc[(2, "IL-O"), "worth"] == pytest.approx(0.75, rel=1e-12)
    exact = worth.loc[(1, "exact optimum")]
    assert exact.worth == pytest.approx(2.0, rel=1e-12)
    assert exact.ci_low < 2.0 < exact.ci_high  # FIFO's deviations alone


def test_a_policy_that_idles_less_than_any_staffing_of_fifo_is_worth_more_than_all():
    worth = operators_worth(runs_of({"FIFO": [40.0, 20.0], "IL-O": [10.0, 9.0]}))
    assert worth.worth.tolist() == [math.inf, math.inf]
    assert worth.ci_high.tolist() == [2.0, 1.0]  # c* clipped to most + 1 = 3


# --- the study on a tiny budget ---

TINY = dict(fleets=[2, 3], operators=[1, 2], most_fixed=3, tl_fleets=[2],
            budget=Budget(50, 10, 40))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The study on two small fleets, its tables kept in a temporary output folder."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("BALKING_OUTPUT", str(tmp_path_factory.mktemp("out")))
        first = staffing.staffing_study(**TINY)
        again = staffing.staffing_study(**TINY)
    return first, again


def test_the_study_runs_every_model_on_every_fleet_and_staffing(tiny):
    (first, again), cells = tiny, staffing_jobs(**TINY)[0]
    runs = first["runs"]
    assert len(runs) == len(cells) * len(TINY["budget"].seeds)
    got = runs[["n_boats", "model", "n_operators"]].drop_duplicates()
    assert list(got.itertuples(index=False, name=None)) == [
        (j["scenario"].n_boats, j["model"], j["scenario"].n_operators) for j in cells]
    learners = runs.model.isin(["IL-O", "TL"])
    assert runs.loc[~learners, ["states", "training_decisions"]].isna().all().all()
    assert (runs.loc[learners, "states"] > 0).all()
    assert (runs.loc[learners, "states"] <= runs.loc[learners, "training_decisions"]).all()
    assert (runs.decisions <= 4 * runs.n_boats).all() and (runs.decisions > 0).all()
    for name in ("runs", "bounds"):
        pd.testing.assert_frame_equal(first[name], again[name])  # read back, the same


def test_the_bounds_are_exact_where_the_full_model_is_solved(tiny):
    bounds = tiny[0]["bounds"]
    assert set(bounds.method) == {"exact optimum"}  # 2 and 3 boats of 6 tasks
    table = summary(tiny[0]["runs"]).set_index(["n_boats", "n_operators", "model", "metric"])
    for row in bounds.itertuples():
        metric = staffing.OBJECTIVES[row.objective]
        sims = table.xs((row.n_boats, row.n_operators, metric), level=[0, 1, 3])
        optimum = row.value / row.n_boats
        slack = 3 * sims["sem"]  # no policy beats the optimum in expectation
        assert ((sims["mean"] + slack >= optimum) if row.objective == "idle_time"
                else (sims["mean"] - slack <= optimum)).all(), row


@pytest.mark.parametrize("model, policy", [("FIFO", AlwaysJoin()), ("Naor", NaorPolicy())])
def test_the_study_s_fixed_policies_agree_with_their_exact_values(tiny, model, policy):
    runs = tiny[0]["runs"]
    for (n, c), group in runs[runs.model == model].groupby(["n_boats", "n_operators"]):
        s = fleet(n, c)
        exact = full_policy_value(s, policy.join_table(s))
        for metric in ("idle_time", "team_reward"):
            x = group[metric].to_numpy()
            sem = x.std(ddof=1) / np.sqrt(len(x))
            assert sem < 0.05 * abs(exact[metric])  # the test has the power to fail
            assert abs(x.mean() - exact[metric]) < 3 * sem, (n, c, metric, x.mean(), exact)


# --- the commentary ---

def test_the_commentary_quotes_the_tables():
    runs = runs_of({"FIFO": [40.0, 20.0, 16.0], "Naor": [30.0, 19.0], "IL-O": [20.0, 17.0]})
    table = summary(runs)
    text = idle_text(table, "the default parameters")
    assert "5 boats: FIFO 40.0 with one operator, 16.0 with 3, IL-O 20.0 with one" in text
    curve = staffing_curve(table, {1.25: 18.0, 1.0: 15.0})
    text = curve_text(curve, "the default parameters")
    assert "- under 18.0 time units per boat (1.25 times a boat's own service): 5 boats: " \
           "FIFO 3, IL-O 2" in text
    assert "(1 times a boat's own service): 5 boats: FIFO more than 3, no balking policy " \
           "with up to 2" in text
    text = worth_text(operators_worth(runs), "the default parameters")
    assert "- 5 boats: with 1, IL-O is worth 1.00 [1.00, 1.00] operators; with 2, IL-O is " \
           "worth 0.75" in text
    infinite = operators_worth(runs_of({"FIFO": [40.0, 20.0], "IL-O": [10.0, 9.0]}))
    assert ("with 1, IL-O is worth more than FIFO reaches with 2 operators (in every "
            "resample)") in worth_text(infinite, "x")
