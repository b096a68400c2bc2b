"""The commentary of the claims, worded from their tables: the size claims against the
exact ceilings of the queue-only problem, and every claim's verdict with its figures."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..studies.claims import VERDICTS
from ..studies.stats import check_frame


def _cell(rows, claim, reading, metric="idle_time"):
    return rows[(rows.claim == claim) & (rows.reading == reading)
                & ((rows.metric == metric) if "metric" in rows else True)].iloc[0]


def _interval(row, column=""):
    prefix = f"{column}_" if column else "ci_"
    value = row[column] if column else row.measured
    return f"{value:.1f} % [{row[prefix + 'low']:.1f}, {row[prefix + 'high']:.1f}]"


def queue_only_text(claims: pd.DataFrame, readings: Sequence[str]) -> str:
    """Per reading, C1-C3 measured on the queue-only problem beside their exact ceilings
    and the paper's figures, the ceilings under the waiting time, and how close the best
    threshold rule comes to every exact ceiling.

    Parameters
    ----------
    claims : pandas.DataFrame
        The claims of `balking.studies.queue_only_claims.queue_only_claims`.
    readings : sequence of str
        The readings it holds.

    Returns
    -------
    str
        Markdown: a sentence, a list item per reading and a closing paragraph.

    Raises
    ------
    ValueError
        If `claims` lacks a column.
    """
    check_frame(claims, ["claim", "reading", "metric", "measured", "ci_low", "ci_high",
                         "ceiling", "ceiling_low", "ceiling_high", "paper", "threshold_gap"],
                "claims")
    lines = []
    for reading in readings:
        c1, c2, c3 = (_cell(claims, c, reading) for c in ("C1", "C2", "C3"))
        w1, w3 = (_cell(claims, c, reading, "wait_time") for c in ("C1", "C3"))
        lines.append(
            f"- **{reading}**: IL-O's idle decrease against FIFO is {_interval(c1)}, the exact "
            f"ceiling {c1.ceiling:.1f} % (paper {c1.paper:g} %); its reward gain over IL-U "
            f"{_interval(c2)}, the ceiling {_interval(c2, 'ceiling')} (paper {c2.paper:g} %); "
            f"its idle decrease against IL-U {_interval(c3)}, the ceiling "
            f"{_interval(c3, 'ceiling')} (paper {c3.paper:g} %). With the waiting time for the "
            f"idle time the ceilings are {w1.ceiling:.1f} % (C1) and {w3.ceiling:.1f} % (C3). "
            f"The best threshold rule comes within "
            f"{claims[claims.reading == reading].threshold_gap.max():.2f} points of every "
            f"exact ceiling.")
    return ("On the queue-only problem, at this notebook's parameters:\n\n" + "\n".join(lines)
            + "\n\nA class of threshold rules therefore loses almost nothing against the "
            "optimum there; the ceilings of the full problem above are those of such rules "
            "(and of thresholds by tasks left), so they should lie near its optimum too, "
            "though that is not proven.")


def verdict_text(table: pd.DataFrame, reading: str) -> str:
    """The claims of one reading grouped by verdict (in the order of `VERDICTS`), each with
    its figures: a size claim with its interval, the paper's figure and its ceiling; the
    others with their figure (and interval) and note.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `balking.studies.claims.claims_table`.
    reading : str
        A reading of `table`.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `table` lacks a column.
    """
    check_frame(table, ["claim", "reading", "verdict", "measured", "ci_low", "ci_high", "paper",
                        "ceiling", "ceiling_low", "ceiling_high", "ceiling_policy", "note"],
                "table")
    rows = table[table.reading == reading]
    parts = []
    for verdict in VERDICTS:
        chosen = rows[rows.verdict == verdict]
        if chosen.empty:
            continue
        items = []
        for row in chosen.itertuples():
            if row.claim in ("C1", "C2", "C3"):
                items.append(f"{row.claim} (measured {row.measured:.1f} % [{row.ci_low:.1f}, "
                             f"{row.ci_high:.1f}], paper {row.paper:g} %, ceiling "
                             f"{row.ceiling:.1f} % [{row.ceiling_low:.1f}, "
                             f"{row.ceiling_high:.1f}] with {row.ceiling_policy})")
            elif np.isnan(row.ci_low):
                items.append(f"{row.claim} ({row.measured:.4g}: {row.note})")
            else:
                items.append(f"{row.claim} ({row.measured:.3g} [{row.ci_low:.3g}, "
                             f"{row.ci_high:.3g}]: {row.note})")
        parts.append(f"*{verdict}*: " + "; ".join(items))
    return f"**{reading} reading.** " + ". ".join(parts) + "."


def verdicts_text(table: pd.DataFrame, readings: Sequence[str]) -> str:
    """`verdict_text` of every reading, after a sentence naming the run's tables.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `balking.studies.claims.claims_table`.
    readings : sequence of str
        The readings of `table`, in the order written.

    Returns
    -------
    str
        Markdown: a sentence, then a paragraph per reading.

    Raises
    ------
    ValueError
        If `table` lacks a column.
    """
    return ("At this notebook's parameters (the tables above), claim by claim:\n\n"
            + "\n\n".join(verdict_text(table, r) for r in readings))


__all__ = ["queue_only_text", "verdict_text", "verdicts_text"]
