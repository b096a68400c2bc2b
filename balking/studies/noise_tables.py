"""The noise test's tables: each model's level at every noise level on lam and mu, its
paired change from the noise-free test, and IL-O's idle time against FIFO's beside the
growth of the mean service time that the noise itself causes.

The seeds are the replications: per-seed means (`per_seed`), changes paired by seed
(`paired_change`), summaries over seeds (`summary`).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from ..model.checks import check_real
from .experiments import per_seed
from .stats import check_frame, paired_change, summary

METRICS = ("team_reward", "idle_time")
"""The metrics of the noise test's tables."""

def noise_table(frame: pd.DataFrame, metrics: Iterable[str] = METRICS
                ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per model, noise level and metric: the mean and SEM over seeds, the paired change
    from noise 0 with its SEM, z = change / change_sem and the change in % of the
    noise-free mean.

    Parameters
    ----------
    frame : pandas.DataFrame
        A noise test (`noise_test`): model, noise, seed, episode and `metrics`, holding
        noise 0.
    metrics : iterable of str
        The metrics (default team reward and idle time).

    Returns
    -------
    by_seed : pandas.DataFrame
        Per-seed means, rows by model, noise and seed.
    table : pandas.DataFrame
        Columns model, noise, metric, seeds, mean, sem, change, change_sem, z, change %
        (change NaN at noise 0), rows by model, then noise.

    Raises
    ------
    ValueError
        If `frame` lacks a column or noise 0.
    """
    metrics = tuple(metrics)
    check_frame(frame, ["model", "noise", "seed", *metrics], "frame")
    by_seed = per_seed(frame, ["model", "noise"]).sort_values(["model", "noise", "seed"])
    change = paired_change(by_seed, "noise", 0.0, metrics, by="model")
    level = summary(by_seed, by=["model", "noise"], metrics=metrics)
    delta = summary(change, by=["model", "noise"], metrics=metrics)
    table = level[["model", "noise", "metric", "n", "mean", "sem"]].rename(columns={"n": "seeds"})
    table = table.merge(delta[["model", "noise", "metric", "mean", "sem"]]
                        .rename(columns={"mean": "change", "sem": "change_sem"}),
                        on=["model", "noise", "metric"], how="left")
    main_mean = level.loc[level.noise == 0.0, ["model", "metric", "mean"]]
    table = table.merge(main_mean.rename(columns={"mean": "main"}), on=["model", "metric"])
    table["z"] = table["change"] / table["change_sem"]
    table["change %"] = 100 * table["change"] / table.pop("main").abs()
    return by_seed, table


def service_time_factor(a: float) -> float:
    """How much longer a service is on average under uniform noise ±a on its rate: the
    mean of 1 / (1 + U(-a, a)), log((1 + a) / (1 - a)) / (2a), and 1 at a = 0.

    Parameters
    ----------
    a : float
        The noise's half-width, in [0, 1).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If `a` is not in [0, 1).

    Examples
    --------
    >>> print(round(service_time_factor(0.5), 4))
    1.0986
    """
    check_real("a", a, 0.0, 1.0, what="a noise half-width", open_high=True)
    return np.log((1 + a) / (1 - a)) / (2 * a) if a else 1.0


def idle_against_fifo(table: pd.DataFrame) -> pd.DataFrame:
    """Per noise level, the mean idle time of IL-O and of FIFO, IL-O's decrease from FIFO
    in %, and the factor of the mean service time (`service_time_factor`).

    Parameters
    ----------
    table : pandas.DataFrame
        The table of `noise_table`, holding IL-O and FIFO.

    Returns
    -------
    pandas.DataFrame
        Indexed by noise; columns FIFO, IL-O, "IL-O decrease vs FIFO %", "service time
        factor".

    Raises
    ------
    ValueError
        If `table` lacks a column.
    """
    check_frame(table, ["model", "noise", "metric", "mean"], "table")
    out = table[table.metric == "idle_time"].pivot(index="noise", columns="model", values="mean")
    out["IL-O decrease vs FIFO %"] = 100 * (1 - out["IL-O"] / out["FIFO"])
    out["service time factor"] = [service_time_factor(a) for a in out.index]
    return out


__all__ = ["METRICS", "noise_table", "service_time_factor", "idle_against_fifo"]
