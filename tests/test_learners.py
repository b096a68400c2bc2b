"""Q-learners: table shapes and decoding, what training and evaluation do to a table,
a new learner defined here, and policies learned where the answer is known."""

import copy
import functools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest

from balking import IndependentLearners, QLearner, Scenario, TeamLearner, evaluate, train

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
    before = {seed: (t.Q.copy(), t.n_rows, dict(t.keys or {}))
              for seed, t in learner.tables.items()}
    f = evaluate(s, learner, 100)
    assert sorted(f.seed.unique()) == [0, 1]
    for seed, t in learner.tables.items():
        Q, n_rows, keys = before[seed]
        np.testing.assert_array_equal(t.Q, Q)
        assert t.n_rows == n_rows and dict(t.keys or {}) == keys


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


@pytest.mark.parametrize("successor", ["own", "team"])
def test_successor_of_a_decision(successor):
    """Eq. 2 with alpha = 1 and random actions, where every episode runs the same way:
    the first boat to decide waits ~1e6 for service or repair, so the second decision is
    the other boat's, seeing N_q = 1, and it is the last. The first decision has no
    successor of its own (target r), but the team's next decision is one
    (target r + gamma max_a Q(N_q = 1, a))."""
    s = Scenario(n_boats=2, n_locations=2, lam=1.0, mu=1e-6, episode_events=2,
                 task_time=math.inf, event_names=("E",), p_fail=(1.0,), event_mix=(1.0,),
                 reading="rates")
    learner = SharedQueueLearner(alpha=1.0, epsilon=1.0, gamma=0.5, successor=successor)
    train(s, learner, 200, seeds=[0])
    Q = learner.tables[0].to_frame().set_index("queue")[["q_join", "q_balk"]]
    second = np.array([s.reward_join(1), s.reward_fail(1)])
    np.testing.assert_allclose(Q.loc[1], second, rtol=1e-12)
    first = np.array([s.reward_join(0), s.reward_fail(0)])
    if successor == "team":
        first = first + 0.5 * second.max()
    np.testing.assert_allclose(Q.loc[0], first, rtol=1e-12)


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


def test_a_team_too_large_for_a_64_bit_key_is_refused():
    s = Scenario(n_boats=14, n_locations=84)
    with pytest.raises(ValueError, match="n_boats must be smaller"):
        train(s, TeamLearner(), 1, seeds=[0])


def test_observe_queue_is_the_only_positional_argument():
    assert IndependentLearners(True).name == "IL-O"
    assert IndependentLearners(False).alpha == 0.1
    with pytest.raises(TypeError):
        TeamLearner(0.5)
    with pytest.raises(ValueError, match="^observe_queue must"):
        IndependentLearners(observe_queue=1)
