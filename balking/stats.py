"""Summaries of the runners' tables: means with standard errors and t intervals, and
smoothed learning curves."""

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


def learning_curve(frame: pd.DataFrame, metric: str = "team_reward", window: int = 50,
                   by: str | list[str] = "policy") -> pd.DataFrame:
    """Mean over seeds of `metric` per episode, smoothed by a centred moving average of
    `window` episodes within each seed, with the standard error over seeds."""
    if not isinstance(window, (int, np.integer)) or window < 1:
        raise ValueError(f"window must be an integer >= 1, got {window!r}")
    by = [by] if isinstance(by, str) else list(by)
    smooth = frame.sort_values([*by, "seed", "episode"]).copy()
    smooth["smoothed"] = (smooth.groupby([*by, "seed"], sort=False)[metric]
                          .transform(lambda s: s.rolling(window, center=True,
                                                         min_periods=1).mean()))
    curve = (smooth.groupby([*by, "episode"], sort=False)["smoothed"]
             .agg(mean="mean", sem="sem", seeds="count").reset_index())
    return curve
