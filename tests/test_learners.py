"""Q-learners: table shapes and decoding, what training and evaluation do to a table,
a new learner defined here, and policies learned where the answer is known."""

import copy
import functools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest

from balking import (IndependentLearners, QLearner, QTable, Scenario, TeamLearner, evaluate,
                     train)
from balking.agents.learners import state_radices

assert_same = functools.partial(pd.testing.assert_frame_equal, check_exact=True)
"""Frames equal to the last bit (pandas compares floats to 1e-5 by default)."""


@dataclass
class SharedQueueLearner(QLearner):
    """One table shared by all boats over <E_j, N_q>; the successor is the boat's own."""

    features: tuple[str, ...] = ("event", "queue")
    successor: str = "own"
    name = "shared-queue"


LEARNERS = {
    "TL": TeamLearner,
    "IL-U": IndependentLearners,
    "IL-O": lambda: IndependentLearners(observe_queue=True),
    "shared-queue": SharedQueueLearner,
}


@pytest.fixture(params=sorted(LEARNERS))
def learner(request):
    return LEARNERS[request.param]()


def test_names_and_features():
    assert (TeamLearner().name, IndependentLearners().name,
            IndependentLearners(observe_queue=True).name) == ("TL", "IL-U", "IL-O")
    assert IndependentLearners().features == ("boat", "event", "tasks")
    assert IndependentLearners(observe_queue=True).features == ("boat", "event", "tasks", "queue")
    assert TeamLearner().successor == "team" and IndependentLearners().successor == "own"
    for learner in (TeamLearner(), IndependentLearners(), SharedQueueLearner()):
        assert (learner.alpha, learner.epsilon, learner.gamma) == (0.1, 0.1, 0.9)


def test_il_o_table_is_dense_over_every_state():
    s = Scenario()
    il_o = IndependentLearners(observe_queue=True)
    train(s, il_o, 50, seeds=[0])
    table = il_o.tables[0]
    # 5 boats x 3 events x 0..6 tasks left x 0..4 others in the system.
    assert not table.sparse and table.Q.shape == (5 * 3 * 7 * 5, 2)
    frame = table.to_frame()
    assert list(frame.columns) == ["boat", "event", "tasks", "queue", "q_join", "q_balk",
                                   "action"]
    states = frame[["boat", "event", "tasks", "queue"]]
    assert not states.duplicated().any()
    expected = pd.MultiIndex.from_product([range(5), range(3), range(7), range(5)])
    assert pd.MultiIndex.from_frame(states).sort_values().equals(expected)
    # Decoding is the inverse of the key: row (b, e, t, q) holds Q[key(b, e, t, q)].
    key = states.to_numpy() @ table.strides[:4]
    np.testing.assert_array_equal(frame[["q_join", "q_balk"]].to_numpy(), table.Q[key])
    assert (frame.action == np.where(frame.q_join > frame.q_balk, "join",
                                     np.where(frame.q_join < frame.q_balk, "balk", "tie"))).all()
    # A boat never decides with no task left; states never reached keep Q = 0.
    assert (frame.loc[frame.tasks == 0, ["q_join", "q_balk"]] == 0).all(axis=None)
    assert (frame[["q_join", "q_balk"]] != 0).any(axis=1).sum() > 0


def test_il_u_table_has_no_queue():
    il_u = IndependentLearners()
    train(Scenario(), il_u, 10, seeds=[0])
    assert il_u.tables[0].Q.shape == (5 * 3 * 7, 2)
    assert "queue" not in il_u.tables[0].to_frame()


