"""The commentary of the landscape of open choices, worded from its claims table: where
the size claims reproduce, how their values and ceilings range, whether C1's 68 % is
within reach, what the learners leave at the default model, how far the ceilings may lie
from the optimum, and how precise the measurements are."""

from __future__ import annotations

import pandas as pd

from ..studies.landscape import CHOICES
from ..studies.stats import check_frame

KEYS = list(CHOICES)
SCENARIO_KEYS = KEYS[:-1]

CLAIM_COLUMNS = [*KEYS, "claim", "panel", "verdict", "measured", "ci_low", "ci_high", "paper",
                 "ceiling", "ceiling_low", "ceiling_high", "ceiling_policy", "ceiling_gap"]
"""The columns of the landscape's claims table that the text reads."""


def combo(row) -> str:
    """A combination of choices as the text names it.

    Parameters
    ----------
    row : pandas.Series
        A row of the landscape's claims table (reading, event_process, repair_factor,
        nq_counts, and metric if the table has one).

    Returns
    -------
    str
        E.g. "literal, autonomy, repair x2, $N_q$ system, idle time".

    Examples
    --------
    >>> import pandas as pd
    >>> combo(pd.Series({"reading": "literal", "event_process": "autonomy",
    ...                  "repair_factor": 2.0, "nq_counts": "system",
    ...                  "metric": "idle_time"}))
    'literal, autonomy, repair x2, $N_q$ system, idle time'
    """
    text = (f"{row.reading}, {row.event_process}, repair x{row.repair_factor:g}, "
            f"$N_q$ {row.nq_counts}")
    return text + (f", {row.metric.replace('_', ' ')}" if "metric" in row.index else "")


def findings_text(claims: pd.DataFrame) -> str:
    """The landscape's findings, one paragraph each.

    Parameters
    ----------
    claims : pandas.DataFrame
        The claims of `balking.studies.landscape_tables.landscape_study` (`CLAIM_COLUMNS`).

    Returns
    -------
    str
        Markdown: a sentence and six paragraphs.

    Raises
    ------
    ValueError
        If `claims` lacks a column.
    """
    check_frame(claims, CLAIM_COLUMNS, "claims")
    reproduced = claims.assign(ok=claims.verdict == "reproduced").groupby(KEYS).ok.sum()
    most = int(reproduced.max())
    best = reproduced[reproduced == most].reset_index()
    hits = claims.merge(best[KEYS], on=KEYS)
    hits = hits[hits.verdict == "reproduced"]
    shown = "; ".join(
        f"{combo(r)} ({', '.join(hits.merge(pd.DataFrame([r[KEYS]]), on=KEYS).claim)})"
        for _, r in best.head(8).iterrows())
    lines = [f"**Most claims reproduced.** At most {most} of the 3 size claims reproduce at one "
             f"combination, at {len(best)} of {len(reproduced)} combinations"
             + (f" (the first {min(8, len(best))}: {shown})." if most else ".")]
    for claim in ("C1", "C2", "C3"):
        part = claims[claims.claim == claim].drop_duplicates(SCENARIO_KEYS + ["panel"])
        near = part.iloc[(part.measured - part.paper).abs().argmin()]
        out = (part.verdict == "out of reach").sum()
        counts = ", ".join(f"{v} {n}" for v, n in part.verdict.value_counts().items())
        lines.append(
            f"**{claim}** (paper {near.paper:g} %): IL-O's value ranges from "
            f"{part.measured.min():.1f} to {part.measured.max():.1f} %, nearest the paper at "
            f"{combo(near)} ({near.measured:.1f} % [{near.ci_low:.1f}, {near.ci_high:.1f}]); the "
            f"ceiling ranges from {part.ceiling.min():.1f} to {part.ceiling.max():.1f} %, and the "
            f"paper's figure is out of reach at {out} of {len(part)} combinations (verdicts: "
            f"{counts}).")
    c1 = claims[claims.claim == "C1"]
    reach = c1[c1.ceiling_high >= c1.paper]
    idle = c1[c1.metric == "idle_time"]
    top = idle.iloc[idle.ceiling.argmax()]
    if len(reach):
        common = {k: sorted(set(reach[k])) for k in KEYS}
        lines.append(
            f"**Is 68 % reachable?** At {len(reach)} of {len(c1)} combinations C1's ceiling "
            f"interval reaches the paper's 68 %; they all have " + ", ".join(
                f"{k} {v[0]}" for k, v in common.items() if len(v) == 1)
            + f". With the idle time the highest ceiling is {top.ceiling:.1f} % "
            f"[{top.ceiling_low:.1f}, {top.ceiling_high:.1f}] ({combo(top)}, "
            f"{top.ceiling_policy}).")
    else:
        lines.append(f"**Is 68 % reachable?** At no combination: the highest ceiling of C1 is "
                     f"{c1.ceiling.max():.1f} %.")
    default = claims[(claims.event_process == "autonomy") & (claims.repair_factor == 2.0)
                     & (claims.nq_counts == "system") & (claims.metric == "idle_time")]
    if len(default):
        lines.append("**Learners or model?** At the default model (events on working boats, "
                     "repairs twice a service, $N_q$ the system, idle time): " + "; ".join(
            f"{r.claim} under {r.reading}: IL-O {r.measured:.1f} %, ceiling {r.ceiling:.1f} % "
            f"[{r.ceiling_low:.1f}, {r.ceiling_high:.1f}] ({r.ceiling - r.measured:.1f} points "
            f"left by the learners), paper {r.paper:g} % ({r.paper - r.ceiling:.1f} points beyond "
            f"the ceiling)" for r in default.itertuples()) + ".")
    gap = claims.ceiling_gap.dropna()
    lines.append(
        f"**How far from optimal the ceilings may be.** On the queue-only versions of the "
        f"{claims.dropna(subset=['ceiling_gap']).groupby(SCENARIO_KEYS).ngroups} scenarios the "
        f"event process lets us solve, the best threshold rule stays at most {gap.max():.2f} "
        f"points (median {gap.median():.2f}) below the exact optimum, in the claims' points.")
    rows = claims.drop_duplicates(SCENARIO_KEYS + ["panel"])
    width = rows.ci_high - rows.ci_low
    wide = rows[width > 10].claim.value_counts()
    lines.append(
        f"**Precision.** The measured intervals have a median width of {width.median():.1f} "
        "points, against a median distance of "
        f"{(rows.paper - rows.measured).abs().median():.1f} "
        f"points between the paper's figure and IL-O's value; {(width <= 10).sum()} of "
        f"{len(rows)} are at most 10 points wide, the others being "
        + ", ".join(f"{n} of {claim}" for claim, n in wide.items()) + ".")
    return "At this notebook's parameters:\n\n" + "\n\n".join(lines)


__all__ = ["KEYS", "SCENARIO_KEYS", "CLAIM_COLUMNS", "combo", "findings_text"]
