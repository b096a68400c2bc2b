"""The commentary of the sensitivity study, worded from its tables.

Each function takes the tables of `balking.studies.sensitivity.headline_sensitivity` and
`balking.studies.sensitivity`, and `run`, the words that name the run
(`balking.report.notebook.run_parameters`), and returns the Markdown that
`balking.report.notebook.prose` renders: what this run's numbers say, computed from them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..studies.sensitivity import factor_label
from ..studies.stats import LEVEL
from ..studies.sensitivity import PAPER, LongRuns, fixed_agreement, trend
from ..studies.stats import check_frame
from .notebook import differs, interval, number, percent, pm, readings_text, versus

SENSITIVITY_COLUMNS = ["factor", "value", "reading", "ratio", "mean", "ci_low", "ci_high"]


def _at(sensitivity, ratio, reading, factor="reading", value=None):
    """The row for `ratio` under `reading` with `factor` at `value` (by default the
    default setting)."""
    value = reading if factor == "reading" else value
    rows = sensitivity[(sensitivity.ratio == ratio) & (sensitivity.reading == reading)
                       & (sensitivity.factor == factor) & (sensitivity.value == value)]
    return rows.iloc[0]


def _rows_of(sensitivity, ratio, reading=None):
    rows = sensitivity[sensitivity.ratio == ratio]
    return rows if reading is None else rows[rows.reading == reading]


def _where(row):
    """The setting of a row, as the prose names it."""
    return "the default" if row.factor == "reading" else f"`{row.factor}` {row.value}"


def _quoted(row):
    """A ratio with its interval: "17.3 % [15.8, 18.6]"."""
    return f"{percent(row['mean'])} {interval(row.ci_low, row.ci_high)}"


def _extreme(rows, largest=True):
    return rows.loc[rows["mean"].idxmax() if largest else rows["mean"].idxmin()]


def headlines_text(sensitivity: pd.DataFrame, readings: Sequence[str],
                   repair_factors: Sequence[float], training_episodes: Sequence[int],
                   run: str) -> str:
    """Four findings of the one-factor-at-a-time table: whether a setting reaches the
    paper's idle-time figures, where the reward gain over IL-U reaches 56 %, IL-O against
    TL, and the effect of the training length.

    Parameters
    ----------
    sensitivity : pandas.DataFrame
        The table of `headline_sensitivity` (`SENSITIVITY_COLUMNS`).
    readings : sequence of str
        The readings it was run under.
    repair_factors, training_episodes : sequence
        The values of the factors `repair_factor` and `episodes` it holds.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown: a sentence and four list items.

    Raises
    ------
    ValueError
        If `sensitivity` lacks a column.
    """
    check_frame(sensitivity, SENSITIVITY_COLUMNS, "sensitivity")

    def at(ratio, reading, factor="reading", value=None):
        return _at(sensitivity, ratio, reading, factor, value)

    def rows_of(ratio, reading=None):
        return _rows_of(sensitivity, ratio, reading)

    def per_reading(ratio, factor, value):
        """`ratio` at one setting under each reading: "x % [a, b] (literal), ..."."""
        return ", ".join(f"{_quoted(at(ratio, r, factor, value))} ({r})" for r in readings)

    # 1. The idle-time decreases against the paper's 68 % and 40 %.
    reached = [ratio for ratio in ("idle IL-O vs FIFO", "idle IL-O vs IL-U")
               if rows_of(ratio).ci_high.max() >= PAPER[ratio]]
    top_fifo = _extreme(rows_of("idle IL-O vs FIFO"))
    top_ilu = _extreme(rows_of("idle IL-O vs IL-U"))
    longest = factor_label(max(repair_factors))
    negative = [r for r in readings
                if at("idle IL-O vs FIFO", r, "repair_factor", longest)["mean"] < 0]
    idle_note = ("; where it is negative IL-O idles more than FIFO: the failure's penalty "
                 r"$R_F \bar\mu/\bar\lambda + N_q$ does not depend on how long a repair takes, "
                 f"so IL-O keeps balking while each failure costs {longest} services"
                 if negative else "")
    first = (f"- **{'No setting reaches' if not reached else 'Some settings reach'} the "
             f"paper's 68 % or 40 %.** IL-O's idle-time decrease against FIFO is at most "
             f"{_quoted(top_fifo)} ({_where(top_fifo)}, {top_fifo.reading} reading), against "
             f"IL-U at most {_quoted(top_ilu)} ({_where(top_ilu)}, {top_ilu.reading} reading). "
             f"With `repair_factor` {longest} (a repair {longest} times as long as a service) "
             f"the decrease against FIFO is "
             f"{per_reading('idle IL-O vs FIFO', 'repair_factor', longest)}{idle_note}.")

    # 2. The reward gain over IL-U against the paper's 56 %.
    gain = "reward IL-O vs IL-U"
    covering = [r for r in readings if rows_of(gain, r).ci_high.max() >= PAPER[gain]]
    spans = []
    for r in readings:
        rows = rows_of(gain, r)
        low, high = _extreme(rows, largest=False), _extreme(rows)
        spans.append(f"{r}: {percent(low['mean'])} ({_where(low)}) to {percent(high['mean'])} "
                     f"({_where(high)}), {percent(at(gain, r)['mean'])} at the default")
    second = (f"- **The paper's 56 % gain over IL-U is reached, its interval covering 56 % or "
              f"lying above, under {readings_text(covering)}.** Over the settings: "
              f"{'; '.join(spans)}.")

    # 3. IL-O against TL.
    tl_gain, tl_idle = "reward IL-O vs TL", "idle IL-O vs TL"
    endless = rows_of(tl_gain)[(rows_of(tl_gain).factor == "task_time")
                               & (rows_of(tl_gain).value == "inf")]
    with_tasks = rows_of(tl_gain).drop(endless.index)
    spans = [f"{percent(with_tasks[with_tasks.reading == r]['mean'].min())} to "
             f"{percent(with_tasks[with_tasks.reading == r]['mean'].max())} ({r})"
             for r in readings]
    all_above = bool((with_tasks.ci_low > 0).all())
    endless_text = (f"; with tasks that never end it is "
                    f"{per_reading(tl_gain, 'task_time', 'inf')}, where the joint state no "
                    "longer holds each boat's tasks left and TL's table is far smaller"
                    if len(endless) else "")
    shortest = factor_label(min(repair_factors))
    repairs = " and ".join(f"{per_reading(tl_idle, 'repair_factor', rf)} with `repair_factor` "
                           f"{rf}" for rf in dict.fromkeys((shortest, longest)))
    third = (f"- **IL-O's reward gain over TL has an interval above 0 in "
             f"{'every' if all_above else 'not every'} setting with tasks**: "
             f"{', '.join(spans)}{endless_text}. The idle-time decrease against TL is "
             f"{repairs}.")

    # 4. Training length.
    lengths = [factor_label(n) for n in training_episodes]
    fourth = ("- **Training length**: IL-O's reward gain over TL is " + "; ".join(
        f"{', '.join(percent(at(tl_gain, r, 'episodes', n)['mean']) for n in lengths)} in the "
        f"{r} reading" for r in readings) + f" after {', '.join(lengths)} episodes.")
    return (f"In this run ({run}), intervals at {100 * LEVEL:g} % over seeds:\n\n"
            f"{first}\n{second}\n{third}\n{fourth}")


def fixed_text(all_models: pd.DataFrame, readings: Sequence[str], run: str) -> str:
    """The best test reward and least idle time of each reading beside Naor's and IL-O's,
    and always-balk against FIFO.

    Parameters
    ----------
    all_models : pandas.DataFrame
        The table of `balking.studies.sensitivity.model_summary` (reading, model, metric,
        mean, sem), holding Naor, IL-O, FIFO and always-balk.
    readings : sequence of str
        The readings it holds.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `all_models` lacks a column.
    """
    check_frame(all_models, ["reading", "model", "metric", "mean", "sem"], "all_models")

    def model_pm(reading, model, metric):
        row = all_models[(all_models.reading == reading) & (all_models.model == model)
                         & (all_models.metric == metric)]
        return pm(row["mean"].iloc[0], row["sem"].iloc[0])

    def best_text(reading, best, metric):
        """The best model's `metric`, with Naor's and IL-O's when they are not the best."""
        others = [f"{m} {model_pm(reading, m, metric)}" for m in ("Naor", "IL-O") if m != best]
        return f"{best}'s ({model_pm(reading, best, metric)}; {', '.join(others)})"

    sentences, balked_less = [], []
    for r in readings:
        part = all_models[all_models.reading == r].pivot(index="model", columns="metric",
                                                         values="mean")
        best_reward, least_idle = part.team_reward.idxmax(), part.idle_time.idxmin()
        worst_reward = part.team_reward.idxmin()
        balk_minus_fifo = part.loc["always-balk", "idle_time"] - part.loc["FIFO", "idle_time"]
        if part.loc["always-balk", "idle_time"] < part.loc["FIFO", "idle_time"]:
            balked_less.append(r)
        sentences.append(
            f"In the {r} reading the highest test reward is "
            f"{best_text(r, best_reward, 'team_reward')} and the lowest idle time is "
            f"{best_text(r, least_idle, 'idle_time')}. Always-balk's reward, "
            f"{model_pm(r, 'always-balk', 'team_reward')}, is "
            f"{'the lowest' if worst_reward == 'always-balk' else 'not the lowest'}, and its "
            f"idle time, {model_pm(r, 'always-balk', 'idle_time')}, is "
            f"{differs(balk_minus_fifo, unit=' time units')} "
            f"FIFO's ({model_pm(r, 'FIFO', 'idle_time')}).")
    why = (" Where always-balk idles less than FIFO, the failures' repairs cost less idle time "
           "than every boat queueing." if balked_less else "")
    return f"In this run ({run}), mean ± SEM over seeds: {' '.join(sentences)}{why}"


