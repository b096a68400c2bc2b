"""The commentary of the test phase, worded from its tables.

Each function takes the tables of `balking.studies.contrasts` (`statistics` as `stats`,
`comparisons` indexed by claim as `ratios`) and `run`, the words that name the run
(`balking.report.notebook.run_parameters`), and returns the Markdown that
`balking.report.notebook.prose` renders.
"""

from __future__ import annotations

import pandas as pd

from ..agents.policies import naor_thresholds
from ..model.scenario import Scenario
from ..studies.contrasts import LEARNER_MODELS, PAPER_FIGURES, PAPER_MODELS, contrast, ranking
from ..studies.stats import check_frame
from .notebook import differs, number, percent, pm, versus


def shown(stats: pd.DataFrame, model: str, metric: str) -> str:
    """A model's mean ± SEM over seeds of `metric`, as the text quotes it.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    model, metric : str
        The row quoted.

    Returns
    -------
    str
        E.g. "-131.2 ± 1.4" (`pm`).

    Raises
    ------
    KeyError
        If `stats` has no row (model, metric).
    """
    return pm(*stats.set_index(["model", "metric"]).loc[(model, metric), ["mean", "sem"]])


def paper_order(ranked: list[str], figure: str) -> str:
    """Whether the learners' order is the paper's (IL-O, IL-U, TL) in one of its figures,
    in words.

    Parameters
    ----------
    ranked : list of str
        The learners in our order (`ranking`).
    figure : str
        The paper's figure, as the text names it ("reward", "waiting").

    Returns
    -------
    str
        "the paper's ordering in Fig. `reward`", or "not the paper's ordering (...)".

    Examples
    --------
    >>> paper_order(["IL-O", "IL-U", "TL"], "reward")
    "the paper's ordering in Fig. `reward`"
    """
    return (f"the paper's ordering in Fig. `{figure}`" if ranked == ["IL-O", "IL-U", "TL"]
            else f"not the paper's ordering (IL-O first, then IL-U, then TL) in Fig. `{figure}`")


def against(stats: pd.DataFrame, model: str, others, metric: str = "idle_time") -> str:
    """How one model's mean `metric` stands to each of `others`.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    model : str
        The model compared.
    others : iterable of str
        The models it is compared with.
    metric : str
        The metric, in time units (default the idle time).

    Returns
    -------
    str
        Per other model the difference in time units and its z, joined by "and": "3.1
        time units below FIFO (z = -2.2) and ...".

    Raises
    ------
    ValueError
        If `stats` lacks a column or a model's row of `metric` (as `contrast`).
    """
    parts = []
    for other in others:
        difference, z = contrast(stats, model, other, metric)
        parts.append(f"{differs(difference, unit=' time units')} {other} (z = {number(z)})")
    return " and ".join(parts)


def ratio_text(ratios: pd.DataFrame, claim: str) -> str:
    """One headline comparison and its z, with where it stands against the paper's
    figure (`PAPER_FIGURES`) when the paper gives one.

    Parameters
    ----------
    ratios : pandas.DataFrame
        The table of `comparisons`, indexed by claim.
    claim : str
        A claim of `COMPARISONS`.

    Returns
    -------
    str
        E.g. "8.6 % (z = 3.1, below the paper's 56 %)".

    Raises
    ------
    ValueError
        If `ratios` lacks a column ("ours %", "z").
    KeyError
        If `ratios` has no row `claim`.
    """
    check_frame(ratios, ["ours %", "z"], "ratios")
    value = ratios.loc[claim, "ours %"]
    paper = (f", {versus(value, PAPER_FIGURES[claim])} the paper's {PAPER_FIGURES[claim]} %"
             if claim in PAPER_FIGURES else "")
    return f"{percent(value)} (z = {number(ratios.loc[claim, 'z'])}{paper})"


def reward_text(stats: pd.DataFrame, ratios: pd.DataFrame, reading: str, run: str) -> str:
    """The learners' test reward, their order against the paper's, and IL-O's gain over
    IL-U against the paper's 56 %.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    ratios : pandas.DataFrame
        The table of `comparisons`, indexed by claim.
    reading : str
        The reading of the test phase.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `stats` lacks a column.
    KeyError
        If `ratios` lacks a headline comparison's row or its column "ours %".
    """
    ranked, order = ranking(stats, "team_reward", LEARNER_MODELS, highest_first=True)
    gain = ratios.loc["C2 reward gain IL-O vs IL-U", "ours %"]
    return f"""
    In this run ({run}), under the {reading} reading, the learners' test
    team reward per episode is {shown(stats, "IL-O", "team_reward")} for IL-O,
    {shown(stats, "IL-U", "team_reward")} for IL-U and {shown(stats, "TL", "team_reward")} for TL
    (mean ± SEM over seeds): {order}, {paper_order(ranked, "reward")}. IL-O's gain over IL-U is
    {percent(gain)}, {versus(gain, 56)} the paper's 56 % (see the ratios below).
    """


