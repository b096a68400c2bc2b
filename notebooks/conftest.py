"""nbval compares the numbered notebooks with their stored outputs; the explorer is stored
without outputs, and tests/test_explore.py runs it instead.

Every cell nbval collects here is marked `slow` (each notebook starts a kernel and runs
whole studies), so that `-m "not slow"` leaves the notebooks out and a plain run keeps
them."""

from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

collect_ignore = ["explore.ipynb"]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items):
    """Mark the items collected from this folder's notebooks `slow`, before `-m` selects
    (tryfirst: the hook of pytest's own mark plugin deselects by marker)."""
    for item in items:
        if Path(item.path).resolve().parent == HERE:
            item.add_marker(pytest.mark.slow)
