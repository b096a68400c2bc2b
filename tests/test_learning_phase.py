"""Tests of the learning phase's summaries on synthetic learning curves with known
answers."""

import numpy as np
import pandas as pd
import pytest

from balking.studies.learning_phase import around_change, convergence, final_levels, phases


def steps(levels, episodes=200, seeds=3, at=100):
    """Curves of each run in `levels` (run -> (before, after)) that step at episode `at`,
    with seed s adding s to every episode."""
    rows = [(run, s, e, (before if e < at else after) + s)
            for run, (before, after) in levels.items() for s in range(seeds)
            for e in range(episodes)]
    return pd.DataFrame(rows, columns=["run", "seed", "episode", "team_reward"])


def test_phases_are_the_windows_around_the_change_and_the_end():
    assert phases(100, 10, 200, 50) == {"before": (90, 100), "after": (100, 110),
                                        "final": (150, 200)}
    with pytest.raises(ValueError, match="change_at"):
        phases(200, 10, 200, 50)
    with pytest.raises(ValueError, match="last"):
        phases(100, 10, 200, 201)


def test_around_change_measures_the_jump_and_the_later_change():
    frame = steps({"up": (1.0, 5.0), "flat": (2.0, 2.0)})
    table = around_change(frame, "run", phases(100, 10, 200, 50))
    assert list(table.index) == ["up", "flat"]
    assert table.loc["up", ("mean", "jump")] == pytest.approx(4.0)
    assert table.loc["up", ("mean", "before")] == pytest.approx(2.0)  # 1 + mean seed 1
    assert table.loc["flat", ("mean", "jump")] == pytest.approx(0.0)
    assert table.loc["up", ("mean", "later")] == pytest.approx(0.0)
    assert table.loc["up", ("sem", "before")] == pytest.approx(1 / np.sqrt(3))
    with pytest.raises(ValueError, match="periods"):
        around_change(frame, "run", {"before": (0, 1)})


def test_convergence_is_the_episode_the_mean_curve_makes_its_rise():
    frame = steps({"A": (0.0, 10.0), "B": (0.0, 0.5)}, at=120).rename(columns={"run": "policy"})
    # A window of 1: the mean curve reaches any share of its rise at the step.
    assert convergence(frame, 1, 50, 0.5) == {"A": 120, "B": 120}
    # A centred window of 20 (episodes i - 10 .. i + 9) holds 19 of its 20 episodes after
    # the step from episode 129 on.
    assert convergence(frame, 20, 50, 0.95)["A"] == 129
    assert convergence(frame, 20, 50, 0.5)["A"] == 120


def test_final_levels_summarise_the_seeds():
    final = pd.DataFrame({"model": ["A"] * 3 + ["B"] * 3, "seed": [0, 1, 2] * 2,
                          "team_reward": [1.0, 2.0, 3.0, 5.0, 5.0, 5.0]})
    table = final_levels(final, "model")
    assert list(table.columns) == ["model", "n", "mean", "sem"]
    assert table["mean"].tolist() == [2.0, 5.0] and table["sem"].tolist() == [1 / np.sqrt(3), 0.0]
