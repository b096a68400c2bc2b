"""Tests of the test phase's commentary on synthetic tables whose verdicts are known."""

import pandas as pd
import pytest

from balking import Scenario
from balking.report.notebook import prose
from balking.report.test_phase_text import (against, idle_text, other_reading_text, paper_order,
                                            queues_text, ratio_text, ratios_text, reward_text,
                                            shown)
from balking.studies.contrasts import EXTRAS, PAPER_MODELS, STATISTICS_COLUMNS, comparisons

REWARD = {"TL": -150.0, "IL-U": -140.0, "IL-O": -130.0, "FIFO": -160.0, "SJF": -155.0,
          "Naor": -120.0, "always-balk": -200.0}
IDLE = {"TL": 50.0, "IL-U": 45.0, "IL-O": 40.0, "FIFO": 60.0, "SJF": 58.0, "Naor": 35.0,
        "always-balk": 55.0}


def stats(reward=REWARD, idle=IDLE, sem=1.0):
    rows = [(m, metric, 30, values[m], sem, 5.0) for m in PAPER_MODELS + EXTRAS
            for metric, values in (("team_reward", reward), ("idle_time", idle),
                                   ("wait_time", idle))]
    return pd.DataFrame(rows, columns=STATISTICS_COLUMNS)


def text(markdown):
    return prose(markdown).data


def test_the_helpers_quote_rows_and_words():
    s = stats()
    assert shown(s, "IL-O", "team_reward") == "-130.0 ± 1.0"
    assert paper_order(["IL-O", "IL-U", "TL"], "reward") == "the paper's ordering in Fig. `reward`"
    assert paper_order(["TL", "IL-U", "IL-O"], "reward").startswith("not the paper's ordering")
    assert against(s, "IL-O", ["FIFO"]) == "20.0 time units below FIFO (z = -14.1)"
    ratios = comparisons(s).set_index("claim")
    assert ratio_text(ratios, "C1 idle-time decrease IL-O vs FIFO") == \
        "33.3 % (z = 14.1, below the paper's 68 %)"
    assert ratio_text(ratios, "C6 idle-time decrease IL-O vs SJF") == "31.0 % (z = 12.7)"


def test_reward_and_idle_texts_name_the_order():
    s = stats()
    ratios = comparisons(s).set_index("claim")
    words = text(reward_text(s, ratios, "literal", run="the default parameters"))
    assert words.startswith("In this run (the default parameters), under the literal reading")
    assert "IL-O > IL-U > TL, the paper's ordering in Fig. `reward`" in words
    assert "IL-O's gain over IL-U is 7.1 %, below the paper's 56 %" in words
    words = text(idle_text(s, ratios, run="r"))
    assert "IL-O < IL-U < TL, the paper's ordering in Fig. `waiting`" in words
    assert "11.1 % below IL-U's" in words


def test_queues_text_says_which_learners_lower_idle_time_below_fifo_and_sjf():
    s = stats()
    ratios = comparisons(s).set_index("claim")
    words = text(queues_text(s, ratios, Scenario(), run="r"))
    assert "FIFO has the longest idle time of the paper's models (60.0 ± 1.0), as in the paper" in words
    assert "holds for TL, IL-U, IL-O." in words
    assert "below every learner's idle time" in words
    assert "5.0 time units below FIFO's: with a repair 2 times as long" in words
    close = stats(idle=IDLE | {"TL": 57.0, "always-balk": 65.0})
    words = text(queues_text(close, comparisons(close).set_index("claim"), Scenario(), run="r"))
    assert "holds for IL-U, IL-O." in words and "with a repair" not in words


def test_ratios_text_counts_the_comparisons_that_go_the_papers_way():
    s = stats()
    ratios = comparisons(s).set_index("claim")
    words = text(ratios_text(ratios, "literal", run="r"))
    # IL-O vs IL-U: idle and waiting z = 3.5, reward z = 7.1; all seven with z >= 2.
    assert "7 of the 7 comparisons go the paper's way" in words
    assert "C4 (IL-O better than TL in both) holds here." in words
    noisy = comparisons(stats(sem=8.0)).set_index("claim")
    assert "does not hold with z ≥ 2 in both" in text(ratios_text(noisy, "literal", run="r"))


@pytest.mark.parametrize("reward, idle, holds", [
    ({"TL": -132.0, "IL-U": -150.0}, {}, False),
    ({"TL": -150.0, "IL-U": -131.0}, {"IL-U": 41.0}, True),
    ({}, {"TL": 41.0, "IL-U": 50.0}, False)])
def test_c4_in_the_text_reads_il_o_against_tl_only(reward, idle, holds):
    """IL-O at reward -130 and idle time 40, SEM 1 (a difference of 2.83 has z = 2): C4's
    verdict in the text follows IL-O's z against TL in both metrics, wherever IL-U is
    (a z of 1.41 against TL with 14.1 against IL-U does not hold, and the other way
    round holds)."""
    s = stats(reward=REWARD | reward, idle=IDLE | idle)
    words = text(ratios_text(comparisons(s).set_index("claim"), "literal", run="r"))
    assert ("C4 (IL-O better than TL in both) holds here." in words) is holds
    assert ("does not hold with z ≥ 2 in both" in words) is not holds

@pytest.mark.parametrize("naor_reward, match", [(-130.5, True), (-100.0, False)])
def test_other_reading_text_compares_naor_with_ilo(naor_reward, match):
    s = stats()
    other = stats(reward=REWARD | {"Naor": naor_reward}, idle=IDLE | {"Naor": 40.5})
    ratios, other_ratios = (comparisons(x).set_index("claim") for x in (s, other))
    words = text(other_reading_text(other, ratios, other_ratios, "literal", "rates",
                                    Scenario(reading="rates"), run="r"))
    assert ("match IL-O's results within 2 combined SEMs in both" in words) == match
    assert "reached under neither reading." in words
