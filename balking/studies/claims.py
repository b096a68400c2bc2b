"""The paper's claims C1-C11 (listed in docs/model.md), each measured on `Runs` by a rule
fixed in advance.

Each claim function takes the `Runs` of one scenario and returns a `Claim`: the paper's
figure, the measured figure, its 95 % interval, for a size claim (C1-C3) its ceiling, and
a verdict in `VERDICTS`. The rules are written in the functions' docstrings and were
fixed before any result was seen.

Verdicts. "reproduced": the paper's figure lies inside the measured 95 % interval, or,
for a claim without a figure, every condition of its direction holds (significantly);
"out of reach": the paper's figure lies above the proven upper bound's 95 % interval, so
that no policy of the model can reach it; "beyond best found": it lies above the
ceiling's 95 % interval (the best policy found) but not above the bound's, so that no
policy found reaches it while the model may allow one that does; "direction only": the
paper's direction is significant, its size outside the interval; "not reproduced":
otherwise (for a claim of several conditions, the note says how many hold); "not
applicable". These
replace an earlier "partly", which covered a size far below the paper's (17 % against
68 %) as well as one within a few points of it, and a claim of which only some
conditions held; the measured numbers and intervals are the same.

Ceilings. The ceiling of a size claim is the best value of its statistic that any policy
of the test phase reaches, the claim's reference fixed (C1: the least idle time's
decrease against FIFO's, C2: the best team reward's gain over IL-U's, C3: the least idle
time's decrease against IL-U's): the learners, the fixed policies and whatever else the
runs' test phase holds (`balking.studies.ceilings.with_best_rules` adds the best threshold rules
found by search), except those run under another operator (`CEILING_EXCLUDED`). The
policy is chosen by its point estimate, then its interval is bootstrapped like the
claim's. It is a lower bound of the best any policy could do: how far below the optimum
it may stay is measured on the queue-only problem (`balking.studies.ceilings.exact`).

Upper bounds. The upper bound of a size claim is the claim's statistic of the best value
that any policy can reach in expectation (`balking.exact.bounds.bound`: the exact optimum
of the full model where it is solved, else a decision-wise bound), against the claim's
reference: C1's, FIFO, valued exactly where the model is solved (`exact_reference`), so
that the bound is one number; otherwise as measured, its interval from the reference's
seeds alone. The idle
and waiting times do not depend on the reward's reading: `claims_table` gives C1's and
C3's ceilings the policies of every reading's runs of the same dynamics (`pooled`), so
that a time ceiling does not depend on which reading's runs found its policy.

Statistics: the seeds are the independent replications. Each seed's episodes are averaged
first (`per_seed`); an interval is a percentile bootstrap over seeds (`bootstrap`): the
seeds are resampled with replacement, the same resample for every model (the models share
the seeds), and a ratio is computed within each resample. Significance is read off the
interval (it excludes 0); a size threshold ("within 10 %") is read off the point estimate.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from ..store import cache
from ..agents.policies import AlwaysJoin
from ..exact.bounds import Bound, bound, exactly_solved, full_policy_value
from ..simulation.arguments import seed_list
from .experiments import Runs, one_at_a_time_settings, per_seed, test_phase
from .jobs import run
from ..model.scenario import READINGS, Scenario
from .stats import moving_average
from ..model.checks import (as_floats, check_choice, check_int, check_memory, check_real,
                         require)

VERDICTS = ("reproduced", "direction only", "beyond best found", "out of reach",
            "not reproduced", "not applicable")

CEILING_EXCLUDED = ("SJF",)
"""Models of a test phase that are no candidates for a ceiling: SJF changes the operator's
discipline, not the boats' decisions."""

SIZE_METRICS = ("idle_time", "wait_time")
"""What C1 and C3 may compare: the idle time (service included) or the waiting time."""

LEVEL = 0.95
"""Coverage of every interval."""

STATEMENTS = {
    "C1": "IL-O's total idle time is up to 68 % lower than FIFO without balking",
    "C2": "IL-O's team reward is 56 % higher than IL-U's",
    "C3": "IL-O's average waiting time is 40 % lower than IL-U's",
    "C4": "IL-O does better than TL in reward and idle time in the test phase",
    "C5": "IL-O converges much faster than TL; both reach a similar team reward",
    "C6": "the balking models have lower idle time than FIFO and SJF",
    "C7": "FIFO without balking has the worst idle time",
    "C8": "after mu changes, IL-O's reward jumps, then settles to a new stationary level",
    "C9": "a larger share of E1 events gives a lower team reward",
    "C10": "IL-O copes with substantial noise on lam and mu",
    "C11": "training took 88-95 hours per model (4000+ episodes)",
}


