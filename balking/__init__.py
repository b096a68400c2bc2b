"""balking: a reproduction of Raeissi & Farinelli, "Cooperative Queuing Policies for
Effective Human-Multi-Robot Interaction".

The scenario (`Scenario`, `Schedule`), the simulator behind `train` and `evaluate`,
Naor's balking-queue analysis, the fixed policies and the Q-learners (TL, IL-U, IL-O).
Beside them: `balking.optimal` (the exact optimum of the queue-only problem),
`balking.search` and `balking.ceilings` (the best threshold rules, the claims' ceilings),
`balking.experiments` (the paper's experiments), `balking.claims` (the claims' rules),
`balking.landscape` (the claims across the open choices), `balking.study` (the learning
study), `balking.env` (PettingZoo and Gymnasium environments), `balking.cache` (results
kept on disk), `balking.stats`, `balking.figures` and `balking.notebook` (what the
notebooks use).
"""

from ._kernel import METRICS
from .analysis import mm1k, naor_threshold, revenue_threshold, social_threshold
from .learners import IndependentLearners, QLearner, QTable, TeamLearner
from .policies import (AlwaysBalk, AlwaysJoin, NaorPolicy, Policy, RandomPolicy,
                       TaskThresholdPolicy, ThresholdPolicy, naor_thresholds)
from .runners import evaluate, train
from .scenario import Scenario, Schedule

__all__ = [
    "METRICS", "Scenario", "Schedule", "train", "evaluate",
    "naor_threshold", "social_threshold", "revenue_threshold", "mm1k",
    "QLearner", "QTable", "TeamLearner", "IndependentLearners",
    "Policy", "AlwaysJoin", "AlwaysBalk", "RandomPolicy", "ThresholdPolicy",
    "TaskThresholdPolicy", "NaorPolicy",
    "naor_thresholds",
]
