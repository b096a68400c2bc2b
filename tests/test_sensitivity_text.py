"""Tests of the sensitivity study's commentary on synthetic tables whose verdicts are known:
each wording follows the numbers it quotes."""

import numpy as np
import pandas as pd
import pytest

from balking.report.notebook import readings_text
from balking.report.sensitivity_text import fixed_text, headlines_text, long_text, optimal_text
from balking.studies.sensitivity import HEADLINES
from balking.studies.sensitivity import LongRuns

SETTINGS = [("reading", "literal"), ("repair_factor", "1"), ("repair_factor", "4"),
            ("task_time", "inf"), ("episodes", "1000"), ("episodes", "4000")]


def sensitivity(idle_fifo=10.0, repair_4=5.0, gain_ilu=20.0, gain_tl_low=1.0):
    """A one-reading table with every ratio at `mean` +- 2, but those set by the args."""
    rows = []
    for factor, value in SETTINGS:
        for ratio in HEADLINES:
            mean = {"idle IL-O vs FIFO": idle_fifo, "reward IL-O vs IL-U": gain_ilu}.get(ratio, 7.0)
            if ratio == "idle IL-O vs FIFO" and factor == "repair_factor" and value == "4":
                mean = repair_4
            if ratio == "reward IL-O vs TL":
                mean = 30.0 if factor != "task_time" else 0.5
            rows.append((factor, value, "literal", ratio, mean, mean - 2, mean + 2))
    table = pd.DataFrame(rows, columns=["factor", "value", "reading", "ratio", "mean", "ci_low",
                                        "ci_high"])
    table.loc[(table.ratio == "reward IL-O vs TL") & (table.factor == "episodes"),
              "ci_low"] = gain_tl_low
    return table


def headlines(**kwargs):
    return headlines_text(sensitivity(**kwargs), ["literal"], [1.0, 4.0], [1000, 4000],
                          run="the default parameters")


def test_headlines_text_says_whether_a_setting_reaches_the_papers_figures():
    assert "**No setting reaches the paper's 68 % or 40 %.**" in headlines()
    assert "**Some settings reach" in headlines(idle_fifo=67.0)  # interval up to 69
    assert "at most 10.0 % [8.0, 12.0] (the default, literal reading)" in headlines()


def test_headlines_text_explains_a_negative_decrease_under_long_repairs():
    assert "IL-O idles more than FIFO" not in headlines()
    text = headlines(repair_4=-3.0)
    assert "is -3.0 % [-5.0, -1.0] (literal); where it is negative IL-O idles more" in text


def test_headlines_text_words_the_gain_over_ilu_and_tl():
    assert "lying above, under neither reading.**" in headlines()
    assert "under the literal reading.**" in headlines(gain_ilu=55.0)
    assert "interval above 0 in every setting with tasks**: 30.0 % to 30.0 % (literal); " \
           "with tasks that never end it is 0.5 %" in headlines()
    assert "not every setting" in headlines(gain_tl_low=-1.0)
    assert "30.0 %, 30.0 % in the literal reading after 1000, 4000 episodes." in headlines()


def models(balk_idle=5.0):
    means = {"IL-O": (-10.0, 8.0), "Naor": (-9.0, 7.0), "FIFO": (-12.0, 9.0),
             "always-balk": (-20.0, balk_idle)}
    rows = [("literal", m, metric, v, 0.1)
            for m, pair in means.items() for metric, v in zip(("team_reward", "idle_time"), pair)]
    return pd.DataFrame(rows, columns=["reading", "model", "metric", "mean", "sem"])


def test_fixed_text_names_the_best_models_and_always_balk_against_fifo():
    text = fixed_text(models(), ["literal"], run="the default parameters")
    assert "the highest test reward is Naor's (-9.00 ± 0.10; IL-O -10.00 ± 0.10)" in text
    assert "the lowest idle time is always-balk's (5.00 ± 0.10; Naor 7.00 ± 0.10, IL-O" in text
    assert "is the lowest, and its idle time, 5.00 ± 0.10, is 4.0 time units below FIFO's" in text
    assert text.endswith("than every boat queueing.")
    text = fixed_text(models(balk_idle=10.0), ["literal"], run="the default parameters")
    assert "1.0 time units above FIFO's" in text and "every boat queueing" not in text


