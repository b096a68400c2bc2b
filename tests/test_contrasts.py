"""Tests of the test phase's comparisons on synthetic tables with known answers."""

import numpy as np
import pandas as pd
import pytest

from balking.studies.contrasts import (COMPARISONS, EXTRAS, PAPER_MODELS, STATISTICS_COLUMNS,
                                       comparisons, contrast, ranking, statistics, wide)
from balking.studies.experiments import per_seed

MODELS = PAPER_MODELS + EXTRAS


def episodes_frame(seeds=4, episodes=3):
    """Episodes whose metrics are 10 * (model's rank + 1) + seed + episode / 10."""
    rows = [(m, s, e, *(10.0 * (k + 1) + s + e / 10 + j for j in range(3)))
            for k, m in enumerate(MODELS) for s in range(seeds) for e in range(episodes)]
    return pd.DataFrame(rows, columns=["model", "seed", "episode", "team_reward", "idle_time",
                                       "wait_time"])


def test_statistics_gives_the_sem_over_seeds_and_over_episodes():
    frame = episodes_frame()
    stats = statistics(per_seed(frame), frame)
    assert list(stats.columns) == STATISTICS_COLUMNS
    row = stats.set_index(["model", "metric"]).loc[("FIFO", "idle_time")]
    seed_means = 10.0 + np.arange(4) + 0.1 + 1.0  # mean of episodes 0, 0.1, 0.2 is 0.1
    assert row["seeds"] == 4 and row["mean"] == pytest.approx(seed_means.mean())
    assert row["sem"] == pytest.approx(seed_means.std(ddof=1) / 2)
    episodes = frame[frame.model == "FIFO"].idle_time
    assert row["sem_episodes"] == pytest.approx(episodes.std(ddof=1) / np.sqrt(12))


def stats_of(means, sems=None):
    sems = sems or {}
    return pd.DataFrame([(m, metric, 30, v, sems.get((m, metric), 1.0), 5.0)
                         for (m, metric), v in means.items()], columns=STATISTICS_COLUMNS)


def test_contrast_is_the_difference_in_combined_sems():
    stats = stats_of({("A", "x"): 3.0, ("B", "x"): 1.0}, {("A", "x"): 0.3, ("B", "x"): 0.4})
    difference, z = contrast(stats, "A", "B", "x")
    assert difference == 2.0 and z == pytest.approx(4.0)
    with pytest.raises(ValueError, match="a row of stats"):
        contrast(stats, "A", "C", "x")


def test_comparisons_are_gains_and_decreases_positive_the_papers_way():
    means = {(m, metric): 100.0 for m in MODELS for metric in ("team_reward", "idle_time",
                                                                "wait_time")}
    means[("IL-O", "team_reward")] = 112.0  # a gain of 12 % over IL-U and TL
    means[("IL-O", "idle_time")] = 60.0  # a decrease of 40 % from every other model
    means[("IL-U", "team_reward")] = -100.0  # over |reference|: a gain of 212 % over IL-U
    ratios = comparisons(stats_of(means)).set_index("claim")
    assert list(ratios.index) == [c[0] for c in COMPARISONS]
    assert ratios.loc["C2 reward gain IL-O vs IL-U", "ours %"] == 212.0
    assert ratios.loc["C4 reward gain IL-O vs TL", "ours %"] == 12.0
    assert ratios.loc["C1 idle-time decrease IL-O vs FIFO", "ours %"] == 40.0
    assert ratios.loc["C3 waiting-time decrease IL-O vs IL-U", "ours %"] == 0.0
    assert ratios.loc["C1 idle-time decrease IL-O vs FIFO", "z"] == pytest.approx(
        round(40 / np.sqrt(2), 1))


def test_wide_and_ranking():
    frame = episodes_frame()
    stats = statistics(per_seed(frame), frame)
    table = wide(stats)
    assert list(table.index) == list(MODELS)
    assert list(table.columns[:3]) == ["team_reward_mean", "team_reward_sem",
                                       "team_reward_sem_episodes"]
    ranked, text = ranking(stats, "team_reward", ["TL", "IL-U", "IL-O"], highest_first=True)
    assert ranked == ["IL-O", "IL-U", "TL"] and text == "IL-O > IL-U > TL"
    assert ranking(stats, "idle_time", ["IL-O", "TL"], highest_first=False)[1] == "TL < IL-O"
    with pytest.raises(ValueError, match="stats"):
        wide(stats.drop(columns="sem_episodes"))
