"""Tests of Naor's analysis beside the model: the rules' table against the threshold
functions, M/M/1/K by capacity, the simulator against M/M/1/K on a short run, and the
summary of learned join tables on synthetic tables with known answers."""

import math

import numpy as np
import pandas as pd
import pytest

from balking import Scenario, naor_thresholds
from balking.exact.naor import mm1k, naor_threshold, social_threshold
from balking.studies.naor_checks import (MAP_COLUMNS, learned_policy_maps, mm1k_by_capacity,
                                         panel_summary, simulated_mm1k, threshold_rules)


def test_threshold_rules_tabulate_the_rules_over_r_over_c():
    table = threshold_rules([1.0, 10.0, 30.0], 0.25, 0.27)
    assert table["individual, Naor n_s"].tolist() == [naor_threshold(x, 1.0, 0.27)
                                                      for x in (1.0, 10.0, 30.0)]
    assert (table["individual, eq. (B-Thresh)"] == table["individual, Naor n_s"] + 1).all()
    assert table.loc[2, "social optimum n_o"] == social_threshold(30.0, 1.0, 0.25, 0.27)
    # Naor: the social optimum never admits more than the individual rule.
    assert (table["social optimum n_o"] <= table["individual, Naor n_s"]).all()


def test_mm1k_by_capacity_is_mm1k_at_each_capacity():
    table = mm1k_by_capacity(0.25, 0.27, 4)
    assert table.K.tolist() == [1, 2, 3, 4]
    assert table.loc[2, "W"] == mm1k(0.25, 0.27, 3).W
    assert table.loc[0, "balk_prob"] == mm1k(0.25, 0.27, 1).balk_prob
    with pytest.raises(ValueError, match="k_max"):
        mm1k_by_capacity(0.25, 0.27, 0)


def test_simulated_mm1k_compares_the_simulator_with_theory():
    scenarios = {K: Scenario(n_boats=K, n_locations=K, task_time=math.inf, episode_events=2000)
                 for K in (1, 2)}
    runs, sim = simulated_mm1k(scenarios, 4)
    assert len(runs) == 8 and set(sim.metric) == {"L", "W"}
    row = sim.set_index(["K", "metric"]).loc[(2, "L")]
    assert row.theory == mm1k(0.25, 0.27, 2).L
    assert row.z == pytest.approx((row["mean"] - row["theory"]) / row["sem"])
    assert sim.z.abs().max() < 5  # the birth-death chain, 4 long episodes per K
    with pytest.raises(ValueError, match="scenarios"):
        simulated_mm1k({}, 4)


def test_learned_policy_maps_hold_the_join_shares_and_naors_thresholds():
    scenario = Scenario()
    maps, ties = learned_policy_maps({"literal": scenario}, episodes=30, seeds=2)
    assert list(maps.columns) == MAP_COLUMNS
    assert maps["join"].between(0, 1).all() and (maps.tasks > 0).all()
    thresholds = naor_thresholds(scenario)
    assert (maps.naor_threshold == maps.event.map(dict(enumerate(thresholds)))).all()
    assert isinstance(ties["literal"], int) and ties["literal"] >= 0


def test_panel_summary_reads_the_majority_threshold_and_the_spreads():
    rows = [("literal", 0, t, q, share, 9) for t in (1, 2) for q, share in
            enumerate([1.0, 0.75 if t == 1 else 0.25, 0.0])]
    maps = pd.DataFrame(rows, columns=MAP_COLUMNS)
    panel = panel_summary(maps).iloc[0]
    assert panel.event == "E1" and panel.naor_n == 2  # capped at the largest N_q
    assert panel.majority_joins_to == 1  # mean share 0.5 at N_q = 1
    assert panel["agreement"] == pytest.approx(np.mean([1, 0.75, 1, 1, 0.75, 1]))
    assert panel.tasks_spread == pytest.approx(0.5)
    never = maps.assign(join=0.0)
    assert panel_summary(never).iloc[0].majority_joins_to == -1
