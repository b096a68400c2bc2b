"""Summaries of the runners' tables: means with standard errors and t intervals, paired
changes from a baseline, smoothed learning curves and when they converge, and the
percentile bootstrap over seeds of the claims' ratios.

The seeds are the independent replications. `bootstrap` resamples them with replacement,
the same resample for every column (the models share the seeds), and computes a ratio
(`percent_decrease`, `percent_gain`) within each resample."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
import pandas as pd
from scipy import stats

from ..model.checks import as_floats, check_int, check_memory, check_real, require


def column_list(name: str, value, *, empty: bool = True) -> list[str]:
    """A column name or a sequence of them, as a list.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : str or iterable of str
        One column name or several.
    empty : bool, default True
        Whether an empty sequence is allowed.

    Returns
    -------
    list of str
        The names.

    Raises
    ------
    ValueError
        If `value` is not a name or an iterable of names (or is empty when not `empty`).

    Examples
    --------
    >>> column_list("by", "policy"), column_list("by", ("policy", "seed"))
    (['policy'], ['policy', 'seed'])
    """
    if isinstance(value, str):
        return [value]
    ok = isinstance(value, Iterable) and not isinstance(value, bytes)
    names = list(value) if ok else []
    require(ok and all(isinstance(c, str) for c in names) and (empty or names), name,
             "a column name or a sequence of column names", value)
    return names


def check_frame(frame, columns, name: str = "frame") -> None:
    """Check that `frame` is a DataFrame with `columns`.

    Parameters
    ----------
    frame : object
        The value to check.
    columns : sequence of str
        The columns it must have.
    name : str, default "frame"
        The argument's name, for the message.

    Raises
    ------
    TypeError
        If `frame` is not a pandas DataFrame.
    ValueError
        If it lacks some of `columns` (the message names them).
    """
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


def standard_error(x) -> float:
    """The standard error of the mean of `x`.

    Parameters
    ----------
    x : numpy.ndarray or pandas.Series
        The values (a Series skips its missing ones, as its `std` does).

    Returns
    -------
    float
        Their sample standard deviation (ddof 1) over the square root of their count; NaN
        for fewer than two values.

    Examples
    --------
    >>> float(standard_error(np.array([1.0, 2.0, 3.0, 4.0])))
    0.6454972243679028
    """
    return x.std(ddof=1) / np.sqrt(len(x)) if len(x) > 1 else np.nan


def t_half_width(x, level: float) -> float:
    """The half-width of Student's t interval of coverage `level` around the mean of `x`.

    Parameters
    ----------
    x : numpy.ndarray or pandas.Series
        At least two values.
    level : float
        The coverage, in (0, 1).

    Returns
    -------
    float
        t_{(1 + level) / 2, n - 1} times the sample standard deviation over sqrt(n).

    Examples
    --------
    >>> round(float(t_half_width(np.array([1.0, 2.0, 3.0, 4.0]), 0.95)), 4)
    2.0543
    """
    return stats.t.ppf(0.5 + level / 2, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))


def summary(frame: pd.DataFrame, by: str | list[str], metrics=("team_reward", "idle_time"),
            level: float = 0.95) -> pd.DataFrame:
    """Per group of `by` and per metric: n, mean, standard error of the mean, t interval.

    Each row of `frame` counts as one observation (for a test phase, one episode).

    Parameters
    ----------
    frame : pandas.DataFrame
        One row per observation, with the columns `by` and `metrics`.
    by : str or list of str
        The grouping column(s), at least one.
    metrics : str or sequence of str, default ("team_reward", "idle_time")
        Numeric columns to summarise.
    level : float, default 0.95
        Coverage of the t interval, in (0, 1).

    Returns
    -------
    pandas.DataFrame
        One row per group and metric, in the groups' order of appearance: the `by`
        columns, metric, n, mean, sem (NaN for n = 1), ci_low and ci_high.

    Raises
    ------
    TypeError
        If `frame` is not a DataFrame.
    ValueError
        If a column is missing, a metric is not numeric, or `level` is not in (0, 1).

    Examples
    --------
    >>> import pandas as pd
    >>> frame = pd.DataFrame({"policy": ["a"] * 3 + ["b"] * 3,
    ...                       "team_reward": [1.0, 2.0, 3.0, 2.0, 4.0, 6.0]})
    >>> summary(frame, "policy", "team_reward").round(3)
      policy       metric  n  mean    sem  ci_low  ci_high
    0      a  team_reward  3   2.0  0.577  -0.484    4.484
    1      b  team_reward  3   4.0  1.155  -0.968    8.968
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
            sem = standard_error(x)
            half = stats.t.ppf(0.5 + level / 2, n - 1) * sem if n > 1 else np.nan
            rows.append((*key, m, n, mean, sem, mean - half, mean + half))
    return pd.DataFrame(rows, columns=[*columns, "metric", "n", "mean", "sem", "ci_low", "ci_high"])


