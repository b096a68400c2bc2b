"""balking: a reproduction of Raeissi & Farinelli, "Cooperative Queuing Policies for
Effective Human-Multi-Robot Interaction".

The scenario (`Scenario`, `Schedule`), the simulator behind `train` and `evaluate`,
Naor's balking-queue analysis, the fixed policies and the Q-learners (TL, IL-U, IL-O).
Beside them: `balking.exact.optimal` (the exact optimum of the queue-only problem),
`balking.studies.search` and `balking.studies.ceilings` (the best threshold rules, the claims' ceilings),
`balking.studies.experiments` (the paper's experiments), `balking.studies.claims` (the claims' rules),
`balking.studies.landscape` (the claims across the open choices), `balking.studies.learning` (the learning
study), `balking.env` (PettingZoo and Gymnasium environments), `balking.store.cache` (results
kept on disk), `balking.studies.stats`, `balking.report.figures` and `balking.report.notebook` (what the
notebooks use).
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