@dataclass(frozen=True)
class Claim:
    """One claim measured on one scenario's runs.

    Parameters
    ----------
    claim : str
        Its label, "C1" .. "C11".
    paper : float
        The paper's figure (NaN for a claim without one).
    measured : float
        The measured figure, in the unit `note` gives.
    ci_low, ci_high : float
        Its 95 % interval (NaN where none).
    verdict : str
        One of `VERDICTS`.
    note : str
        Unit of `measured`, and the other numbers the verdict rests on.
    ceiling, ceiling_low, ceiling_high : float, default NaN
        A size claim's ceiling (`ceiling`) and its interval.
    ceiling_policy : str, default ""
        The policy that reaches the ceiling.
    upper_bound, upper_bound_low, upper_bound_high : float, default NaN
        The claim's statistic of the best value any policy can reach (`upper_bound`), and
        its interval.
    bound_method : str, default ""
        How the bound is obtained: a `balking.exact.bounds.METHODS` entry.

    Raises
    ------
    ValueError
        If `verdict` is not one of `VERDICTS`.
    """

    claim: str
    paper: float
    """The paper's figure (NaN for a claim without one)."""
    measured: float
    ci_low: float
    ci_high: float
    verdict: str
    note: str
    """Unit of `measured`, and the other numbers the verdict rests on."""
    ceiling: float = np.nan
    """The best value of the claim's statistic any policy of the test phase reaches (a
    size claim's, in its unit; NaN for the others)."""
    ceiling_low: float = np.nan
    ceiling_high: float = np.nan
    ceiling_policy: str = ""
    """The policy that reaches the ceiling."""
    upper_bound: float = np.nan
    """The claim's statistic of the best value any policy can reach (`upper_bound`), against
    the reference, exact or measured (`exact_reference`; NaN for a claim without a
    figure)."""
    upper_bound_low: float = np.nan
    upper_bound_high: float = np.nan
    bound_method: str = ""
    """How the bound is obtained: a `balking.exact.bounds.METHODS` entry."""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")


def _apply(statistic, means: np.ndarray) -> np.ndarray:
    """`statistic(means)` as floats, or ValueError unless it gives one value per row."""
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
    point = float(_apply(statistic, values.mean(axis=0, keepdims=True))[0])
    # Each resample's sums added up draw by draw, not as a matrix product: the BLAS kernel
    # a CPU selects rounds a product its own way, and this gives every machine the same bits.
    sums = np.zeros((n_resamples, values.shape[1]))
    for j in range(n):
        sums += values[rows[:, j]]
    sums /= n
    with np.errstate(divide="ignore", invalid="ignore"):
        boot = _apply(statistic, sums)
    tail = 50 * (1 - LEVEL)
    low, high = np.nanpercentile(boot, [tail, 100 - tail])
    return point, float(low), float(high)


def _wide(frame: pd.DataFrame, models, metric: str, by: str = "model") -> np.ndarray:
    """Per-seed means of `metric`, one column per entry of `models` (seeds aligned)."""
    table = per_seed(frame, by).pivot(index="seed", columns=by, values=metric)
    missing = [m for m in models if m not in table.columns]
    if missing:
        raise ValueError(f"the runs lack {missing} (have {sorted(table.columns)})")
    table = table[list(models)]
    if table.isna().any().any():
        raise ValueError(f"{list(models)} must be run on the same seeds")
    return table.to_numpy()


def _curves(frame: pd.DataFrame, metric: str = "team_reward") -> np.ndarray:
    """One row per seed, one column per episode."""
    return frame.pivot(index="seed", columns="episode", values=metric).to_numpy()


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


def _diff(m):
    return m[:, 0] - m[:, 1]


def _mean(m):
    return m[:, 0]


def _fmt(point, low, high, digits=2):
    return f"{point:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def size_verdict(paper: float, estimate, ceiling, upper=None) -> str:
    """The verdict of a size claim.

    Parameters
    ----------
    paper : float
        The paper's figure.
    estimate, ceiling : tuple of float
        (point, low, high) of the measured statistic and of its ceiling (best found).
    upper : tuple of float, optional
        (point, low, high) of the proven upper bound; None: no bound known.

    Returns
    -------
    str
        "reproduced" if the paper's figure lies in the measured interval; else "out of
        reach" if it lies above the upper bound's interval; else "beyond best found" if it
        lies above the ceiling's interval; else "direction only" if the measured interval
        lies above 0; else "not reproduced". Without a bound, a figure above the
        ceiling's interval is "beyond best found": nothing proves it out of reach.
    """
    _, low, high = estimate
    if low <= paper <= high:
        return "reproduced"
    if upper is not None and paper > upper[2]:
        return "out of reach"
    if paper > ceiling[2]:
        return "beyond best found"
    return "direction only" if low > 0 else "not reproduced"


