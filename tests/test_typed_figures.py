"""Every figure typed in the prose of the README and docs/claims.md and docs/learning.md
(outside their computed tables) is the one the data file it comes from holds: each
sentence is written here with the figure as it comes out of data/, and must appear, so
that new data with other figures fails until the prose is updated."""

import re

import pandas as pd
import pytest

from balking.store.paths import ROOT

DATA = ROOT / "data"


def claim(name: str, reading: str) -> pd.Series:
    claims = pd.read_csv(DATA / "claims.csv")
    (row,) = claims[(claims.claim == name) & (claims.reading == reading)].itertuples()
    return row


def landscape_row(claim_: str, metric: str, reading="literal", repair_factor=2.0):
    """The landscape's row at the defaults but `reading`, `repair_factor`, `metric`."""
    d = pd.read_csv(DATA / "landscape.csv")
    (row,) = d[(d.claim == claim_) & (d.metric == metric) & (d.reading == reading)
               & (d.event_process == "autonomy") & (d.repair_factor == repair_factor)
               & (d.nq_counts == "system")].itertuples()
    return row


def queue_only(claim_: str, metric="idle_time", reading="literal"):
    d = pd.read_csv(DATA / "claims-queue-only.csv")
    (row,) = d[(d.claim == claim_) & (d.metric == metric) & (d.reading == reading)].itertuples()
    return row


def c1_c3_sentences() -> list[str]:
    """The sentences on C1 and C3 of the README and docs/claims.md."""
    c1 = {r: claim("C1", r) for r in ("literal", "rates")}
    c3 = {r: claim("C3", r) for r in ("literal", "rates")}
    assert c1["literal"].ceiling == c1["rates"].ceiling  # idle time does not read the reward
    assert c1["literal"].upper_bound == c1["rates"].upper_bound
    wait = landscape_row("C3", "wait_time")
    return [
        f"{c1['literal'].ceiling:.0f} % less than FIFO",
        f"({queue_only('C1').ceiling:.0f} % on the queue-only problem, exactly)",
        f"no policy at all can idle more than {c1['literal'].upper_bound:.0f} % less",
        f"IL-O reaches {c1['literal'].measured:.0f} % and {c1['rates'].measured:.0f} %",
        f"(best found {c3['literal'].ceiling:.0f} %)",
        f"IL-O reaches {wait.measured:.1f} % against a best found of {wait.ceiling:.1f} %",
    ]


def flat(text: str) -> str:
    """`text` with its line breaks and runs of spaces as single spaces."""
    return re.sub(r"\s+", " ", text)


@pytest.mark.parametrize("page", ["README.md", "docs/claims.md"])
def test_the_c1_and_c3_figures_are_the_data(page):
    text = flat((ROOT / page).read_text())
    missing = [s for s in c1_c3_sentences() if flat(s) not in text]
    assert not missing, f"{page} does not say {missing}: update its prose to data/"


def test_the_c3_waiting_time_reading_is_direction_only_and_c2_reproduces_under_rates():
    assert landscape_row("C3", "wait_time").verdict == "direction only"
    assert claim("C2", "rates").verdict == "reproduced"
    assert claim("C2", "rates").paper == 56
    text = flat((ROOT / "README.md").read_text())
    assert "direction only" in text.split("read as the waiting time")[1][:200]


def test_the_details_of_the_claims_are_the_data():
    text = flat((ROOT / "docs" / "claims.md").read_text())
    c1 = {r: claim("C1", r) for r in ("literal", "rates")}
    c3 = {r: claim("C3", r) for r in ("literal", "rates")}
    gap = pd.read_csv(DATA / "claims-queue-only.csv").threshold_gap.max()
    assert f"within {gap:.3f} points of each exact optimum" in text
    rates = c3["rates"]
    assert rates.ceiling < 40 and rates.upper_bound < 40  # "lie below 40"
    assert rates.ceiling_high >= 40 and rates.upper_bound_high >= 40  # "their intervals reach it"
    assert (f"both the best found ({rates.ceiling:.1f} %) and the bound "
            f"({rates.upper_bound:.1f} %) lie below 40") in text
    assert f"where IL-O reaches {c3['rates'].measured:.0f} %" in text
    left = [row.ceiling - row.measured for row in (*c1.values(), *c3.values())]
    assert 20 <= min(left) and max(left) <= 30
    assert "leave 20 to 30 points" in text
    assert f"another {68 - c1['literal'].ceiling:.0f} points short" in text