def test_tl_table_is_sparse_and_holds_visited_states():
    tl = TeamLearner()
    f = train(Scenario(), tl, 300, seeds=[0])
    table = tl.tables[0]
    assert table.sparse
    assert table.n_rows == len(table.keys) <= f.decisions.sum()
    frame = table.to_frame()
    assert len(frame) == table.n_rows
    assert not frame.drop(columns=["q_join", "q_balk", "action"]).duplicated().any()
    status = frame[[f"status_{b}" for b in range(5)]].to_numpy()
    tasks = frame[[f"tasks_{b}" for b in range(5)]].to_numpy()
    deciding = frame.boat.to_numpy()
    rows = np.arange(len(frame))
    # The deciding boat is in autonomy with a task left; `queue` counts the other boats
    # waiting or failed; every visited state was updated (the terminal one included).
    assert (status[rows, deciding] == "A").all()
    assert (tasks[rows, deciding] == frame.tasks).all() and (frame.tasks >= 1).all()
    assert ((tasks >= 0) & (tasks <= 6)).all()
    assert (frame.queue == (status != "A").sum(axis=1)).all()
    assert (frame.queue <= 4).all()
    assert ((frame.q_join != 0) | (frame.q_balk != 0)).all()


def test_tl_first_decisions_are_the_start_state():
    """With one decision an episode and tasks that never end, TL sees only the start."""
    tl = TeamLearner()
    train(Scenario(episode_events=1, task_time=math.inf), tl, 200, seeds=[0])
    frame = tl.tables[0].to_frame()
    assert len(frame) == 5 * 3 and not frame[["boat", "event"]].duplicated().any()
    assert (frame[[f"status_{b}" for b in range(5)]] == "A").all(axis=None)
    assert (frame[[f"tasks_{b}" for b in range(5)]] == 6).all(axis=None)
    assert (frame.queue == 0).all()


def test_tl_table_of_a_long_training_is_small():
    tl = TeamLearner()
    f = train(Scenario(), tl, 4000, seeds=[0])
    table = tl.tables[0]
    assert table.n_rows <= f.decisions.sum()
    # At most 80 000 visited states of 16 + 16 bytes: a few MB, far below 1 GiB.
    assert table.nbytes < 2**26


def test_evaluation_does_not_change_the_table(learner):
    s = Scenario()
    train(s, learner, 100, seeds=[0, 1])
    before = {seed: [a.copy() for a in t.arrays] for seed, t in learner.tables.items()}
    f = evaluate(s, learner, 100)
    assert sorted(f.seed.unique()) == [0, 1]
    for seed, t in learner.tables.items():
        for a, b in zip(t.arrays, before[seed]):
            np.testing.assert_array_equal(a, b)


def test_training_again_continues_from_the_table(learner):
    # Training twice for n episodes is training once for 2n: the same table, the same
    # stream of draws and the episodes numbered on.
    s = Scenario()
    once, twice = copy.deepcopy(learner), learner
    whole = train(s, once, 200, seeds=[0])
    table = twice.table(0, s)
    halves = pd.concat([train(s, twice, 100, seeds=[0]), train(s, twice, 100, seeds=[0])],
                       ignore_index=True)
    assert twice.tables[0] is table and table.episodes == 200
    pd.testing.assert_frame_equal(halves, whole, check_exact=True)
    assert_same(twice.tables[0].to_frame(), once.tables[0].to_frame())


def test_a_new_learner_trains_and_evaluates():
    s = Scenario()
    shared = SharedQueueLearner()
    learned = train(s, shared, 200, seeds=[0, 1])
    tested = evaluate(s, shared)
    assert (learned.policy == "shared-queue").all() and (tested.policy == "shared-queue").all()
    assert len(learned) == 400 and len(tested) == 60
    table = shared.tables[0]
    assert not table.sparse and table.Q.shape == (3 * 5, 2)
    frame = shared.policy_frame()
    assert list(frame.columns) == ["event", "queue", "q_join", "q_balk", "action", "seed"]
    assert len(frame) == 2 * 15
    assert ((frame.q_join != 0) | (frame.q_balk != 0)).sum() > 0


