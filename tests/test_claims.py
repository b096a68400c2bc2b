"""Tests of the claims' rules and intervals on synthetic runs with known answers (no training)."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from balking import AlwaysJoin, Scenario
from balking.studies.claims import (CLAIMS, COLUMNS, VERDICTS, c1, c2, c3, c4, c5, c6, c7,
                                    c8, c9, c10, c11, claims_table, size_verdict)
from balking.studies.sensitivity import HEADLINES, headline, headline_sensitivity
from balking.studies.size_limits import exact_reference, pool
from balking.studies.stats import bootstrap, convergence_episode
from balking.exact.bounds import bound, full_policy_value
from balking.store.paths import ROOT
from balking.studies.experiments import Runs, e1_mix, one_at_a_time, per_seed
from balking.studies.stats import moving_average
from blas import outputs_under_kernels, x86_only

SEEDS = 20
EPISODES = 4000


def _noise(rng, n, sd):
    """Noise of exactly zero mean, so that a group's mean is exactly its target."""
    z = rng.normal(0.0, sd, n)
    return z - z.mean()


def episodes_frame(means, seeds=SEEDS, episodes=5, sd=1.0, seed=0):
    """Test episodes of each model with the given means of team_reward and idle_time."""
    rng = np.random.default_rng(seed)
    n = seeds * episodes
    frames = []
    for model, (reward, idle) in means.items():
        idle_values = idle + _noise(rng, n, sd)
        frames.append(pd.DataFrame({
            "model": model, "seed": np.repeat(np.arange(seeds), episodes),
            "episode": np.tile(np.arange(episodes), seeds),
            "team_reward": reward + _noise(rng, n, sd), "idle_time": idle_values,
            "wait_time": idle_values / 2, "decisions": 20}))
    return pd.concat(frames, ignore_index=True)




def curve_frame(curves, seeds=SEEDS, episodes=EPISODES, sd=1.0, seed=0, model="IL-O",
                column=None):
    """Training episodes: `curves` maps a model (or a value of `column`) to f(episode)."""
    rng = np.random.default_rng(seed)
    t = np.arange(episodes)
    frames = []
    for key, f in curves.items():
        frames.append(pd.DataFrame({
            "model": key if column is None else model,
            **({} if column is None else {column: key}),
            "seed": np.repeat(np.arange(seeds), episodes), "episode": np.tile(t, seeds),
            "team_reward": np.tile(f(t), seeds) + rng.normal(0.0, sd, seeds * episodes),
            "idle_time": 10.0, "decisions": 20}))
    return pd.concat(frames, ignore_index=True)


def rise(start, end, tau):
    return lambda t: end - (end - start) * np.exp(-t / tau)


FREE = Scenario(n_boats=2, n_locations=2, p_fail=(0.0, 0.0, 0.0))
"""The scenario of the synthetic runs: balks never fail, so that no policy need idle or
wait (C1's and C3's upper bounds 100 %) and a balk earns R_T > 0 (C2's bound above 100 %
against the synthetic IL-U's -100): the bounds stay above every synthetic figure."""


def runs_of(test=None, training=None, scenario=FREE, **parts):
    return Runs(scenario, training, test, **parts)


BASE = {"TL": (-120.0, 120.0), "IL-U": (-100.0, 100.0), "FIFO": (-150.0, 100.0),
        "SJF": (-140.0, 95.0)}


BEST = {"best rule": (-40.0, 20.0)}
"""A policy better than every other in reward and idle time: the ceiling's candidate."""


@pytest.mark.parametrize("idle, others, verdict", [
    (32.0, {}, "reproduced"), (30.0, {}, "direction only"), (70.0, BEST, "direction only"),
    (70.0, {}, "beyond best found"), (110.0, {}, "beyond best found"),
    (110.0, BEST, "not reproduced")])
def test_c1_rule(idle, others, verdict):
    claim = c1(runs_of(episodes_frame({**BASE, **others, "IL-O": (-90.0, idle)})))
    assert claim.measured == pytest.approx(100 - idle)
    assert claim.ci_low <= 100 - idle <= claim.ci_high
    assert claim.verdict == verdict and claim.paper == 68


@pytest.mark.parametrize("idle, others, policy, ceiling", [
    (70.0, {}, "IL-O", 30.0), (70.0, BEST, "best rule", 80.0), (110.0, {}, "IL-U", 0.0),
    (90.0, {"SJF": (-140.0, 10.0)}, "IL-O", 10.0)])
