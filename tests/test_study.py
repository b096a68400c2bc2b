"""balking.studies.learning and balking.exact.optimal.policies_value: the batch evaluation against
policy_value, the representational bests against the optimum and the threshold rules,
no learner above the optimum, the runs' bookkeeping, bad input."""

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from balking import (AlwaysJoin, IndependentLearners, Scenario, TeamLearner, evaluate, train)
from balking.exact import optimal
from balking.studies import learning as study
from balking.exact.optimal import policies_value, policy_value, queue_only, solve

QUEUE = queue_only(Scenario())
SMALL = queue_only(Scenario(n_boats=3, n_locations=3, lam=0.4, mu=0.5, episode_events=6))
VARIANTS = [queue_only(Scenario(reading=r, nq_counts=n))
            for r in ("literal", "rates") for n in ("system", "queue")] + [SMALL]


def random_tables(scenario, n, seed=0):
    rng = np.random.default_rng(seed)
    shape = (n, scenario.n_events, scenario.n_boats + 1)
    stochastic = rng.random(shape)
    deterministic = (rng.random(shape) < 0.5).astype(float)
    return np.concatenate([stochastic, deterministic])


# --- the batch evaluation ---

@pytest.mark.parametrize("scenario", VARIANTS, ids=lambda s: f"{s.reading}-{s.nq_counts}-"
                         f"{s.n_boats}")
@pytest.mark.parametrize("batch_bytes", [1, optimal.BATCH_BYTES], ids=["one", "all"])
def test_the_batch_evaluation_equals_policy_value(scenario, batch_bytes, monkeypatch):
    monkeypatch.setattr(optimal, "BATCH_BYTES", batch_bytes)  # a policy, or all, at a time
    tables = random_tables(scenario, 4)
    values, idle = policies_value(scenario, tables)
    expected = np.array([policy_value(scenario, t) for t in tables])
    np.testing.assert_allclose(values, expected[:, 0], rtol=1e-12)
    np.testing.assert_allclose(idle, expected[:, 1], rtol=1e-12)


def test_with_one_boat_the_il_u_class_holds_the_optimum():
    """With one boat, N_q is always 0: the optimum depends on the event only."""
    one = queue_only(Scenario(n_boats=1, n_locations=1))
    best = study.representational_best(one, "IL-U")
    assert best.value == pytest.approx(solve(one).value, rel=1e-12)


@pytest.mark.parametrize("tables, message", [
    (np.ones((3, 6)), r"join_probs must be an array of probabilities of shape \(n_policies, "
                      r"3, 6\).*got shape \(3, 6\)"),
    (np.ones((2, 3, 5)), r"got shape \(2, 3, 5\)"),
    (np.ones((0, 3, 6)), r"n_policies >= 1.*got shape \(0, 3, 6\)"),
    (np.full((1, 3, 6), 1.5), r"join_probs must hold probabilities in \[0, 1\]"),
    (np.full((1, 3, 6), np.nan), r"join_probs must hold probabilities in \[0, 1\]"),
    ([[["a"] * 6] * 3], "join_probs must be an array of probabilities"),
])
def test_the_batch_evaluation_refuses_bad_tables(tables, message):
    with pytest.raises(ValueError, match=message):
        policies_value(QUEUE, tables)


def test_the_batch_evaluation_needs_the_queue_only_problem():
    with pytest.raises(ValueError, match="task_time must be math.inf"):
        policies_value(Scenario(), np.ones((1, 3, 6)))


# --- the representational limit ---