def _time_scenario(scenario: Scenario, objective: str) -> Scenario:
    """`scenario` under the first main reading for a time, which no reading changes."""
    return scenario if objective == "team_reward" else replace(scenario, reading=READINGS[0])


def upper_bound(scenario: Scenario, objective: str) -> Bound:
    """`balking.exact.bounds.bound` of `objective` under `scenario` (a time's under the
    first main reading, since the idle and waiting times do not depend on the reward).

    Parameters
    ----------
    scenario : Scenario
        The scenario of the claim's runs.
    objective : str
        "team_reward", "idle_time" or "wait_time".

    Returns
    -------
    Bound
        The best value any policy can reach in expectation, and how it was obtained.
    """
    return bound(_time_scenario(scenario, objective), objective)


@functools.lru_cache(maxsize=64)
def _fifo_value(scenario: Scenario, metric: str) -> float:
    return full_policy_value(scenario, AlwaysJoin().join_table(scenario))[metric]


def exact_reference(scenario: Scenario, reference: str, metric: str) -> float | None:
    """The exact expected `metric` of an episode of the claim's `reference` where it is a
    fixed policy of a model solved exactly (FIFO without balking: `full_policy_value`),
    else None (a learner's, or a model not solved: measured).

    Parameters
    ----------
    scenario : Scenario
        The scenario of the claim's runs (anything else, e.g. a schedule: None).
    reference : str
        The claim's reference model ("FIFO", "IL-U").
    metric : str
        A column of `balking.model.kernel.METRICS`.

    Returns
    -------
    float or None
        The exact value, or None where it is measured.
    """
    if reference != "FIFO" or not isinstance(scenario, Scenario):
        return None
    scenario = _time_scenario(scenario, metric)
    return _fifo_value(scenario, metric) if exactly_solved(scenario) else None


def ceiling(test: pd.DataFrame, reference: str, metric: str,
            statistic: Callable[[np.ndarray], np.ndarray]
            ) -> tuple[tuple[float, float, float], str]:
    """The best `statistic` of (policy, `reference`) in `metric` over the policies of a test
    phase (all but `CEILING_EXCLUDED`): its (point, low, high) and the policy's name.

    The policy is chosen by its point estimate, then its interval is bootstrapped
    (`bootstrap`).

    Parameters
    ----------
    test : pandas.DataFrame
        A test phase, columns model, seed, episode and `metric`.
    reference : str
        The claim's reference model, a model of `test`.
    metric : str
        The column compared.
    statistic : callable
        As `bootstrap` takes it: columns (policy, reference).

    Returns
    -------
    tuple
        ((point, low, high), the best policy's model name).

    Raises
    ------
    ValueError
        If `test` lacks `reference` or its models are not run on the same seeds.
    """
    models = [m for m in test.model.unique() if m not in CEILING_EXCLUDED]
    means = _wide(test, models + [reference], metric)
    points = [float(_apply(statistic, means[:, [i, -1]].mean(axis=0, keepdims=True))[0])
              for i in range(len(models))]
    best = models[int(np.argmax(points))]
    return bootstrap(_wide(test, [best, reference], metric), statistic), best


def _size_claim(claim: str, paper: float, runs: Runs, reference: str, metric: str,
                statistic, note: str) -> Claim:
    """IL-O's `statistic` against `reference` in `metric`, its ceiling and verdict."""
    est = bootstrap(_wide(runs.test, ["IL-O", reference], metric), statistic)
    best, policy = ceiling(runs.test, reference, metric, statistic)
    most = upper_bound(runs.scenario, metric)
    exact = exact_reference(runs.scenario, reference, metric)
    if exact is not None:
        point = float(_apply(statistic, np.array([[most.value, exact]]))[0])
        upper = (point, point, point)
    else:
        ref = _wide(runs.test, [reference], metric)[:, 0]
        upper = bootstrap(np.column_stack([np.full(len(ref), most.value), ref]), statistic)
    return Claim(claim, paper, *est, size_verdict(paper, est, best, upper), note, *best,
                 policy, *upper, most.method)


def _all_verdict(met: int, total: int) -> str:
    """A claim of `total` conditions: "reproduced" if every one holds."""
    return "reproduced" if met == total else "not reproduced"


def _held(met: int, total: int) -> str:
    return f"; {met} of {total} conditions hold"


TIME_WORDS = {"idle_time": "idle time", "wait_time": "waiting time (service excluded)"}


def _time_metric(metric: str) -> str:
    return check_choice("metric", metric, SIZE_METRICS)


