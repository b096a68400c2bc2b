"""The benchmark's loops simulate what the kernel does, so that their speeds are those of
the same work: the specialized loops (FIFO's test phase, IL-O's training) to the last bit
(benchmarks/specialized.py), the dedicated IL-O loop to the statistics
(benchmarks/dedicated.py)."""

import sys
from pathlib import Path

import pytest

import balking as b

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import dedicated  # noqa: E402
import specialized  # noqa: E402


@pytest.mark.parametrize("scenario", [
    b.Scenario(),
    b.Scenario(n_boats=20, n_locations=130, episode_events=80, lam=0.9),
    b.Scenario(task_time=float("inf"), mu=0.6),
], ids=["paper", "20-boats", "endless-tasks"])
def test_the_specialized_loops_give_the_kernels_metrics_and_table_to_the_last_bit(scenario):
    specialized.check(scenario, 300, 7)


def test_the_specialized_loop_refuses_a_configuration_it_does_not_simulate():
    with pytest.raises(ValueError, match="scenario: the specialized loop simulates FIFO"):
        specialized.run(b.Scenario(discipline="sjf"), 10, 0)
    with pytest.raises(ValueError, match="learner: the specialized loop trains"):
        specialized.train(b.Scenario(), b.IndependentLearners(target="sarsa"), 10, 0)


def test_the_dedicated_loop_gives_the_kernels_statistics():
    """The benchmark's dedicated IL-O loop (benchmarks/dedicated.py), an implementation of
    the model apart from the kernel, gives train's means of the team reward, the idle,
    wait and service times and the decisions, within 4 standard errors (16 seeds x 2000
    episodes each; fixed seeds, so the outcome is fixed)."""
    table = dedicated.check(seeds=16, episodes=2000, z=4.0)
    assert list(table.statistic) == list(dedicated.STATISTICS)
    assert table.agree.all()