def test_c1_ceiling_is_the_least_idle_time_of_the_test_phase(idle, others, policy, ceiling):
    """The best policy but SJF (another operator), FIFO itself a candidate (0 %)."""
    claim = c1(runs_of(episodes_frame({**BASE, **others, "IL-O": (-90.0, idle)})))
    # With no policy better than the reference, FIFO (its own reference) ties IL-U at 0 %.
    assert claim.ceiling_policy in ((policy, "FIFO") if ceiling == 0 else (policy,))
    assert claim.ceiling == pytest.approx(ceiling, abs=1e-9)
    assert claim.ceiling_low <= claim.ceiling <= claim.ceiling_high
    assert claim.ci_low <= claim.ceiling_high


def test_c1_reads_the_waiting_time():
    """With metric "wait_time" C1 compares wait_time (here half the idle time, with FIFO's
    50 + noise): the same decrease, on its own column; a bad metric is refused."""
    frame = episodes_frame({**BASE, "IL-O": (-90.0, 40.0)})
    frame["wait_time"] = frame["idle_time"] / 4
    claim = c1(runs_of(frame), metric="wait_time")
    assert claim.measured == pytest.approx(60.0)
    assert "waiting time" in claim.note
    with pytest.raises(ValueError, match="metric must be one of"):
        c1(runs_of(frame), metric="team_reward")


@pytest.mark.parametrize("reward, others, verdict", [
    (-44.0, {}, "reproduced"), (-80.0, {}, "beyond best found"),
    (-80.0, BEST, "direction only"), (-120.0, BEST, "not reproduced")])
def test_c2_rule(reward, others, verdict):
    claim = c2(runs_of(episodes_frame({**BASE, **others, "IL-O": (reward, 50.0)})))
    assert claim.measured == pytest.approx((reward + 100) / 100 * 100)
    assert claim.verdict == verdict
    best = max(reward, -40.0 if others else -100.0)
    assert claim.ceiling == pytest.approx(best + 100, abs=1e-9)


def test_c2_gain_is_relative_to_the_size_of_a_positive_reward():
    claim = c2(runs_of(episodes_frame({"IL-U": (10.0, 50.0), "IL-O": (15.6, 40.0)}, sd=0.1)))
    assert claim.measured == pytest.approx(56.0) and claim.verdict == "reproduced"
    assert claim.ceiling == pytest.approx(56.0) and claim.ceiling_policy == "IL-O"


@pytest.mark.parametrize("idle, others, verdict", [
    (60.0, {}, "reproduced"), (80.0, {}, "beyond best found"),
    (80.0, BEST, "direction only"), (100.0, BEST, "not reproduced")])
def test_c3_rule(idle, others, verdict):
    claim = c3(runs_of(episodes_frame({**BASE, **others, "IL-O": (-90.0, idle)})))
    assert claim.measured == pytest.approx(100 - idle)
    assert claim.verdict == verdict


def test_a_measured_interval_never_lies_above_its_ceiling():
    """IL-O is a candidate: the ceiling is at least the measured point, for every size
    claim and a spread of synthetic runs (noise sd 5, 6 seeds)."""
    rng = np.random.default_rng(5)
    for trial in range(20):
        ilo = (rng.uniform(-150, -50), rng.uniform(40, 140))
        runs = runs_of(episodes_frame({**BASE, "IL-O": ilo}, seeds=6, sd=5.0, seed=trial))
        for claim in (c1(runs), c2(runs), c3(runs)):
            assert claim.ci_low <= claim.measured <= claim.ceiling <= claim.ceiling_high


def test_size_verdict_order():
    """Inside the interval wins; then beyond the bound's interval; then beyond the
    ceiling's; then the direction. Without a bound nothing is out of reach."""
    assert size_verdict(50, (40, 30, 50), (45, 40, 49), (46, 45, 47)) == "reproduced"
    assert size_verdict(50, (40, 30, 45), (45, 40, 49), (47, 46, 49.9)) == "out of reach"
    assert size_verdict(50, (40, 30, 45), (45, 40, 49), (48, 47, 50)) == "beyond best found"
    assert size_verdict(50, (40, 30, 45), (45, 40, 49)) == "beyond best found"
    assert size_verdict(50, (40, 30, 45), (45, 40, 50), (60, 55, 65)) == "direction only"
    assert size_verdict(50, (10, -1, 20), (45, 40, 60), (70, 65, 75)) == "not reproduced"
    assert size_verdict(50, (60, 55, 65), (60, 55, 65), (60, 55, 65)) == "direction only"