@pytest.mark.parametrize("case", ["join", "balk"])
def test_learns_the_obvious_policy(learner, case):
    """Two boats with one endless task each. If every balk fails and a failure costs
    ~15 000, joining is always better; if no balk ever fails, balking earns R_T = 0.3 and
    joining at most 1 - 1/0.27 < 0. The greedy action must be right in every state a boat
    met; when joining is better, that needs a balk explored in each (epsilon = 0.1), or
    its Q = 0 would beat the join's negative reward."""
    fields = ({"p_fail": (1.0, 1.0, 1.0), "R_F": -1000.0} if case == "join"
              else {"p_fail": (0.0, 0.0, 0.0)})
    s = Scenario(n_boats=2, n_locations=2, task_time=math.inf, **fields)
    train(s, learner, 300, seeds=[0, 1])
    frame = learner.policy_frame()
    tried = (frame.q_join != 0) | (frame.q_balk != 0)
    assert tried.sum() >= 2 * 3 * 2
    assert (frame.action[tried] == case).all()
    f = evaluate(s, learner, 50)
    assert (f.balks == 0).all() if case == "join" else (f.joins == 0).all()


TWO_DECISIONS = Scenario(n_boats=2, n_locations=2, lam=1.0, mu=1e-6, episode_events=2,
                         task_time=math.inf, event_names=("E",), p_fail=(1.0,),
                         event_mix=(1.0,), reading="rates")
"""Every episode runs the same way: the first boat to decide waits ~1e6 for service or
repair, so the second decision is the other boat's, seeing N_q = 1, and it is the last."""


@pytest.mark.parametrize("successor, target", [
    ("own", "q-learning"), ("team", "q-learning"), ("team", "expected-sarsa"),
    ("team", "sarsa"), ("after-action", "q-learning")])
def test_successor_and_target_of_a_decision(successor, target):
    """Eq. 2 with alpha = 1 and random actions (epsilon = 1) on `TWO_DECISIONS`. The second
    decision is terminal: Q = its reward. The first has no successor of its own, nor when
    the successor is the state right after the action (target r); the team's next
    decision is one: target r + gamma V, V the max of its Q-values (Q-learning), their
    mean (expected SARSA with epsilon = 1), or the Q-value of the action taken (SARSA)."""
    s = TWO_DECISIONS
    learner = SharedQueueLearner(alpha=1.0, epsilon=1.0, gamma=0.5, successor=successor,
                                 target=target)
    train(s, learner, 200, seeds=[0])
    Q = learner.tables[0].to_frame().set_index("queue")[["q_join", "q_balk"]]
    second = np.array([s.reward_join(1), s.reward_fail(1)])
    np.testing.assert_allclose(Q.loc[1], second, rtol=1e-12)
    first = np.array([s.reward_join(0), s.reward_fail(0)])
    if successor != "team":
        np.testing.assert_allclose(Q.loc[0], first, rtol=1e-12)
    elif target == "sarsa":
        # Each first action's target used the Q-value of one of the second's actions.
        bootstrap = (Q.loc[0].to_numpy() - first) / 0.5
        assert all(np.isclose(b, second, rtol=1e-12).any() for b in bootstrap)
    else:
        value = second.max() if target == "q-learning" else second.mean()
        np.testing.assert_allclose(Q.loc[0], first + 0.5 * value, rtol=1e-12)


ONE_BOAT = Scenario(n_boats=1, n_locations=1, lam=1.0, mu=1e6, episode_events=3,
                    task_time=math.inf, event_names=("E",), p_fail=(1.0,), event_mix=(1.0,))
"""One boat, which decides three times an episode in one state (its one event type, its
one task that never ends); served within about 1e-6 of joining, it always sees N_q = 0,
where joining earns about R_S."""


@pytest.mark.parametrize("observe_queue", [False, True], ids=["IL-U", "IL-O"])
@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9])
def test_an_independent_learner_discounts_its_own_successor(observe_queue, gamma):
    """Eq. 2 with alpha = 0.5 for a greedy IL (epsilon = 0, ties to join) on `ONE_BOAT`:
    it joins at every decision (Q_join > 0 = Q_balk after the first), and each join's
    target is r + gamma Q_join, the boat's own next decision, but the last, whose target is
    r. The table equals that recursion run here, to rounding."""
    s, alpha = ONE_BOAT, 0.5
    learner = IndependentLearners(observe_queue=observe_queue, alpha=alpha, epsilon=0.0,
                                  gamma=gamma, ties="join")
    f = train(s, learner, 40, seeds=[0])
    assert (f.joins == s.episode_events).all()
    r, q_join = s.reward_join(0), 0.0
    assert r > 0
    for _ in range(40):
        for _ in range(s.episode_events - 1):
            q_join += alpha * (r + gamma * q_join - q_join)
        q_join += alpha * (r - q_join)
    table = learner.tables[0]
    visited = table.visits.sum(axis=1) > 0
    assert visited.sum() == 1
    np.testing.assert_allclose(table.Q[visited][0], [q_join, 0.0], rtol=1e-12, atol=0)
    assert table.visits[visited][0].tolist() == [40 * s.episode_events, 0]