def idle_text(stats: pd.DataFrame, ratios: pd.DataFrame, run: str) -> str:
    """The learners' idle times, their order against the paper's, and IL-O's decrease
    from IL-U against the paper's 40 %.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    ratios : pandas.DataFrame
        The table of `comparisons`, indexed by claim.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `stats` lacks a column.
    KeyError
        If `ratios` lacks a headline comparison's row or its column "ours %".
    """
    ranked, order = ranking(stats, "idle_time", LEARNER_MODELS, highest_first=False)
    from_ilu = ratios.loc["C3 idle-time decrease IL-O vs IL-U", "ours %"]
    from_tl = ratios.loc["C4 idle-time decrease IL-O vs TL", "ours %"]
    return f"""
    In this run ({run}), IL-O's total idle time is
    {shown(stats, "IL-O", "idle_time")} time units per episode, {differs(-from_ilu, unit=" %")}
    IL-U's ({shown(stats, "IL-U", "idle_time")}) and {differs(-from_tl, unit=" %")} TL's
    ({shown(stats, "TL", "idle_time")}): {order}, {paper_order(ranked, "waiting")}. The decrease
    from IL-U, {percent(from_ilu)}, is {versus(from_ilu, 40)} the paper's 40 %
    ({percent(ratios.loc["C3 waiting-time decrease IL-O vs IL-U", "ours %"])} if "waiting time"
    means idle time without service).
    """


def queues_text(stats: pd.DataFrame, ratios: pd.DataFrame, scenario: Scenario, run: str) -> str:
    """Every model's idle time: the longest of the paper's models, the learners against
    FIFO and SJF (z <= -2 against both: "balking lowers idle time"), Naor's thresholds
    and always-balk against FIFO.

    Parameters
    ----------
    stats, ratios : pandas.DataFrame
        The tables of `statistics` and `comparisons` (by claim).
    scenario : Scenario
        The scenario of the test phase (its Naor thresholds and repair factor are named).
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    KeyError
        If `stats` lacks a model of the test phase (the paper's, Naor, always-balk) or
        `ratios` the C1 comparison.
    """
    idle = stats[stats.metric == "idle_time"].set_index("model")["mean"]
    worst = idle.loc[list(PAPER_MODELS)].idxmax()
    lower_than_both = [m for m in LEARNER_MODELS
                       if all(contrast(stats, m, base, "idle_time")[1] <= -2
                              for base in ("FIFO", "SJF"))]
    naor_best = idle["Naor"] < idle.loc[list(LEARNER_MODELS)].min()
    balk_vs_fifo = idle["always-balk"] - idle["FIFO"]
    if balk_vs_fifo < 0:
        why = (f": with a repair {scenario.repair_factor:g} times as long as a service [choice], "
               "the failures that balking causes cost less idle time than queueing every request")
    else:
        why = ""
    where = "as in the paper" if worst == "FIFO" else "where the paper has FIFO without balking"
    lower = ", ".join(lower_than_both) if lower_than_both else "none of the learners"
    return rf"""
    In this run ({run}), {worst} has the longest idle time of the paper's
    models ({shown(stats, worst, "idle_time")}), {where}. Against FIFO and SJF, $z$ being the
    difference in units of the combined SEM over seeds, TL is {against(stats, "TL", ("FIFO", "SJF"))};
    IL-U is {against(stats, "IL-U", ("FIFO", "SJF"))}; IL-O is
    {against(stats, "IL-O", ("FIFO", "SJF"))}. So "balking lowers idle time below FIFO and SJF"
    ($z \le -2$ against both) holds for {lower}. IL-O's idle time
    is {differs(-ratios.loc["C1 idle-time decrease IL-O vs FIFO", "ours %"], unit=" %")} FIFO's
    (the paper: up to 68 % below). Beyond the paper, Naor's thresholds read off the reward
    ({", ".join(map(str, naor_thresholds(scenario)))} per event type) give
    {shown(stats, "Naor", "idle_time")}, {"below" if naor_best else "not below"} every learner's
    idle time. Always-balk's ({shown(stats, "always-balk", "idle_time")}) is
    {differs(balk_vs_fifo, unit=" time units")} FIFO's{why}.
    """


C4 = ("C4 reward gain IL-O vs TL", "C4 idle-time decrease IL-O vs TL")