def optimal(fifo_reward=-10.0, optimum_idle=6.0):
    rows = [("literal", "FIFO", fifo_reward, 0.5, -10.0, 8.0, 0.5, 8.0),
            ("literal", "Naor", -9.0, 0.5, -9.0, 7.0, 0.5, 7.0),
            ("literal", "always-balk", -20.0, 0.5, -20.0, 5.0, 0.5, 5.0)]
    rows += [("literal", m, r, 0.3, np.nan, 7.5, 0.2, np.nan)
             for m, r in (("TL", -11.0), ("IL-U", -10.5), ("IL-O", -10.0), ("SJF", -10.0))]
    rows.append(("literal", "optimal", np.nan, np.nan, -8.0, np.nan, np.nan, optimum_idle))
    table = pd.DataFrame(rows, columns=["reading", "model", "reward", "reward_sem",
                                        "reward_exact", "idle", "idle_sem", "idle_exact"])
    table["gap"] = -8.0 - table.reward.fillna(table.reward_exact)
    return table


def test_optimal_text_checks_the_simulator_against_the_solver():
    text = optimal_text(optimal(), ["literal"], run="the default parameters")
    assert "fixed policies agree with their exact values within 2 SEMs (largest $|z|$ 0.0" in text
    assert "differ from" in optimal_text(optimal(fifo_reward=-12.0), ["literal"], run="r")
    assert "Naor's 1.00 (literal); IL-O's 2.00 (literal); TL's 3.00 (literal)" in text
    assert "(z = -2.4)" in text  # (-11 - -10) / hypot(0.3, 0.3)


def test_optimal_text_says_when_the_optimum_idles_more_than_another_model():
    text = optimal_text(optimal(), ["literal"], run="r")
    assert "6.0 in the literal reading, above the lowest of the other models' (5.0): in the " \
           "literal reading the policy that maximises the reward does not minimise" in text
    assert "does not minimise" not in optimal_text(optimal(optimum_idle=4.0), ["literal"], run="r")


def long_runs(tl_slope):
    blocks = pd.DataFrame([("literal", "TL", s, x, tl_slope * x * (1 + 0.1 * s))
                           for s in range(3) for x in range(0, 1000, 100)],
                          columns=["reading", "model", "seed", "block_start", "team_reward"])
    test = pd.DataFrame([("literal", m, metric, n, v, 0.2)
                         for m, n, r in (("TL", 100, -12.0), ("TL", 1000, -10.2), ("IL-O", 50, -10.0))
                         for metric, v in (("team_reward", r), ("idle_time", 8.0))],
                        columns=["reading", "model", "metric", "trained_episodes", "mean", "sem"])
    return LongRuns(blocks, pd.DataFrame(), pd.DataFrame(), test)


def test_long_text_reports_the_trend_and_c5s_similar_reward():
    table = sensitivity()
    text = long_text(long_runs(1e-3), table, ["literal"], [1000, 100], 50, run="r")
    assert "TL trained up to 1000 episodes, 20 times the 50 of the other runs." in text
    assert "-12.00 ± 0.20 after 100, -10.20 ± 0.20 after 1000 episodes" in text
    assert "TL's reward is 0.2 below IL-O's" in text
    assert "TL still rising, in the literal reading." in text
    assert "holds after 1000 episodes in the literal reading." in text
    assert "0.5 % against 30.0 % with tasks (literal): this supports" in text
    flat = long_text(long_runs(-1e-3), table, ["literal"], [100, 1000], 50, run="r")
    assert "TL still rising, in neither reading." in flat


def test_readings_text_lists_the_readings():
    assert readings_text([]) == "neither reading"
    assert readings_text(["rates"]) == "the rates reading"
    assert readings_text(["literal", "rates"]) == "the literal and rates readings"


def test_the_texts_refuse_a_table_without_its_columns():
    with pytest.raises(ValueError, match="sensitivity"):
        headlines_text(pd.DataFrame({"ratio": []}), ["literal"], [1.0], [1], run="r")
    with pytest.raises(ValueError, match="all_models"):
        fixed_text(pd.DataFrame({"model": []}), ["literal"], run="r")