@pytest.mark.parametrize("bound_at, verdict", [(30.0, "out of reach"),
                                               (60.0, "beyond best found")])
def test_c3_upper_bound_is_the_least_idle_time_any_policy_reaches(bound_at, verdict):
    """On a scenario with failing balks, C3's upper bound is 100 (1 - I* / I_ILU), I* the
    exact least idle time (`balking.exact.bounds.bound`), IL-U's measured: IL-U's synthetic
    idle time set so that it is `bound_at` %, the paper's 40 % is out of reach below it
    and beyond the best found (IL-O's 20 %) above."""
    s = Scenario(n_boats=2, n_locations=2)
    least = bound(s, "idle_time").value
    ilu = least / (1 - bound_at / 100)
    frame = episodes_frame({"FIFO": (-150.0, ilu), "IL-U": (-100.0, ilu),
                            "IL-O": (-90.0, 0.8 * ilu)}, sd=0.001 * ilu)
    claim = c3(runs_of(frame, scenario=s))
    assert claim.upper_bound == pytest.approx(bound_at, abs=1e-6)
    assert claim.upper_bound_low <= claim.upper_bound <= claim.upper_bound_high
    assert claim.ceiling == pytest.approx(20.0, abs=1e-6)
    assert claim.bound_method == "exact optimum" and claim.verdict == verdict


def test_c1_upper_bound_against_fifo_valued_exactly():
    """C1's reference, FIFO, is valued exactly where the model is solved: the bound is
    100 (1 - I* / I_FIFO) of exact values, one number, whatever FIFO's runs measured."""
    s = Scenario(n_boats=2, n_locations=2)
    least = bound(s, "idle_time").value
    fifo = full_policy_value(s, AlwaysJoin().join_table(s))["idle_time"]
    assert exact_reference(s, "FIFO", "idle_time") == fifo
    assert exact_reference(s, "IL-U", "idle_time") is None
    assert exact_reference(replace(s, event_process="any-boat"), "FIFO", "idle_time") is None
    frame = episodes_frame({"FIFO": (-150.0, 2 * fifo), "IL-U": (-100.0, fifo),
                            "IL-O": (-90.0, fifo)})
    claim = c1(runs_of(frame, scenario=replace(s, reading="rates")))
    expected = 100 * (1 - least / fifo)
    assert claim.upper_bound == claim.upper_bound_low == claim.upper_bound_high
    assert claim.upper_bound == pytest.approx(expected, rel=1e-12)


def test_time_ceilings_take_every_readings_policies():
    """`pool`: a policy of the other reading's runs of the same dynamics is a candidate of
    C1's ceiling (named with its reading), SJF is not; C2 keeps its own runs."""
    literal = runs_of(episodes_frame({**BASE, "IL-O": (-90.0, 60.0)}))
    rates = runs_of(episodes_frame({**BASE, "IL-O": (-95.0, 40.0)}, seed=1),
                    scenario=replace(FREE, reading="rates"))
    by_reading = {"literal": literal, "rates": rates}
    c1s = {r: c1(pool(by_reading, r)) for r in by_reading}
    assert c1s["literal"].ceiling_policy == "IL-O [rates]"
    assert c1s["rates"].ceiling_policy == "IL-O"
    assert c1s["literal"].ceiling == pytest.approx(60.0) == c1s["rates"].ceiling
    assert c1(literal).ceiling == pytest.approx(40.0) and c2(literal).ceiling_policy == "IL-O"
    models = set(pool({"literal": literal, "rates": rates}, "literal").test.model)
    assert "SJF [rates]" not in models and "FIFO [rates]" in models
    other = runs_of(literal.test, scenario=replace(FREE, repair_factor=4.0))
    assert set(pool({"literal": literal, "rates": other}, "literal").test.model) == set(
        literal.test.model)


@pytest.mark.parametrize("ilo, verdict", [((-100.0, 100.0), "reproduced"),
                                          ((-100.0, 120.0), "not reproduced"),
                                          ((-120.0, 100.0), "not reproduced"),
                                          ((-120.0, 120.0), "not reproduced"),
                                          ((-130.0, 130.0), "not reproduced")])
