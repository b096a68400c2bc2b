"""Tests of the landscape's commentary on a synthetic claims table whose findings are
known."""

import numpy as np
import pandas as pd

from balking.report.landscape_text import CLAIM_COLUMNS, combo, findings_text

PAPER = {"C1": 68.0, "C2": 56.0, "C3": 40.0}


def claims():
    """Two combinations (repair factor 2 and 4) of the idle-time claims: C1 reproduces at
    repair 4 only (its ceiling reaching 68 %), C2 and C3 never."""
    rows = []
    for repair in (2.0, 4.0):
        for claim in ("C1", "C2", "C3"):
            measured = {"C1": 66.0 if repair == 4.0 else 17.0, "C2": 8.0, "C3": 6.0}[claim]
            ceiling = {"C1": 70.0 if repair == 4.0 else 30.0, "C2": 12.0, "C3": 9.0}[claim]
            rows.append(dict(reading="literal", event_process="autonomy", repair_factor=repair,
                             nq_counts="system", metric="idle_time", claim=claim,
                             panel=f"{claim} idle" if claim != "C2" else "C2",
                             verdict="reproduced" if measured > 60 else "out of reach",
                             measured=measured, ci_low=measured - 3, ci_high=measured + 3,
                             paper=PAPER[claim], ceiling=ceiling, ceiling_low=ceiling - 1,
                             ceiling_high=ceiling + 1, ceiling_policy="Naor",
                             ceiling_gap=0.02 if claim == "C1" else np.nan))
    return pd.DataFrame(rows)[CLAIM_COLUMNS]


def test_findings_text_reports_where_claims_reproduce_and_reach():
    text = findings_text(claims())
    assert ("At most 1 of the 3 size claims reproduce at one combination, at 1 of 2 "
            "combinations (the first 1: literal, autonomy, repair x4, $N_q$ system, idle time "
            "(C1)).") in text
    assert "**C1** (paper 68 %): IL-O's value ranges from 17.0 to 66.0 %" in text
    assert "out of reach at 1 of 2 combinations (verdicts: out of reach 1, reproduced 1)" in text
    assert "At 1 of 2 combinations C1's ceiling interval reaches the paper's 68 %; they all " \
           "have reading literal, event_process autonomy, repair_factor 4.0" in text
    assert "C1 under literal: IL-O 17.0 %, ceiling 30.0 % [29.0, 31.0] (13.0 points left" in text
    assert "at most 0.02 points (median 0.02)" in text
    assert "6 of 6 are at most 10 points wide" in text


def test_findings_text_when_no_ceiling_reaches_68():
    table = claims()
    table.loc[table.repair_factor == 4.0, ["ceiling", "ceiling_high"]] = [50.0, 51.0]
    assert "At no combination: the highest ceiling of C1 is 50.0 %." in findings_text(table)


def test_combo_names_a_combination():
    row = claims().iloc[0]
    assert combo(row) == "literal, autonomy, repair x2, $N_q$ system, idle time"
