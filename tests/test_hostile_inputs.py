"""Hostile inputs to the public API: each bad argument is refused with a ValueError or a
TypeError whose message names the parameter and what it accepts; the extremes that are
allowed give finite, right results; sizes are checked before anything is allocated.

(Bad inputs already covered by test_scenario.py, test_analysis.py and the other modules'
tests are not repeated here.)
"""

import functools
import math
import re
import tracemalloc
from fractions import Fraction

import numpy as np
import pandas as pd
import pytest

import balking.model.checks
from balking import (AlwaysBalk, AlwaysJoin, IndependentLearners, NaorPolicy, Policy,
                     QLearner, QTable, RandomPolicy, Scenario, Schedule, TeamLearner,
                     ThresholdPolicy, evaluate, mm1k, naor_threshold, naor_thresholds,
                     revenue_threshold, social_threshold, train)
from balking.exact.naor import MM1K, REAL_RANGE, revenue, welfare
from balking.studies.claims import claims_table
from balking.studies.sensitivity import headline
from balking.studies.stats import bootstrap, convergence_episode
from balking.studies.experiments import (e1_mix, long_training, mix_change, noise_test,
                                 one_at_a_time, paper_runs, per_seed, rate_change,
                                 test_phase)
from balking.agents.learners import UntrainedSeedError
from balking.exact.optimal import policy_value, queue_only, solve
from balking.model.scenario import RATE_RANGE, REWARD_LIMIT, SIZE_LIMITS
from balking.studies.stats import learning_curve, moving_average, paired_change, summary

S = Scenario()
SCHEDULE = S.changed(5, mu=0.3)
QUEUE_ONLY = queue_only(S)
SHAPE = (S.n_events, S.n_boats + 1)
ONE_EVENT = Scenario(event_names=("E",), p_fail=(0.5,), event_mix=(1.0,))
FRAME = pd.DataFrame({"model": ["A", "A", "B", "B"], "seed": [0, 1, 0, 1],
                      "episode": [0, 0, 0, 0], "team_reward": [1.0, 2.0, 3.0, 4.0],
                      "idle_time": [1.0, 1.0, 2.0, 2.0]})


def first_column(m):
    """A bootstrap statistic: the first column's mean."""
    return m[:, 0]


@functools.cache
def trained_il_o():
    """IL-O trained for one episode on seed 0."""
    learner = IndependentLearners(observe_queue=True)
    train(S, learner, 1, seeds=[0], progress=False)
    return learner


def shown(value) -> str:
    """A value as a test id shows it, the same in every process (no memory address)."""
    return re.sub(r" at 0x[0-9a-f]+", "", repr(value))


def case(func, *args, match, exc=ValueError, **kwargs):
    """One hostile call: func(*args, **kwargs) must raise `exc` matching `match`."""
    shown_args = ", ".join([shown(a)[:30] for a in args]
                           + [f"{k}={shown(v)}"[:40] for k, v in kwargs.items()])
    name = getattr(func, "__name__", "call")
    return pytest.param(func, args, kwargs, exc, match, id=f"{name}({shown_args})")


RATE = r"a finite rate in \[1e-9, 1e9\]"
SCENARIO_RATE = rf"{RATE} \(> 0, and bounded so that every reward stays finite\)"
REWARD = r"a finite number in \[-1e9, 1e9\]"
REAL = r"a finite real number in \[1e-100, 1e100\]"
NEED = r"would need [\d.]+ [KMGTPE]iB of memory, more than MEMORY_LIMIT = 1 GiB"

