"""The commentary of the learning phase, worded from its tables.

Each function takes the tables of `balking.studies.learning_phase` and `run`, the words
that name the run (`balking.report.notebook.run_parameters`), and returns the Markdown
that `balking.report.notebook.prose` renders.
"""

from __future__ import annotations

import pandas as pd

from ..model.scenario import Scenario
from .notebook import number, percent, pm, versus


def change_pm(table: pd.DataFrame, name: str, metric: str) -> str:
    """Mean ± SEM of `metric` for one group of an `around_change` table.

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `balking.studies.learning_phase.around_change`: indexed by group,
        columns ("mean", metric) and ("sem", metric).
    name : str
        The group (a row of `table`).
    metric : str
        The metric.

    Returns
    -------
    str
        E.g. "-131.2 ± 1.4" (`balking.report.notebook.pm`).

    Raises
    ------
    KeyError
        If `table` has no row `name` or no columns of `metric`.
    """
    return pm(table.loc[name, ("mean", metric)], table.loc[name, ("sem", metric)])


def convergence_text(levels: pd.DataFrame, curve: pd.DataFrame,
                     reached: tuple[dict[str, int], dict[str, int]], seeds: int, episodes: int,
                     window: int, last: int, run: str) -> str:
    """The learners' final levels, their convergence episodes (C5's "much faster": IL-O's
    at most half TL's), IL-O against IL-U, and C5's "similar team reward" (within 5 %).

    Parameters
    ----------
    levels : pandas.DataFrame
        `final_levels` indexed by model.
    curve : pandas.DataFrame
        `learning_curve` by policy (policy, episode, mean).
    reached : tuple of two dicts of str to int
        `convergence` at shares 0.5 and 0.95: the episode by which each learner's curve
        makes half, and 95 %, of its rise.
    seeds, episodes, window, last : int
        The run's seeds, learning episodes, smoothing window and final episodes.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    KeyError
        If `levels`, `curve` or `reached` lacks a learner (TL, IL-U, IL-O).
    """
    half, converged = reached
    speed = converged["IL-O"] / max(converged["TL"], 1)
    smooth = curve.pivot(index="episode", columns="policy", values="mean")
    behind = smooth.index[smooth["IL-O"] <= smooth["IL-U"]]
    if len(behind) == 0:
        above_ilu = "lies above IL-U's throughout"
    elif behind.max() < smooth.index.max():
        above_ilu = f"lies above IL-U's from episode {behind.max() + 1} on"
    else:
        above_ilu = "ends below IL-U's"
    final = levels["mean"]
    ilo_tl = final["IL-O"] - final["TL"]
    similar = abs(ilo_tl) <= 0.05 * abs(final["TL"])
    return f"""
    In this run ({run}), over the last {last} episodes IL-O earns
    {pm(*levels.loc["IL-O", ["mean", "sem"]])} per episode, IL-U
    {pm(*levels.loc["IL-U", ["mean", "sem"]])} and TL {pm(*levels.loc["TL", ["mean", "sem"]])}
    (mean ± SEM over the {seeds} runs). The mean curve over runs makes half of its rise (from
    its first 100 episodes to its last {last}, smoothed over {window}) by episode {half["IL-O"]}
    for IL-O, {half["IL-U"]} for IL-U and {half["TL"]} for TL, and 95 % of it by episode
    {converged["IL-O"]}, {converged["IL-U"]} and {converged["TL"]}:
    IL-O's convergence episode is {number(speed, 2)} times TL's, so the paper's "the
    convergence rate of IL-O is much faster than the TL" {"holds" if speed <= 0.5 else
    "does not hold"} here by the rule of claim C5 (at most half). IL-O's smoothed curve
    {above_ilu}, and its final level is {number(abs(final["IL-O"] - final["IL-U"]))}
    {versus(final["IL-O"], final["IL-U"])} IL-U's: the effect of observing the queue. TL's
    smoothed curve goes from {number(smooth["TL"].iloc[0])} at the start to
    {number(smooth["TL"].iloc[-1])} at the end, and its final level is {number(abs(ilo_tl))}
    {versus(final["TL"], final["IL-O"])} IL-O's ({percent(100 * abs(ilo_tl) / abs(final["TL"]))}
    of TL's): "they both reach a similar team reward" {"holds" if similar else "does not hold"}
    within {episodes} episodes by C5's size criterion (within 5 %).
    """