def c1(runs: Runs, metric: str = "idle_time") -> Claim:
    """C1: idle decrease of IL-O vs FIFO, 100 (1 - I_ILO / I_FIFO), paper 68 %.

    `metric` "wait_time" reads the idle time as the waiting time alone. Ceiling: the
    least idle time of the test phase's policies, 100 (1 - I_best / I_FIFO); upper
    bound: the same of the least idle time any policy can reach (`upper_bound`).
    Rule (`size_verdict`): "reproduced" if the interval covers 68 %; "out of reach" if
    68 % lies above the upper bound's interval; "beyond best found" if it lies above the
    ceiling's; "direction only" if the interval lies above 0; else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).
    metric : str, default "idle_time"
        One of `SIZE_METRICS`.

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If `metric` is not one of `SIZE_METRICS`, or the test phase lacks IL-O or FIFO.
    """
    _time_metric(metric)
    return _size_claim("C1", 68.0, runs, "FIFO", metric, percent_decrease,
                       f"% decrease of the test-phase {TIME_WORDS[metric]} per episode "
                       "(time units), IL-O vs FIFO")


def c2(runs: Runs) -> Claim:
    """C2: reward gain of IL-O vs IL-U, 100 (R_ILO - R_ILU) / |R_ILU|, paper 56 %.

    Ceiling: the best team reward of the test phase's policies, 100 (R_best - R_ILU) /
    |R_ILU|. Rule: as C1 with 56 %.

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If the test phase lacks IL-O or IL-U.
    """
    return _size_claim("C2", 56.0, runs, "IL-U", "team_reward", percent_gain,
                       "% gain of the test-phase team reward per episode, IL-O vs IL-U")


def c3(runs: Runs, metric: str = "idle_time") -> Claim:
    """C3: idle decrease of IL-O vs IL-U, 100 (1 - I_ILO / I_ILU), paper 40 %.

    The paper's text says "average waiting time", its figure (`waiting`) shows the total
    idle time; the rule uses the idle time, or with `metric` "wait_time" the waiting time
    alone (service excluded); with the idle time the note adds the decrease of the
    waiting time. Ceiling: the least idle time of the test phase's policies,
    100 (1 - I_best / I_ILU). Rule: as C1 with 40 %.

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).
    metric : str, default "idle_time"
        One of `SIZE_METRICS`.

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If `metric` is not one of `SIZE_METRICS`, or the test phase lacks IL-O or IL-U.
    """
    _time_metric(metric)
    note = f"% decrease of the test-phase {TIME_WORDS[metric]} per episode, IL-O vs IL-U"
    if metric == "idle_time":
        wait = bootstrap(_wide(runs.test, ["IL-O", "IL-U"], "wait_time"), percent_decrease)
        note += f"; of the waiting time (service excluded): {_fmt(*wait, 1)} %"
    return _size_claim("C3", 40.0, runs, "IL-U", metric, percent_decrease, note)


def c4(runs: Runs) -> Claim:
    """C4: IL-O better than TL in the test phase, in team reward and in idle time.

    Measured: R_ILO - R_TL (reward per episode); also I_TL - I_ILO (time units).
    Rule: "reproduced" if both differences' intervals lie above 0 (IL-O better), else
    "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If the test phase lacks IL-O or TL.
    """
    reward = bootstrap(_wide(runs.test, ["IL-O", "TL"], "team_reward"), _diff)
    idle = bootstrap(_wide(runs.test, ["TL", "IL-O"], "idle_time"), _diff)
    met = int(reward[1] > 0) + int(idle[1] > 0)
    return Claim("C4", np.nan, *reward, _all_verdict(met, 2),
                 f"R_ILO - R_TL, team reward per episode; I_TL - I_ILO = "
                 f"{_fmt(*idle)} time units" + _held(met, 2))


def _crossing(ma, start, end, share):
    """First index at which each row of `ma` has made `share` of the way from `start` to
    `end` (in the direction of end - start); the row's length if it never does."""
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
        Width of the centred moving average (`balking.studies.stats.moving_average`).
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
    return _crossing(moving_average(curves, window), curves[:, :head].mean(axis=1),
                     curves[:, -tail:].mean(axis=1), share)


