"""docs/extending.md's worked example: the block it shows is examples/fixed_policy.py, and
the file runs: its policy's table is the rule it states, and registered once it is among
the comparison's references, then gone from the registry."""

import re
import runpy
from pathlib import Path

import numpy as np
import pytest

from balking import Scenario
from balking.agents import registry

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "fixed_policy.py"
GUIDE = ROOT / "docs" / "extending.md"


@pytest.fixture(scope="module")
def example():
    return runpy.run_path(str(EXAMPLE), run_name="example")


def test_the_guide_shows_the_example_file_as_it_is():
    blocks = re.findall(r"^```python\n(.*?)^```", GUIDE.read_text(encoding="utf-8"),
                        re.MULTILINE | re.DOTALL)
    assert EXAMPLE.read_text(encoding="utf-8") in blocks


def test_the_example_policy_joins_exactly_the_risky_events(example):
    s = Scenario()  # p_fail (0.9, 0.4, 0.2)
    np.testing.assert_array_equal(example["RiskyOnly"]().join_table(s),
                                  np.repeat([[1.0], [1.0], [0.0]], s.capacity + 1, axis=1))
    np.testing.assert_array_equal(example["RiskyOnly"](0.5).join_table(s)[:, 0], [1, 0, 0])
    np.testing.assert_array_equal(example["RiskyOnly"](0.4).join_table(s)[:, 0], [1, 1, 0])
    with pytest.raises(ValueError, match=r"p_min must be a probability in \[0, 1\]"):
        example["RiskyOnly"](1.5)


def test_the_registered_example_is_a_reference_of_the_comparison(example, capsys):
    table = example["main"](episodes=3, seeds=[5, 6], train_episodes=20)
    assert "risky-only" in set(table.reference) and "risky-only" in set(table.policy)
    assert "risky-only" in capsys.readouterr().out  # the registry's table, printed
    assert "risky-only" not in registry.names()