GAP_MODELS = ("Naor", "IL-O", "TL", "IL-U", "FIFO", "SJF")
"""The models whose gap to the optimum `optimal_text` quotes, in its order."""


def optimal_text(optimal: pd.DataFrame, readings: Sequence[str], run: str) -> str:
    """The fixed policies' simulated values against their exact values, each model's gap
    to the optimum, TL against IL-O, and the optimum's idle time on the queue-only
    problem.

    Parameters
    ----------
    optimal : pandas.DataFrame
        The table of `balking.studies.sensitivity.optimal_gap`.
    readings : sequence of str
        The readings it holds.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `optimal` lacks a column.
    """
    z_reward, z_idle = fixed_agreement(optimal)
    agree = max(z_reward, z_idle) <= 2
    gaps = optimal.set_index(["reading", "model"])["gap"]
    by_model = "; ".join(f"{m}'s " + ", ".join(f"{number(gaps[(r, m)], 2)} ({r})"
                                               for r in readings) for m in GAP_MODELS)
    table = optimal.set_index(["reading", "model"])

    def tl_and_ilo(r):
        """TL's and IL-O's simulated reward, and z of TL - IL-O."""
        (tl, tl_sem), (ilo, ilo_sem) = (table.loc[(r, m), ["reward", "reward_sem"]]
                                        for m in ("TL", "IL-O"))
        return (f"{pm(tl, tl_sem)} and {pm(ilo, ilo_sem)} in the {r} reading "
                f"(z = {number((tl - ilo) / np.hypot(tl_sem, ilo_sem))})")

    above, idle_words = [], []
    for r in readings:
        others = table.loc[r].drop("optimal")
        lowest = others["idle"].fillna(others["idle_exact"]).min()
        optimum_idle = table.loc[(r, "optimal"), "idle_exact"]
        if optimum_idle > lowest:
            above.append(r)
        idle_words.append(f"{number(optimum_idle)} in the {r} reading, "
                          f"{versus(optimum_idle, lowest)} the lowest of the other models' "
                          f"({number(lowest)})")
    trade = (f": in {readings_text(above)} the policy that maximises the reward does not "
             "minimise the idle time" if above else "")
    return (f"In this run ({run}), the simulated values of the fixed policies "
            f"{'agree with' if agree else 'differ from'} their exact values within 2 SEMs "
            f"(largest $|z|$ {number(z_reward)} in reward and {number(z_idle)} in idle time), "
            "a check of the simulator and the solver against each other. The gap to the "
            f"optimum's expected reward per episode is {by_model}. In this problem the reward "
            f"of TL and that of IL-O are {'; '.join(tl_and_ilo(r) for r in readings)}. The "
            f"reward-optimal policy's expected idle time is {'; '.join(idle_words)}{trade}.")