def c5(runs: Runs) -> Claim:
    """C5: IL-O converges much faster than TL, and both reach a similar team reward.

    Convergence episode: the first episode at which the seed-mean learning curve of the
    team reward, smoothed by a centred moving average of 100 episodes, has made 95 % of
    its total rise (from the mean of the first 100 episodes to that of the last 500).
    Plateau: mean team reward of the last 500 training episodes.
    "Much faster": IL-O's convergence episode at most half TL's (point estimate).
    "Similar": the interval of the plateau difference IL-O - TL covers 0, or the
    difference is within 5 % of |TL's plateau|.
    Measured: the ratio of the convergence episodes, IL-O / TL.
    Rule: "reproduced" if both hold, else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If IL-O and TL are not trained on the same seeds and episodes.
    """
    ilo = _curves(runs.training[runs.training.model == "IL-O"])
    tl = _curves(runs.training[runs.training.model == "TL"])
    if ilo.shape != tl.shape:
        raise ValueError("IL-O and TL must be trained on the same seeds and episodes")
    n = ilo.shape[1]
    # The moving average and the head and tail means are linear in the curve: those of
    # a resample's mean curve are the resample's means of each seed's.
    parts = [np.column_stack([moving_average(c, 100), c[:, :100].mean(1), c[:, -500:].mean(1)])
             for c in (ilo, tl)]

    def ratio(m):
        ilo_m, tl_m = m[:, : n + 2], m[:, n + 2:]
        conv = [_crossing(x[:, :n], x[:, n], x[:, n + 1], 0.95) for x in (ilo_m, tl_m)]
        return conv[0] / conv[1]

    est = bootstrap(np.hstack(parts), ratio)
    conv = convergence_episode(np.vstack([ilo.mean(axis=0), tl.mean(axis=0)]))
    diff = bootstrap(np.column_stack([parts[0][:, -1], parts[1][:, -1]]), _diff)
    tl_plateau = tl[:, -500:].mean()
    faster = est[0] <= 0.5
    similar = diff[1] <= 0 <= diff[2] or abs(diff[0]) <= 0.05 * abs(tl_plateau)
    met = int(faster) + int(similar)
    return Claim("C5", np.nan, *est, _all_verdict(met, 2),
                 f"ratio of convergence episodes IL-O / TL ({conv[0]} / {conv[1]}); "
                 f"plateau difference IL-O - TL {_fmt(*diff)} team reward per episode, "
                 f"TL's plateau {tl_plateau:.2f}" + _held(met, 2))


def c6(runs: Runs) -> Claim:
    """C6: TL, IL-U and IL-O each have a lower idle time than FIFO and than SJF.

    Measured: how many of the 6 differences I_model - I_baseline have an interval below 0.
    Rule: "reproduced" if all 6, else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If the test phase lacks one of the five models.
    """
    parts, met = [], 0
    for model in ("TL", "IL-U", "IL-O"):
        for base in ("FIFO", "SJF"):
            est = bootstrap(_wide(runs.test, [model, base], "idle_time"), _diff)
            met += int(est[2] < 0)
            parts.append(f"{model}-{base} {_fmt(*est, 1)}")
    return Claim("C6", np.nan, float(met), np.nan, np.nan, _all_verdict(met, 6),
                 "significant comparisons out of 6; idle differences (time units): "
                 + ", ".join(parts))


def c7(runs: Runs) -> Claim:
    """C7: FIFO without balking has the worst idle time among FIFO, SJF, TL, IL-U, IL-O.

    Measured: I_FIFO - I_second, the second being the model with the largest mean idle
    time after FIFO. Rule: "reproduced" if FIFO's interval lies above every other model's
    mean and the interval of I_FIFO - I_second lies above 0, else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If the test phase lacks one of the five models.
    """
    models = ["FIFO", "SJF", "TL", "IL-U", "IL-O"]
    idle = _wide(runs.test, models, "idle_time")
    means = idle.mean(axis=0)
    second = 1 + int(np.argmax(means[1:]))
    fifo = bootstrap(idle[:, 0], _mean)
    diff = bootstrap(idle[:, [0, second]], _diff)
    met = int(fifo[1] > means[1:].max()) + int(diff[1] > 0)
    return Claim("C7", np.nan, *diff, _all_verdict(met, 2),
                 f"I_FIFO - I_{models[second]} (time units); I_FIFO {_fmt(*fifo, 1)}; "
                 f"FIFO's mean the largest: {'yes' if means[0] > means[1:].max() else 'no'}"
                 + _held(met, 2))


def _slope(m):
    """Least-squares slope along the last axis, per 1000 episodes (summed, not as a matrix
    product, for the same bits under every BLAS kernel: see `bootstrap`)."""
    x = np.arange(m.shape[-1]) - (m.shape[-1] - 1) / 2
    return 1000 * (m * x).sum(axis=-1) / (x * x).sum()


