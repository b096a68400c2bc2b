"""Tests of the learning phase's commentary on synthetic tables whose verdicts are known."""

import pandas as pd

from balking import Scenario
from balking.report.learning_phase_text import (change_pm, convergence_text, mix_change_text,
                                                rate_change_text)
from balking.report.notebook import prose


def text(markdown):
    return prose(markdown).data


def levels(means, sem=0.5):
    return pd.DataFrame({"mean": means, "sem": sem})


def changes(jumps, later):
    columns = pd.MultiIndex.from_product([["mean", "sem"], ["jump", "later"]])
    rows = {run: [jumps[run], later[run], 0.1, 0.1] for run in jumps}
    return pd.DataFrame.from_dict(rows, orient="index", columns=columns)


def curve(ilo, ilu, tl):
    return pd.DataFrame([(p, e, v) for p, values in (("IL-O", ilo), ("IL-U", ilu), ("TL", tl))
                         for e, v in enumerate(values)], columns=["policy", "episode", "mean"])


def convergence_words(converged, final):
    return text(convergence_text(levels(final), curve([1, 3, 4], [2, 2, 2], [0, 1, 2]),
                                 ({"IL-O": 10, "IL-U": 20, "TL": 30}, converged), 2, 300, 20,
                                 50, run="r"))


def test_convergence_text_applies_c5s_rules():
    fast = convergence_words({"IL-O": 40, "IL-U": 60, "TL": 100},
                             {"IL-O": -100.0, "IL-U": -110.0, "TL": -102.0})
    assert "IL-O's convergence episode is 0.40 times TL's" in fast
    assert "much faster than the TL\" holds here" in fast
    assert "lies above IL-U's from episode 1 on" in fast
    assert "\"they both reach a similar team reward\" holds within 300 episodes" in fast
    slow = convergence_words({"IL-O": 60, "IL-U": 60, "TL": 100},
                             {"IL-O": -100.0, "IL-U": -110.0, "TL": -120.0})
    assert "0.60 times TL's" in slow and "does not hold here" in slow
    assert "similar team reward\" does not hold" in slow


def test_rate_change_text_compares_the_jumps_with_the_papers():
    labels = {0.37: "mu -> 0.37", 0.17: "mu -> 0.17"}
    table = changes({"mu -> 0.37": 3.0, "mu -> 0.17": -2.0, "same": 0.0},
                    {"mu -> 0.37": 0.5, "mu -> 0.17": 0.2, "same": 0.1})
    words = text(rate_change_text(table, labels, "same", Scenario(), 2150, 100, 500, run="r"))
    assert "by 3.00 ± 0.10 for μ = 0.37, a rise; by -2.00 ± 0.10 for μ = 0.17, a drop" in words
    assert "so does this run" in words and "literal reading" in words
    assert "between episodes 2100 and 2200" in words
    assert change_pm(table, "same", "later") in words
    flipped = changes({"mu -> 0.37": -3.0, "mu -> 0.17": -2.0, "same": 0.0},
                      {"mu -> 0.37": 0.5, "mu -> 0.17": 0.2, "same": 0.1})
    words = text(rate_change_text(flipped, labels, "same", Scenario(reading="rates"), 2150, 100,
                                  500, run="r"))
    assert "this run does not" in words and "rates reading" in words


def test_mix_change_text_says_whether_the_reward_falls_with_e1s_share():
    labels = {1.0: "E1-100", 0.0: "E1-0", 0.5: "E1-50"}
    later = {"E1-0": 0.1, "E1-50": -4.0, "E1-100": 1.0, "uniform (unchanged)": 0.0}
    table = changes(dict.fromkeys(later, 0.0), later)
    falling = levels({"E1-0": -90.0, "E1-50": -100.0, "E1-100": -110.0,
                      "uniform (unchanged)": -95.0})
    words = text(mix_change_text(falling, table, labels, "uniform (unchanged)", Scenario(), 100,
                                 500, run="r"))
    assert "-90.00 ± 0.50 for E1-0, -100.00 ± 0.50 for E1-50, -110.00 ± 0.50 for E1-100" in words
    assert "The larger the share of E1 events, the lower the reward" in words
    assert "the most for E1-50" in words
    rising = levels({"E1-0": -90.0, "E1-50": -80.0, "E1-100": -110.0,
                     "uniform (unchanged)": -95.0})
    words = text(mix_change_text(rising, table, labels, "uniform (unchanged)", Scenario(), 100,
                                 500, run="r"))
    assert "does not fall steadily" in words