@pytest.mark.parametrize("ties, action", [("join", "joins"), ("balk", "balks")])
def test_ties_go_as_the_rule_says(ties, action):
    """A greedy learner (epsilon = 0) meets its first state with both Q-values at q_init."""
    s = Scenario(episode_events=1, task_time=math.inf)
    learner = IndependentLearners(observe_queue=True, epsilon=0.0, ties=ties)
    f = train(s, learner, 1, seeds=range(20))
    assert (f[action] == 1).all()


def test_a_visit_count_step_averages_the_rewards():
    """step = "visits", omega = 1: Q(s, a) is the mean of the targets of (s, a); with one
    decision an episode and one event type, the mean of the rewards each action earned."""
    s = Scenario(episode_events=1, task_time=math.inf, event_names=("E",), p_fail=(0.5,),
                 event_mix=(1.0,))
    learner = SharedQueueLearner(step="visits", omega=1.0, epsilon=1.0)
    f = train(s, learner, 2000, seeds=[0])
    table = learner.tables[0].to_frame().set_index("queue")
    joined = f.joins == 1
    assert 500 < joined.sum() < 1500
    np.testing.assert_allclose(table.loc[0, "q_join"], s.reward_join(0), rtol=1e-12)
    np.testing.assert_allclose(table.loc[0, "q_balk"], f.team_reward[~joined].mean(),
                               rtol=1e-9)
    n = learner.tables[0].visits[0]
    assert n.tolist() == [joined.sum(), (~joined).sum()]


def test_exploration_decays_as_scheduled(assert_proportion):
    """With joining always best (rates reading, every balk fails with a large penalty)
    and ties to join, a balk is an exploration: probability epsilon_e / 2 at episode e,
    epsilon_e = epsilon / (1 + epsilon_decay e)."""
    s = Scenario(episode_events=1, task_time=math.inf, reading="rates",
                 p_fail=(1.0, 1.0, 1.0), R_F=-100.0)
    learner = IndependentLearners(observe_queue=True, epsilon=0.8, epsilon_decay=0.01,
                                  ties="join")
    f = train(s, learner, 3000, seeds=range(4))
    p = 0.5 * 0.8 / (1 + 0.01 * f.episode.to_numpy())
    for early in (True, False):
        part = (f.episode < 300) == early
        assert_proportion(f.balks[part].sum(), part.sum(), p[part].mean())


def test_states_never_updated_keep_the_initial_value():
    learner = IndependentLearners(observe_queue=True, q_init=5.0)
    train(Scenario(), learner, 20, seeds=[0])
    table = learner.tables[0]
    untouched = table.visits == 0
    assert untouched.any() and (~untouched).any()
    assert (table.Q[untouched] == 5.0).all() and (table.Q[~untouched] != 5.0).all()


def test_policy_frame_stacks_seeds():
    il_o = IndependentLearners(observe_queue=True)
    train(Scenario(), il_o, 10, seeds=[4, 7])
    frame = il_o.policy_frame()
    assert sorted(frame.seed.unique()) == [4, 7] and len(frame) == 2 * 525
    assert_same(
        frame[frame.seed == 7].drop(columns="seed").reset_index(drop=True),
        il_o.tables[7].to_frame())