def test_c4_rule(ilo, verdict):
    claim = c4(runs_of(episodes_frame({**BASE, "IL-O": ilo})))
    assert claim.measured == pytest.approx(ilo[0] + 120)
    assert claim.verdict == verdict



@pytest.mark.parametrize("others, ilo, verdict", [
    ({"IL-U": (-130.0, 90.0), "FIFO": (-150.0, 130.0), "SJF": (-140.0, 95.0)},
     (-100.0, 100.0), "reproduced"),
    ({"IL-U": (-80.0, 90.0), "FIFO": (-90.0, 130.0), "SJF": (-60.0, 95.0)},
     (-125.0, 100.0), "not reproduced")])
def test_c4_reads_the_reward_and_idle_time_of_il_o_and_tl_only(others, ilo, verdict):
    """TL at (-120, 120). In the first frame only IL-O beats TL in reward, in the second
    every model but IL-O does: C4's reward difference is IL-O's minus TL's (exact: the
    noise has zero mean), and a rule reading any other model's reward would change it
    and, for IL-O's place, the verdict; the idle time in its note is I_TL - I_ILO."""
    claim = c4(runs_of(episodes_frame({"TL": (-120.0, 120.0), **others, "IL-O": ilo})))
    assert claim.measured == pytest.approx(ilo[0] + 120.0, abs=1e-9)
    assert claim.ci_low < claim.measured < claim.ci_high
    assert claim.verdict == verdict
    assert claim.note.startswith(f"R_ILO - R_TL, team reward per episode; I_TL - I_ILO = "
                                 f"{120.0 - ilo[1]:.2f} [")

def test_convergence_episode_of_a_step():
    step = (np.arange(EPISODES) >= 1000).astype(float)
    # The centred average of 100 episodes, [i - 50, i + 50), holds 95 ones from i = 1045.
    assert convergence_episode(step)[0] == 1045
    assert convergence_episode(-step)[0] == 1045
    assert convergence_episode(np.zeros(EPISODES))[0] == 0


def test_moving_average_matches_a_direct_mean():
    x = np.random.default_rng(1).normal(size=(2, 300))
    ma = moving_average(x, 10)
    assert ma[1, 100] == pytest.approx(x[1, 95:105].mean())
    assert ma[0, 0] == pytest.approx(x[0, :5].mean())
    assert ma[0, -1] == pytest.approx(x[0, -6:].mean())


@pytest.mark.parametrize("ilo, tl, verdict", [
    (rise(-200, -100, 100), rise(-200, -100, 400), "reproduced"),
    (rise(-200, -100, 300), rise(-200, -100, 400), "not reproduced"),
    (rise(-200, -100, 100), rise(-200, -150, 400), "not reproduced"),
    (rise(-200, -100, 400), rise(-200, -150, 400), "not reproduced")])
def test_c5_rule(ilo, tl, verdict):
    claim = c5(runs_of(training=curve_frame({"IL-O": ilo, "TL": tl})))
    assert claim.verdict == verdict


def test_c5_ratio_of_exponential_rises():
    claim = c5(runs_of(training=curve_frame({"IL-O": rise(-200, -100, 100),
                                             "TL": rise(-200, -100, 400)}, sd=0.5)))

    def converged(tau):
        # The first 100 episodes' mean lies a = tau (1 - exp(-100 / tau)) / 100 of the
        # rise below the end, so 95 % of the rest is made when exp(-t / tau) = 0.05 a.
        a = tau * (1 - np.exp(-100 / tau)) / 100
        return tau * np.log(20 / a)

    assert claim.measured == pytest.approx(converged(100) / converged(400), abs=0.01)
    # The interval is of the estimator, whose noise-free value the moving average shifts.
    t = np.arange(EPISODES)
    noise_free = convergence_episode(np.vstack([rise(-200, -100, 100)(t),
                                                rise(-200, -100, 400)(t)]))
    assert claim.ci_low <= noise_free[0] / noise_free[1] <= claim.ci_high


@pytest.mark.parametrize("tl_idle, met, verdict", [(60.0, 6, "reproduced"),
                                                    (97.0, 5, "not reproduced"),
                                                    (130.0, 4, "not reproduced")])