def test_the_landscape_figures_are_the_data():
    d = pd.read_csv(DATA / "landscape.csv")
    keys = ["reading", "event_process", "repair_factor", "nq_counts", "metric"]
    n = d.groupby(keys).ngroups
    size = d[d.claim.isin(["C1", "C2", "C3"])]
    most = size.groupby(keys).verdict.apply(lambda v: (v == "reproduced").sum()).max()
    assert most <= 1
    c1 = d[d.claim == "C1"]
    within = c1[~c1.verdict.isin(["out of reach", "beyond best found"])]
    assert len(within) and (within.metric == "wait_time").all()
    assert (within.repair_factor == 1).all()
    beyond = c1[c1.verdict == "beyond best found"]
    assert (beyond.bound_method == "decision-wise").all()
    assert (c1[c1.bound_method == "exact optimum"].verdict != "beyond best found").all()
    any_boat = c1[c1.event_process == "any-boat"]
    text = flat((ROOT / "docs" / "claims.md").read_text())
    assert f"in {len(beyond)} of its {len(any_boat)} rows" in text
    for page in ("README.md", "docs/claims.md"):
        assert f"{n} combinations" in flat((ROOT / page).read_text()), page


def test_the_learning_study_figures_are_the_data():
    study = pd.read_csv(DATA / "learning-study.csv")
    gaps = pd.read_csv(DATA / "learning-gaps.csv")
    optimal = pd.read_csv(DATA / "optimal-gap.csv")
    text = flat((ROOT / "docs" / "learning.md").read_text())
    assert f"under {study.setting.nunique()} learning rules" in text
    assert f"under {study.setting.nunique()} learning rules" in flat(
        (ROOT / "README.md").read_text())
    assert f"{study.seeds.unique().item()} seeds each" in text
    assert f"to {study.episodes.max():,}".replace(",", " ") in text
    naor = optimal[optimal.model == "Naor"]
    assert (naor.gap < 1).all() and "within a point of the exact optimum" in text
    best = gaps.groupby(["problem", "learner"], sort=False).nth(-1).set_index(
        ["problem", "learner"])
    first = gaps.groupby(["problem", "learner"], sort=False).nth(0).set_index(
        ["problem", "learner"])
    il_o = best.loc[("full", "IL-O")]
    assert abs(il_o.gap) < 2 * il_o.reward_sem and "IL-O comes level with" in text
    assert best.loc[("full", "TL")].gap > first.loc[("full", "TL")].gap / 2
    assert "closes less than half of its gap" in text
    full = best.loc["full"].reward
    assert full["IL-O"] > full["IL-U"] > full["TL"]
    assert best.loc[("queue-only", "TL")].reward > best.loc[("queue-only", "IL-O")].reward
    readme = flat((ROOT / "README.md").read_text())
    assert (f"trained {study.episodes.max() // 4000} times longer with a visit-count step, "
            "IL-O comes level with the best fixed rule found") in readme
    assert best.loc[("full", "IL-O")].setting.startswith("visits")


def test_tl_trained_longer_is_the_data():
    tl = pd.read_csv(DATA / "tl-long.csv")
    longest = tl[tl.model == "TL"].trained_episodes.max()
    times = int(round(longest / 4000))
    assert f"TL trained {times} times longer" in flat((ROOT / "README.md").read_text())


