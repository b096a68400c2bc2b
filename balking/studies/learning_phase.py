"""The learning phase's summaries: the final level of each run, the episode by which a
mean learning curve makes a share of its rise, and the team reward around a change of
the service rate or of the event mix.

Every function takes a learning phase (one row per group, seed and episode, as `train`
and `balking.studies.experiments.rate_change` give it) and averages within each seed
first: the seeds are the replications.
"""

from __future__ import annotations

import pandas as pd

from ..model.checks import check_int, require
from .stats import check_frame, convergence_episode, summary


def final_levels(final: pd.DataFrame, by: str) -> pd.DataFrame:
    """Mean and SEM over seeds of the team reward per episode at the end of training.

    Parameters
    ----------
    final : pandas.DataFrame
        Per-seed means of the last episodes (`per_seed(frame, by, last=...)`).
    by : str
        The column of the groups (a model, or a run).

    Returns
    -------
    pandas.DataFrame
        Columns `by`, n (seeds), mean and sem, in the order of the groups of `final`.

    Raises
    ------
    ValueError
        If `final` lacks `by` or team_reward.
    """
    return summary(final, by=by, metrics=("team_reward",))[[by, "n", "mean", "sem"]]


def convergence(frame: pd.DataFrame, window: int, last: int, share: float,
                by: str = "policy") -> dict[str, int]:
    """Per group, the episode by which the mean learning curve over seeds makes `share`
    of its rise (`convergence_episode`: from its first 100 episodes to its last `last`,
    smoothed over `window`).

    Parameters
    ----------
    frame : pandas.DataFrame
        A learning phase: `by`, seed, episode, team_reward.
    window, last : int
        The smoothing window and the episodes of the final level.
    share : float
        The share of the rise, in (0, 1].
    by : str
        The column of the groups.

    Returns
    -------
    dict of str to int
        The episode of each group, in the order of the groups' names.

    Raises
    ------
    ValueError
        If `frame` lacks a column, or `window`, `last` or `share` is out of range.
    """
    check_frame(frame, [by, "seed", "episode", "team_reward"], "frame")
    mean_curves = frame.groupby([by, "episode"])["team_reward"].mean().unstack()
    return {name: int(convergence_episode(mean_curves.loc[name].to_numpy(), window,
                                          tail=last, share=share)[0])
            for name in mean_curves.index}


def phases(change_at: int, window: int, episodes: int, last: int
           ) -> dict[str, tuple[int, int]]:
    """Episodes [first, end) of the phases around a change at `change_at`: the `window`
    before it, the `window` after it, and the `last` of the run.

    Parameters
    ----------
    change_at : int
        The first episode of the change, in [1, episodes - 1].
    window : int
        Episodes of the phases either side of the change, at least 1.
    episodes : int
        The run's episodes.
    last : int
        Episodes of the final phase, in [1, episodes].

    Returns
    -------
    dict of str to tuple of int
        "before", "after" and "final".

    Raises
    ------
    ValueError
        If an argument is out of range.
    """
    episodes = check_int("episodes", episodes, 2)
    change_at = check_int("change_at", change_at, 1, episodes - 1)
    window, last = check_int("window", window, 1), check_int("last", last, 1, episodes)
    return {"before": (change_at - window, change_at), "after": (change_at, change_at + window),
            "final": (episodes - last, episodes)}


def around_change(frame: pd.DataFrame, by: str, periods: dict[str, tuple[int, int]]
                  ) -> pd.DataFrame:
    """Per group, mean and SEM over seeds of the team reward per episode in each of
    `periods`, of its jump (after - before) and of its later change (final - after).

    Parameters
    ----------
    frame : pandas.DataFrame
        A learning phase: `by`, seed, episode, team_reward.
    by : str
        The column of the groups (the runs).
    periods : dict of str to tuple of int
        The phases of `phases`: episodes [first, end) of "before", "after" and "final"
        (clipped to the run).

    Returns
    -------
    pandas.DataFrame
        Indexed by group, in the order of `frame`; columns ("mean" | "sem", metric) for
        the metrics before, after, final, jump and later.

    Raises
    ------
    ValueError
        If `frame` lacks a column or `periods` a phase.
    """
    check_frame(frame, [by, "seed", "episode", "team_reward"], "frame")
    require(set(periods) == {"before", "after", "final"}, "periods",
            "the phases 'before', 'after' and 'final'", periods)
    per_run = pd.DataFrame({
        phase: frame[frame["episode"].between(first, end - 1)]
        .groupby([by, "seed"], sort=False)["team_reward"].mean()
        for phase, (first, end) in periods.items()})
    per_run["jump"] = per_run["after"] - per_run["before"]
    per_run["later"] = per_run["final"] - per_run["after"]
    table = summary(per_run.reset_index(), by=by, metrics=[*periods, "jump", "later"])
    table = table.pivot(index=by, columns="metric", values=["mean", "sem"])
    return table.loc[list(frame[by].unique())]


__all__ = ["final_levels", "convergence", "phases", "around_change"]
