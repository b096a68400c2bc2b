"""The commentary of the staffing study, worded from its tables.

Each function takes tables of `balking.studies.staffing` and `run`, the words that name
the run (`balking.report.notebook.run_parameters`), and returns the Markdown that
`balking.report.notebook.prose` renders.
"""

from __future__ import annotations

import math

import pandas as pd

from ..studies.staffing import BALKING
from ..studies.stats import check_frame
from .notebook import interval, number


def _operators(x: float, most: int) -> str:
    """A staffing read off a curve: "3", or "more than 4" when none run reaches it."""
    return f"more than {most}" if math.isnan(x) else f"{x:g}"


def idle_text(table: pd.DataFrame, run: str) -> str:
    """Per fleet, FIFO's idle time per boat with one operator and with its most, and the
    best balking policy's with one operator.

    Parameters
    ----------
    table : pandas.DataFrame
        `balking.studies.staffing.summary`'s table.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `table` lacks a column.
    """
    check_frame(table, ["n_boats", "n_operators", "model", "metric", "mean"], "table")
    idle = table[table.metric == "idle_per_boat"]
    parts = []
    for n, group in idle.groupby("n_boats"):
        fifo = group[group.model == "FIFO"].set_index("n_operators")["mean"]
        one = group[(group.n_operators == 1) & group.model.isin(BALKING)].set_index("model")
        best = one["mean"].idxmin()
        parts.append(f"{n} boats: FIFO {number(fifo.loc[1])} with one operator, "
                     f"{number(fifo.iloc[-1])} with {fifo.index[-1]}, {best} "
                     f"{number(one.loc[best, 'mean'])} with one")
    return f"""
    In this run ({run}), the idle time per boat and episode (time units) is, for
    {"; ".join(parts)}.
    """


def curve_text(curve: pd.DataFrame, run: str) -> str:
    """Per target and fleet, the operators FIFO needs and those the best balking policy
    needs.

    Parameters
    ----------
    curve : pandas.DataFrame
        `balking.studies.staffing.staffing_curve`'s table.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one list item per target.

    Raises
    ------
    ValueError
        If `curve` lacks a column.
    """
    check_frame(curve, ["factor", "target", "n_boats", "model", "operators", "most"], "curve")
    items = []
    for factor, rows in curve.groupby("factor", sort=False):
        parts = []
        for n, group in rows.groupby("n_boats"):
            g = group.set_index("model")
            fifo = _operators(g.loc["FIFO", "operators"], g.loc["FIFO", "most"])
            balking = g[g.index.isin(BALKING)]
            least = balking["operators"].min()
            if math.isnan(least):
                best = f"no balking policy with up to {int(balking['most'].max())}"
            else:
                who = ", ".join(balking.index[balking["operators"] == least])
                best = f"{who} {least:g}"
            parts.append(f"{n} boats: FIFO {fifo}, {best}")
        items.append(f"- under {number(rows['target'].iloc[0])} time units per boat "
                     f"({factor:g} times a boat's own service): " + "; ".join(parts))
    return f"In this run ({run}), the operators needed are\n\n" + "\n".join(items)


def worth_text(worth: pd.DataFrame, run: str) -> str:
    """Per fleet and staffing, what the best balking policy is worth in operators.

    Parameters
    ----------
    worth : pandas.DataFrame
        `balking.studies.staffing.operators_worth`'s table.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one list item per fleet.

    Raises
    ------
    ValueError
        If `worth` lacks a column.
    """
    check_frame(worth, ["n_boats", "n_operators", "policy", "worth", "ci_low", "ci_high",
                        "most"], "worth")
    items = []
    for n, group in worth[worth.policy != "exact optimum"].groupby("n_boats"):
        parts = []
        for row in group.itertuples():
            if math.isinf(row.worth) and row.worth > 0:
                low = ("in every resample" if row.ci_low >= row.most + 1 - row.n_operators
                       else f"the interval's low end {number(row.ci_low, 2)}")
                value = f"more than FIFO reaches with {row.most} operators ({low})"
            elif math.isinf(row.worth):
                value = "less than nothing (FIFO with one operator idles less)"
            else:
                value = (f"{number(row.worth, 2)} {interval(row.ci_low, row.ci_high, 2)} "
                         f"operators")
            parts.append(f"with {row.n_operators}, {row.policy} is worth {value}")
        items.append(f"- {n} boats: " + "; ".join(parts))
    return (f"In this run ({run}), the best balking policy, against FIFO with more "
            f"operators (95 % bootstrap intervals over seeds):\n\n" + "\n".join(items))


__all__ = ["idle_text", "curve_text", "worth_text"]
