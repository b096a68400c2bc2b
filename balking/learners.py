"""Tabular Q-learners: the team learner (TL) and independent learners (IL-U, IL-O).

A learner is defined by what it observes when an event strikes a boat (a subset of
`FEATURES`) and by whose next decision is the successor s' in the paper's Eq. 2:

    Q(s, a) <- Q(s, a) + alpha (r + gamma max_a' Q(s', a') - Q(s, a))

For an independent learner the successor is the same boat's next decision (its states
W, F and A have no actions to bootstrap from); for the team learner it is the team's next
decision. Per-boat tables are a key that includes the feature "boat". To add a learner,
subclass `QLearner` and set `features` and `successor`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numba import typed, types

from ._kernel import FEATURES
from .scenario import Scenario, _check_scenario
from .validation import _as_tuple, _check_choice, _check_int, _check_real, _is_int, _require

DENSE_LIMIT = 1 << 20
"""Tables with more states than this are stored sparsely (only the states visited)."""

STATUS_NAMES = ("A", "W", "F")


class UntrainedSeedError(KeyError, ValueError):
    """A seed looked up in `QLearner.tables` that was not trained (a KeyError, so the
    tables keep a dict's semantics, and a ValueError like the package's other refusals)."""

    def __str__(self) -> str:
        return str(self.args[0])


class SeedTables(dict):
    """A learner's tables by training seed; looking up a seed not trained says which were."""

    def __missing__(self, seed):
        trained = (f"the trained seeds are {sorted(self)}" if self
                   else "no seed was trained: call train() first")
        raise UntrainedSeedError(f"seed {seed!r} was not trained; {trained}")


def _features(features) -> tuple[str, ...]:
    """`features` as a tuple, or ValueError unless it is a non-empty tuple of distinct
    names from `FEATURES`."""
    allowed = f"a non-empty tuple of distinct names from {FEATURES}"
    value = _as_tuple("features", features, allowed)
    _require(len(value) >= 1 and all(isinstance(f, str) and f in FEATURES for f in value)
             and len(set(value)) == len(value), "features", allowed, features)
    return value


def _radices(scenario: Scenario) -> dict[str, int]:
    t1 = max(scenario.tasks) + 1
    return {"boat": scenario.n_boats, "event": scenario.n_events, "tasks": t1,
            "queue": scenario.n_boats, "team": (3 * t1) ** scenario.n_boats}