def rate_change_text(changes: pd.DataFrame, labels: dict[float, str], unchanged: str,
                     scenario: Scenario, change_at: int, window: int, last: int,
                     run: str) -> str:
    """The jump of the team reward when the service rate changes, against the paper's
    rise for a faster operator and drop for a slower one, and its later change.

    Parameters
    ----------
    changes : pandas.DataFrame
        `around_change` by run.
    labels : dict of float to str
        The run of each changed service rate, by rate.
    unchanged : str
        The unchanged run.
    scenario : Scenario
        The scenario before the change (its mu and reading).
    change_at, window, last : int
        The change's episode, the phases' width and the final episodes.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    KeyError
        If `changes` lacks a run of `labels` or `unchanged`.
    """
    jumps = [f"{change_pm(changes, labels[m], 'jump')} for μ = {m}, a "
             f"{'rise' if changes.loc[labels[m], ('mean', 'jump')] > 0 else 'drop'}"
             for m in labels]
    as_paper = all((changes.loc[labels[m], ("mean", "jump")] > 0) == (m > scenario.mu)
                   for m in labels if m != scenario.mu)
    if scenario.reading == "literal":
        why = ("In the literal reading the cost of a join and the penalty of a failure both "
               "scale with $1/\\mu$, so a faster operator raises the reward directly, besides "
               "shortening the queue.")
    else:
        why = ("In the rates reading the cost of a join and the penalty of a failure both scale "
               "with $\\mu$, so a faster operator lowers the reward directly, against the "
               "shorter queue it gives.")
    later = ", ".join(f"{change_pm(changes, labels[m], 'later')} for μ = {m}" for m in labels)
    follows = "so does this run" if as_paper else "this run does not"
    return f"""
    In this run ({run}), from the {window} episodes before episode
    {change_at} to the {window} after, the team reward per episode changes (mean ± SEM over
    runs) by {"; by ".join(jumps)}. The paper shows a sudden rise when the operator
    becomes faster and a drop when it becomes slower: {follows}. {why} The centred
    {window}-episode average moves from one level to the other between episodes
    {change_at - (window - window // 2)} and {change_at + window // 2}. From the {window}
    episodes after the change to the last {last}, the reward changes by {later}, against
    {change_pm(changes, unchanged, 'later')} for the unchanged run over the same episodes.
    """


def mix_change_text(levels: pd.DataFrame, changes: pd.DataFrame, labels: dict[float, str],
                    unchanged: str, scenario: Scenario, window: int, last: int,
                    run: str) -> str:
    """The final levels under each share of E1 events, whether the reward falls as the
    share grows (the paper's statement), and the later change after the change of mix.

    Parameters
    ----------
    levels : pandas.DataFrame
        `final_levels` indexed by run.
    changes : pandas.DataFrame
        `around_change` by run.
    labels : dict of float to str
        The run of each share of E1, by share.
    unchanged : str
        The unchanged run.
    scenario : Scenario
        The scenario before the change (its failure probabilities).
    window, last : int
        The phases' width and the final episodes.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    KeyError
        If `levels` or `changes` lacks a run of `labels` or `unchanged`.
    """
    names = [labels[p] for p in sorted(labels)]
    ordered = all(a > b for a, b in zip(levels.loc[names, "mean"], levels.loc[names, "mean"][1:]))
    if ordered:
        order_text = ("The larger the share of E1 events, the lower the reward, as the paper "
                      'states ("as there are more $E_1$, the system will gain less reward").')
    else:
        order_text = ("The reward does not fall steadily as the share of E1 grows, unlike the "
                      'paper\'s "as there are more $E_1$, the system will gain less reward".')
    most = max(names, key=lambda n: abs(changes.loc[n, ("mean", "later")]))
    level_words = ", ".join(f"{pm(*levels.loc[n, ['mean', 'sem']])} for {n}" for n in names)
    later = ", ".join(f"{change_pm(changes, n, 'later')} for {n}" for n in names)
    return f"""
    In this run ({run}), over the last {last} episodes the team reward per
    episode is {level_words}
    (mean ± SEM over runs), against {pm(*levels.loc[unchanged, ["mean", "sem"]])}
    for the unchanged mix. E1 is the event type most likely to fail when a boat balks
    (probability {scenario.p_fail[0]}, against {", ".join(map(str, scenario.p_fail[1:]))}).
    {order_text} From the {window} episodes after the change to the last {last}, the reward
    changes by {later}, the most
    for {most}, as IL-O re-learns; the unchanged mix changes by
    {change_pm(changes, unchanged, "later")} over the same episodes.
    """


__all__ = ["change_pm", "convergence_text", "rate_change_text", "mix_change_text"]