def test_the_classes_hold_every_deterministic_policy_once():
    ilu, ilo = study.class_tables(QUEUE, "IL-U"), study.class_tables(QUEUE, "IL-O")
    assert ilu.shape == (2**3, 3, 6) and ilo.shape == (2**15, 3, 6)
    for tables in (ilu, ilo):
        assert set(np.unique(tables)) == {0.0, 1.0}
        assert len(np.unique(tables.reshape(len(tables), -1), axis=0)) == len(tables)
    assert (ilu == ilu[:, :, :1]).all(), "IL-U's policies do not depend on N_q"
    assert (ilo[:, :, -1] == ilo[:, :, -2]).all(), "N_q = n_boats is never seen"
    queue = study.class_tables(queue_only(Scenario(nq_counts="queue")), "IL-O")
    assert queue.shape == (2**12, 3, 6)


@pytest.mark.parametrize("scenario", [pytest.param(QUEUE, marks=pytest.mark.slow), SMALL,
                                      replace(SMALL, reading="rates")],
                         ids=["paper", "small", "small-rates"])
def test_the_representational_best_lies_between_the_threshold_rules_and_the_optimum(scenario):
    optimum = solve(scenario).value
    bests = {}
    for name in ("IL-U", "IL-O"):
        best = study.representational_best(scenario, name)
        rules = study.best_of(scenario, study.threshold_tables(scenario, name))
        assert rules.value - 1e-9 <= best.value <= optimum + 1e-9
        assert policy_value(scenario, best.join) == pytest.approx((best.value, best.idle_time),
                                                                   rel=1e-12)
        bests[name] = best.value
    assert bests["IL-U"] <= bests["IL-O"] + 1e-9, "IL-U's class is within IL-O's"


def test_the_threshold_rules_of_il_u_always_or_never_join():
    tables = study.threshold_tables(QUEUE, "IL-U")
    assert len(tables) == 2**3
    assert len(study.threshold_tables(QUEUE)) == 6**3 == len(study.threshold_tables(QUEUE,
                                                                                      "IL-O"))


def test_the_exact_references():
    exact = study.exact_references(SMALL, {"always": AlwaysJoin()}).set_index("policy")
    assert exact.loc["optimum", "value"] == pytest.approx(solve(SMALL).value)
    assert exact.loc["always", "value"] == pytest.approx(policy_value(
        SMALL, AlwaysJoin().join_table(SMALL))[0])
    assert exact.loc["best IL-O class", "policies"] == 2**9
    assert exact.loc["best IL-O class", "value"] <= exact.loc["optimum", "value"]


# --- no learner above the optimum ---

def test_no_learner_beats_the_exact_optimum():
    """The optimum bounds every policy: no learner's mean test reward over seeds exceeds
    it by more than 3 standard errors (fixed seeds: the same verdict on every run)."""
    settings = {s: study.SETTINGS[s] for s in ("paper", "visits-decay-gamma-0", "optimistic")}
    jobs = study.grid_jobs(["TL", "IL-U", "IL-O"], settings, [300, 1500], ["queue-only"])
    runs = study.run_jobs(Scenario(), jobs, settings, seeds=8, test_episodes=100)
    optimum = solve(QUEUE)
    table = study.summary(runs["tests"], {"queue-only": (optimum.value, optimum.idle_time)})
    assert len(table) == 3 * 3 * 2
    excess = (table["reward"] - optimum.value) / table["reward_sem"]
    assert (excess <= 3).all(), table[excess > 3]


# --- the runs ---

def test_train_to_is_a_plain_training_whatever_the_chunks(monkeypatch):
    monkeypatch.setattr(study, "CHUNK", 130)
    s, setting = Scenario(), study.SETTINGS["visits-decay"]
    curve, tests = study.train_to(s, "IL-O", setting, [200, 500], seeds=[3, 5],
                                  test_episodes=20, per_decade=4)
    plain = study.learner("IL-O", setting)
    frame = train(s, plain, 500, seeds=[3, 5])
    test = evaluate(s, plain, 20).groupby("seed")["team_reward"].mean()
    final = tests[tests.episodes == 500].set_index("seed")
    np.testing.assert_allclose(final["team_reward"], test.loc[[3, 5]], rtol=1e-12)
    assert sorted(tests.episodes) == [200, 200, 500, 500]
    edges = study.bin_edges(500, 4)
    assert list(curve.start.unique()) == list(edges[:-1])
    for row in curve.itertuples():
        part = frame[(frame.seed == row.seed) & (frame.episode >= row.start)
                     & (frame.episode < row.stop)]
        assert row.team_reward == pytest.approx(part.team_reward.mean(), rel=1e-12)


