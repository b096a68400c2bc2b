"""A learning study small enough for a unit test (two seeds, two settings, the paper's
length and one longer checkpoint), shared by the tests of its tables and of its text."""

import functools

from balking import Scenario
from balking.studies.learning_tables import StudyPlan, learning_study

ARGUMENTS = dict(settings=["paper", "visits-0.8"], checkpoints=[1000, 4000],
                 long_checkpoints=[5000], tl_full_max=4000, seeds=2, test_episodes=2,
                 per_decade=2, search_seeds=2, search_episodes=2, validation_seeds=2,
                 validation_episodes=2)
"""The study's arguments beside the default scenario."""


def study_of(scenario, arguments: dict):
    """`learning_study` of `scenario` under `arguments`: its settings and the fields of its
    `StudyPlan`."""
    plan = StudyPlan(**{k: v for k, v in arguments.items() if k != "settings"})
    return learning_study(scenario, arguments["settings"], plan)


@functools.cache
def tiny_study():
    """`learning_study` of the default scenario under `ARGUMENTS` (made once a session)."""
    return study_of(Scenario(), ARGUMENTS)