CASES = [
    # Scenario: sizes.
    case(Scenario, n_boats=1001, n_locations=1001,
         match=r"^n_boats must be an integer in \[1, 1000\], got 1001$"),
    case(Scenario, n_boats=np.int64(0), match=r"^n_boats must be an integer in \[1, 1000\]"),
    case(Scenario, n_boats="5", match=r"^n_boats must be an integer"),
    case(Scenario, n_boats=None, match=r"^n_boats must be an integer"),
    case(Scenario, n_locations=10**7 + 1,
         match=r"^n_locations must be an integer in \[1, 10000000\]"),
    case(Scenario, n_locations=30.0, match=r"^n_locations must be an integer"),
    case(Scenario, episode_events=10**7 + 1,
         match=r"^episode_events must be an integer in \[1, 10000000\]"),
    case(Scenario, episode_events=10**400, match=r"^episode_events must be an integer in"),
    case(Scenario, episode_events=20.0, match=r"^episode_events must be an integer"),
    # Scenario: rates and reward constants.
    case(Scenario, mu=5e-324, match=rf"^mu must be {SCENARIO_RATE}, got 5e-324$"),
    case(Scenario, mu=1e300, match=rf"^mu must be {RATE}"),
    case(Scenario, mu=1e-10, match=rf"^mu must be {RATE}"),
    case(Scenario, lam=5e-324, match=rf"^lam must be {RATE}"),
    case(Scenario, lam=1e10, match=rf"^lam must be {RATE}"),
    case(Scenario, lam=None, match=rf"^lam must be {RATE}"),
    case(Scenario, lam=1 + 0j, match=rf"^lam must be {RATE}"),
    case(Scenario, lam=np.array([0.25]), match=rf"^lam must be {RATE}"),
    case(Scenario, R_S=1e308, match=rf"^R_S must be {REWARD}, got 1e\+308$"),
    case(Scenario, R_F=-1e10, match=rf"^R_F must be {REWARD}"),
    case(Scenario, R_T=2e9, match=rf"^R_T must be {REWARD}"),
    case(Scenario, R_S=None, match=rf"^R_S must be {REWARD}"),
    case(Scenario, task_time=1e-12, match=r"^task_time must be math.inf .* in \[1e-9, 1e9\]"),
    case(Scenario, task_time=1e10, match=r"^task_time must be math.inf"),
    case(Scenario, task_time=-math.inf, match=r"^task_time must be math.inf"),
    case(Scenario, task_time=np.array([1.0]), match=r"^task_time must be math.inf"),
    case(Scenario, repair_factor=1e-12,
         match=r"^repair_factor must be a finite number in \[1e-9, 1e9\]"),
    case(Scenario, repair_factor="2", match=r"^repair_factor must be a finite number"),
    # Scenario: the event types.
    case(Scenario, event_names="abc", p_fail=(0.1,) * 3,
         match=r"^event_names must be a tuple of event type names, got 'abc'$"),
    case(Scenario, event_names=None, match=r"^event_names must be a tuple"),
    case(Scenario, event_names=(),
         match=r"^event_names must be a tuple of 1 to 1000 distinct non-empty strings"),
    case(Scenario, event_names=("a", "a", "b"),
         match=r"^event_names must be a tuple of 1 to 1000 distinct"),
    case(Scenario, event_names=("a", 1, "b"), match=r"^event_names must be .* strings"),
    case(Scenario, event_names=("a", "", "b"), match=r"^event_names must be .* non-empty strings"),
    case(Scenario, event_names=tuple(f"E{i}" for i in range(1001)), p_fail=(0.5,) * 1001,
         event_mix=(1 / 1001,) * 1001, match=r"^event_names must be a tuple of 1 to 1000"),
    case(Scenario, p_fail=0.9,
         match=r"^p_fail must be a tuple of 3 probabilities in \[0, 1\], one per event type, "
               r"got 0.9$"),
    case(Scenario, p_fail=None, match=r"^p_fail must be a tuple of 3 probabilities"),
    case(Scenario, p_fail="0.9", match=r"^p_fail must be a tuple of 3 probabilities"),
    case(Scenario, p_fail={0.9, 0.4, 0.2}, match=r"^p_fail must be a tuple of 3 probabilities"),
    case(Scenario, p_fail=(0.9, math.nan, 0.2),
         match=r"^p_fail must be a tuple of 3 probabilities"),
    case(Scenario, event_mix=np.full((1, 3), 1 / 3),
         match=r"^event_mix must be a tuple of 3 probabilities"),
    case(Scenario, event_mix=(0.5, 0.5, None),
         match=r"^event_mix must be a tuple of 3 probabilities"),
    case(Scenario, event_mix="abc", match=r"^event_mix must be a tuple of 3 probabilities"),
    # Scenario: the choices.
    case(Scenario, reading=["literal"],
         match=r"^reading must be one of \('literal', 'rates', 'mixed', 'times'\)"),
    case(Scenario, reading=np.array(["literal"]), match=r"^reading must be one of"),
    case(Scenario, reading=None, match=r"^reading must be one of"),
    case(Scenario, discipline="FIFO", match=r"^discipline must be one of \('fifo', 'sjf'\)"),
    case(Scenario, nq_counts=1, match=r"^nq_counts must be one of \('system', 'queue'\)"),
    # Schedule, Scenario.changed, Schedule.at.
    case(Schedule, None,
         match=r"^phases must be a non-empty tuple of \(episode, Scenario\) pairs, got None$"),
    case(Schedule, (), match=r"^phases must be a non-empty tuple"),
    case(Schedule, "abc", match=r"^phases must be a non-empty tuple"),
    case(Schedule, S, match=r"^phases must be a non-empty tuple"),
    case(Schedule, ((0.0, S),),
         match=r"^phases must be pairs whose episode is an integer >= 0, got 0.0$"),
    case(Schedule, ((0, S), (5.5, S)), match=r"^phases must be pairs whose episode is an integer"),
    case(Schedule, ((True, S),), match=r"^phases must be pairs whose episode is an integer"),
    case(Schedule, ((-1, S),), match=r"^phases must be pairs whose episode is an integer >= 0"),
    case(Schedule, ((0,),),
         match=r"^phases must be a non-empty tuple of \(episode, Scenario\) pairs"),
    case(Schedule, ((0, S, 1),),
         match=r"^phases must be a non-empty tuple of \(episode, Scenario\)"),
    case(Schedule, ((0, "S"),), match=r"^phases must be \(episode, Scenario\) pairs"),
    case(S.changed, "5", mu=0.3, match=r"^at must be an episode after the last change \(0\)"),
    case(S.changed, None, mu=0.3, match=r"^at must be an episode"),
    case(S.changed, 5, speed=1.0, match=r"cannot schedule a change of \['speed'\]"),
    case(S.changed, 5, mu=5e-324, match=rf"^mu must be {RATE}"),
    case(S.changed, 5, event_mix=(1.0, 0.0), match=r"^event_mix must be a tuple of 3"),
    case(SCHEDULE.changed, 5, mu=0.2, match=r"^at must be an episode after the last change \(5\)"),
    case(SCHEDULE.at, -1, match=r"^episode must be an integer >= 0, got -1$"),
    case(SCHEDULE.at, 1.5, match=r"^episode must be an integer >= 0"),
    case(SCHEDULE.at, "3", match=r"^episode must be an integer >= 0"),
    # Naor analysis.
    case(mm1k, 1e300, 1e-300, 5, match=rf"^lam must be {REAL}, got 1e\+300$"),
    case(mm1k, 0.25, 1e-101, 3, match=rf"^mu must be {REAL}"),
    case(mm1k, None, 0.27, 3, match=rf"^lam must be {REAL}"),
    case(mm1k, 0.25, 0.27, np.float64(3), match=r"^K must be an integer >= 0"),
    case(MM1K, 0.25, 0.27, -1, match=r"^K must be an integer >= 0"),
    case(mm1k, 0.25, 0.27, 10**12,
         match=r"^K = 1000000000000 \(4 arrays of K \+ 1 floats\) would need 29.1 TiB of memory, "
               r"more than MEMORY_LIMIT = 1 GiB"),
    case(mm1k, 0.25, 0.27, 10**400,
         match=r"^K = about 1e400 \(4 arrays of K \+ 1 floats\) would need about 1e401 bytes"),
    case(naor_threshold, 1e300, 1e-300, 1.0, match=rf"^R must be {REAL}"),
    case(naor_threshold, 1.0, 1e-300, 1.0, match=rf"^C must be {REAL}"),
    case(naor_threshold, 1.0, 0.1, 0.3, rtol=1.0,
         match=r"^rtol must be a relative tolerance in \[0, 1\), got 1.0$"),
    case(naor_threshold, 1.0, 0.1, 0.3, rtol=math.inf, match=r"^rtol must be a relative tolerance"),
    case(naor_threshold, 1.0, 0.1, 0.3, rtol=None, match=r"^rtol must be a relative tolerance"),
    case(social_threshold, 1e12, 1.0, 0.25, 0.27,
         match=rf"^R \* mu / C = 2.7e\+11, searched up to K = 270000000001, "
               rf"\(10 arrays of K \+ 1 floats\) {NEED}"),
    case(revenue_threshold, 1e100, 1e-100, 1.0, 1e100,
         match=r"^R \* mu / C = 1e\+300, searched up to K = 1e\+300, .* would need 8e\+301 bytes"),
    case(social_threshold, 1.0, 0.1, 0.25, 0.27, rtol=2,
         match=r"^rtol must be a relative tolerance in \[0, 1\)"),
    case(revenue_threshold, 1.0, 0.1, 1e200, 0.27, match=rf"^lam must be {REAL}"),
    case(welfare, 1.0, 0.1, 0.25, 0.27, 10**12,
         match=rf"^K up to 1000000000000 \(10 arrays of K \+ 1 floats\) {NEED}"),
    case(revenue, 1.0, 0.1, 0.25, 0.27, [1, 10**12], match=rf"^K up to 1000000000000 .* {NEED}"),
    case(welfare, 1.0, 0.1, 0.25, 0.27, None, match=r"^K must be integers >= 0"),
    case(welfare, 1.0, 0.1, 0.25, 0.27, [1, None], match=r"^K must be integers >= 0"),
    # Policies and naor_thresholds.
    case(Policy, match=r"abstract class Policy .*join_table", exc=TypeError),
    case(RandomPolicy, "0.5", match=r"^p_join must be a probability in \[0, 1\], got '0.5'$"),
    case(RandomPolicy, None, match=r"^p_join must be a probability in \[0, 1\]"),
    case(RandomPolicy, True, match=r"^p_join must be a probability in \[0, 1\]"),
    case(RandomPolicy, math.inf, match=r"^p_join must be a probability in \[0, 1\]"),
    case(ThresholdPolicy, 3,
         match=r"^thresholds must be a tuple of integers, one per event type, got 3$"),
    case(ThresholdPolicy, (math.nan, 2, 3), match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy, (1.0, 2, 3), match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy, (True, 2, 3), match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy, "123", match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy, (), match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy, None, match=r"^thresholds must be a tuple of integers"),
    case(ThresholdPolicy((1, 2, 3)).join_table, SCHEDULE,
         exc=TypeError,
         match=r"^scenario must be a Scenario, got Schedule \(for a Schedule, pass one of its"),
    case(AlwaysJoin().join_table, None,
         exc=TypeError, match=r"^scenario must be a Scenario, got NoneType$"),
    case(AlwaysBalk().join_table, SCHEDULE,
         exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(RandomPolicy().join_table, "S",
         exc=TypeError, match=r"^scenario must be a Scenario, got str"),
    case(NaorPolicy().join_table, SCHEDULE,
         exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(naor_thresholds, SCHEDULE,
         exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(naor_thresholds, None, exc=TypeError, match=r"^scenario must be a Scenario, got NoneType"),
    # Learners.
    case(QLearner, features=("boat", "boat", "event"),
         match=r"^features must be a non-empty tuple of distinct names from "
               r"\('boat', 'event', 'tasks', 'queue', 'team'\)"),
    case(QLearner, features="boat", match=r"^features must be a non-empty tuple of distinct names"),
    case(QLearner, features=None, match=r"^features must be a non-empty tuple"),
    case(QLearner, features=("boat", 3), match=r"^features must be a non-empty tuple"),
    case(QLearner, features=("event",), successor=["own"],
         match=r"^successor must be one of \('own', 'team', 'after-action'\)"),
    case(QLearner, features=("event",), successor=None, match=r"^successor must be one of"),
    case(TeamLearner, alpha="0.1", match=r"^alpha must be a learning rate in \(0, 1\], got '0.1'$"),
    case(TeamLearner, alpha=None, match=r"^alpha must be a learning rate in \(0, 1\]"),
    case(TeamLearner, gamma=True, match=r"^gamma must be a discount factor in \[0, 1\]"),
    case(TeamLearner, epsilon=math.inf, match=r"^epsilon must be a probability in \[0, 1\]"),
    case(IndependentLearners, observe_queue="yes", match=r"^observe_queue must be True or False"),
    case(IndependentLearners, tables=[],
         exc=TypeError,
         match=r"^tables must be a dict of QTable by seed \(an integer >= 0\), got list$"),
    case(IndependentLearners, tables={0: "table"},
         exc=TypeError, match=r"^tables must be a dict of QTable by seed .*got \{0: 'str'\}"),
    case(IndependentLearners, tables={"a": None},
         exc=TypeError, match=r"^tables must be a dict of QTable by seed"),
    case(lambda: IndependentLearners().tables[0],
         exc=UntrainedSeedError,
         match=r"^seed 0 was not trained; no seed was trained: call train\(\) first$"),
    case(IndependentLearners().table, "0", S, match=r"^seed must be an integer >= 0, got '0'$"),
    case(IndependentLearners().table, 0, SCHEDULE,
         exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(QTable.empty, ("boat", "boat"), S,
         match=r"^features must be a non-empty tuple of distinct names"),
    case(QTable.empty, ("event",), None,
         exc=TypeError, match=r"^scenario must be a Scenario, got NoneType"),
    # The exact optimum.
    case(solve, SCHEDULE, exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(solve, None, exc=TypeError, match=r"^scenario must be a Scenario, got NoneType"),
    case(queue_only, SCHEDULE, exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(queue_only, "S", exc=TypeError, match=r"^scenario must be a Scenario, got str"),
    case(solve, queue_only(Scenario(n_boats=12, n_locations=12, episode_events=10**6)),
         match=rf"^the exact solution with episode_events = 1000000, n_boats = 12 and 3 event "
               rf"types {NEED}"),
    case(policy_value, QUEUE_ONLY, "abc",
         match=r"^join_prob must be an array of probabilities of shape \(3, 6\)"),
    case(policy_value, QUEUE_ONLY, {"a": 1},
         match=r"^join_prob must be an array of probabilities of shape \(3, 6\)"),
    case(policy_value, QUEUE_ONLY, None, match=r"^join_prob must have shape \(3, 6\)"),
    case(policy_value, QUEUE_ONLY, np.full(SHAPE, math.nan),
         match=r"^join_prob must hold probabilities in \[0, 1\]"),
    # Experiments: every argument checked before the first run.
    case(test_phase, SCHEDULE, exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(test_phase, S, episodes=0, match=r"^episodes must be an integer >= 1, got 0$"),
    case(test_phase, S, test_episodes=0, match=r"^test_episodes must be an integer >= 1, got 0$"),
    case(test_phase, S, seeds=0, match=r"^seeds must be a count >= 1"),
    case(test_phase, S, extras="yes", match=r"^extras must be True or False, got 'yes'$"),
    case(test_phase, S, learners="TL", match=r"^learners must be a non-empty sequence, got 'TL'$"),
    case(test_phase, S, learners=[], match=r"^learners must be a non-empty sequence"),
    case(test_phase, S, learners=["TL", "TL"], match=r"^learners must be distinct names"),
    case(test_phase, S, learners=["XX"],
         match=r"^learners\[0\] must be one of \('TL', 'IL-U', 'IL-O'\), got 'XX'$"),
    case(rate_change, None,
         exc=TypeError, match=r"^scenario must be a Scenario or a Schedule, got NoneType"),
    case(rate_change, S, values=[], match=r"^values must be a non-empty sequence"),
    case(rate_change, S, values=0.37, match=r"^values must be a non-empty sequence, got 0.37$"),
    case(rate_change, S, values=[0.37, "x"], match=rf"^values\[1\] must be {RATE}, got 'x'$"),
    case(rate_change, S, values=[5e-324], match=rf"^values\[0\] must be {RATE}"),
    case(rate_change, S, at=4000, episodes=4000,
         match=r"^at must be an integer in \[1, 3999\], got 4000$"),
    case(rate_change, S, at=2150.0, match=r"^at must be an integer in \[1, 3999\]"),
    case(e1_mix, S, "0.5", match=r"^share must be a share in \[0, 1\], got '0.5'$"),
    case(e1_mix, S, math.nan, match=r"^share must be a share in \[0, 1\]"),
    case(e1_mix, SCHEDULE, 0.5, exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(e1_mix, ONE_EVENT, 0.5, match=r"^share needs a scenario with at least two event types"),
    case(mix_change, S, shares=[1.5], match=r"^shares\[0\] must be a share in \[0, 1\], got 1.5$"),
    case(mix_change, S, shares=[], match=r"^shares must be a non-empty sequence"),
    case(mix_change, S, at=0, match=r"^at must be an integer in \[1, 3999\], got 0$"),
    case(mix_change, ONE_EVENT, match=r"^share needs a scenario with at least two event types"),
    case(noise_test, S, TeamLearner(),
         match=r"^learner must be a trained QLearner \(call train\(\) first\)"),
    case(noise_test, S, AlwaysJoin(),
         exc=TypeError, match=r"^learner must be a trained QLearner, got AlwaysJoin$"),
    case(lambda: noise_test(S, trained_il_o(), levels=[0.0, 1.0]),
         match=r"^levels\[1\] must be a noise level in \[0, 1\), got 1.0$"),
    case(lambda: noise_test(S, trained_il_o(), levels=[0.0, 0.6], noise_scale="stdev"),
         match=r"^levels\[1\] must be a noise level in \[0, 0\.57735\d*\), got 0.6$"),
    case(lambda: noise_test(S, trained_il_o(), noise_scale="sd"),
         match=r"^noise_scale must be one of \('half-width', 'stdev'\)"),
    case(lambda: noise_test(S, trained_il_o(), test_episodes=0),
         match=r"^test_episodes must be an integer >= 1"),
    case(lambda: noise_test(SCHEDULE, trained_il_o()),
         exc=TypeError, match=r"^scenario must be a Scenario, got Schedule"),
    case(paper_runs, S, at=5000, match=r"^at must be an integer in \[1, 3999\], got 5000$"),
    case(paper_runs, S, mu_values=[-1.0], match=rf"^mu_values\[0\] must be {RATE}"),
    case(paper_runs, S, e1_shares=[2], match=r"^e1_shares\[0\] must be a share in \[0, 1\]"),
    case(paper_runs, S, noise_levels=[1.0],
         match=r"^noise_levels\[0\] must be a noise level in \[0, 1\)"),
    case(paper_runs, ONE_EVENT, match=r"^share needs a scenario with at least two event types"),
    case(per_seed, None, exc=TypeError, match=r"^frame must be a pandas DataFrame, got NoneType$"),
    case(per_seed, FRAME.drop(columns="seed"),
         match=r"^frame must have the column\(s\) \['model', 'seed'\]; it has no column\(s\) "
               r"\['seed'\]$"),
    case(per_seed, FRAME, by=3,
         match=r"^by must be a column name or a sequence of column names, got 3$"),
    case(per_seed, FRAME, last="5", match=r"^last must be an integer >= 1, got '5'$"),
    case(one_at_a_time, S, {"mu": [5e-324]}, match=rf"^mu must be {RATE}"),
    case(one_at_a_time, S, {"episodes": [100, 0]},
         match=r"^episodes\[1\] must be an integer >= 1, got 0$"),
    case(one_at_a_time, S, {"mu": 0.3}, match=r"^mu must be a non-empty sequence, got 0.3$"),
    case(one_at_a_time, S, ["mu"],
         exc=TypeError,
         match=r"^factors must be a dict of values by Scenario field or 'episodes', got list$"),
    case(one_at_a_time, SCHEDULE, {},
         exc=TypeError, match=r"^base must be a Scenario, got Schedule"),
    case(one_at_a_time, S, {}, test_episodes=0, match=r"^test_episodes must be an integer >= 1"),
    case(long_training, S, learner="XX",
         match=r"^learner must be one of \('TL', 'IL-U', 'IL-O'\), got 'XX'$"),
    case(long_training, S, learner=["TL"], match=r"^learner must be one of"),
    case(long_training, S, checkpoints=(4000.5,),
         match=r"^checkpoints\[0\] must be an integer >= 1, got 4000.5$"),
    case(long_training, S, checkpoints=(), match=r"^checkpoints must be a non-empty sequence"),
    case(long_training, S, block=True, match=r"^block must be an integer >= 1, got True$"),
    case(long_training, S, test_episodes=0, match=r"^test_episodes must be an integer >= 1"),
    case(long_training, None, exc=TypeError, match=r"^scenario must be a Scenario or a Schedule"),
    # Summaries.
    case(summary, FRAME, "model", level="0.95",
         match=r"^level must be a coverage in \(0, 1\), got '0.95'$"),
    case(summary, FRAME, "model", level=1.0, match=r"^level must be a coverage in \(0, 1\)"),
    case(summary, FRAME, "model", level=math.nan, match=r"^level must be a coverage in \(0, 1\)"),
    case(summary, FRAME, "nope", match=r"^frame must have the column\(s\) \['nope'\]"),
    case(summary, FRAME, [],
         match=r"^by must be a column name or a sequence of column names, got \[\]$"),
    case(summary, FRAME, "model", metrics=(),
         match=r"^metrics must be a non-empty sequence of numeric columns"),
    case(summary, FRAME, "seed", metrics=("model",),
         match=r"^metrics must be a non-empty sequence of numeric columns"),
    case(summary, None, "model", exc=TypeError, match=r"^frame must be a pandas DataFrame"),
    case(paired_change, FRAME, "model", "A", metrics=(),
         match=r"^metrics must be a non-empty sequence"),
    case(paired_change, FRAME, 3, "A", match=r"^condition must be a column name, got 3$"),
    case(moving_average, np.ones(5), 0, match=r"^window must be an integer >= 1, got 0$"),
    case(moving_average, np.ones(5), 2.5, match=r"^window must be an integer >= 1"),
    case(moving_average, 5.0, 3,
         match=r"^curves must be an array of numbers with at least one axis"),
    case(moving_average, ["a", "b"], 1, match=r"^curves must be an array of numbers"),
    case(learning_curve, FRAME, window=True, by="model",
         match=r"^window must be an integer >= 1, got True$"),
    case(learning_curve, FRAME, metric="nope", by="model",
         match=r"^frame must have the column\(s\) \['nope'\]"),
    case(learning_curve, FRAME, metric=["team_reward"], by="model",
         match=r"^metric must be a column name"),
    case(learning_curve, FRAME, by="policy",
         match=r"^frame must have the column\(s\) \['policy', 'seed', 'episode'\]"),
    # The bootstrap of the claims.
    case(bootstrap, 5.0, first_column,
         match=r"^values must be a finite 1-D or 2-D array \(a row per seed\)"),
    case(bootstrap, np.ones((3, 3, 3)), first_column,
         match=r"^values must be a finite 1-D or 2-D array"),
    case(bootstrap, ["a", "b"], first_column,
         match=r"^values must be an array of numbers, got \['a', 'b'\]$"),
    case(bootstrap, [1.0, math.nan], first_column,
         match=r"^values must be a finite 1-D or 2-D array"),
    case(bootstrap, [1.0, 2.0], "mean",
         exc=TypeError, match=r"^statistic must be a function, got str$"),
    case(bootstrap, [1.0, 2.0], lambda m: 1.0,
         match=r"^statistic must return one value per row of its \(B, k\) argument, "
               r"got shape \(\) for B = 1$"),
    case(bootstrap, [1.0, 2.0], first_column, n_resamples=10**9,
         match=rf"^n_resamples = 1000000000 resamples of 2 seeds {NEED}"),
    case(bootstrap, [1.0, 2.0], first_column, n_resamples=2000.0,
         match=r"^n_resamples must be an integer >= 100, got 2000.0$"),
    case(bootstrap, [1.0, 2.0], first_column, seed=-1,
         match=r"^seed must be an integer >= 0, got -1$"),
    case(bootstrap, [1.0, 2.0], first_column, seed="0", match=r"^seed must be an integer >= 0"),
    # The claims' other entry points.
    case(convergence_episode, np.ones((2, 600)), head=0, match=r"^head must be an integer >= 1"),
    case(convergence_episode, np.ones((2, 600)), tail=1.5, match=r"^tail must be an integer >= 1"),
    case(convergence_episode, np.ones((2, 600)), share=0,
         match=r"^share must be a share of the rise in \(0, 1\], got 0$"),
    case(convergence_episode, np.ones((2, 0)), match=r"^curves must be a 1-D or 2-D array"),
    case(convergence_episode, "abc", match=r"^curves must be an array of learning curves"),
    case(claims_table, {"literal": 5}, exc=TypeError,
         match=r"^runs_by_reading must be a dict of Runs by reading"),
    case(headline, None, exc=TypeError, match=r"^runs must be Runs \(see balking.studies.experiments\)"),
]


def test_the_table_is_large():
    assert len(CASES) >= 120


@pytest.mark.parametrize("func, args, kwargs, exc, match", CASES)
def test_a_hostile_input_is_refused_clearly(func, args, kwargs, exc, match):
    with pytest.raises(exc, match=match) as info:
        func(*args, **kwargs)
    assert isinstance(info.value, (ValueError, TypeError))


# Valid extremes: finite and right.

@pytest.mark.parametrize("lam, mu", [(1e-6, 1e6), (1e6, 1e-6)])
def test_mm1k_at_rho_1e12_either_way(lam, mu):
    K = 10
    q = mm1k(lam, mu, K)
    rho = lam / mu
    assert np.all(np.isfinite(q.pi)) and q.pi.sum() == pytest.approx(1.0, abs=1e-14)
    # pi_n is proportional to rho^n: the ratios of neighbours, where both are normal floats.
    ok = (q.pi[:-1] > 1e-300) & (q.pi[1:] > 1e-300)
    np.testing.assert_allclose(q.pi[1:][ok] / q.pi[:-1][ok], rho, rtol=1e-12)
    assert q.throughput == pytest.approx(mu * q.pi[1:].sum(), rel=1e-9)
    assert q.L == pytest.approx(q.throughput * q.W, rel=1e-12)
    if rho < 1:
        assert q.L == pytest.approx(rho, rel=1e-9) and q.W == pytest.approx(1 / mu, rel=1e-9)
    else:
        assert q.balk_prob == pytest.approx(1 - 1 / rho, rel=1e-12)
        assert q.L == pytest.approx(K, rel=1e-9) and q.throughput == pytest.approx(mu, rel=1e-9)


@pytest.mark.parametrize("lam, mu", [REAL_RANGE, REAL_RANGE[::-1]])
def test_mm1k_at_the_ends_of_the_allowed_rates(lam, mu):
    q = mm1k(lam, mu, 3)
    values = [q.rho, q.L, q.Lq, q.W, q.Wq, q.throughput, q.balk_prob]
    assert all(math.isfinite(v) for v in values)
    assert q.rho == lam / mu
    # Whatever the load, the operator serves at rate mu while busy (1 - pi_0 of the time).
    assert q.throughput == pytest.approx(mu * q.pi[1:].sum(), rel=1e-9)
    if lam < mu:
        assert q.pi[0] == 1.0 and q.W == pytest.approx(1 / mu, rel=1e-9)
    else:
        assert q.balk_prob == 1.0 and q.L == 3.0 and q.W == pytest.approx(3 / mu, rel=1e-9)


def test_a_large_allowed_capacity():
    lam, mu, K = 0.25, 0.27, 10**6
    q = mm1k(lam, mu, K)
    rho = lam / mu
    assert q.pi.shape == (K + 1,) and q.pi.sum() == pytest.approx(1.0, abs=1e-9)
    # rho^K underflows: the queue is M/M/1 to within double precision.
    assert q.L == pytest.approx(rho / (1 - rho), rel=1e-9)
    assert q.pi[0] == pytest.approx(1 - rho, rel=1e-9)


def test_a_long_allowed_threshold_search():
    R, C, lam, mu = 1e6, 1.0, 0.25, 0.27
    n_o, n_r = social_threshold(R, C, lam, mu), revenue_threshold(R, C, lam, mu)
    n_s = naor_threshold(R, C, mu)
    assert n_s == 270000 and 0 <= n_r <= n_o <= n_s
    # n_o is a maximum of the welfare, n_r of the revenue, up to the ties of rtol = 1e-9;
    # and the welfare is that of the M/M/1/n_o queue.
    for value, k in ((welfare, n_o), (revenue, n_r)):
        v = value(R, C, lam, mu, [k - 1, k, k + 1])
        assert np.all(np.isfinite(v)) and v[1] >= v.max() - 1e-9 * np.abs(v).max()
    q = mm1k(lam, mu, n_o)
    assert welfare(R, C, lam, mu, n_o) == pytest.approx(q.throughput * R - C * q.L, rel=1e-9)


def test_naor_threshold_at_the_largest_ratio():
    R, C, mu = REAL_RANGE[1], REAL_RANGE[0], REAL_RANGE[1]
    assert naor_threshold(R, C, mu) == int(R * mu / C)


def test_a_fraction_is_still_a_real_number():
    assert mm1k(Fraction(1, 4), 1, 3).pi == pytest.approx(mm1k(0.25, 1.0, 3).pi, rel=1e-15)


EXTREMES = [
    # The slowest operator and the rarest events: a failure costs |R_F| / (mu lam) = 1e27.
    dict(lam=RATE_RANGE[0], mu=RATE_RANGE[0], R_F=-REWARD_LIMIT, R_S=REWARD_LIMIT,
         R_T=-REWARD_LIMIT, repair_factor=RATE_RANGE[1]),
    # Events that come at once and an operator at the slowest: the boats fail in turn.
    dict(lam=RATE_RANGE[1], mu=RATE_RANGE[0], R_F=-REWARD_LIMIT, repair_factor=RATE_RANGE[0]),
    dict(lam=RATE_RANGE[0], mu=RATE_RANGE[1], R_F=-REWARD_LIMIT, reading="rates",
         task_time=RATE_RANGE[0]),
]


@pytest.mark.parametrize("fields", EXTREMES)
def test_a_balk_that_always_fails_earns_its_reward_at_the_extremes(fields):
    """Every balk fails, so an episode's team reward is decisions R_F mu_bar / lam_bar plus
    the N_q seen, decisions x mean_queue: finite, and exactly that (0 when tasks that end
    at once leave no decision)."""
    s = Scenario(**{"task_time": math.inf, "p_fail": (1.0, 1.0, 1.0), **fields})
    f = evaluate(s, AlwaysBalk(), episodes=20, seeds=[0, 1], progress=False)
    assert np.isfinite(f[["team_reward", "idle_time", "mission_time"]].to_numpy()).all()
    expected = f.decisions * s.reward_fail(0) + f.decisions * f.mean_queue.fillna(0.0)
    np.testing.assert_allclose(f.team_reward, expected, rtol=1e-12)


@pytest.mark.parametrize("fields", EXTREMES)
@pytest.mark.parametrize("make", [TeamLearner, lambda: IndependentLearners(observe_queue=True)])
def test_learners_stay_finite_at_the_extremes(fields, make):
    s = Scenario(**fields)
    learner = make()
    f = train(s, learner, 30, seeds=[0], progress=False)
    assert np.isfinite(f.team_reward).all()
    assert np.isfinite(learner.tables[0].Q).all()
    assert np.isfinite(evaluate(s, learner, 5, progress=False).team_reward).all()


def direct_thresholds(s):
    """Per event type, the largest N_q <= n_boats at which joining earns at least a balk's
    expected reward, -1 if there is none."""
    out = []
    for p in s.p_fail:
        worth = [n for n in range(s.n_boats + 1)
                 if s.reward_join(n) >= p * s.reward_fail(n) + (1 - p) * s.R_T]
        out.append(len(worth) - 1)
    return tuple(out)


@pytest.mark.parametrize("fields", EXTREMES + [
    dict(reading="rates", mu=RATE_RANGE[1], R_S=REWARD_LIMIT, R_T=REWARD_LIMIT),
    dict(reading="rates", mu=0.5, R_T=0.5, p_fail=(0.0, 0.0, 0.0)),  # R = 0 exactly
])
def test_naor_thresholds_at_the_extremes(fields):
    s = Scenario(**fields)
    assert naor_thresholds(s) == direct_thresholds(s)


def test_the_largest_sizes_are_allowed():
    big = Scenario(n_boats=SIZE_LIMITS["n_boats"], n_locations=SIZE_LIMITS["n_locations"],
                   episode_events=SIZE_LIMITS["episode_events"])
    assert len(big.tasks) == 1000 and sum(big.tasks) == 10**7
    assert AlwaysJoin().join_table(big).shape == (3, 1001)
    n = SIZE_LIMITS["event types"]
    many = Scenario(event_names=tuple(f"E{i}" for i in range(n)), p_fail=(0.5,) * n,
                    event_mix=(1 / n,) * n)
    assert many.n_events == n


# Sequences are stored as tuples: equal and hashable whatever was given.

def test_sequences_are_stored_as_tuples():
    given = Scenario(event_names=list(S.event_names), p_fail=np.array([0.9, 0.4, 0.2]),
                     event_mix=[0.5, 0.25, 0.25])
    stated = Scenario(p_fail=(0.9, 0.4, 0.2), event_mix=(0.5, 0.25, 0.25))
    assert given == stated and hash(given) == hash(stated)
    assert all(isinstance(getattr(given, f), tuple) for f in ("event_names", "p_fail", "event_mix"))
    assert hash(S.changed(5, event_mix=[1.0, 0.0, 0.0]))
    assert Schedule([[0, S], [5, given]]) == Schedule(((0, S), (5, given)))
    assert ThresholdPolicy([1, 2, 3]) == ThresholdPolicy((1, 2, 3))
    assert hash(ThresholdPolicy(np.array([1, 2, 3])))
    assert QLearner(features=["event", "queue"]).features == ("event", "queue")


def test_a_seed_not_trained_is_a_key_error_and_a_value_error():
    learner = IndependentLearners()
    train(S, learner, 1, seeds=[5, 2], progress=False)
    assert 0 not in learner.tables and learner.tables.get(0) is None
    with pytest.raises(KeyError):
        learner.tables[0]
    with pytest.raises(ValueError, match=r"^seed 0 was not trained; the trained seeds are "
                                         r"\[2, 5\]$"):
        learner.tables[0]
    assert isinstance(learner.tables[5], QTable)


def test_a_policy_subclass_defines_join_table():
    class Half(Policy):
        name = "half"

        def join_table(self, scenario):
            return np.full((scenario.n_events, scenario.n_boats + 1), 0.5)

    assert Half().join_table(S).shape == SHAPE


# Sizes are checked before anything is allocated.

def peak_bytes(call):
    """The exception `call` raises and the peak of memory traced meanwhile."""
    tracemalloc.start()
    try:
        with pytest.raises(ValueError) as info:
            call()
        return info.value, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("call", [
    lambda: mm1k(0.25, 0.27, 10**6),
    lambda: social_threshold(1e6, 1.0, 0.25, 0.27),
    lambda: welfare(1.0, 0.1, 0.25, 0.27, 10**6),
    lambda: bootstrap(np.ones(30), first_column, n_resamples=10**5),
    lambda: solve(queue_only(Scenario(n_boats=10, n_locations=10, episode_events=1000))),
])
def test_a_call_over_the_memory_limit_is_refused_before_allocating(monkeypatch, call):
    monkeypatch.setattr(balking.model.checks, "MEMORY_LIMIT", 2**20)
    error, peak = peak_bytes(call)
    assert re.search(r"would need [\d.]+ MiB of memory, more than MEMORY_LIMIT = 1 MiB", str(error))
    assert peak < 2**19


def test_the_memory_limit_is_exact(monkeypatch):
    monkeypatch.setattr(balking.model.checks, "MEMORY_LIMIT", 4 * 8 * 101)  # K = 100 fits
    assert mm1k(0.25, 0.27, 100).pi.shape == (101,)
    with pytest.raises(ValueError, match=r"^K = 101 \(4 arrays of K \+ 1 floats\) would need "
                                         r"3.19 KiB of memory, more than MEMORY_LIMIT = 3.16 KiB"):
        mm1k(0.25, 0.27, 101)
