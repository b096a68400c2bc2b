"""A new fixed policy, registered in one place: the comparison then runs it as one of its
references, and the figures colour it.

The policy joins an event whatever the queue when the event's failure probability is at
least `p_min`, and balks otherwise: a boat struck by a risky event asks the operator,
one struck by a safe event goes on alone.

    python examples/fixed_policy.py

prints the registry with the new entry, then the comparison of always-balk against the
references (the paper's budget: IL-O and TL trained 4000 episodes on each of 30 seeds, a
few minutes on one core); `main` takes smaller budgets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from balking import AlwaysBalk, Policy, Scenario
from balking.agents import registry
from balking.model.checks import check_real
from balking.model.scenario import check_scenario
from balking.studies.compare import comparison


@dataclass(frozen=True)
class RiskyOnly(Policy):
    """Join an event iff its failure probability is at least `p_min`, whatever N_q.

    Parameters
    ----------
    p_min : float, default 0.3
        The least failure probability of an event joined, in [0, 1].
    """

    p_min: float = 0.3
    name = "risky-only"

    def __post_init__(self):
        check_real("p_min", self.p_min, 0.0, 1.0, what="a probability")

    def join_table(self, scenario):
        check_scenario(scenario)
        risky = np.asarray(scenario.p_fail) >= self.p_min
        return np.repeat(risky[:, None], scenario.capacity + 1, axis=1).astype(float)


RISKY_ONLY = registry.Model(
    "risky-only", RiskyOnly, learns=False, label="joins the events likely to fail",
    colour="#F0E442", studies=(registry.COMPARISON,))
"""Its registry entry: the comparison runs it beside FIFO, Naor, IL-O and TL."""


def main(episodes: int = 30, seeds=30, train_episodes: int = 4000) -> pd.DataFrame:
    """The comparison of always-balk against the references, "risky-only" among them.

    Parameters
    ----------
    episodes, seeds, train_episodes
        As `balking.studies.compare.comparison` takes them.

    Returns
    -------
    pandas.DataFrame
        The comparison's table.
    """
    registry.register(RISKY_ONLY)
    try:
        print(registry.table()[["name", "learns", "label", "colour"]].to_string(index=False))
        return comparison(Scenario(), {"always balk": AlwaysBalk()}, episodes, seeds,
                          train_episodes)
    finally:
        registry.unregister(RISKY_ONLY.name)


if __name__ == "__main__":
    table = main()
    print(table.query("metric == 'team_reward' and reference == 'risky-only'").to_string())