def test_c6_rule(tl_idle, met, verdict):
    claim = c6(runs_of(episodes_frame({**BASE, "TL": (-100.0, tl_idle), "IL-U": (-95.0, 60.0),
                                       "IL-O": (-90.0, 50.0)})))
    assert claim.measured == met and claim.verdict == verdict


def test_c6_nothing_below_the_baselines():
    models = {m: (-100.0, 100.0) for m in ("TL", "IL-U", "IL-O", "FIFO", "SJF")}
    assert c6(runs_of(episodes_frame(models))).verdict == "not reproduced"


@pytest.mark.parametrize("sjf, verdict, held", [(90.0, "reproduced", 2),
                                                (99.8, "not reproduced", 0),
                                                (110.0, "not reproduced", 0)])
def test_c7_rule(sjf, verdict, held):
    claim = c7(runs_of(episodes_frame({**BASE, "TL": (-100.0, 60.0), "IL-U": (-100.0, 60.0),
                                   "IL-O": (-90.0, 50.0), "SJF": (-100.0, sjf)}, sd=3.0)))
    assert claim.verdict == verdict
    assert claim.note.endswith(f"{held} of 2 conditions hold")
    assert ("largest: yes" in claim.note) == (sjf < 100.0)
    assert claim.measured == pytest.approx(100.0 - sjf)


def rate_frame(after_up, after_down, sd=1.0):
    def phase(after):
        return lambda t: np.where(t < 2150, -100.0, after(t))
    return curve_frame({0.37: phase(after_up), 0.17: phase(after_down)}, sd=sd,
                       column="mu_after")


@pytest.mark.parametrize("up, down, verdict", [
    (lambda t: -80.0 + 0 * t, lambda t: -120.0 + 0 * t, "reproduced"),
    (lambda t: -120.0 + 0 * t, lambda t: -120.0 + 0 * t, "not reproduced"),
    (lambda t: -120.0 - 0.01 * (t - 2150), lambda t: -80.0 + 0.01 * (t - 2150),
     "not reproduced")])
def test_c8_rule(up, down, verdict):
    claim = c8(runs_of(rate_change=rate_frame(up, down)))
    assert claim.verdict == verdict


def test_c8_counts_a_slope_settled_by_its_size():
    """A slope of 1 per 1000 episodes, significant but below 2 % of a plateau of -80 or
    -120, counts as settled: 4 of 4 conditions, each counted once."""
    claim = c8(runs_of(rate_change=rate_frame(lambda t: -80.0 + 0.001 * (t - 4000),
                                              lambda t: -120.0 + 0.001 * (t - 4000),
                                              sd=0.2)))
    assert "slope 1.00 [" in claim.note
    assert claim.verdict == "reproduced" and claim.note.endswith("4 of 4 conditions hold")


def test_c8_jump_and_slope_are_measured():
    claim = c8(runs_of(rate_change=rate_frame(lambda t: -80.0 + 0 * t,
                                              lambda t: -120.0 + 0 * t)))
    assert claim.measured == pytest.approx(20.0, abs=0.2)
    assert claim.ci_low < claim.measured < claim.ci_high < claim.ci_low + 1.0


def mix_frame(plateaus, sd=1.0):
    return curve_frame({p: (lambda t, r=r: np.where(t < 2150, -100.0, r))
                        for p, r in plateaus.items()}, sd=sd, column="e1_share")


@pytest.mark.parametrize("plateaus, verdict", [
    ({1.0: -150, 0.8: -140, 0.5: -125, 0.1: -105, 0.0: -100}, "reproduced"),
    ({1.0: -150, 0.8: -120, 0.5: -125, 0.1: -105, 0.0: -100}, "not reproduced"),
    ({1.0: -100, 0.8: -120, 0.5: -125, 0.1: -105, 0.0: -150}, "not reproduced")])
def test_c9_rule(plateaus, verdict):
    claim = c9(runs_of(mix_change=mix_frame(plateaus)))
    assert claim.verdict == verdict
    assert claim.measured == pytest.approx(plateaus[0.0] - plateaus[1.0], abs=0.5)


def test_c9_equal_plateaus_are_not_ordered():
    claim = c9(runs_of(mix_change=mix_frame({p: -100 for p in (1.0, 0.5, 0.0)}, sd=0.0)))
    assert claim.verdict == "not reproduced"