def long_text(long: LongRuns, sensitivity: pd.DataFrame, readings: Sequence[str],
              checkpoints: Sequence[int], episodes: int, run: str) -> str:
    """TL's test phases after long training against IL-O's, the trend of TL's learning
    curve (`trend`), C5's "similar team reward", and IL-O's gain over TL with tasks that
    never end.

    Parameters
    ----------
    long : LongRuns
        The runs of `balking.studies.sensitivity.long_runs` (TL beside IL-O).
    sensitivity : pandas.DataFrame
        The table of `headline_sensitivity`.
    readings : sequence of str
        The readings of `long`.
    checkpoints : sequence of int
        TL's checkpoints.
    episodes : int
        IL-O's training episodes.
    run : str
        The words naming the run.

    Returns
    -------
    str
        Markdown, one paragraph.

    Raises
    ------
    ValueError
        If `sensitivity` lacks a column.
    """
    check_frame(sensitivity, SENSITIVITY_COLUMNS, "sensitivity")
    long_test = long.test

    def test_pm(reading, model, metric, trained):
        row = long_test[(long_test.reading == reading) & (long_test.model == model)
                        & (long_test.metric == metric) & (long_test.trained_episodes == trained)]
        return row["mean"].iloc[0], row["sem"].iloc[0]

    checkpoints = sorted(checkpoints)
    sentences, still_rising, similar = [], [], []
    for r in readings:
        rewards = ", ".join(f"{pm(*test_pm(r, 'TL', 'team_reward', n))} after {n}"
                            for n in checkpoints)
        idles = ", ".join(f"{pm(*test_pm(r, 'TL', 'idle_time', n))}" for n in checkpoints)
        last_gap = (test_pm(r, "IL-O", "team_reward", episodes)[0]
                    - test_pm(r, "TL", "team_reward", checkpoints[-1])[0])
        slope, slope_sem = trend(long.blocks, r)
        if slope >= 2 * slope_sem:
            still_rising.append(r)
        if abs(last_gap) <= 0.05 * abs(test_pm(r, "TL", "team_reward", checkpoints[-1])[0]):
            similar.append(r)
        sentences.append(
            f"In the {r} reading TL's test reward is {rewards} episodes (IL-O after {episodes}: "
            f"{pm(*test_pm(r, 'IL-O', 'team_reward', episodes))}), its idle time {idles} (IL-O: "
            f"{pm(*test_pm(r, 'IL-O', 'idle_time', episodes))}); after {checkpoints[-1]} "
            f"episodes TL's reward is {differs(-last_gap)} IL-O's, and its learning curve's "
            f"slope over the last fifth of training is {pm(slope, slope_sem)} per 10000 "
            "episodes.")
    gains = sensitivity[sensitivity.ratio == "reward IL-O vs TL"]
    endless = gains[(gains.factor == "task_time")
                    & (gains.value == "inf")].set_index("reading")["mean"]
    default_gain = gains[gains.factor == "reading"].set_index("reading")["mean"]
    if len(endless):
        smaller = bool((endless < default_gain[endless.index]).all())
        state_text = (
            " With tasks that never end, where TL's joint state is much smaller, IL-O's reward "
            "gain over TL is " + ", ".join(f"{percent(endless[r])} against "
                                           f"{percent(default_gain[r])} with tasks ({r})"
                                           for r in endless.index)
            + (": this supports the paper's explanation that the size of TL's state space, not "
               "what it observes, holds it back." if smaller else
               ": it is not smaller in every reading, so this run does not support the paper's "
               "explanation that the size of TL's state space holds it back."))
    else:
        state_text = ""
    return (f"In this run ({run}), TL trained up to {checkpoints[-1]} episodes, "
            f"{checkpoints[-1] / episodes:g} times the {episodes} of the other runs. "
            f"{' '.join(sentences)} The slope is at least twice its SEM, TL still rising, in "
            f"{readings_text(still_rising)}. \"Both reach a similar team reward\" (IL-O - TL "
            "within 5 % of TL's reward, the size criterion of claim C5) holds after "
            f"{checkpoints[-1]} episodes in {readings_text(similar)}.{state_text}")


__all__ = ["SENSITIVITY_COLUMNS", "GAP_MODELS", "headlines_text", "fixed_text",
           "optimal_text", "long_text"]
