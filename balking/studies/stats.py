"""Summaries of the runners' tables: means with standard errors and t intervals, paired
changes from a baseline, and smoothed learning curves."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd
from scipy import stats

from ..model.checks import check_int, check_real, require


def column_list(name: str, value, *, empty: bool = True) -> list[str]:
    """A column name or a sequence of them (an empty one only if `empty`), as a list."""
    if isinstance(value, str):
        return [value]
    ok = isinstance(value, Iterable) and not isinstance(value, bytes)
    names = list(value) if ok else []
    require(ok and all(isinstance(c, str) for c in names) and (empty or names), name,
             "a column name or a sequence of column names", value)
    return names


def check_frame(frame, columns, name: str = "frame") -> None:
    """TypeError unless `frame` is a DataFrame, ValueError unless it has `columns`."""
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"{name} must be a pandas DataFrame, got {type(frame).__name__}")
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{name} must have the column(s) {list(columns)}; it has no "
                         f"column(s) {missing}")


def _numeric(frame: pd.DataFrame, metrics: list[str], name: str = "metrics") -> None:
    """ValueError unless `metrics` is a non-empty list of numeric columns of `frame`."""
    check_frame(frame, metrics)
    require(len(metrics) >= 1
             and all(pd.api.types.is_numeric_dtype(frame[m]) for m in metrics),
             name, "a non-empty sequence of numeric columns of frame", metrics)


def summary(frame: pd.DataFrame, by: str | list[str], metrics=("team_reward", "idle_time"),
            level: float = 0.95) -> pd.DataFrame:
    """Per group of `by` and per metric: n, mean, standard error of the mean, t interval.

    Each row of `frame` counts as one observation (for a test phase, one episode).
    """
    check_real("level", level, 0.0, 1.0, what="a coverage", open_low=True, open_high=True)
    columns, metrics = column_list("by", by, empty=False), column_list("metrics", metrics)
    check_frame(frame, columns)
    _numeric(frame, metrics)
    rows = []
    for key, group in frame.groupby(by if isinstance(by, str) else columns, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        for m in metrics:
            x = group[m].to_numpy(float)
            n = len(x)
            mean = x.mean()
            sem = x.std(ddof=1) / np.sqrt(n) if n > 1 else np.nan
            half = stats.t.ppf(0.5 + level / 2, n - 1) * sem if n > 1 else np.nan
            rows.append((*key, m, n, mean, sem, mean - half, mean + half))
    return pd.DataFrame(rows, columns=[*columns, "metric", "n", "mean", "sem", "ci_low", "ci_high"])


def paired_change(frame: pd.DataFrame, condition: str, baseline,
                  metrics=("team_reward", "idle_time"), by: str | list[str] = ()
                  ) -> pd.DataFrame:
    """Per seed and group of `by`, each metric minus its value at `condition == baseline`
    in the same seed and group: one row per seed, group and other value of `condition`.

    `frame` holds one row per (group, condition, seed), e.g. per-seed means of a test
    phase; a seed without a baseline row is dropped. The changes are paired differences,
    so `summary` of them gives their mean and its standard error over seeds.
    """
    by, metrics = column_list("by", by), column_list("metrics", metrics)
    require(isinstance(condition, str), "condition", "a column name", condition)
    check_frame(frame, [*by, condition, "seed", *metrics])
    _numeric(frame, metrics)
    keys = [*by, "seed"]
    base = frame.loc[frame[condition] == baseline, [*keys, *metrics]]
    if base.empty:
        raise ValueError(f"baseline must be a value of {condition!r}, got {baseline!r}")
    if base.duplicated(keys).any():
        raise ValueError(f"frame must hold one row per {[*keys, condition]}")
    change = frame[frame[condition] != baseline].merge(base, on=keys,
                                                       suffixes=("", "_baseline"))
    for m in metrics:
        change[m] = change[m] - change.pop(f"{m}_baseline")
    return change


def moving_average(curves: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average along the last axis: the mean of episodes
    [i - window // 2, i + window - window // 2), clipped to the curve."""
    curves = np.asarray(curves)
    require(curves.ndim >= 1 and curves.dtype.kind in "iuf", "curves",
             "an array of numbers with at least one axis", curves)
    window = check_int("window", window, 1)
    n = curves.shape[-1]
    cum = np.concatenate([np.zeros(curves.shape[:-1] + (1,)), np.cumsum(curves, axis=-1)],
                         axis=-1)
    i = np.arange(n)
    lo, hi = np.maximum(i - window // 2, 0), np.minimum(i + window - window // 2, n)
    return (cum[..., hi] - cum[..., lo]) / (hi - lo)


def smoothed(frame: pd.DataFrame, metric: str = "team_reward", window: int = 50,
             by: str | list[str] = "policy") -> pd.DataFrame:
    """The rows of `frame` sorted by `by`, seed and episode, in the columns `by`, seed,
    episode and `metric`, with a column `smoothed`: `metric` smoothed by `moving_average`
    of `window` episodes within each seed (the per-seed curves that `learning_curve`
    averages)."""
    window = check_int("window", window, 1)
    by = column_list("by", by)
    require(isinstance(metric, str), "metric", "a column name", metric)
    keys = [*by, "seed", "episode"]
    check_frame(frame, keys)
    _numeric(frame, [metric], "metric")
    smooth = frame[list(dict.fromkeys([*keys, metric]))].sort_values(keys)
    smooth["smoothed"] = (smooth.groupby([*by, "seed"], sort=False)[metric]
                          .transform(lambda s: moving_average(s.to_numpy(float), window)))
    return smooth


def learning_curve(frame: pd.DataFrame, metric: str = "team_reward", window: int = 50,
                   by: str | list[str] = "policy") -> pd.DataFrame:
    """Mean over seeds of `metric` per episode, smoothed by `moving_average` of `window`
    episodes within each seed (`smoothed`), with the standard error over seeds."""
    smooth = smoothed(frame, metric, window, by)
    by = column_list("by", by)
    curve = (smooth.groupby([*by, "episode"], sort=False)["smoothed"]
             .agg(mean="mean", sem="sem", seeds="count").reset_index())
    return curve