def noise_frame(reward_noisy, idle_noisy):
    clean = episodes_frame({"IL-O": (-100.0, 50.0), "FIFO": (-150.0, 100.0)}).assign(noise=0.0)
    noisy = episodes_frame({"IL-O": (reward_noisy, idle_noisy), "FIFO": (-150.0, 100.0)},
                       seed=1).assign(noise=0.5)
    return pd.concat([clean, noisy], ignore_index=True)


@pytest.mark.parametrize("reward, idle, verdict, held", [
    (-105.0, 50.0, "reproduced", 2), (-130.0, 50.0, "not reproduced", 1),
    (-105.0, 100.0, "not reproduced", 1), (-130.0, 100.0, "not reproduced", 0)])
def test_c10_rule(reward, idle, verdict, held):
    claim = c10(runs_of(noise=noise_frame(reward, idle)))
    assert claim.measured == pytest.approx(reward + 100)
    assert claim.verdict == verdict
    assert claim.note.endswith(f"{held} of 2 conditions hold")


def test_c11_counts_decisions_per_model_and_seed():
    claim = c11(runs_of(training=curve_frame({"IL-O": np.zeros_like, "TL": np.zeros_like},
                                             seeds=3, episodes=100)))
    assert claim.verdict == "not applicable" and claim.measured == 100 * 20


def test_missing_runs_are_reported():
    with pytest.raises(ValueError, match="rate_change"):
        c8(runs_of(test=episodes_frame(BASE)))
    with pytest.raises(ValueError, match="IL-O"):
        c1(runs_of(test=episodes_frame(BASE)))


def test_bootstrap_interval_of_a_mean_contains_the_truth():
    x = np.random.default_rng(2).normal(5.0, 2.0, 400)
    point, low, high = bootstrap(x, lambda m: m[:, 0])
    assert point == pytest.approx(x.mean())
    assert low < 5.0 < high
    assert high - low == pytest.approx(2 * 1.96 * 2.0 / np.sqrt(400), rel=0.15)



def test_bootstrap_interval_is_at_the_95_percent_level():
    """Resampling 400 values of mean 0 and (population) standard deviation 1 gives means
    of standard deviation 1 / 20, nearly normal: the 95 % percentile interval's ends are
    at -+1.96 / 20, within 4 % (20000 resamples: the Monte Carlo error of a 2.5 % quantile
    is about 1 %). A 90 % interval's ends, at -+1.645 / 20, are 16 % closer in."""
    x = np.random.default_rng(5).normal(size=400)
    x = (x - x.mean()) / x.std()
    _, low, high = bootstrap(x, lambda m: m[:, 0], n_resamples=20000, seed=1)
    assert low == pytest.approx(-1.96 / 20, rel=0.04)
    assert high == pytest.approx(1.96 / 20, rel=0.04)

def test_bootstrap_resamples_seeds_jointly():
    x = np.random.default_rng(3).normal(0.0, 10.0, 30)
    point, low, high = bootstrap(np.column_stack([x + 1.0, x]), lambda m: m[:, 0] - m[:, 1])
    assert point == pytest.approx(1.0) and low == pytest.approx(1.0)
    assert high == pytest.approx(1.0)


BOOTSTRAP_BITS = """
import numpy as np
from balking.studies.claims import _slope
from balking.studies.stats import bootstrap
values = np.random.default_rng(1).normal(size=(30, 2)) * 37.3
print(bootstrap(values, lambda m: m[:, 0] / m[:, 1]))
print(bootstrap(values.T.copy(), _slope))
"""


@pytest.mark.slow
@x86_only
def test_bootstrap_gives_the_same_bits_under_every_blas_kernel():
    """The interval does not depend on the matrix-product kernel OpenBLAS selects for the
    CPU (as a matrix product of resample counts and values did, in the last bits)."""
    assert len(outputs_under_kernels(BOOTSTRAP_BITS)) == 1


def test_bootstrap_interval_of_a_ratio_covers_the_truth_95_percent_of_the_time():
    rng = np.random.default_rng(4)
    covered = 0
    for i in range(300):
        x = np.column_stack([rng.normal(30.0, 5.0, 30), rng.normal(100.0, 10.0, 30)])
        _, low, high = bootstrap(x, lambda m: 100 * (1 - m[:, 0] / m[:, 1]), 1000, seed=i)
        covered += low <= 70.0 <= high
    # A percentile bootstrap of 30 seeds covers slightly less than 95 %; 300 trials.
    assert 0.89 <= covered / 300 <= 0.98


