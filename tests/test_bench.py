"""The benchmark's specialized loop simulates exactly what the kernel does, so that the
two speeds are those of the same work (benchmarks/specialized.py)."""

import sys
from pathlib import Path

import pytest

import balking as b

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import specialized  # noqa: E402


@pytest.mark.parametrize("scenario", [
    b.Scenario(),
    b.Scenario(n_boats=20, n_locations=130, episode_events=80, lam=0.9),
    b.Scenario(task_time=float("inf"), mu=0.6),
], ids=["paper", "20-boats", "endless-tasks"])
def test_the_specialized_loop_gives_the_kernels_metrics_to_the_last_bit(scenario):
    specialized.check(scenario, 300, 7)


def test_the_specialized_loop_refuses_a_configuration_it_does_not_simulate():
    with pytest.raises(ValueError, match="scenario: the specialized loop simulates FIFO"):
        specialized.run(b.Scenario(discipline="sjf"), 10, 0)
