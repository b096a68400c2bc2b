"""The test phase's models compared: mean and SEM of each metric over seeds, differences
between two models in units of their combined SEM (z), the paper's headline comparisons
as relative changes with their z, and rankings.

The seeds are the replications: `statistics` takes the per-seed means
(`balking.studies.experiments.per_seed`) and gives the SEM over seeds, with the SEM over
all episodes beside it for reference. z = (mean_a - mean_b) / hypot(sem_a, sem_b) treats
the two models' means as independent (they share the seeds, so it is conservative when
the models' per-seed values are positively correlated).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from ..model.checks import require
from .stats import check_frame, summary

METRICS = ("team_reward", "idle_time", "wait_time")
"""The metrics compared: team reward, idle time (service included) and waiting time
(service excluded), per episode."""

LEARNER_MODELS = ("TL", "IL-U", "IL-O")
PAPER_MODELS = ("FIFO", "SJF") + LEARNER_MODELS
"""The models of the paper's test phase."""

EXTRAS = ("Naor", "always-balk")
"""The models of the test phase beyond the paper."""

COMPARISONS = (
    ("C2 reward gain IL-O vs IL-U", "team_reward", "IL-O", "IL-U", "56 %", 1),
    ("C3 idle-time decrease IL-O vs IL-U", "idle_time", "IL-O", "IL-U", "40 %", -1),
    ("C3 waiting-time decrease IL-O vs IL-U", "wait_time", "IL-O", "IL-U", "40 %", -1),
    ("C1 idle-time decrease IL-O vs FIFO", "idle_time", "IL-O", "FIFO", "up to 68 %", -1),
    ("C6 idle-time decrease IL-O vs SJF", "idle_time", "IL-O", "SJF", "> 0", -1),
    ("C4 reward gain IL-O vs TL", "team_reward", "IL-O", "TL", "> 0", 1),
    ("C4 idle-time decrease IL-O vs TL", "idle_time", "IL-O", "TL", "> 0", -1),
)
"""The paper's headline comparisons: (claim, metric, model, reference, the paper's
figure, +1 for a gain or -1 for a decrease)."""

PAPER_FIGURES = {"C2 reward gain IL-O vs IL-U": 56, "C3 idle-time decrease IL-O vs IL-U": 40,
                 "C3 waiting-time decrease IL-O vs IL-U": 40,
                 "C1 idle-time decrease IL-O vs FIFO": 68}
"""The comparisons of `COMPARISONS` the paper quantifies, with its figure in %."""

STATISTICS_COLUMNS = ["model", "metric", "seeds", "mean", "sem", "sem_episodes"]


def statistics(seed_means: pd.DataFrame, frame: pd.DataFrame,
               metrics: Iterable[str] = METRICS) -> pd.DataFrame:
    """Per model and metric: the mean and SEM over seeds of the per-seed means, and the
    SEM over all episodes for reference.

    Parameters
    ----------
    seed_means : pandas.DataFrame
        Per-seed means of a test phase (`per_seed(frame)`): model, seed and `metrics`.
    frame : pandas.DataFrame
        The test phase, one row per (model, seed, episode).
    metrics : iterable of str
        The metrics (default `METRICS`).

    Returns
    -------
    pandas.DataFrame
        Columns `STATISTICS_COLUMNS`.

    Raises
    ------
    ValueError
        If a frame lacks a column.
    """
    metrics = tuple(metrics)
    over_seeds = summary(seed_means, by="model", metrics=metrics)[
        ["model", "metric", "n", "mean", "sem"]].rename(columns={"n": "seeds"})
    over_episodes = summary(frame, by="model", metrics=metrics)[
        ["model", "metric", "sem"]].rename(columns={"sem": "sem_episodes"})
    return over_seeds.merge(over_episodes, on=["model", "metric"])


def _check(stats: pd.DataFrame) -> pd.DataFrame:
    check_frame(stats, ["model", "metric", "mean", "sem"], "stats")
    return stats.set_index(["model", "metric"])