def test_bin_edges():
    edges = study.bin_edges(400000, 10)
    assert list(edges[:3]) == [0, study.FIRST_BIN, 12] and edges[-1] == 400000
    assert (np.diff(edges) > 0).all() and len(edges) == 2 + 10 * 4 + 6
    assert list(study.bin_edges(1)) == [0, 1] and list(study.bin_edges(7)) == [0, 7]


def test_long_jobs_extend_the_paper_and_the_best_setting():
    best = {("full", "TL"): "gamma-0", ("queue-only", "IL-O"): "paper"}
    jobs = study.long_jobs(best, [1000, 4000, 100000, 400000], {("full", "TL"): 100000})
    assert jobs == [study.Job("full", "TL", "paper", (1000, 4000, 100000)),
                    study.Job("full", "TL", "gamma-0", (1000, 4000, 100000)),
                    study.Job("queue-only", "IL-O", "paper", (1000, 4000, 100000, 400000))]
    limited = study.long_jobs(best, [1000, 4000], {("full", "TL"): 2000})
    assert limited[0].checkpoints == (1000, 2000)


def test_merged_keeps_the_first_run_of_a_checkpoint():
    key = {"problem": "full", "learner": "TL", "setting": "paper"}
    first = pd.DataFrame([key | {"episodes": 1000, "seed": 0, "x": 1.0}])
    then = pd.DataFrame([key | {"episodes": 1000, "seed": 0, "x": 2.0},
                         key | {"episodes": 5000, "seed": 0, "x": 3.0}])
    assert list(study.merge(first, then).x) == [1.0, 3.0]


def seed_tests():
    rows = [{"problem": "queue-only", "learner": name, "setting": "paper", "episodes": 100,
             "seed": seed, "team_reward": -10.0 - seed - 2 * (name == "TL"), "idle_time": 5.0,
             "states": 10, "table_mib": 0.1, "seconds": 0.5}
            for name in ("TL", "IL-O") for seed in range(4)]
    return pd.DataFrame(rows)


def test_summary_gaps_and_differences():
    tests = seed_tests()
    table = study.summary(tests, {"queue-only": (-5.0, 3.0)}, {"paper": {}})
    ilo = table.set_index("learner").loc["IL-O"]
    assert ilo.reward == -11.5 and ilo.gap == 6.5 and ilo.fraction == pytest.approx(-0.3)
    assert ilo.alpha == 0.1 and ilo.target == "q-learning" and ilo.optimum_idle_time == 3.0
    exact = pd.DataFrame({"policy": ["optimum", "best IL-O class"], "value": [-5.0, -6.0]})
    split = study.gaps(table, exact, [("TL", "paper", 100), ("IL-O", "paper", 100)])
    assert list(split.representation_gap) == [1.0, 1.0]
    assert list(split.learning_gap) == [7.5, 5.5] and list(split.exact) == [False, True]
    diff = study.difference(tests, ("queue-only", "IL-O", "paper", 100),
                            ("queue-only", "TL", "paper", 100))
    assert diff == (2.0, 2.0, 2.0), "paired by seed, the difference is exactly 2"
    assert study.similar((0.5, 0.1, 0.9), -20.0) and not study.similar((2.0, 1.0, 3.0), -20.0)
    assert study.best_settings(table) == {("queue-only", "TL"): "paper",
                                          ("queue-only", "IL-O"): "paper"}