def test_the_words_on_points_intervals_and_bounds_are_the_data():
    """C2's best found above its bound by a point inside the intervals, C3's rates reading
    below 40 by both points and reaching it by both intervals (README)."""
    readme = flat((ROOT / "README.md").read_text())
    c2 = claim("C2", "rates")
    assert c2.ceiling > c2.upper_bound and c2.ceiling_low <= c2.upper_bound_high
    assert (f"(C2 under the rates reading: best found {c2.ceiling:.1f} % against a bound of "
            f"{c2.upper_bound:.1f} %)") in readme
    c3 = claim("C3", "rates")
    assert max(c3.ceiling, c3.upper_bound) < 40 <= min(c3.ceiling_high, c3.upper_bound_high)
    assert c3.verdict != "out of reach" and c3.ci_high < 40
    assert (f"(best found {c3.ceiling:.1f} %, bound {c3.upper_bound:.1f} %) and only their "
            f"intervals reach it (to {c3.ceiling_high:.1f} % and {c3.upper_bound_high:.1f} %)"
            ) in readme


def test_c1_s_best_found_and_bound_at_repair_factor_1_are_the_data():
    """The best found there is always-balking, valued against FIFO as measured; the bound
    sets the same policy's exact value against FIFO valued exactly (docs/claims.md)."""
    row = landscape_row("C1", "idle_time", repair_factor=1.0)
    assert row.ceiling_policy == "thresholds (-1, -1, -1)" and row.ceiling < row.upper_bound
    text = flat((ROOT / "docs" / "claims.md").read_text())
    assert f"reads {row.ceiling:.2f} % against a bound of {row.upper_bound:.2f} %" in text


def test_where_68_percent_is_proven_out_of_reach_is_the_data():
    """docs/model.md: out of reach on idle time under autonomy at each factor computed;
    not on waiting time at factor 1, nor under any-boat's decision-wise bound."""
    d = pd.read_csv(DATA / "landscape.csv")
    c1 = d[(d.claim == "C1") & (d.nq_counts == "system") & (d.reading == "literal")]
    idle = c1[(c1.event_process == "autonomy") & (c1.metric == "idle_time")]
    assert sorted(idle.repair_factor) == [1, 2, 4] and (idle.verdict == "out of reach").all()
    assert (idle.upper_bound_high < 68).all()
    wait = c1[(c1.event_process == "autonomy") & (c1.metric == "wait_time")
              & (c1.repair_factor == 1)].upper_bound.item()
    any_boat = c1[(c1.event_process == "any-boat") & (c1.metric == "idle_time")
                  & (c1.repair_factor == 1)].upper_bound.item()
    assert wait > 68 and any_boat > 68
    text = flat((ROOT / "docs" / "model.md").read_text())
    assert "proven out of reach at each repair factor computed (1, 2 and 4)" in text
    assert f"(the bound there is {wait:.1f} %)" in text
    assert f"({any_boat:.1f} % at factor 1, on idle time)" in text


def test_the_rows_whose_best_found_passes_the_bounds_point_are_the_data():
    """docs/claims.md: how many, of which claims and policies, and that the intervals of
    the best found and the bound overlap in each."""
    d = pd.read_csv(DATA / "landscape.csv")
    sizes = d[d.claim.isin(["C1", "C2", "C3"])]
    passing = sizes[sizes.ceiling > sizes.upper_bound]
    assert set(passing.claim) <= {"C2", "C3"}
    assert (passing.ceiling_low <= passing.upper_bound_high).all()
    il_u = (passing.ceiling_policy == "IL-U").sum()
    rules = passing.ceiling_policy.str.startswith("thresholds").sum()
    assert il_u + rules == len(passing)
    text = flat((ROOT / "docs" / "claims.md").read_text())
    assert f"In {len(passing)} of the landscape's {len(sizes)} size rows" in text
    assert f"(IL-U itself in {il_u} rows, a threshold rule in {rules}, often" in text