@dataclass
class QTable:
    """One learned Q-table: rows of (Q[Join], Q[Balk]) and, if sparse, their keys."""

    features: tuple[str, ...]
    radices: dict[str, int]
    Q: np.ndarray
    keys: typed.Dict | None
    n_rows: int
    rng: np.random.Generator | None = None
    """The training stream, continued by further training of the same seed."""
    episodes: int = 0
    """Training episodes done: a further `train` call numbers its episodes from here."""

    @classmethod
    def empty(cls, features, scenario):
        features = _features(features)
        radices = _radices(_check_scenario(scenario))
        n_states = math.prod(radices[f] for f in features)
        if n_states >= 2**62:
            raise ValueError(f"the state space of features {features} has {n_states} keys, "
                             f"more than a 64-bit key holds: n_boats must be smaller "
                             f"(got {scenario.n_boats})")
        sparse = n_states > DENSE_LIMIT
        keys = typed.Dict.empty(types.int64, types.int64) if sparse else None
        return cls(features, radices, np.zeros((0 if sparse else n_states, 2)), keys,
                   0 if sparse else n_states)

    @property
    def sparse(self) -> bool:
        return self.keys is not None

    @property
    def strides(self) -> np.ndarray:
        """Multiplier of each of `FEATURES` in a state's key (0: not observed)."""
        strides, s = np.zeros(len(FEATURES), np.int64), 1
        for f in reversed(self.features):
            strides[FEATURES.index(f)] = s
            s *= self.radices[f]
        return strides

    def reserve(self, rows: int) -> None:
        """Make room for `rows` more states (sparse tables only)."""
        if self.sparse and self.Q.shape[0] < self.n_rows + rows:
            grown = np.zeros((self.n_rows + rows, 2))
            grown[: self.n_rows] = self.Q[: self.n_rows]
            self.Q = grown

    @property
    def nbytes(self) -> int:
        """Memory held by the table (Q-values, and keys at 16 bytes each if sparse)."""
        return self.Q.nbytes + (16 * len(self.keys) if self.sparse else 0)

    def to_frame(self) -> pd.DataFrame:
        """One row per state: the decoded features, Q-values and the greedy action.

        A dense table lists every state; a sparse one those visited. A "team" key is
        decoded into each boat's status and tasks, the deciding boat's `tasks` and the
        `queue`, the number of other boats waiting or failed.
        """
        if self.sparse:
            keys = np.fromiter(self.keys.keys(), np.int64, len(self.keys))
            rows = np.fromiter(self.keys.values(), np.int64, len(self.keys))
        else:
            keys = rows = np.arange(self.n_rows)
        cols = {}
        rest = keys.copy()
        for f in reversed(self.features):
            cols[f] = rest % self.radices[f]
            rest //= self.radices[f]
        if "team" in cols:
            n_boats, t1 = self.radices["boat"], self.radices["tasks"]
            code = cols.pop("team")
            in_queue = np.zeros_like(code)
            for b in range(n_boats):
                cell = code % (3 * t1)
                code //= 3 * t1
                cols[f"status_{b}"] = np.asarray(STATUS_NAMES)[cell // t1]
                cols[f"tasks_{b}"] = cell % t1
                in_queue += cell // t1 > 0
            if "boat" in cols:
                deciding = cols["boat"]
                cols["tasks"] = np.choose(deciding, [cols[f"tasks_{b}"] for b in range(n_boats)])
            cols["queue"] = in_queue
        frame = pd.DataFrame({f: cols[f] for f in sorted(cols, key=_column_order)})
        frame["q_join"] = self.Q[rows, 0]
        frame["q_balk"] = self.Q[rows, 1]
        frame["action"] = np.where(frame["q_join"] > frame["q_balk"], "join",
                                   np.where(frame["q_join"] < frame["q_balk"], "balk", "tie"))
        return frame


def _column_order(name: str):
    order = ("boat", "event", "tasks", "queue")
    return (order.index(name), "") if name in order else (len(order), name)


@dataclass(kw_only=True)
class QLearner:
    """Tabular epsilon-greedy Q-learning over the features the learner observes."""

    alpha: float = 0.1
    """[paper] Learning rate."""
    epsilon: float = 0.1
    """[paper] Exploration probability during training."""
    gamma: float = 0.9
    """[paper] Discount factor."""
    tables: dict[int, QTable] = field(default_factory=SeedTables, repr=False, compare=False)
    """The table learned for each training seed (filled by `train`); a seed not trained
    raises `UntrainedSeedError`."""

    features: tuple[str, ...] = ()
    successor: str = "own"
    name = "q-learner"

    def __post_init__(self):
        _check_real("alpha", self.alpha, 0.0, 1.0, what="a learning rate", open_low=True)
        _check_real("epsilon", self.epsilon, 0.0, 1.0, what="a probability")
        _check_real("gamma", self.gamma, 0.0, 1.0, what="a discount factor")
        self.features = _features(self.features)
        _check_choice("successor", self.successor, ("own", "team"))
        if not (isinstance(self.tables, dict) and all(
                _is_int(seed) and seed >= 0 and isinstance(table, QTable)
                for seed, table in self.tables.items())):
            got = ({seed: type(t).__name__ for seed, t in self.tables.items()}
                   if isinstance(self.tables, dict) else type(self.tables).__name__)
            raise TypeError(f"tables must be a dict of QTable by seed (an integer >= 0), "
                            f"got {got}")
        if not isinstance(self.tables, SeedTables):
            self.tables = SeedTables(self.tables)

    def table(self, seed: int, scenario: Scenario) -> QTable:
        """The table of `seed`, new and empty if that seed has not been trained."""
        _check_int("seed", seed, 0)
        if seed not in self.tables:
            self.tables[seed] = QTable.empty(self.features, scenario)
        return self.tables[seed]

    def policy_frame(self) -> pd.DataFrame:
        """Every seed's table as one frame, with a `seed` column."""
        if not self.tables:
            raise ValueError(f"{self.name} has not been trained: call train() first")
        return pd.concat([t.to_frame().assign(seed=s) for s, t in self.tables.items()],
                         ignore_index=True)


@dataclass(kw_only=True)
class TeamLearner(QLearner):
    """TL: one table over the joint state of all boats and which boat decides."""

    features: tuple[str, ...] = ("boat", "event", "team")
    successor: str = "team"
    name = "TL"


@dataclass
class IndependentLearners(QLearner):
    """IL-U (observe_queue=False) or IL-O (True): one table per boat over its own state."""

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
