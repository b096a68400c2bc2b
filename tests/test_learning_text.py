"""Tests of the learning study's commentary on a study small enough to run
(`tiny_study`): each number it quotes is the table's, each verdict follows its interval."""

import re

from tiny_study import ARGUMENTS, tiny_study

from balking.report.learning_text import (conclusion_text, describe, gaps_text, ordering_text,
                                          r, settings_text, setup_text)
from balking.studies import learning as study


def test_describe_and_r_write_settings_and_numbers():
    assert describe("paper") == "the paper's rule"
    assert describe("visits-0.8") == "step = visits, omega = 0.8"
    assert r(-0.04) == "-0.0" and r(2.345, 2) == "2.35" and r(7.0, 0) == "7"


def test_setup_text_lists_the_grid_and_the_runs():
    a = ARGUMENTS
    text = setup_text(a["settings"], a["checkpoints"], a["long_checkpoints"], a["tl_full_max"],
                      a["seeds"], a["test_episodes"])
    assert "| `paper` | the paper's rule |\n| `visits-0.8` | step = visits, omega = 0.8 |" in text
    assert "**What runs.** 2 training seeds" in text
    assert "trained on to [5000] episodes" in text and "which stops at 4000" in text
    rule = study.rule({})
    assert (f"alpha = {rule['alpha']}, epsilon = {rule['epsilon']}, gamma = {rule['gamma']},\n"
            f"Q-values starting at {rule['q_init']}") in text


def test_settings_text_quotes_the_gaps_of_the_table():
    s = tiny_study()
    text = settings_text(s)
    paper = s.table[(s.table.setting == "paper") & (s.table.episodes == study.PAPER_EPISODES)]
    for p in study.PROBLEMS:
        rows = paper[paper.problem == p].set_index("learner").gap
        assert ("gaps to the reference are " + ", ".join(f"{n} {r(rows[n])}" for n in
                                                         ("TL", "IL-U", "IL-O"))) in text
    visits = sum(study.SETTINGS[x].get("step") == "visits" for x in s.well.setting)
    assert f"In {visits} of the 6 learner and problem pairs" in text


def test_gaps_text_quotes_the_split():
    s = tiny_study()
    text = " ".join(gaps_text(s).split())
    ilu = s.split.iloc[1]
    assert ilu.learner == "IL-U"
    assert f"IL-U's gap of {r(ilu.representation_gap + ilu.learning_gap)} is " \
           f"{r(ilu.representation_gap)} of representation" in text


def verdicts(text):
    return re.findall(r"IL-O > IL-U > TL (holds|does not hold|is not resolved)", text)


def test_ordering_text_follows_the_intervals_of_the_differences():
    s = tiny_study()
    text = ordering_text(s)
    expected = []
    for keys in ("paper", "well"):
        for p in ("full", "queue-only"):
            key = {n: (p, n, "paper", study.PAPER_EPISODES) if keys == "paper" else s.key(p, n)
                   for n in s.learners}
            expected.append(study.holds([study.difference(s.tests, key["IL-O"], key["IL-U"]),
                                         study.difference(s.tests, key["IL-U"], key["TL"])]))
    assert verdicts(text) == expected
    tl = s.well.loc[("full", "TL")]
    assert f"TL (`{tl.setting}`, {tl.episodes} episodes) earns {r(tl.reward)}" in text


def test_conclusion_text_says_mostly_only_when_both_gaps_close_by_half():
    s = tiny_study()
    text = conclusion_text(s, 2, 2)
    paper = s.table[(s.table.setting == "paper") & (s.table.episodes == study.PAPER_EPISODES)
                    & (s.table.learner == "IL-O")].set_index("problem").gap
    closed = [1 - s.well.loc[(p, "IL-O"), "gap"] / paper[p] for p in study.PROBLEMS]
    word = "mostly" if all(c > 0.5 for c in closed) else "not mostly"
    assert f"The learners' gap is {word} a property" in text
    assert f"IL-O closes {r(100 * closed[1], 0)} % of its gap" in text
    assert "the settings `paper`, `visits-0.8`, checkpoints\n[1000, 4000] and [5000]" in text