def test_an_ordering_holds_when_every_difference_is_above_zero():
    assert study.holds([(2.0, 1.0, 3.0), (1.0, 0.5, 1.5)]) == "holds"
    assert study.holds([(2.0, 1.0, 3.0), (-1.0, -1.5, -0.5)]) == "does not hold"
    assert study.holds([(2.0, 1.0, 3.0), (0.2, -0.5, 0.9)]) == "is not resolved"


def test_fraction():
    assert study.fraction(-120.0, -100.0) == pytest.approx(0.8)
    assert study.fraction(8.0, 10.0) == pytest.approx(0.8)


def test_a_setting_builds_the_learner_it_names():
    tl = study.learner("TL", {"step": "visits", "omega": 0.6, "gamma": 0.0})
    assert isinstance(tl, TeamLearner) and (tl.step, tl.omega, tl.gamma) == ("visits", 0.6, 0.0)
    ilo = study.learner("IL-O", {})
    assert isinstance(ilo, IndependentLearners) and ilo.observe_queue and ilo.alpha == 0.1
    assert study.rule({"alpha": 0.01})["alpha"] == 0.01
    assert study.rule({})["gamma"] == 0.9
    assert len(study.SETTINGS) >= 12 and study.SETTINGS["paper"] == {}


# --- bad input ---

