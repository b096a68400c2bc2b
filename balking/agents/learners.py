"""Tabular Q-learners: the team learner (TL) and independent learners (IL-U, IL-O).

A learner is defined by what it observes when an event strikes a boat (a subset of
`FEATURES`), by whose next decision is the successor s' in the paper's Eq. 2,

    Q(s, a) <- Q(s, a) + alpha (r + gamma max_a' Q(s', a') - Q(s, a)),

and by its learning rule, whose defaults are the paper's (Q-learning's max, a constant
alpha = 0.1, epsilon = 0.1, gamma = 0.9) and whose alternatives are settings: SARSA or
expected SARSA, a step size n(s, a)^-omega, a decaying epsilon, optimistic initial
values, how ties are broken, the successor read as the state right after the action.
For an independent learner the successor is the same boat's next decision (its states
W, F and A have no actions to bootstrap from); for the team learner it is the team's next
decision. Per-boat tables are a key that includes the feature "boat". To add a learner,
subclass `QLearner` and set `features` and `successor`. The learners, their settings and
where each comes from are in docs/model.md, section "Learners".
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..model import kernel
from ..model.scenario import Scenario, check_scenario
from ..model.checks import as_tuple, check_choice, check_int, check_real, is_int, require

FEATURES = ("boat", "event", "tasks", "queue", "team")
"""What a learner can observe: the deciding boat, its event type, its tasks left, the
queue size N_q it sees, and the team's joint state (every boat's status and tasks)."""

DENSE_LIMIT = 1 << 20
"""Tables with more states than this are stored sparsely (only the states visited)."""

STATUS_NAMES = ("A", "W", "F")
"""A boat's status as text: autonomy, waiting, failed (the kernel's AUTONOMY, WAITING,
FAILED)."""

TARGETS = {"q-learning": kernel.Q_LEARNING, "sarsa": kernel.SARSA,
           "expected-sarsa": kernel.EXPECTED_SARSA}
STEPS = {"constant": kernel.CONSTANT, "visits": kernel.VISITS}
TIES = {"random": kernel.RANDOM, "join": kernel.TO_JOIN, "balk": kernel.TO_BALK}
SUCCESSORS = {"own": kernel.OWN, "team": kernel.TEAM, "after-action": kernel.AFTER_ACTION}


class UntrainedSeedError(KeyError, ValueError):
    """A seed looked up in `QLearner.tables` that was not trained (a KeyError, so the
    tables keep a dict's semantics, and a ValueError like the package's other refusals)."""

    def __str__(self) -> str:
        return str(self.args[0])


class SeedTables(dict):
    """A learner's tables by training seed (a dict); looking up a seed not trained raises
    `UntrainedSeedError`, which says which seeds were."""

    def __missing__(self, seed):
        trained = (f"the trained seeds are {sorted(self)}" if self
                   else "no seed was trained: call train() first")
        raise UntrainedSeedError(f"seed {seed!r} was not trained; {trained}")


def _features(features) -> tuple[str, ...]:
    """`features` as a tuple, or ValueError unless it is a non-empty tuple of distinct
    names from `FEATURES`."""
    allowed = f"a non-empty tuple of distinct names from {FEATURES}"
    value = as_tuple("features", features, allowed)
    require(len(value) >= 1 and all(isinstance(f, str) and f in FEATURES for f in value)
             and len(set(value)) == len(value), "features", allowed, features)
    return value


def state_radices(scenario: Scenario) -> dict[str, int]:
    """The number of values of each indexed feature in `scenario`.

    Parameters
    ----------
    scenario : Scenario
        The scenario learned.

    Returns
    -------
    dict of str to int
        For "boat", "event", "tasks" (0 .. the most tasks of a boat) and "queue" (N_q
        0 .. capacity - 1, as a deciding boat sees it).

    Examples
    --------
    >>> from balking import Scenario
    >>> state_radices(Scenario())
    {'boat': 5, 'event': 3, 'tasks': 7, 'queue': 5}
    """
    return {"boat": scenario.n_boats, "event": scenario.n_events,
            "tasks": max(scenario.tasks) + 1, "queue": scenario.capacity}


@dataclass
class QTable:
    """One learned Q-table: rows of (Q[Join], Q[Balk]) and, if sparse, their keys.

    Made by `QTable.empty` (through `QLearner.table`) and filled by `train`.

    Parameters
    ----------
    features : tuple of str
        The features observed, from `FEATURES`.
    radices : dict of str to int
        `state_radices` of the scenario.
    arrays : balking.model.kernel.Table
        The compiled table.
    scenario : Scenario, optional
        The scenario it was trained on.
    streams : tuple of numpy.random.Generator, optional
        The training streams, continued by further training.
    episodes : int, default 0
        Training episodes done.
    """

    features: tuple[str, ...]
    radices: dict[str, int]
    arrays: kernel.Table
    """The compiled table (`balking.kernel.Table`)."""
    scenario: Scenario | None = None
    """The scenario it was trained on (the first phase's, for a schedule)."""
    streams: tuple[np.random.Generator, ...] | None = None
    """The environment's (first page, overflow) and the agent's training streams
    (`balking.model.streams`), continued by further training."""
    episodes: int = 0
    """Training episodes done: a further `train` call numbers its episodes from here."""

    @classmethod
    def empty(cls, features, scenario, q_init: float = 0.0):
        """A table of `features` for `scenario` with every Q-value `q_init`.

        Parameters
        ----------
        features : tuple of str
            A non-empty tuple of distinct names from `FEATURES`.
        scenario : Scenario
            The scenario to learn.
        q_init : float, default 0.0
            The initial Q-value of every state and action.

        Returns
        -------
        QTable
            Dense (every state a row) unless it observes "team" or has more than
            `DENSE_LIMIT` states; sparse (rows added as states are visited) otherwise.

        Raises
        ------
        ValueError
            If `features` is not such a tuple.
        TypeError
            If `scenario` is not a `Scenario`.
        """
        features = _features(features)
        radices = state_radices(check_scenario(scenario))
        indexed = [f for f in features if f != "team"]
        n_states = math.prod(radices[f] for f in indexed)
        width = 1 + (-(-scenario.n_boats // kernel.cells_per_word(_cell_bits(radices)))
                     if "team" in features else 0)
        if "team" in features or n_states > DENSE_LIMIT:
            arrays = kernel.sparse_table(width, q_init)
        else:
            arrays = kernel.dense_table(n_states, width, q_init)
        return cls(features, radices, arrays, scenario)

    @property
    def sparse(self) -> bool:
        """Whether the table holds only the states visited (keyed by a hash table)."""
        return self.arrays.slots.shape[0] > 0

    @property
    def n_rows(self) -> int:
        """States in the table: all of a dense one, those visited of a sparse one."""
        return int(self.arrays.size[0])

    @property
    def Q(self) -> np.ndarray:
        """Q-values (join, balk) of the rows in use."""
        return self.arrays.Q[: self.n_rows]

    @property
    def visits(self) -> np.ndarray:
        """Updates of each (state, action) of the rows in use."""
        return self.arrays.N[: self.n_rows]

    @property
    def keys(self) -> np.ndarray:
        """A sparse table's keys: the row index of the other features, then each boat's
        status and tasks cell (status * (max tasks + 1) + tasks), unpacked from the
        compiled table's words."""
        packed = self.arrays.keys[: self.n_rows]
        if "team" not in self.features:
            return packed
        bits = _cell_bits(self.radices)
        per_word = kernel.cells_per_word(bits)
        boat = np.arange(self.radices["boat"])
        words = packed[:, 1 + boat // per_word]
        cells = (words >> (bits * (boat % per_word))) & ((1 << bits) - 1)
        return np.column_stack([packed[:, 0], cells])

    @property
    def strides(self) -> np.ndarray:
        """Multiplier of boat, event, tasks and queue in a state's row index (0: not
        observed)."""
        strides, s = np.zeros(4, np.int64), 1
        for f in reversed([f for f in self.features if f != "team"]):
            strides[FEATURES.index(f)] = s
            s *= self.radices[f]
        return strides

    @property
    def spec(self) -> kernel.Spec:
        """How the compiled loop reads a state's key from the simulator (`kernel.Spec`)."""
        return kernel.Spec(self.strides, int("team" in self.features), self.radices["tasks"],
                            _cell_bits(self.radices))

    @property
    def nbytes(self) -> int:
        """Memory held by the table's arrays."""
        return sum(a.nbytes for a in self.arrays)

    @property
    def row_bytes(self) -> int:
        """Memory of one more row of a sparse table (with its two hash slots)."""
        width = self.arrays.keys.shape[1]
        return 8 * (2 + 2 + width + 2 * (width + 1))

    def to_frame(self) -> pd.DataFrame:
        """The table as a frame of decoded states.

        Returns
        -------
        pandas.DataFrame
            One row per state (every state of a dense table, those visited of a sparse
            one): the observed features, then q_join, q_balk and the greedy action
            ("join", "balk" or "tie"). A "team" key is decoded into each boat's status
            and tasks (status_b, tasks_b), the deciding boat's `tasks` and the `queue`,
            the number of other boats waiting or failed.
        """
        index = self.keys[:, 0] if self.sparse else np.arange(self.n_rows)
        cols, rest = {}, index.copy()
        for f in reversed([f for f in self.features if f != "team"]):
            cols[f] = rest % self.radices[f]
            rest //= self.radices[f]
        if "team" in self.features:
            t1 = self.radices["tasks"]
            cells = self.keys[:, 1:]
            for b in range(cells.shape[1]):
                cols[f"status_{b}"] = np.asarray(STATUS_NAMES)[cells[:, b] // t1]
                cols[f"tasks_{b}"] = cells[:, b] % t1
            if "boat" in cols:
                cols["tasks"] = cells[np.arange(len(cells)), cols["boat"]] % t1
            cols["queue"] = (cells // t1 > 0).sum(axis=1)
        frame = pd.DataFrame({f: cols[f] for f in sorted(cols, key=_column_order)})
        frame["q_join"] = self.Q[:, 0]
        frame["q_balk"] = self.Q[:, 1]
        frame["action"] = np.where(frame["q_join"] > frame["q_balk"], "join",
                                   np.where(frame["q_join"] < frame["q_balk"], "balk", "tie"))
        return frame


def _cell_bits(radices: dict[str, int]) -> int:
    """Bits of a boat's status-and-tasks cell in a team key: three statuses times the
    tasks' radix."""
    return (3 * radices["tasks"] - 1).bit_length()


class KeptArrays:
    """A table's arrays as `balking.store.cache.remembered` keeps them (`.arrays`): a sparse
    table is pickled as its rows in use, with integers in the narrowest type that holds
    them, and rebuilt on loading (its hash slots by `balking.model.kernel.grown`) into
    arrays equal to those kept; a dense table is pickled as it is.

    Parameters
    ----------
    arrays : balking.model.kernel.Table
        The table's compiled arrays.
    """

    def __init__(self, arrays: kernel.Table):
        self.arrays = arrays

    @functools.cached_property
    def _packed(self):
        """The rows in use, the table's row count and the value of the rows not in use;
        None unless a sparse table whose free rows hold only that value, as `grown`
        leaves them. Made once: the size that decides whether to keep it (`nbytes`) and
        the pickle are both of it."""
        Q, N, keys, slots, size = self.arrays
        n, rows = int(size[0]), Q.shape[0]
        if slots.shape[0] != 2 * rows or n == rows:
            return None
        fill = Q[n, 0]
        if not ((Q[n:] == fill).all() and (N[n:] == 0).all() and (keys[n:] == 0).all()):
            return None
        return tuple(_narrow(a[:n]) for a in (Q, N, keys)) + (rows, float(fill))

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays as kept."""
        packed = self._packed
        return (sum(a.nbytes for a in self.arrays) if packed is None
                else sum(a.nbytes for a in packed[:3]))

    def __reduce__(self):
        packed = self._packed
        return (KeptArrays, (self.arrays,)) if packed is None else (_rebuilt, packed)


def _narrow(a: np.ndarray) -> np.ndarray:
    """An integer array in the narrowest type that holds its values; others as they are."""
    if a.dtype.kind != "i" or a.size == 0:
        return a
    return a.astype(np.promote_types(np.min_scalar_type(a.min()), np.min_scalar_type(a.max())))


def _rebuilt(Q, N, keys, rows: int, fill: float) -> KeptArrays:
    """The sparse table that `KeptArrays._packed` gave these rows of."""
    n = Q.shape[0]
    full = (np.full((rows, 2), fill), np.zeros((rows, 2), np.int64),
            np.zeros((rows, keys.shape[1]), np.int64))
    for whole, part in zip(full, (Q, N, keys)):
        whole[:n] = part
    slots = np.zeros((0, keys.shape[1] + 1), np.int64)
    table = kernel.Table(*full, slots, np.array([n], np.int64))
    return KeptArrays(kernel.grown(table, fill, rows))


def _column_order(name: str):
    order = ("boat", "event", "tasks", "queue")
    return (order.index(name), "") if name in order else (len(order), name)


@dataclass(kw_only=True)
class QLearner:
    """Tabular epsilon-greedy learning over the features the learner observes.

    The base of `TeamLearner` and `IndependentLearners`; each setting's own docstring
    says what it does, docs/model.md ("Learners") gives the table of settings and their
    sources. Settings are checked at construction and again at every use.

    Parameters
    ----------
    target : str, default "q-learning"
        A key of `TARGETS`: "q-learning", "sarsa" or "expected-sarsa".
    alpha : float, default 0.1
        The constant learning rate, in (0, 1].
    step : str, default "constant"
        A key of `STEPS`: "constant" or "visits".
    omega : float, default 0.8
        Exponent of the "visits" step size, in (0, 1].
    epsilon : float, default 0.1
        Exploration probability during training, in [0, 1].
    epsilon_decay : float, default 0.0
        Decay rate of the exploration, in [0, 1e9].
    gamma : float, default 0.9
        Discount factor, in [0, 1].
    q_init : float, default 0.0
        Initial Q-value, of size at most 1e15.
    ties : str, default "random"
        A key of `TIES`: "random", "join" or "balk".
    tables : dict of int to QTable, optional
        Tables by training seed (an integer >= 0), empty by default; `train` fills it.
    features : tuple of str
        The features observed, a non-empty tuple of distinct names from `FEATURES`.
    successor : str, default "own"
        A key of `SUCCESSORS`: "own", "team" or "after-action".

    Raises
    ------
    ValueError
        If a setting is out of its range or not one of its choices.
    TypeError
        If `tables` is not a dict of `QTable` by seed.

    Examples
    --------
    >>> from balking import QLearner
    >>> QLearner(features=("event", "tasks"), target="sarsa", gamma=0.5).rule.gamma
    0.5
    """

    target: str = "q-learning"
    """[paper] The update's target: "q-learning" (max over a', Eq. 2), "sarsa" (the action
    taken at s'), "expected-sarsa" (its expectation under epsilon-greedy)."""
    alpha: float = 0.1
    """[paper] The constant learning rate (with step="constant")."""
    step: str = "constant"
    """[paper] "constant" (alpha), or "visits": n(s, a)^-omega at the n-th update of (s, a)."""
    omega: float = 0.8
    """Exponent of the "visits" step size, in (0, 1] (1: the running mean of the targets)."""
    epsilon: float = 0.1
    """[paper] Exploration probability during training (at episode 0 if it decays)."""
    epsilon_decay: float = 0.0
    """Exploration at training episode e is epsilon / (1 + epsilon_decay e); 0: constant."""
    gamma: float = 0.9
    """[paper] Discount factor."""
    q_init: float = 0.0
    """[choice] Initial Q-value of every state and action (above the rewards: optimistic)."""
    ties: str = "random"
    """[choice] Equal Q-values: act at random ("random", a draw of the agent's stream), or
    always "join" or "balk"."""
    tables: dict[int, QTable] = field(default_factory=SeedTables, repr=False, compare=False)
    """The table learned for each training seed (filled by `train`); a seed not trained
    raises `UntrainedSeedError`."""

    features: tuple[str, ...] = ()
    successor: str = "own"
    name = "q-learner"

    def __post_init__(self):
        self._check()
        self.features = _features(self.features)
        if not (isinstance(self.tables, dict) and all(
                is_int(seed) and seed >= 0 and isinstance(table, QTable)
                for seed, table in self.tables.items())):
            got = ({seed: type(t).__name__ for seed, t in self.tables.items()}
                   if isinstance(self.tables, dict) else type(self.tables).__name__)
            raise TypeError(f"tables must be a dict of QTable by seed (an integer >= 0), "
                            f"got {got}")
        if not isinstance(self.tables, SeedTables):
            self.tables = SeedTables(self.tables)

    def _check(self) -> None:
        """The learning rule's settings, checked (at construction and at every use, so
        that a setting assigned later is checked too)."""
        check_real("alpha", self.alpha, 0.0, 1.0, what="a learning rate", open_low=True)
        check_real("omega", self.omega, 0.0, 1.0, what="an exponent", open_low=True)
        check_real("epsilon", self.epsilon, 0.0, 1.0, what="a probability")
        check_real("epsilon_decay", self.epsilon_decay, 0.0, 1e9, what="a rate")
        check_real("gamma", self.gamma, 0.0, 1.0, what="a discount factor")
        check_real("q_init", self.q_init, -1e15, 1e15, what="a value")
        check_choice("target", self.target, tuple(TARGETS))
        check_choice("step", self.step, tuple(STEPS))
        check_choice("ties", self.ties, tuple(TIES))
        check_choice("successor", self.successor, tuple(SUCCESSORS))

    @property
    def rule(self) -> kernel.Rule:
        """The learning rule as the compiled loop takes it (its settings checked)."""
        self._check()
        return kernel.Rule(TARGETS[self.target], STEPS[self.step], float(self.alpha),
                            float(self.omega), float(self.epsilon), float(self.epsilon_decay),
                            float(self.gamma), TIES[self.ties], SUCCESSORS[self.successor],
                            float(self.q_init))

    def untrained(self) -> QLearner:
        """A copy of this learner (its settings) with no table.

        Returns
        -------
        QLearner
            A learner of the same class and settings, its `tables` empty.
        """
        return dataclasses.replace(self, tables=SeedTables())

    def table(self, seed: int, scenario: Scenario) -> QTable:
        """The table of `seed`, new and empty if that seed has not been trained.

        Parameters
        ----------
        seed : int
            A training seed, >= 0.
        scenario : Scenario
            The scenario a new table is made for.

        Returns
        -------
        QTable
            ``self.tables[seed]``, made by `QTable.empty` (and kept) if missing.

        Raises
        ------
        ValueError
            If `seed` is not an integer >= 0.
        """
        check_int("seed", seed, 0)
        if seed not in self.tables:
            self.tables[seed] = QTable.empty(self.features, scenario, self.q_init)
        return self.tables[seed]

    def policy_frame(self) -> pd.DataFrame:
        """Every seed's table as one frame.

        Returns
        -------
        pandas.DataFrame
            `QTable.to_frame` of each trained seed's table, with a `seed` column.

        Raises
        ------
        ValueError
            If no seed has been trained.
        """
        if not self.tables:
            raise ValueError(f"{self.name} has not been trained: call train() first")
        return pd.concat([t.to_frame().assign(seed=s) for s, t in self.tables.items()],
                         ignore_index=True)


@dataclass(kw_only=True)
class TeamLearner(QLearner):
    """TL: one table over the joint state of all boats and which boat decides.

    The learning rule's settings are `QLearner`'s.

    Parameters
    ----------
    features : tuple of str, default ("boat", "event", "team")
        The deciding boat, its event type and the team's joint state.
    successor : str, default "team"
        The team's next decision, whichever boat it is.

    Examples
    --------
    >>> from balking import TeamLearner
    >>> TeamLearner().name, TeamLearner(epsilon=0.2).epsilon
    ('TL', 0.2)
    """

    features: tuple[str, ...] = ("boat", "event", "team")
    successor: str = "team"
    name = "TL"


@dataclass
class IndependentLearners(QLearner):
    """IL-U (observe_queue=False) or IL-O (True): one table per boat over its own state.

    The features are ("boat", "event", "tasks"), and "queue" with `observe_queue`; the
    learning rule's settings are `QLearner`'s.

    Parameters
    ----------
    observe_queue : bool, default False
        Whether each boat sees S_q, the queue size, besides <E_j, N_tasks>.

    Raises
    ------
    ValueError
        If `observe_queue` is not a bool, or a setting is out of its range.

    Examples
    --------
    >>> from balking import IndependentLearners
    >>> learner = IndependentLearners(observe_queue=True)
    >>> learner.name, learner.features
    ('IL-O', ('boat', 'event', 'tasks', 'queue'))
    """

    observe_queue: bool = False
    """Whether each boat sees S_q, the queue size, besides <E_j, N_tasks>."""
    features: tuple[str, ...] = field(default=(), init=False)

    def __post_init__(self):
        if not isinstance(self.observe_queue, bool):
            raise ValueError(f"observe_queue must be True or False, got {self.observe_queue!r}")
        self.features = ("boat", "event", "tasks") + (("queue",) if self.observe_queue else ())
        super().__post_init__()

    @property
    def name(self) -> str:
        return "IL-O" if self.observe_queue else "IL-U"
