"""What bounds the team learner (TL): the minimal loop with TL's own table lookups.

TL's table has a row per joint state visited, found through open-addressing hash slots
on the whole key (`balking.model.kernel.find`). `team_loop` does the minimal loop's
work (`bench.minimal_loop`: the draws the model needs and one Q-value read and written a
decision), but finds each decision's row as TL does: it looks up the key of a state that
TL visited, in the slots of TL's own table after training. The states come in an order
drawn beforehand, each with the frequency TL visited it (a decision's state independent
of the last one's, so that caches help this loop less than they help TL, whose
consecutive states are alike). It simulates nothing: its speed is what a loop of TL's
table, hashing and keys can reach, and the gap between it and the minimal loop is what
the table costs. `bench.py` runs it beside TL's kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from balking.model import kernel


@njit(cache=True, nogil=True)
def team_loop(rng_env, rng_agent, episodes, decisions, tasks, order, keys, slots, Q):
    """The minimal loop's work for `episodes` episodes of `decisions` decisions, the row
    of decision i found from the key keys[order[i]] through `slots`."""
    total, i = 0.0, 0
    for _ in range(episodes):
        for _ in range(tasks):
            total += rng_env.standard_exponential()
        for _ in range(decisions):
            gap = rng_env.standard_exponential()
            length = rng_env.standard_exponential()
            rng_env.random()
            fail = rng_env.random() < 0.5
            action = int(rng_env.random() < 0.5) if rng_agent.random() < 0.1 else 0
            r = gap - length if fail else gap
            _, row = kernel.find(slots, keys[order[i]])
            Q[row, action] += 0.1 * (r - Q[row, action])
            i += 1
    return total + Q.sum()


def setup(table: kernel.Table, n: int, seed: int = 0):
    """The arguments of `team_loop` after the generators and sizes, for `n` decisions on
    a trained TL `table`: states drawn with TL's visit frequencies, its keys and slots,
    and a copy of its Q-values."""
    rows = int(table.size[0])
    visits = table.N[:rows].sum(axis=1).astype(float)
    order = np.random.default_rng(seed).choice(rows, size=n, p=visits / visits.sum())
    return order, table.keys[:rows], table.slots, table.Q[:rows].copy()