def wide(stats: pd.DataFrame, models: Iterable[str] = PAPER_MODELS + EXTRAS,
         metrics: Iterable[str] = METRICS) -> pd.DataFrame:
    """`statistics` one row per model: columns <metric>_mean, <metric>_sem and
    <metric>_sem_episodes for each metric, rows in the order of `models`.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    models, metrics : iterable of str
        The rows and the metrics shown.

    Returns
    -------
    pandas.DataFrame
        Indexed by model.

    Raises
    ------
    ValueError
        If `stats` lacks a column.
    """
    check_frame(stats, STATISTICS_COLUMNS, "stats")
    table = stats.pivot(index="model", columns="metric", values=["mean", "sem", "sem_episodes"])
    table.columns = [f"{m}_{v}" for v, m in table.columns]
    table = table[[f"{m}_{v}" for m in metrics for v in ("mean", "sem", "sem_episodes")]]
    return table.loc[list(models)]


def contrast(stats: pd.DataFrame, a: str, b: str, metric: str) -> tuple[float, float]:
    """The mean of `metric` of model `a` minus that of `b`, and that difference in units
    of their combined SEM over seeds (z).

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics` (model, metric, mean, sem).
    a, b : str
        Two models of `stats`.
    metric : str
        A metric of `stats`.

    Returns
    -------
    tuple of numpy.float64
        (difference, z).

    Raises
    ------
    ValueError
        If `stats` lacks a column, or (a, metric) or (b, metric) a row.

    Examples
    --------
    >>> stats = pd.DataFrame({"model": ["A", "B"], "metric": "x", "mean": [3.0, 1.0],
    ...                       "sem": [0.3, 0.4]})
    >>> difference, z = contrast(stats, "A", "B", "x")
    >>> print(difference, z)
    2.0 4.0
    """
    s = _check(stats)
    for model in (a, b):
        require((model, metric) in s.index, "model and metric", "a row of stats",
                (model, metric))
    (ma, sa), (mb, sb) = s.loc[(a, metric), ["mean", "sem"]], s.loc[(b, metric), ["mean", "sem"]]
    return ma - mb, (ma - mb) / np.hypot(sa, sb)


def comparisons(stats: pd.DataFrame) -> pd.DataFrame:
    """The paper's headline comparisons (`COMPARISONS`) in a test phase: the relative
    change in %, positive the paper's way (a gain, or a decrease), and its z, both
    rounded to one decimal.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`, holding IL-O, IL-U, TL, FIFO and SJF.

    Returns
    -------
    pandas.DataFrame
        Columns claim, paper (the paper's figure, as text), "ours %" and z.

    Raises
    ------
    ValueError
        If `stats` lacks a column or a model's row.
    """
    s = _check(stats)
    rows = []
    for claim, metric, a, b, paper, sign in COMPARISONS:
        difference, z = contrast(stats, a, b, metric)
        rows.append({"claim": claim, "paper": paper,
                     "ours %": round(100 * sign * difference / abs(s.loc[(b, metric), "mean"]), 1),
                     "z": round(sign * z, 1)})
    return pd.DataFrame(rows)


def ranking(stats: pd.DataFrame, metric: str, models: Iterable[str],
            highest_first: bool) -> tuple[list[str], str]:
    """`models` ordered by their mean `metric`.

    Parameters
    ----------
    stats : pandas.DataFrame
        The table of `statistics`.
    metric : str
        The metric ranked.
    models : iterable of str
        The models ranked.
    highest_first : bool
        Whether the largest mean comes first.

    Returns
    -------
    ranked : list of str
        The models in order.
    text : str
        The order in words: "IL-O > IL-U > TL" (highest first) or "IL-O < IL-U < TL".

    Raises
    ------
    ValueError
        If `stats` lacks a column.
    """
    check_frame(stats, ["model", "metric", "mean"], "stats")
    means = stats[stats.metric == metric].set_index("model")["mean"]
    ranked = sorted(models, key=means.get, reverse=highest_first)
    return ranked, (" > " if highest_first else " < ").join(ranked)


__all__ = ["METRICS", "LEARNER_MODELS", "PAPER_MODELS", "EXTRAS", "COMPARISONS",
           "PAPER_FIGURES", "STATISTICS_COLUMNS", "statistics", "wide", "contrast",
           "comparisons", "ranking"]