def paired_change(frame: pd.DataFrame, condition: str, baseline,
                  metrics=("team_reward", "idle_time"), by: str | list[str] = ()
                  ) -> pd.DataFrame:
    """Per seed and group of `by`, each metric minus its value at `condition == baseline`
    in the same seed and group.

    The changes are paired differences, so `summary` of them gives their mean and its
    standard error over seeds.

    Parameters
    ----------
    frame : pandas.DataFrame
        One row per (group, condition, seed), e.g. per-seed means of a test phase, with
        the columns `by`, `condition`, seed and `metrics`.
    condition : str
        The column whose values are compared.
    baseline : object
        The value of `condition` the others are compared with.
    metrics : str or sequence of str, default ("team_reward", "idle_time")
        Numeric columns to compare.
    by : str or list of str, default ()
        Grouping columns.

    Returns
    -------
    pandas.DataFrame
        The rows of `frame` whose `condition` is not `baseline`, each metric replaced by
        its change from the baseline row of the same seed and group; a seed without a
        baseline row is dropped.

    Raises
    ------
    TypeError
        If `frame` is not a DataFrame.
    ValueError
        If a column is missing, a metric is not numeric, `baseline` is not a value of
        `condition`, or the baseline has more than one row per seed and group.

    Examples
    --------
    >>> import pandas as pd
    >>> frame = pd.DataFrame({"policy": ["a"] * 2 + ["b"] * 2, "seed": [0, 1] * 2,
    ...                       "team_reward": [1.0, 2.0, 4.0, 3.0]})
    >>> paired_change(frame, "policy", "a", "team_reward")
      policy  seed  team_reward
    0      b     0          3.0
    1      b     1          1.0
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
    """Centred moving average along the last axis.

    Parameters
    ----------
    curves : array_like
        Numbers, with at least one axis; the last is the episodes.
    window : int
        Episodes averaged, >= 1.

    Returns
    -------
    numpy.ndarray
        At episode i, the mean of episodes [i - window // 2, i + window - window // 2),
        clipped to the curve; the shape of `curves`.

    Raises
    ------
    ValueError
        If `curves` is not numbers with an axis, or `window` is not an integer >= 1.

    Examples
    --------
    >>> moving_average([1.0, 2.0, 3.0, 4.0, 5.0], 2)
    array([1. , 1.5, 2.5, 3.5, 4.5])
    """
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
    """Per-seed learning curves, smoothed (the curves that `learning_curve` averages).

    Parameters
    ----------
    frame : pandas.DataFrame
        A training frame: the columns `by`, seed, episode and `metric`.
    metric : str, default "team_reward"
        The numeric column smoothed.
    window : int, default 50
        Episodes of the moving average, >= 1.
    by : str or list of str, default "policy"
        Grouping columns.

    Returns
    -------
    pandas.DataFrame
        The rows of `frame` sorted by `by`, seed and episode, in the columns `by`, seed,
        episode and `metric`, with a column smoothed: `metric` smoothed by
        `moving_average` of `window` episodes within each seed.

    Raises
    ------
    TypeError
        If `frame` is not a DataFrame.
    ValueError
        If a column is missing, `metric` is not numeric or `window` not an integer >= 1.
    """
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
    """Mean over seeds of `metric` per episode, smoothed within each seed.

    Parameters
    ----------
    frame : pandas.DataFrame
        A training frame: the columns `by`, seed, episode and `metric`.
    metric : str, default "team_reward"
        The numeric column.
    window : int, default 50
        Episodes of the moving average within each seed (`smoothed`), >= 1.
    by : str or list of str, default "policy"
        Grouping columns.

    Returns
    -------
    pandas.DataFrame
        One row per group and episode: the `by` columns, episode, mean (over seeds of the
        smoothed curves), sem (their standard error) and seeds (their count).

    Raises
    ------
    TypeError, ValueError
        As `smoothed`.
    """
    smooth = smoothed(frame, metric, window, by)
    by = column_list("by", by)
    curve = (smooth.groupby([*by, "episode"], sort=False)["smoothed"]
             .agg(mean="mean", sem="sem", seeds="count").reset_index())
    return curve


LEVEL = 0.95
"""Coverage of every interval."""


def apply_statistic(statistic, means: np.ndarray) -> np.ndarray:
    """`statistic(means)` as floats, checked to give one value per row.

    Parameters
    ----------
    statistic : callable
        Maps an array of column means, shape (B, k), to B values.
    means : numpy.ndarray
        Shape (B, k).

    Returns
    -------
    numpy.ndarray
        B floats.

    Raises
    ------
    ValueError
        Unless `statistic` gives one value per row of `means`.

    Examples
    --------
    >>> import numpy as np
    >>> apply_statistic(percent_decrease, np.array([[1.0, 4.0], [3.0, 4.0]]))
    array([75., 25.])
    """
    out = np.asarray(statistic(means), dtype=float)
    if out.shape != means.shape[:1]:
        raise ValueError(f"statistic must return one value per row of its (B, k) argument, "
                         f"got shape {out.shape} for B = {means.shape[0]}")
    return out


def bootstrap(values, statistic: Callable[[np.ndarray], np.ndarray],
              n_resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """Point estimate and percentile interval of `statistic` of the means over seeds.

    The seeds (rows) are resampled with replacement, the same resample for every column.

    Parameters
    ----------
    values : array_like
        One row per seed (the per-seed values, aligned across columns), 1-D or 2-D,
        finite, at least 2 rows.
    statistic : callable
        Maps an array of column means, shape (B, k), to B values.
    n_resamples : int, default 2000
        Resamples, >= 100.
    seed : int, default 0
        Seed of the resampling's generator, >= 0.

    Returns
    -------
    tuple of float
        (statistic of the sample means, low, high), the interval at the level `LEVEL`.

    Raises
    ------
    TypeError
        If `statistic` is not callable.
    ValueError
        If `values` is not a finite 1-D or 2-D array of at least 2 rows, `n_resamples` or
        `seed` is out of range, the resamples would need too much memory, or `statistic`
        does not give one value per row.

    Examples
    --------
    >>> point, low, high = bootstrap([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]], percent_decrease)
    >>> round(point, 6)
    25.0
    >>> bool(low <= point <= high)
    True
    """
    values = as_floats("values", values, "an array of numbers")
    require(values.ndim in (1, 2) and np.isfinite(values).all(), "values",
             "a finite 1-D or 2-D array (a row per seed)", values)
    values = values[:, None] if values.ndim == 1 else values
    n = values.shape[0]
    if n < 2:
        raise ValueError(f"values must hold at least 2 seeds (rows), got {n}")
    if not callable(statistic):
        raise TypeError(f"statistic must be a function, got {type(statistic).__name__}")
    check_int("n_resamples", n_resamples, 100)
    check_int("seed", seed, 0)
    check_memory(8 * n_resamples * (n + 2 * values.shape[1]),
                  f"n_resamples = {n_resamples} resamples of {n} seeds")
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, n, size=(n_resamples, n))
    point = float(apply_statistic(statistic, values.mean(axis=0, keepdims=True))[0])
    # Each resample's sums added up draw by draw, not as a matrix product: the BLAS kernel
    # a CPU selects rounds a product its own way, and this gives every machine the same bits.
    sums = np.zeros((n_resamples, values.shape[1]))
    for j in range(n):
        sums += values[rows[:, j]]
    sums /= n
    with np.errstate(divide="ignore", invalid="ignore"):
        boot = apply_statistic(statistic, sums)
    tail = 50 * (1 - LEVEL)
    low, high = np.nanpercentile(boot, [tail, 100 - tail])
    return point, float(low), float(high)


def percent_decrease(m):
    """100 (1 - a / b): how much lower, in %, the first column is than the second.

    Parameters
    ----------
    m : numpy.ndarray
        Shape (B, 2): columns a, b.

    Returns
    -------
    numpy.ndarray
        B values.

    Examples
    --------
    >>> import numpy as np
    >>> percent_decrease(np.array([[1.0, 4.0]]))
    array([75.])
    """
    return 100 * (1 - m[:, 0] / m[:, 1])


def percent_gain(m):
    """100 (a - b) / |b|: how much higher, in %, the first column is than the second.

    Parameters
    ----------
    m : numpy.ndarray
        Shape (B, 2): columns a, b.

    Returns
    -------
    numpy.ndarray
        B values.

    Examples
    --------
    >>> import numpy as np
    >>> percent_gain(np.array([[3.0, -2.0]]))
    array([250.])
    """
    return 100 * (m[:, 0] - m[:, 1]) / np.abs(m[:, 1])


def first_crossing(ma: np.ndarray, start: np.ndarray, end: np.ndarray,
                   share: float) -> np.ndarray:
    """First index at which each row of `ma` has made `share` of the way from `start` to
    `end` (in the direction of end - start); the row's length if it never does.

    Parameters
    ----------
    ma : numpy.ndarray
        Shape (n, T): one curve per row (a smoothed learning curve).
    start, end : numpy.ndarray
        Shape (n,): where each curve's rise starts and ends.
    share : float
        The share of the rise, in (0, 1].

    Returns
    -------
    numpy.ndarray
        n indices in 0 .. T.

    Examples
    --------
    >>> import numpy as np
    >>> first_crossing(np.array([[0.0, 5.0, 9.0, 10.0]]), np.array([0.0]), np.array([10.0]), 0.9)
    array([2])
    """
    rise = end - start
    target = (start + share * rise)[:, None]
    reached = np.where((rise >= 0)[:, None], ma >= target, ma <= target)
    return np.where(reached.any(axis=1), reached.argmax(axis=1), ma.shape[1])


def convergence_episode(curves: np.ndarray, window: int = 100, head: int = 100,
                        tail: int = 500, share: float = 0.95) -> np.ndarray:
    """First episode at which the moving average of each curve (last axis) has made
    `share` of its total rise, from the mean of the first `head` episodes to the mean of
    the last `tail` (a fall for a falling curve); the curve's length if it never does.

    Parameters
    ----------
    curves : array_like
        A learning curve, or one per row (episodes on the last axis).
    window : int, default 100
        Width of the centred moving average (`moving_average`).
    head : int, default 100
        Episodes of the start's mean, >= 1.
    tail : int, default 500
        Episodes of the end's mean, >= 1.
    share : float, default 0.95
        Share of the rise, in (0, 1].

    Returns
    -------
    numpy.ndarray
        One episode index per curve.

    Raises
    ------
    ValueError
        If `curves` is not a 1-D or 2-D array of numbers, or another argument is out of
        its range.
    """
    curves = np.atleast_2d(as_floats("curves", curves, "an array of learning curves"))
    require(curves.ndim == 2 and curves.shape[1] >= 1, "curves",
             "a 1-D or 2-D array of learning curves (episodes on the last axis)", curves)
    head, tail = check_int("head", head, 1), check_int("tail", tail, 1)
    check_real("share", share, 0.0, 1.0, what="a share of the rise", open_low=True)
    return first_crossing(moving_average(curves, window), curves[:, :head].mean(axis=1),
                     curves[:, -tail:].mean(axis=1), share)
