"""balking: a reproduction of Raeissi & Farinelli, "Cooperative Queuing Policies for
Effective Human-Multi-Robot Interaction".

The small public API: the scenario (`Scenario`, `Schedule`), the simulator behind `train`
and `evaluate` (and the columns of its frames, `METRICS`), Naor's balking-queue analysis
(`naor_threshold`, `social_threshold`, `revenue_threshold`, `mm1k`), the fixed policies
(`Policy` and its subclasses, `naor_thresholds`) and the Q-learners (`QLearner`,
`QTable`, `TeamLearner` for TL, `IndependentLearners` for IL-U and IL-O). None of them
needs matplotlib or seaborn.

The subpackages, each importing only those before it: `balking.store` (paths, results
kept on disk), `balking.model` (the scenario, its checks, the random streams, the
compiled kernel), `balking.exact` (Naor's queue, the exact optimum of the queue-only
problem, and the full model's exact optimum, the proven bound of the size claims), `balking.agents` (policies, learners), `balking.simulation` (`train`,
`evaluate`), `balking.env` (PettingZoo and Gymnasium environments), `balking.studies` (the
paper's experiments, claims, searches and studies) and `balking.report` (the notebooks'
figures and prose). docs/api.md lists every public name; docs/model.md describes the
model.

Examples
--------
>>> import balking
>>> scenario = balking.Scenario(mu=0.5)
>>> balking.naor_thresholds(scenario)
(4, 2, 0)
>>> balking.NaorPolicy().join_table(scenario).shape
(3, 6)
"""

from .model.kernel import METRICS
from .exact.naor import mm1k, naor_threshold, revenue_threshold, social_threshold
from .agents.learners import IndependentLearners, QLearner, QTable, TeamLearner
from .agents.policies import (AlwaysBalk, AlwaysJoin, NaorPolicy, Policy, RandomPolicy,
                       TaskThresholdPolicy, ThresholdPolicy, naor_thresholds)
from .simulation.runners import evaluate, train
from .model.scenario import Scenario, Schedule

__all__ = [
    "METRICS", "Scenario", "Schedule", "train", "evaluate",
    "naor_threshold", "social_threshold", "revenue_threshold", "mm1k",
    "QLearner", "QTable", "TeamLearner", "IndependentLearners",
    "Policy", "AlwaysJoin", "AlwaysBalk", "RandomPolicy", "ThresholdPolicy",
    "TaskThresholdPolicy", "NaorPolicy",
    "naor_thresholds",
]