def c8(runs: Runs) -> Claim:
    """C8: after mu changes at episode `at`, IL-O's reward jumps, then settles.

    For each new mu of `runs.rate_change`: jump = mean team reward of episodes
    [at, at + 100) minus that of [at - 100, at), per seed; it must have an interval
    excluding 0 on the expected side (a rise for a larger mu than the scenario's, a drop
    for a smaller). Settles: the least-squares slope of the seed-mean curve over the last
    1000 episodes, per 1000 episodes, has an interval covering 0, or is smaller in size
    than 2 % of |plateau| (mean of the last 500 episodes).
    Measured: the jump after the first new mu (team reward per episode).
    Rule: "reproduced" if all conditions hold (2 per new mu), else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If `runs.rate_change` is missing, or `runs.at` leaves fewer than 100 episodes
        either side.
    """
    frame = _present(runs.rate_change, "rate_change")
    at, met, parts, first = runs.at, 0, [], None
    values = frame.mu_after.unique()
    for mu in values:
        curves = _curves(frame[frame.mu_after == mu])
        if not 100 <= at <= curves.shape[1] - 100:
            raise ValueError(f"at must leave 100 episodes either side, got {at}")
        jump = bootstrap(curves[:, at:at + 100].mean(1) - curves[:, at - 100:at].mean(1),
                         _mean)
        sign = 1 if mu > runs.scenario.mu else -1
        jumped = jump[1] > 0 if sign > 0 else jump[2] < 0
        slope = bootstrap(curves[:, -1000:], _slope)
        plateau = curves[:, -500:].mean()
        settled = slope[1] <= 0 <= slope[2] or abs(slope[0]) < 0.02 * abs(plateau)
        met += int(jumped) + int(settled)
        first = jump if first is None else first
        parts.append(f"mu {mu:g}: jump {_fmt(*jump)} (expected {'rise' if sign > 0 else 'drop'}),"
                     f" slope {_fmt(*slope)} per 1000 episodes, plateau {plateau:.2f}")
    return Claim("C8", np.nan, *first, _all_verdict(met, 2 * len(values)),
                 "jump of the team reward per episode after the first new mu; "
                 + "; ".join(parts) + _held(met, 2 * len(values)))


def c9(runs: Runs) -> Claim:
    """C9: a larger share of E1 events gives a lower team reward.

    Plateau: each seed's mean team reward over the last 500 episodes, per share of E1 in
    `runs.mix_change`. Ordered: the plateaus' means strictly decrease as the share grows.
    Measured: plateau at the smallest share minus plateau at the largest.
    Rule: "reproduced" if ordered and the difference's interval lies above 0, else
    "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If `runs.mix_change` is missing.
    """
    frame = _present(runs.mix_change, "mix_change")
    tail = frame[frame.episode >= frame.episode.max() - 499]
    shares = sorted(frame.e1_share.unique())
    plateau = _wide(tail, shares, "team_reward", by="e1_share")
    means = plateau.mean(axis=0)
    ordered = bool(np.all(np.diff(means) < 0))
    diff = bootstrap(plateau[:, [0, -1]], _diff)
    met = int(ordered) + int(diff[1] > 0)
    return Claim("C9", np.nan, *diff, _all_verdict(met, 2),
                 f"plateau team reward per episode, E1 {shares[0]:.0%} minus E1 "
                 f"{shares[-1]:.0%}; plateaus " + ", ".join(
                     f"E1 {p:.0%} {m:.2f}" for p, m in zip(shares, means)) + _held(met, 2))


def c10(runs: Runs) -> Claim:
    """C10: IL-O copes with substantial noise on lam and mu.

    At the largest noise level of `runs.noise` (50 % by default): the change of IL-O's
    test reward from noise-free, 100 (R_a - R_0) / |R_0|, is within 10 % in size (point
    estimate), and IL-O's idle time is below FIFO's under the same noise (the interval of
    I_ILO - I_FIFO lies below 0). Measured: the change in %.
    Rule: "reproduced" if both, else "not reproduced".

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim

    Raises
    ------
    ValueError
        If `runs.noise` is missing or lacks the noise-free level.
    """
    frame = _present(runs.noise, "noise")
    a = frame.noise.max()
    ilo = frame[frame.model == "IL-O"]
    reward = bootstrap(_wide(ilo, [a, 0.0], "team_reward", by="noise"), percent_gain)
    idle = bootstrap(_wide(frame[frame.noise == a], ["IL-O", "FIFO"], "idle_time"), _diff)
    met = int(abs(reward[0]) <= 10) + int(idle[2] < 0)
    return Claim("C10", np.nan, *reward, _all_verdict(met, 2),
                 f"% change of IL-O's test reward per episode at noise {a:.0%} vs none; "
                 f"I_ILO - I_FIFO at noise {a:.0%} = {_fmt(*idle, 1)} time units"
                 + _held(met, 2))


def c11(runs: Runs) -> Claim:
    """C11: training took 88-95 hours per model: a property of the paper's implementation
    and hardware, "not applicable" here. Measured: the decisions of one model's learning
    phase on one seed (the paper's workload per model), mean over models and seeds.

    Parameters
    ----------
    runs : Runs
        One scenario's runs (`balking.studies.experiments`).

    Returns
    -------
    Claim
    """
    decisions = runs.training.groupby(["model", "seed"]).decisions.sum().mean()
    episodes = runs.training.episode.max() + 1
    return Claim("C11", np.nan, float(decisions), np.nan, np.nan, "not applicable",
                 f"decisions per model and seed in {episodes} training episodes; the paper "
                 "reports 88-95 h per model; this package's wall time: `make bench`")