@pytest.mark.parametrize("param", ["alpha", "epsilon", "gamma"])
@pytest.mark.parametrize("bad", [-0.1, 1.5, math.nan])
@pytest.mark.parametrize("make", [TeamLearner, IndependentLearners, SharedQueueLearner])
def test_bad_learning_parameters(make, param, bad):
    with pytest.raises(ValueError, match=rf"^{param} must"):
        make(**{param: bad})


def test_alpha_zero_would_never_learn():
    with pytest.raises(ValueError, match="^alpha must"):
        IndependentLearners(alpha=0.0)


@pytest.mark.parametrize("fields", [{"features": ()}, {"features": ("event", "weather")},
                                    {"successor": "next"}])
def test_bad_learner_definitions(fields):
    with pytest.raises(ValueError, match=f"^{next(iter(fields))} must"):
        SharedQueueLearner(**fields)


def test_untrained_learner_has_no_policy():
    with pytest.raises(ValueError, match="not been trained"):
        TeamLearner().policy_frame()


@pytest.mark.parametrize("n_boats, tasks, episodes, words", [(20, 6, 200, 2), (3, 10**6, 3, 2)],
                         ids=["20-boats", "wide-cells"])
def test_tl_keys_every_fleet_exactly(n_boats, tasks, episodes, words):
    """20 boats: a joint state of 21**20 x 20 x 3 keys, beyond any 64-bit code, its cells
    of 5 bits packed 12 to a word; 3 boats of a million tasks: cells of 22 bits, 2 to a
    word. Each row holds one key, no two rows the same, and decoding the packed words
    gives back every boat's status and tasks."""
    s = Scenario(n_boats=n_boats, n_locations=n_boats * tasks)
    tl = TeamLearner()
    f = train(s, tl, episodes, seeds=[0])
    table = tl.tables[0]
    assert table.arrays.keys.shape[1] == 1 + words
    assert 0 < table.n_rows <= f.decisions.sum()
    keys = table.keys
    assert keys.shape == (table.n_rows, 1 + n_boats)
    assert len(np.unique(keys, axis=0)) == len(keys)
    frame = table.to_frame()
    t1 = table.radices["tasks"]
    status = frame[[f"status_{b}" for b in range(n_boats)]].replace({"A": 0, "W": 1, "F": 2})
    cells = status.to_numpy(int) * t1 + frame[[f"tasks_{b}" for b in range(n_boats)]].to_numpy()
    assert (cells % t1 <= tasks).all() and (cells // t1 <= 2).all()
    np.testing.assert_array_equal(cells, keys[:, 1:])
    np.testing.assert_array_equal(frame.boat * table.strides[0]
                                  + frame.event * table.strides[1], keys[:, 0])


@pytest.mark.parametrize("which", ["TL", "shared-queue"])
def test_a_sparse_table_learns_the_same_whatever_its_first_size(which, monkeypatch):
    """The hash table grows as it fills: starting it with 1 row or with room for every
    state gives the same learning, row for row."""
    from balking.model import kernel as _kernel

    def run(first_rows):
        monkeypatch.setattr(_kernel, "FIRST_ROWS", first_rows)
        learner = LEARNERS[which]()
        if which == "shared-queue":
            learner.tables[0] = QTable(learner.features, state_radices(Scenario()),
                                       _kernel.sparse_table(1, 0.0))
        frame = train(Scenario(), learner, 300, seeds=[0])
        return frame, learner.tables[0]

    (f1, t1), (f2, t2) = run(1), run(1 << 16)
    assert t1.arrays.Q.shape[0] < t2.arrays.Q.shape[0]
    assert_same(f1, f2)
    np.testing.assert_array_equal(t1.keys, t2.keys)
    np.testing.assert_array_equal(t1.Q, t2.Q)
    np.testing.assert_array_equal(t1.visits, t2.visits)


def test_observe_queue_is_the_only_positional_argument():
    assert IndependentLearners(True).name == "IL-O"
    assert IndependentLearners(False).alpha == 0.1
    with pytest.raises(TypeError):
        TeamLearner(0.5)
    with pytest.raises(ValueError, match="^observe_queue must"):
        IndependentLearners(observe_queue=1)
