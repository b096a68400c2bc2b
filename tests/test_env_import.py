"""`import balking.env` without its extra says which extra to install."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == {missing!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None
sys.meta_path.insert(0, Block())
try:
    import balking.env
except ImportError as error:
    print("REFUSED", error)
else:
    print("IMPORTED")
import balking
print("BASE", balking.Scenario().n_boats)
"""


@pytest.mark.parametrize("missing", ["gymnasium", "pettingzoo"])
def test_the_error_names_the_extra_and_the_missing_module(missing):
    run = subprocess.run([sys.executable, "-c", BLOCK.format(missing=missing)], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    refused = next(line for line in run.stdout.splitlines() if line.startswith("REFUSED"))
    assert 'pip install "balking[env]"' in refused and missing in refused
    assert "BASE 5" in run.stdout