def test_bootstrap_checks_its_input():
    with pytest.raises(ValueError, match="seeds"):
        bootstrap([1.0], lambda m: m[:, 0])
    with pytest.raises(ValueError, match="n_resamples"):
        bootstrap([1.0, 2.0], lambda m: m[:, 0], n_resamples=10)


def full_runs():
    test = episodes_frame({**BASE, "IL-O": (-90.0, 30.0)})
    return runs_of(test=test, training=curve_frame({"IL-O": rise(-200, -100, 100),
                                                    "TL": rise(-200, -100, 400)}),
                   rate_change=rate_frame(lambda t: -80.0 + 0 * t, lambda t: -120.0 + 0 * t),
                   mix_change=mix_frame({1.0: -150, 0.5: -125, 0.0: -100}),
                   noise=noise_frame(-105.0, 50.0))


def test_claims_table_has_every_claim_and_reading():
    runs = full_runs()
    table = claims_table({"literal": runs, "rates": runs})
    assert list(table.columns) == COLUMNS
    assert len(table) == 22 and set(table.claim) == set(CLAIMS)
    assert set(table.verdict) <= set(VERDICTS)
    assert set(zip(table.claim, table.reading)) == {(c, r) for c in CLAIMS
                                                    for r in ("literal", "rates")}
    assert (table.note.str.len() > 0).all()
    assert table.set_index(["claim", "reading"]).loc[("C1", "rates"), "verdict"] == "direction only"
    sizes = table.claim.isin(["C1", "C2", "C3"])
    assert table[sizes].ceiling.notna().all() and table[~sizes].ceiling.isna().all()
    assert (table[sizes].ceiling_policy != "").all() and (table[~sizes].ceiling_policy == "").all()


def test_headline_ratios():
    table = headline(runs_of(test=episodes_frame({**BASE, "IL-O": (-90.0, 50.0)})))
    assert list(table.ratio) == list(HEADLINES)
    expected = {"idle IL-O vs FIFO": 50.0, "reward IL-O vs IL-U": 10.0,
                "idle IL-O vs IL-U": 50.0, "reward IL-O vs TL": 25.0, "idle IL-O vs TL": 58.333}
    assert table.set_index("ratio")["mean"].to_dict() == pytest.approx(expected, abs=1e-3)
    assert (table.ci_low <= table["mean"]).all() and (table["mean"] <= table.ci_high).all()


