"""Tests of the size claims on the queue-only problem against the functions they gather,
and of the claims' commentary on synthetic tables."""

import numpy as np
import pandas as pd
import pytest

from balking import Scenario
from balking.exact.optimal import queue_only
from balking.report.claims_text import queue_only_text, verdict_text, verdicts_text
from balking.studies.ceilings import exact, exact_claims
from balking.studies.landscape import learner_runs
from balking.studies.queue_only_claims import queue_only_claims


@pytest.mark.slow
def test_queue_only_claims_gather_exact_and_exact_claims_per_reading_and_metric():
    scenarios = {"literal": Scenario(), "rates": Scenario(reading="rates")}
    values, claims = queue_only_claims(scenarios, episodes=30, seeds=2, test_episodes=2)
    assert values.reading.unique().tolist() == ["literal", "rates"]
    assert claims.groupby(["reading", "metric"]).size().to_dict() == {
        (r, m): 3 for r in scenarios for m in ("idle_time", "wait_time")}
    problem = queue_only(Scenario(reading="rates"))
    expected = exact(problem)
    pd.testing.assert_frame_equal(values[values.reading == "rates"].drop(columns="reading")
                                  .reset_index(drop=True), expected)
    runs = learner_runs(problem, 30, 2, 2)
    direct = exact_claims(runs, expected.assign(reading="rates"), "wait_time")
    mine = claims[(claims.reading == "rates") & (claims.metric == "wait_time")]
    pd.testing.assert_frame_equal(mine.drop(columns="reading").reset_index(drop=True),
                                  direct.reset_index(drop=True))


def test_queue_only_claims_refuse_bad_arguments():
    with pytest.raises(ValueError, match="scenarios"):
        queue_only_claims({}, 30, 2, 2)
    with pytest.raises(ValueError, match=r"metrics\[0\]"):
        queue_only_claims({"literal": Scenario()}, 30, 2, 2, metrics=["team_reward"])


def size_rows(reading="literal"):
    rows = []
    for metric in ("idle_time", "wait_time"):
        for claim, measured, ceiling, paper in (("C1", 17.0, 30.0, 68), ("C2", 8.6, 12.0, 56),
                                                ("C3", 6.6, 9.0, 40)):
            bump = 1.0 if metric == "wait_time" else 0.0
            rows.append(dict(claim=claim, reading=reading, metric=metric, measured=measured,
                             ci_low=measured - 1, ci_high=measured + 1, ceiling=ceiling + bump,
                             ceiling_low=ceiling - 2, ceiling_high=ceiling + 2, paper=paper,
                             threshold_gap=0.01 * len(rows)))
    return pd.DataFrame(rows)


def test_queue_only_text_quotes_each_claim_beside_its_ceiling():
    text = queue_only_text(size_rows(), ["literal"])
    assert "- **literal**: IL-O's idle decrease against FIFO is 17.0 % [16.0, 18.0], the exact " \
           "ceiling 30.0 % (paper 68 %)" in text
    assert "the ceiling 12.0 % [10.0, 14.0] (paper 56 %)" in text
    assert "the ceilings are 31.0 % (C1) and 10.0 % (C3)" in text
    assert "comes within 0.05 points of every exact ceiling" in text


def verdict_rows():
    base = dict(reading="literal", ceiling=np.nan, ceiling_low=np.nan, ceiling_high=np.nan,
                ceiling_policy="", paper=np.nan, note="")
    return pd.DataFrame([
        base | dict(claim="C1", verdict="direction only", measured=17.0, ci_low=16.0,
                    ci_high=18.0, paper=68, ceiling=30.0, ceiling_low=28.0, ceiling_high=32.0,
                    ceiling_policy="Naor"),
        base | dict(claim="C5", verdict="not reproduced", measured=0.8, ci_low=np.nan,
                    ci_high=np.nan, note="IL-O is not faster"),
        base | dict(claim="C7", verdict="reproduced", measured=2.5, ci_low=1.25, ci_high=3.75,
                    note="significant")])


def test_verdict_text_groups_the_claims_by_verdict_in_order():
    text = verdict_text(verdict_rows(), "literal")
    assert text == ("**literal reading.** *reproduced*: C7 (2.5 [1.25, 3.75]: significant). "
                    "*direction only*: C1 (measured 17.0 % [16.0, 18.0], paper 68 %, ceiling "
                    "30.0 % [28.0, 32.0] with Naor). *not reproduced*: C5 (0.8: IL-O is not "
                    "faster).")
    assert verdicts_text(verdict_rows(), ["literal"]).endswith(text)
    with pytest.raises(ValueError, match="table"):
        verdict_text(verdict_rows().drop(columns="note"), "literal")