def _present(frame, name):
    if frame is None:
        raise ValueError(f"runs.{name} is missing: make the runs with paper_runs()")
    return frame


CLAIMS = {"C1": c1, "C2": c2, "C3": c3, "C4": c4, "C5": c5, "C6": c6, "C7": c7, "C8": c8,
          "C9": c9, "C10": c10, "C11": c11}

COLUMNS = ["claim", "statement", "reading", "paper", "measured", "ci_low", "ci_high",
           "ceiling", "ceiling_low", "ceiling_high", "ceiling_policy", "upper_bound",
           "upper_bound_low", "upper_bound_high", "bound_method", "verdict", "note"]

TIME_CLAIMS = ("C1", "C3")
"""The size claims on a time, whose ceilings take the policies of every reading (`pooled`)."""


def _dynamics(runs: Runs):
    """What the policies' times depend on: the scenario but its reading, and the test
    phase's seeds and episodes (None for a schedule: never pooled)."""
    if not isinstance(runs.scenario, Scenario):
        return None
    test = runs.test
    return (replace(runs.scenario, reading=READINGS[0]),
            tuple(sorted(test.seed.unique())), int(test.episode.max()))


def pooled(runs_by_reading: dict[str, Runs], reading: str) -> Runs:
    """The runs of `reading`, their test phase joined by the policies of the other
    readings' runs of the same dynamics, named "<model> [<reading>]" (those of
    `CEILING_EXCLUDED` left out).

    The reward's reading changes no time: a policy found under one reading is a policy of
    every reading, with the same idle and waiting time on the same episodes. These are
    the candidates of C1's and C3's ceilings, the same for every reading.

    Parameters
    ----------
    runs_by_reading : dict of Runs
        Runs by reading, as `claims_table` takes them.
    reading : str
        A key of `runs_by_reading`.

    Returns
    -------
    Runs
        The runs of `reading` with the other readings' policies in their test phase.
    """
    own = runs_by_reading[reading]
    key = _dynamics(own)
    frames = [own.test]
    for other, runs in runs_by_reading.items():
        if other == reading or key is None or _dynamics(runs) != key:
            continue
        test = runs.test[~runs.test.model.isin(CEILING_EXCLUDED)]
        frames.append(test.assign(model=test.model + f" [{other}]"))
    return replace(own, test=pd.concat(frames, ignore_index=True))


def claims_table(runs_by_reading: dict[str, Runs]) -> pd.DataFrame:
    """Every claim for every reading's runs: one row per (claim, reading); C1's and C3's
    ceilings over the policies of every reading (`pooled`).

    Parameters
    ----------
    runs_by_reading : dict of Runs
        The runs of each reading, by reading.

    Returns
    -------
    pandas.DataFrame
        Columns `COLUMNS`: the `Claim`'s fields, its statement (`STATEMENTS`) and reading.

    Raises
    ------
    TypeError
        If `runs_by_reading` is not a dict of `Runs`.
    ValueError
        If the runs lack a model or experiment a claim needs (see the claim functions).
    """
    if not (isinstance(runs_by_reading, dict)
            and all(isinstance(runs, Runs) for runs in runs_by_reading.values())):
        raise TypeError(f"runs_by_reading must be a dict of Runs by reading, got "
                        f"{type(runs_by_reading).__name__}")
    rows = []
    for claim, measure in CLAIMS.items():
        for reading, runs in runs_by_reading.items():
            if claim in TIME_CLAIMS:
                runs = pooled(runs_by_reading, reading)
            row = asdict(measure(runs))
            rows.append({**row, "statement": STATEMENTS[claim], "reading": reading})
    return pd.DataFrame(rows)[COLUMNS]


HEADLINES = {
    "idle IL-O vs FIFO": (["IL-O", "FIFO"], "idle_time", percent_decrease),
    "reward IL-O vs IL-U": (["IL-O", "IL-U"], "team_reward", percent_gain),
    "idle IL-O vs IL-U": (["IL-O", "IL-U"], "idle_time", percent_decrease),
    "reward IL-O vs TL": (["IL-O", "TL"], "team_reward", percent_gain),
    "idle IL-O vs TL": (["IL-O", "TL"], "idle_time", percent_decrease),
}
"""The headline ratios, in %, positive when IL-O is better: an idle time's decrease
100 (1 - I_ILO / I_other), a reward's gain 100 (R_ILO - R_other) / |R_other|."""