def test_the_headline_sensitivity_is_the_headline_of_each_setting_kept_and_read_back(
        tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    factors = {"task_time": [40 / 6, np.inf], "nq_counts": ["queue"]}
    table = headline_sensitivity(["literal"], factors, episodes=30, seeds=2, test_episodes=3)
    settings = [("reading", "literal"), ("task_time", "6.667"), ("task_time", "inf"),
                ("nq_counts", "queue")]
    assert list(zip(table.factor, table.value))[::len(HEADLINES)] == settings
    assert (table.reading == "literal").all() and len(table) == 4 * len(HEADLINES)
    queue = next(runs for factor, _, runs in one_at_a_time(
        Scenario(), {"nq_counts": ["queue"]}, 30, 2, 3) if factor == "nq_counts")
    expected = headline(queue)
    got = table[table.factor == "nq_counts"].reset_index(drop=True)
    pd.testing.assert_frame_equal(got[list(expected.columns)], expected, check_exact=True,
                                  check_dtype=False)
    assert headline_sensitivity(["literal"], factors, 30, 2, 3).equals(table)
    with pytest.raises(ValueError, match=r"readings\[1\] must be one of"):
        headline_sensitivity(["literal", "both"], factors, 30, 2, 3)
    for readings in (5, "literal", []):
        with pytest.raises(ValueError, match=r"^readings must be a non-empty list of"):
            headline_sensitivity(readings, factors, 30, 2, 3)
    with pytest.raises(TypeError, match="factors must be a dict"):
        headline_sensitivity(["literal"], 5, 30, 2, 3)
    with pytest.raises(ValueError, match="task_time must be a non-empty sequence"):
        headline_sensitivity(["literal"], {"task_time": 5}, 30, 2, 3)


def test_per_seed_averages_within_seed_and_model():
    frame = episodes_frame({"A": (1.0, 2.0), "B": (3.0, 4.0)}, seeds=3, episodes=4, sd=0.0)
    means = per_seed(frame)
    assert len(means) == 6 and "episode" not in means.columns
    assert means.set_index(["model", "seed"]).loc[("B", 2), "idle_time"] == 4.0


def test_e1_mix_and_factor_checks():
    assert e1_mix(Scenario(), 0.5) == (0.5, 0.25, 0.25)
    with pytest.raises(ValueError, match="share"):
        e1_mix(Scenario(), 1.5)
    with pytest.raises(ValueError, match="factors"):
        next(one_at_a_time(Scenario(), {"speed": [1]}))


@pytest.mark.parametrize("name, rows", [("claims", 6), ("landscape", 432)])
def test_the_committed_claims_respect_their_ceilings(name, rows):
    """data/claims.csv and data/landscape.csv: every size claim has a ceiling that its
    measured interval does not lie above and an upper bound whose interval reaches the
    ceiling's; it says "out of reach" exactly when the paper's figure lies above the
    bound's interval and outside the measured one, "beyond best found" when it lies
    between the ceiling's interval and the bound's.

    The bound is an exact expectation (C2's and C3's relative to IL-U as measured), the
    ceiling one policy measured on the same finite test episodes (often the optimal policy
    itself, or IL-U), so the ceiling's point can lie above the bound's by the sampling
    error of that policy or of the IL-U reference: only the intervals are compared, and
    C1, whose bound involves no measured run, must not lie below the ceiling's interval."""
    table = pd.read_csv(ROOT / "data" / f"{name}.csv")
    sizes = table[table.claim.isin(["C1", "C2", "C3"])]
    assert len(sizes) == rows and sizes.ceiling.notna().all()
    assert (sizes.ci_low <= sizes.ceiling_high).all()
    assert (sizes.measured <= sizes.ceiling + 1e-9).all()
    assert sizes.upper_bound.notna().all()
    assert (sizes.upper_bound_high >= sizes.ceiling_low).all()
    c1 = sizes[sizes.claim == "C1"]
    assert (c1.upper_bound >= c1.ceiling_low).all()
    inside = (sizes.ci_low <= sizes.paper) & (sizes.paper <= sizes.ci_high)
    out = ~inside & (sizes.paper > sizes.upper_bound_high)
    beyond = ~inside & ~out & (sizes.paper > sizes.ceiling_high)
    assert ((sizes.verdict == "out of reach") == out).all()
    assert ((sizes.verdict == "beyond best found") == beyond).all()
    assert set(table.verdict) <= set(VERDICTS)


@pytest.mark.parametrize("name, home", [
    ("LEVEL", "balking.studies.stats"), ("CEILING_EXCLUDED", "balking.studies.size_limits"),
    ("HEADLINES", "balking.studies.sensitivity"), ("headline", "balking.studies.sensitivity"),
    ("factor_label", "balking.studies.sensitivity"),
    ("headline_sensitivity", "balking.studies.sensitivity")])
def test_the_names_that_left_the_claims_warn_and_give_their_new_homes(name, home):
    import importlib

    import balking.studies.claims as claims
    with pytest.warns(DeprecationWarning, match=f"claims.{name} is deprecated.*use {home}.{name}"):
        found = getattr(claims, name)
    assert found is getattr(importlib.import_module(home), name)


def test_the_names_the_claims_still_use_import_from_them_without_a_warning():
    import warnings

    from balking.studies import size_limits, stats
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from balking.studies.claims import (bootstrap, ceiling, convergence_episode,
                                            exact_reference, percent_gain)
    assert (bootstrap, convergence_episode, percent_gain) == (
        stats.bootstrap, stats.convergence_episode, stats.percent_gain)
    assert (ceiling, exact_reference) == (size_limits.ceiling, size_limits.exact_reference)


@pytest.mark.parametrize("module, old, new", [
    ("balking.studies.size_limits", "pooled", "pool"),
    ("balking.studies.claims", "pooled", "pool"),
    ("balking.studies.experiments", "tagged", "tag"),
    ("balking.studies.learning", "merged", "merge"),
    ("balking.report.learning_text", "described", "describe")])
def test_the_renamed_actions_keep_their_old_names_for_a_release(module, old, new):
    import importlib

    found = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=f"{module}.{old} is deprecated.*use .*{new}"):
        alias = getattr(found, old)
    home = {"balking.studies.claims": "balking.studies.size_limits"}.get(module, module)
    assert alias is getattr(importlib.import_module(home), new)
