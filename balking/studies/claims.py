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
applicable".

Ceilings and upper bounds. A size claim (C1-C3) is read against the best value of its
statistic that a policy of its runs reaches (`balking.studies.size_limits.ceiling`) and
the best that any policy can reach in expectation
(`balking.studies.size_limits.upper_bound`); C1's and C3's ceilings take the policies of
every reading's runs of the same dynamics (`balking.studies.size_limits.pool`), since
no reading changes a time.

Statistics: the seeds are the independent replications. Each seed's episodes are averaged
first (`per_seed`); an interval is a percentile bootstrap over seeds
(`balking.studies.stats.bootstrap`): the
seeds are resampled with replacement, the same resample for every model (the models share
the seeds), and a ratio is computed within each resample. Significance is read off the
interval (it excludes 0); a size threshold ("within 10 %") is read off the point estimate.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from ..model.checks import check_choice
from ..model.deprecation import deprecated
from . import sensitivity, size_limits, stats
from .experiments import Runs, seed_columns
from .size_limits import ceiling, exact_reference, pool, upper_bound
from .stats import (apply_statistic, bootstrap, convergence_episode, first_crossing,
                    moving_average, percent_decrease, percent_gain)

VERDICTS = ("reproduced", "direction only", "beyond best found", "out of reach",
            "not reproduced", "not applicable")

SIZE_METRICS = ("idle_time", "wait_time")
"""What C1 and C3 may compare: the idle time (service included) or the waiting time."""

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


def _curves(frame: pd.DataFrame, metric: str = "team_reward") -> np.ndarray:
    """One row per seed, one column per episode."""
    return frame.pivot(index="seed", columns="episode", values=metric).to_numpy()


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


def _size_claim(claim: str, paper: float, runs: Runs, reference: str, metric: str,
                statistic, note: str) -> Claim:
    """IL-O's `statistic` against `reference` in `metric`, its ceiling and verdict."""
    est = bootstrap(seed_columns(runs.test, ["IL-O", reference], metric), statistic)
    best, policy = ceiling(runs.test, reference, metric, statistic)
    most = upper_bound(runs.scenario, metric)
    exact = exact_reference(runs.scenario, reference, metric)
    if exact is not None:
        point = float(apply_statistic(statistic, np.array([[most.value, exact]]))[0])
        upper = (point, point, point)
    else:
        ref = seed_columns(runs.test, [reference], metric)[:, 0]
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
        wait = bootstrap(seed_columns(runs.test, ["IL-O", "IL-U"], "wait_time"), percent_decrease)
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
    reward = bootstrap(seed_columns(runs.test, ["IL-O", "TL"], "team_reward"), _diff)
    idle = bootstrap(seed_columns(runs.test, ["TL", "IL-O"], "idle_time"), _diff)
    met = int(reward[1] > 0) + int(idle[1] > 0)
    return Claim("C4", np.nan, *reward, _all_verdict(met, 2),
                 f"R_ILO - R_TL, team reward per episode; I_TL - I_ILO = "
                 f"{_fmt(*idle)} time units" + _held(met, 2))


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
        conv = [first_crossing(x[:, :n], x[:, n], x[:, n + 1], 0.95) for x in (ilo_m, tl_m)]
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
            est = bootstrap(seed_columns(runs.test, [model, base], "idle_time"), _diff)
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
    idle = seed_columns(runs.test, models, "idle_time")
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
    plateau = seed_columns(tail, shares, "team_reward", by="e1_share")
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
    reward = bootstrap(seed_columns(ilo, [a, 0.0], "team_reward", by="noise"), percent_gain)
    idle = bootstrap(seed_columns(frame[frame.noise == a], ["IL-O", "FIFO"], "idle_time"), _diff)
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
"""The size claims on a time, whose ceilings take the policies of every reading (`pool`)."""


def claims_table(runs_by_reading: dict[str, Runs]) -> pd.DataFrame:
    """Every claim for every reading's runs: one row per (claim, reading); C1's and C3's
    ceilings over the policies of every reading (`pool`).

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
                runs = pool(runs_by_reading, reading)
            row = asdict(measure(runs))
            rows.append({**row, "statement": STATEMENTS[claim], "reading": reading})
    return pd.DataFrame(rows)[COLUMNS]


__getattr__ = deprecated(__name__, {
    name: (f"{module.__name__}.{new}", lambda module=module, new=new: getattr(module, new))
    for module, names in ((stats, {"LEVEL": "LEVEL"}),
                          (size_limits, {"CEILING_EXCLUDED": "CEILING_EXCLUDED", "pooled": "pool"}),
                          (sensitivity, {n: n for n in ("HEADLINES", "headline", "factor_label",
                                                        "headline_sensitivity")}))
    for name, new in names.items()})

__all__ = ["VERDICTS", "SIZE_METRICS", "STATEMENTS", "Claim", "size_verdict", "TIME_CLAIMS",
           "CLAIMS", "claims_table", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9",
           "c10", "c11"]
