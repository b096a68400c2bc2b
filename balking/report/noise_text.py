"""The commentary of the noise test, worded from its tables.

Each function takes the tables of `balking.studies.noise_tables` and `run`, the words that
name the run (`balking.report.notebook.run_parameters`), and returns the Markdown that
`balking.report.notebook.prose` renders.
"""

from __future__ import annotations

import pandas as pd

from ..studies.stats import check_frame
from .notebook import number, percent, pm


def _noisy(table: pd.DataFrame, metric: str, model: str) -> pd.DataFrame:
    """The rows of a `noise_table` for `metric` and `model` at the noise levels above 0,
    indexed by noise."""
    check_frame(table, ["model", "noise", "metric"], "table")
    rows = table[(table.metric == metric) & (table.model == model) & (table.noise > 0)]
    return rows.set_index("noise")


def levels_text(levels) -> str:
    """Noise levels in words.

    Parameters
    ----------
    levels : sequence of float
        Noise levels, as shares (0.1 for 10 %).

    Returns
    -------
    str
        The levels in % ("10, 30 %"), or "no level" if there is none.

    Examples
    --------
    >>> levels_text([0.1, 0.3]), levels_text([])
    ('10, 30 %', 'no level')
    """
    return ", ".join(f"{100 * a:g}" for a in levels) + " %" if len(levels) else "no level"


def _change_text(rows: pd.DataFrame, a: float) -> str:
    """The paired change at noise `a` of `_noisy` rows: "a = 40 % (2.8 ± 1.3, 2.1 %, z = 2.2)"."""
    row = rows.loc[a]
    return (f"a = {100 * a:g} % ({pm(row['change'], row['change_sem'])}, "
            f"{percent(row['change %'])}, z = {number(row['z'])})")


def _main_level(table: pd.DataFrame, metric: str) -> str:
    """IL-O's noise-free mean ± SEM of `metric`."""
    row = table[(table.metric == metric) & (table.model == "IL-O") & (table.noise == 0.0)]
    return pm(row["mean"].iloc[0], row["sem"].iloc[0])


def reward_text(table: pd.DataFrame, run: str) -> str:
    """IL-O's noise-free team reward, the levels at which its paired change (and FIFO's)
    reaches |z| >= 2, and its largest change.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `noise_table`.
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
    ilo, fifo = _noisy(table, "team_reward", "IL-O"), _noisy(table, "team_reward", "FIFO")
    if ilo.empty:
        moves = "This run tests no noise level above 0."
    else:
        largest = ilo["change"].abs().idxmax()
        moves = (f"Its paired change from noise-free reaches $|z| \\ge 2$ at "
                 f"{levels_text(ilo.index[ilo['z'].abs() >= 2])}; the largest change is at "
                 f"{_change_text(ilo, largest)}. FIFO's reward reaches $|z| \\ge 2$ at "
                 f"{levels_text(fifo.index[fifo['z'].abs() >= 2])} (largest $|z|$ "
                 f"{number(fifo['z'].abs().max())}).")
    return f"""
    In this run ({run}), IL-O's team reward per episode is
    {_main_level(table, "team_reward")} without noise. {moves} The reward uses the nominal
    lam_bar and mu_bar, so it feels the noise only through the queue sizes seen and the
    failures: it is a weak test of robustness, and the idle time below is the telling one.
    """


def idle_text(table: pd.DataFrame, against: pd.DataFrame, run: str) -> str:
    """IL-O's noise-free idle time, up to which level it stays within 2 SEMs of it, the
    levels where its paired change reaches |z| >= 2, FIFO's change at the top level,
    IL-O's decrease from FIFO across the levels, and the service time's own growth.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `noise_table`.
    against : pandas.DataFrame
        The table of `idle_against_fifo`.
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
    ilo, fifo = _noisy(table, "idle_time", "IL-O"), _noisy(table, "idle_time", "FIFO")
    decrease = against["IL-O decrease vs FIFO %"]
    span = (percent(decrease.iloc[0]) if len(decrease) == 1
            else f"{percent(decrease.min())} to {percent(decrease.max())}")
    if (decrease > 0).all():
        against_fifo = f"IL-O's idle time is {span} below FIFO's"
    else:
        against_fifo = f"IL-O's idle-time decrease from FIFO is {span} (negative: above FIFO's)"
    if ilo.empty:
        text = f"This run tests no noise level above 0; {against_fifo}."
    else:
        risen = ilo.index[ilo["z"].abs() >= 2]
        calm = [a for a in ilo.index if not len(risen) or a < risen.min()]
        stays = (f"it stays within 2 SEMs of that up to a = {100 * max(calm):g} %" if calm
                 else "it leaves 2 SEMs of that at the lowest level")
        rises = ("; its paired change reaches $|z| \\ge 2$ at "
                 + "; ".join(_change_text(ilo, a) for a in risen) if len(risen) else
                 "; its paired change stays below $|z|$ = 2 at every level")
        keeps = ("IL-O copes with the noise in this sense: the policy learned without noise "
                 "keeps its advantage over not balking at every level." if (decrease > 0).all()
                 else "At some levels the policy learned without noise loses its advantage "
                 "over not balking.")
        top = ilo.index.max()
        text = (f"{stays}{rises}. FIFO's idle time changes at {_change_text(fifo, top)}, and "
                f"{against_fifo} across the levels. {keeps} Part of any rise is the mean "
                f"service time itself, which grows by "
                f"{percent(100 * (against.loc[top, 'service time factor'] - 1))} at "
                f"a = {100 * top:g} % and which no policy can avoid.")
    return f"""
    In this run ({run}), IL-O's idle time is {_main_level(table, "idle_time")} time
    units per episode without noise; {text}
    """


__all__ = ["levels_text", "reward_text", "idle_text"]
