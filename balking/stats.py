"""Summaries of the runners' tables: means with standard errors and t intervals, paired
changes from a baseline, and smoothed learning curves."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats


def summary(frame: pd.DataFrame, by: str | list[str], metrics=("team_reward", "idle_time"),
            level: float = 0.95) -> pd.DataFrame:
    """Per group of `by` and per metric: n, mean, standard error of the mean, t interval.

    Each row of `frame` counts as one observation (for a test phase, one episode).
    """
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    rows = []
    for key, group in frame.groupby(by, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        for m in metrics:
            x = group[m].to_numpy(float)
            n = len(x)
            mean = x.mean()
            sem = x.std(ddof=1) / np.sqrt(n) if n > 1 else np.nan
            half = stats.t.ppf(0.5 + level / 2, n - 1) * sem if n > 1 else np.nan
            rows.append((*key, m, n, mean, sem, mean - half, mean + half))
    by = [by] if isinstance(by, str) else list(by)
    return pd.DataFrame(rows, columns=[*by, "metric", "n", "mean", "sem", "ci_low", "ci_high"])


def paired_change(frame: pd.DataFrame, condition: str, baseline,
                  metrics=("team_reward", "idle_time"), by: str | list[str] = ()
                  ) -> pd.DataFrame:
    """Per seed and group of `by`, each metric minus its value at `condition == baseline`
    in the same seed and group: one row per seed, group and other value of `condition`.

    `frame` holds one row per (group, condition, seed), e.g. per-seed means of a test
    phase; a seed without a baseline row is dropped. The changes are paired differences,
    so `summary` of them gives their mean and its standard error over seeds.
    """
    by = [by] if isinstance(by, str) else list(by)
    missing = [c for c in (*by, condition, "seed", *metrics) if c not in frame.columns]
    if missing:
        raise ValueError(f"frame has no column(s) {missing}")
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
    n = curves.shape[-1]
    cum = np.concatenate([np.zeros(curves.shape[:-1] + (1,)), np.cumsum(curves, axis=-1)],
                         axis=-1)
    i = np.arange(n)
    lo, hi = np.maximum(i - window // 2, 0), np.minimum(i + window - window // 2, n)
    return (cum[..., hi] - cum[..., lo]) / (hi - lo)



def learning_curve(frame: pd.DataFrame, metric: str = "team_reward", window: int = 50,
                   by: str | list[str] = "policy") -> pd.DataFrame:
    """Mean over seeds of `metric` per episode, smoothed by `moving_average` of `window`
    episodes within each seed, with the standard error over seeds."""
    if not isinstance(window, (int, np.integer)) or window < 1:
        raise ValueError(f"window must be an integer >= 1, got {window!r}")
    by = [by] if isinstance(by, str) else list(by)
    smooth = frame.sort_values([*by, "seed", "episode"]).copy()
    smooth["smoothed"] = (smooth.groupby([*by, "seed"], sort=False)[metric]
                          .transform(lambda s: moving_average(s.to_numpy(float), window)))
    curve = (smooth.groupby([*by, "episode"], sort=False)["smoothed"]
             .agg(mean="mean", sem="sem", seeds="count").reset_index())
    return curve