def headline(runs: Runs) -> pd.DataFrame:
    """The headline ratios (`HEADLINES`) of a test phase.

    Parameters
    ----------
    runs : Runs
        Runs whose test phase holds IL-O, IL-U, TL and FIFO.

    Returns
    -------
    pandas.DataFrame
        One row per ratio: ratio, mean, ci_low, ci_high (%).

    Raises
    ------
    TypeError
        If `runs` is not `Runs`.
    ValueError
        If the test phase lacks a model.
    """
    if not isinstance(runs, Runs):
        raise TypeError(f"runs must be Runs (see balking.studies.experiments), got {type(runs).__name__}")
    rows = []
    for name, (models, metric, statistic) in HEADLINES.items():
        point, low, high = bootstrap(_wide(runs.test, models, metric), statistic)
        rows.append((name, point, low, high))
    return pd.DataFrame(rows, columns=["ratio", "mean", "ci_low", "ci_high"])


def factor_label(value) -> str:
    """A factor's value as `headline_sensitivity` writes it (a float to 4 digits).

    Parameters
    ----------
    value : object
        A factor's value.

    Returns
    -------
    str

    Examples
    --------
    >>> factor_label(0.123456), factor_label(30), factor_label("rates")
    ('0.1235', '30', 'rates')
    """
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def headline_sensitivity(readings: Iterable[str], factors: dict[str, Iterable],
                         episodes: int = 4000, seeds: int = 30,
                         test_episodes: int = 30, executor=None) -> pd.DataFrame:
    """The headline ratios (`headline`) of `one_at_a_time` from the default scenario of
    each reading, the reading itself a factor. A study (its table kept by
    `cache.stored`); each distinct setting is a job (`balking.studies.jobs.run`, through
    `executor`: by default here, one after another), the table the same whatever runs
    them.

    Parameters
    ----------
    readings : iterable of str
        A non-empty list of `balking.model.scenario.READINGS`.
    factors : dict
        Values by Scenario field or "episodes", as `one_at_a_time_settings` takes them.
    episodes : int, default 4000
        Training episodes of the default setting.
    seeds : int or iterable of int, default 30
        Seeds (an int n: seeds 0 .. n - 1).
    test_episodes : int, default 30
        Test episodes per seed.
    executor : optional
        What runs the jobs (see `balking.studies.jobs.run`).

    Returns
    -------
    pandas.DataFrame
        Columns factor, value (`factor_label`), reading, ratio, mean, ci_low, ci_high.

    Raises
    ------
    TypeError
        If `factors` is not a dict.
    ValueError
        If an argument is out of its range (a factor's value checked as a Scenario's).
    """
    listed = isinstance(readings, Iterable) and not isinstance(readings, str)
    require(listed, "readings", f"a non-empty list of {READINGS}", readings)
    readings = [check_choice(f"readings[{i}]", r, READINGS) for i, r in enumerate(readings)]
    require(len(readings) > 0, "readings", f"a non-empty list of {READINGS}", readings)
    seed_values, test_count = seed_list(seeds), check_int("test_episodes", test_episodes, 1)
    settings = {r: one_at_a_time_settings(Scenario(reading=r), {"reading": [r], **factors}
                                          if isinstance(factors, Mapping) else factors,
                                          episodes) for r in readings}

    def compute():
        distinct = list(dict.fromkeys((scenario, n) for listed in settings.values()
                                      for _, _, scenario, n in listed))
        found = run("sensitivity", _headline_of, [
            dict(scenario=scenario, episodes=n, seeds=seed_values, test_episodes=test_count)
            for scenario, n in distinct], executor)
        of = dict(zip(distinct, found))
        rows = [of[(scenario, n)].assign(reading=reading, factor=factor,
                                         value=factor_label(value))
                for reading, listed in settings.items() for factor, value, scenario, n in listed]
        columns = ["factor", "value", "reading", "ratio", "mean", "ci_low", "ci_high"]
        return {"headlines": pd.concat(rows, ignore_index=True)[columns]}

    inputs = dict(readings=readings, factors={f: list(v) for f, v in factors.items()},
                  episodes=episodes, seeds=seeds, test_episodes=test_episodes)
    return cache.stored("sensitivity", inputs, compute)["headlines"]


def _headline_of(scenario: Scenario, episodes: int, seeds: list[int],
                 test_episodes: int) -> pd.DataFrame:
    """A job of `headline_sensitivity`: the headline ratios of one setting's test phase."""
    return headline(test_phase(scenario, episodes, seeds, test_episodes))


__all__ = ["VERDICTS", "CEILING_EXCLUDED", "SIZE_METRICS", "STATEMENTS", "Claim", "bootstrap",
           "size_verdict", "upper_bound", "exact_reference", "TIME_CLAIMS", "pooled", "ceiling", "convergence_episode", "CLAIMS", "claims_table",
           "HEADLINES", "headline", "factor_label", "headline_sensitivity", "c1", "c2", "c3",
           "c4", "c5", "c6", "c7", "c8", "c9", "c10", "c11"]