@pytest.mark.parametrize("call, error, message", [
    (lambda: study.learner("IL", {}), ValueError, "learner must be one of"),
    (lambda: study.learner("TL", {"lr": 0.1}), ValueError,
     r"settings\['setting'\] names \['lr'\], which are not learning rule fields"),
    (lambda: study.learner("TL", {"alpha": 2.0}), ValueError,
     r"settings\['setting'\]: alpha must be a learning rate in \(0, 1\], got 2.0"),
    (lambda: study.learner("TL", [("alpha", 0.1)]), TypeError,
     r"settings\['setting'\] must be a dict of QLearner fields"),
    (lambda: study.run_jobs(Scenario(), [], {"paper": {}}), ValueError,
     "jobs must be a non-empty sequence of Job"),
    (lambda: study.run_jobs(Scenario(), [study.Job("full", "TL", "fast", (10,))],
                            {"paper": {}}), ValueError, "job.setting must be one of"),
    (lambda: study.run_jobs(Scenario(), [study.Job("half", "TL", "paper", (10,))],
                            {"paper": {}}), ValueError, "job.problem must be one of"),
    (lambda: study.run_jobs(Scenario(), [study.Job("full", "TL", "paper", (10,))], {}),
     TypeError, "settings must be a non-empty dict"),
    (lambda: study.train_to(Scenario(), "TL", {}, [100, 10]), ValueError,
     "checkpoints must be a non-empty sequence of increasing integers"),
    (lambda: study.train_to(Scenario(), "TL", {}, [0]), ValueError,
     r"checkpoints\[0\] must be an integer >= 1, got 0"),
    (lambda: study.train_to(Scenario(), "TL", {}, [10], seeds=0), ValueError,
     "seeds must be a count >= 1"),
    (lambda: study.train_to(Scenario(), "TL", {}, [10], test_episodes=0), ValueError,
     "test_episodes must be an integer >= 1"),
    (lambda: study.train_to(Scenario(), "TL", {}, [10], per_decade=0), ValueError,
     "per_decade must be an integer >= 1"),
    (lambda: study.train_to(Scenario().changed(5, mu=0.3), "TL", {}, [10]), TypeError,
     "scenario must be a Scenario"),
    (lambda: study.grid_jobs(["TL", "TL"], ["paper"], [10]), ValueError,
     "names must be a non-empty sequence of distinct names"),
    (lambda: study.grid_jobs(["TL"], ["paper"], [10], ["queue"]), ValueError,
     r"problems\[0\] must be one of \('queue-only', 'full'\)"),
    (lambda: study.long_jobs({("full", "TL"): "paper"}, [10], {("full", "TL"): 0}),
     ValueError, r"limits\[\('full', 'TL'\)\] must be an integer >= 1"),
    (lambda: study.summary(seed_tests(), {"full": (1.0, 1.0)}), ValueError,
     "references must be a value for every problem of tests"),
    (lambda: study.summary(seed_tests(), {"queue-only": 1.0}), ValueError,
     "references must be a dict of \\(value, idle_time\\) by problem"),
    (lambda: study.summary(seed_tests().drop(columns="seconds"), {"queue-only": (1.0, 1.0)}),
     ValueError, r"tests must have the column\(s\)"),
    (lambda: study.summary([], {"queue-only": (1.0, 1.0)}), TypeError,
     "tests must be a pandas DataFrame"),
    (lambda: study.fraction(-1.0, 0.0), ValueError, "optimum must be a non-zero number"),
    (lambda: study.fraction(-1.0, math.nan), ValueError, "optimum must be a non-zero number"),
    (lambda: study.class_tables(QUEUE, "TL"), ValueError, r"name must be one of \('IL-U', "
                                                           r"'IL-O'\)"),
    (lambda: study.class_tables(queue_only(Scenario(n_boats=8, n_locations=8)), "IL-O"),
     ValueError, r"IL-O's class holds 2\^24 policies, more than CLASS_LIMIT"),
    (lambda: study.class_tables(Scenario().changed(5, mu=0.3), "IL-O"), TypeError,
     "scenario must be a Scenario"),
    (lambda: study.gaps(study.summary(seed_tests(), {"queue-only": (-5.0, 3.0)}),
                        pd.DataFrame({"policy": ["optimum"], "value": [1.0]}),
                        [("IL-U", "paper", 100)]), ValueError, "keys must be"),
    (lambda: study.difference(seed_tests(), ("queue-only", "TL", "paper", 100),
                              ("queue-only", "TL", "paper"), "team_reward"), ValueError,
     "key must be a tuple"),
    (lambda: study.difference(seed_tests(), ("queue-only", "TL", "paper", 100),
                              ("full", "TL", "paper", 100)), ValueError,
     "tests must be at least two seeds shared by"),
    (lambda: study.exact_references(SMALL, [AlwaysJoin()]), TypeError,
     "fixed must be a dict of Policy by name"),
    (lambda: study.best_known(Scenario(), fixed={"x": 1}), TypeError,
     "fixed must be a dict of Policy by name"),
    (lambda: study.best_known(Scenario(), validation_seeds=[1000]), ValueError,
     "validation_seeds must be at least two seeds"),
    (lambda: study.setting_name("settings[1]", "fast"), ValueError,
     r"settings\[1\] must be one of \('paper'"),
    (lambda: study.increasing("checkpoints", [4000, 1000]), ValueError,
     r"checkpoints must be increasing, got \[4000, 1000\]"),
])
def test_bad_input_is_refused_with_its_name(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_a_scenario_of_another_shape_is_refused_by_the_queue_only_check():
    with pytest.raises(ValueError, match="discipline must be 'fifo'"):
        policies_value(replace(QUEUE, discipline="sjf"), np.ones((1, 3, 6)))


def test_the_committed_study_stays_below_the_exact_optimum():
    """Every row of data/learning-study.csv on the queue-only problem (the notebook's own
    run, 20 seeds) is at most 3 standard errors above the exact optimum."""
    from balking.store.paths import ROOT
    table = pd.read_csv(ROOT / "data" / "learning-study.csv")
    queue = table[table.problem == "queue-only"]
    assert len(queue) >= 12 * 3 and set(queue.learner) == {"TL", "IL-U", "IL-O"}
    assert np.allclose(queue.optimum, solve(QUEUE).value, rtol=1e-5)  # 6 digits in data/
    excess = (queue.reward - queue.optimum) / queue.reward_sem
    assert (excess <= 3).all(), queue[excess > 3]