def ratios_text(ratios: pd.DataFrame, reading: str, run: str) -> str:
    """How many comparisons go the paper's way with z >= 2, each headline comparison
    with its z, and whether C4 (IL-O better than TL in reward and idle time) holds.

    Parameters
    ----------
    ratios : pandas.DataFrame
        The table of `comparisons`, indexed by claim.
    reading : str
        The reading of the test phase.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    KeyError, ValueError
        If `ratios` lacks a column ("ours %", "z") or a headline comparison's row.
    """
    favour = int((ratios["z"] >= 2).sum())
    c4 = "holds" if (ratios.loc[list(C4), "z"] >= 2).all() else "does not hold with z ≥ 2 in both"
    return rf"""
    In this run ({run}), under the {reading} reading, {favour} of the
    {len(ratios)} comparisons go the paper's way with $z \ge 2$ (smallest $z$
    {number(ratios["z"].min())}). IL-O's reward gain over IL-U is
    {ratio_text(ratios, "C2 reward gain IL-O vs IL-U")}; its idle-time decrease from IL-U is
    {ratio_text(ratios, "C3 idle-time decrease IL-O vs IL-U")} and, on the waiting time without
    service, {ratio_text(ratios, "C3 waiting-time decrease IL-O vs IL-U")}; from FIFO it is
    {ratio_text(ratios, "C1 idle-time decrease IL-O vs FIFO")}. Against TL, IL-O's reward gain is
    {ratio_text(ratios, "C4 reward gain IL-O vs TL")} and its idle-time decrease
    {ratio_text(ratios, "C4 idle-time decrease IL-O vs TL")}: the paper's C4 (IL-O better than TL
    in both) {c4} here.
    """


IDLE_CLAIMS = ("C3 idle-time decrease IL-O vs IL-U", "C1 idle-time decrease IL-O vs FIFO")
"""The comparisons whose paper figures (40 %, 68 %) `other_reading_text` checks."""


def other_reading_text(stats_other: pd.DataFrame, ratios: pd.DataFrame,
                       other: pd.DataFrame, reading: str, other_reading: str,
                       scenario_other: Scenario, run: str) -> str:
    """The other reading's headline comparisons beside this one's, Naor's thresholds
    against IL-O (within 2 combined SEMs?), and under which readings the paper's
    idle-time figures are reached.

    Parameters
    ----------
    stats_other : pandas.DataFrame
        `statistics` of the other reading's test phase.
    ratios, other : pandas.DataFrame
        `comparisons` (by claim) of this reading and of the other.
    reading, other_reading : str
        The two readings.
    scenario_other : Scenario
        The other reading's scenario.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `stats_other` lacks Naor's or IL-O's rows (as `contrast`).
    KeyError
        If `ratios` or `other` lacks a headline comparison.
    """
    naor_vs_ilo = {metric: contrast(stats_other, "Naor", "IL-O", metric)[1]
                   for metric in ("team_reward", "idle_time")}
    match = all(abs(z) < 2 for z in naor_vs_ilo.values())
    reached = [r for r, table in ((reading, ratios), (other_reading, other))
               if any(table.loc[claim, "ours %"] >= PAPER_FIGURES[claim] for claim in IDLE_CLAIMS)]
    naor = ("match IL-O's results within" if match
            else "differ from IL-O's results by more than")
    both = "both reward and idle time" if match else "reward or idle time"
    readings = f"{' and '.join(reached) if reached else 'neither'} reading{'s' if len(reached) > 1 else ''}"
    return f"""
    In this run ({run}), under the {other_reading} reading IL-O's reward
    gain over IL-U is {ratio_text(other, "C2 reward gain IL-O vs IL-U")}, against
    {percent(ratios.loc["C2 reward gain IL-O vs IL-U", "ours %"])} under the {reading} reading;
    its idle-time decreases are {ratio_text(other, "C3 idle-time decrease IL-O vs IL-U")} from
    IL-U and {ratio_text(other, "C1 idle-time decrease IL-O vs FIFO")} from FIFO, and from SJF
    {ratio_text(other, "C6 idle-time decrease IL-O vs SJF")}. Naor's thresholds
    ({", ".join(map(str, naor_thresholds(scenario_other)))}) {naor} 2 combined SEMs in {both}
    ($z$ = {number(naor_vs_ilo["team_reward"])} and {number(naor_vs_ilo["idle_time"])}, Naor
    minus IL-O). The paper's idle-time figures (40 % from IL-U, up to 68 % from FIFO) are
    reached under {readings}.
    """


__all__ = ["shown", "paper_order", "against", "ratio_text", "reward_text", "idle_text",
           "queues_text", "ratios_text", "IDLE_CLAIMS", "other_reading_text", "C4"]
