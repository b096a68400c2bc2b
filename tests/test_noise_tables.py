"""Tests of the noise test's tables and commentary on synthetic noise tests with known
answers."""

import math

import numpy as np
import pandas as pd
import pytest

from balking.report.notebook import prose
from balking.report.noise_text import idle_text, levels_text, reward_text
from balking.studies.noise_tables import idle_against_fifo, noise_table, service_time_factor


def noise_frame(shift, seeds=4, episodes=2):
    """A noise test whose idle time is base[model] + shift[model][noise] + seed / 10 +
    episode / 100 and whose team reward is minus that."""
    base = {"IL-O": 40.0, "FIFO": 50.0}
    rows = []
    for model, by_level in shift.items():
        for a, d in by_level.items():
            for s in range(seeds):
                for e in range(episodes):
                    idle = base[model] + d + s / 10 + e / 100
                    rows.append((model, a, s, e, -idle, idle))
    return pd.DataFrame(rows, columns=["model", "noise", "seed", "episode", "team_reward",
                                       "idle_time"])


SHIFT = {"IL-O": {0.0: 0.0, 0.2: 0.0, 0.4: 4.0}, "FIFO": {0.0: 0.0, 0.2: 1.0, 0.4: 2.0}}


def jittered(shift):
    """`noise_frame` with a seed-dependent change at each noise level (so changes have an
    SEM > 0): seed s adds s / 20 at every level above 0."""
    frame = noise_frame(shift)
    frame.loc[frame.noise > 0, "idle_time"] += frame.seed / 20
    frame["team_reward"] = -frame["idle_time"]
    return frame


def test_noise_table_gives_levels_and_paired_changes():
    by_seed, table = noise_table(jittered(SHIFT))
    assert by_seed[["model", "noise", "seed"]].equals(
        by_seed[["model", "noise", "seed"]].sort_values(["model", "noise", "seed"]))
    row = table.set_index(["model", "noise", "metric"]).loc[("IL-O", 0.4, "idle_time")]
    assert row["seeds"] == 4
    assert row["change"] == pytest.approx(4.0 + np.mean(np.arange(4) / 20))
    assert row["change_sem"] == pytest.approx(np.std(np.arange(4) / 20, ddof=1) / 2)
    assert row["z"] == pytest.approx(row["change"] / row["change_sem"])
    main = 40.0 + np.mean(np.arange(4) / 10) + 0.005
    assert row["change %"] == pytest.approx(100 * row["change"] / main)
    assert table[table.noise == 0.0]["change"].isna().all()


def test_service_time_factor_is_the_mean_of_the_inverse_rate():
    assert service_time_factor(0.0) == 1.0
    a = 0.5
    n = 100000
    x = -a + (np.arange(n) + 0.5) * 2 * a / n  # midpoints of U(-a, a)
    assert service_time_factor(a) == pytest.approx(np.mean(1 / (1 + x)), rel=1e-8)
    with pytest.raises(ValueError, match="a must"):
        service_time_factor(1.0)


def test_idle_against_fifo_is_ilos_decrease_at_each_level():
    _, table = noise_table(jittered(SHIFT))
    against = idle_against_fifo(table)
    assert list(against.index) == [0.0, 0.2, 0.4]
    assert against.loc[0.0, "IL-O decrease vs FIFO %"] == pytest.approx(
        100 * (1 - against.loc[0.0, "IL-O"] / against.loc[0.0, "FIFO"]))
    assert against.loc[0.4, "service time factor"] == service_time_factor(0.4)


def test_the_texts_name_the_levels_where_the_change_is_significant():
    _, table = noise_table(jittered(SHIFT))
    words = prose(reward_text(table, run="r")).data
    # IL-O's reward changes by -0.075 ± 0.032 at 20 % (z = -2.3) and by -4.075 at 40 %.
    assert "reaches $|z| \\ge 2$ at 20, 40 %" in words
    assert "the largest change is at a = 40 %" in words
    words = prose(idle_text(table, idle_against_fifo(table), run="r")).data
    assert "IL-O's idle time is" in words and "below FIFO's across the levels" in words
    assert "keeps its advantage over not balking at every level" in words
    assert f"grows by {100 * (service_time_factor(0.4) - 1):.1f} % at a = 40 %" in words
    worse = noise_table(jittered({"IL-O": {0.0: 0.0, 0.4: 20.0}, "FIFO": {0.0: 0.0, 0.4: 0.0}}))[1]
    words = prose(idle_text(worse, idle_against_fifo(worse), run="r")).data
    assert "(negative: above FIFO's)" in words and "loses its advantage" in words
    assert "it leaves 2 SEMs of that at the lowest level" in words


def test_levels_text_and_a_run_without_noise():
    assert levels_text([0.1, 0.3]) == "10, 30 %" and levels_text([]) == "no level"
    _, table = noise_table(jittered({"IL-O": {0.0: 0.0}, "FIFO": {0.0: 0.0}}))
    assert "This run tests no noise level above 0." in prose(reward_text(table, run="r")).data
    words = prose(idle_text(table, idle_against_fifo(table), run="r")).data
    assert "This run tests no noise level above 0; IL-O's idle time is" in words
