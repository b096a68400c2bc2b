"""Shared fixtures: the statistical checks against theory; unit tests run uncached and write
to an output folder of their own."""

import numpy as np
import pytest


LONGEST_FIRST = ("tests/test_make_figures.py", "tests/test_readme_commands.py",
                 "tests/test_notebook_parameters.py", "tests/test_book.py",
                 "tests/test_claims.py", "tests/test_explore.py", "notebooks/06_sensitivity.ipynb",
                 "notebooks/05_claims.ipynb", "notebooks/07_environments.ipynb",
                 "notebooks/09_learning_study.ipynb", "notebooks/10_operators.ipynb",
                 "notebooks/02_learning_phase.ipynb",
                 "tests/test_figures.py", "tests/test_memo.py", "tests/test_study.py",
                 "notebooks/03_test_phase.ipynb", "notebooks/01_naor_analysis.ipynb",
                 "notebooks/08_landscape.ipynb", "tests/test_simulator.py",
                 "tests/test_ceilings.py", "tests/test_optimal.py", "tests/test_landscape.py",
                 "tests/test_cache.py", "tests/test_runners.py", "tests/test_env.py",
                 "tests/test_analysis.py")
"""The modules that take longest, in that order, run before the others (which keep their
order): xdist (`make test`: --dist loadscope --no-loadscope-reorder) hands out whole
modules in this order, so that the short ones fill in beside the long ones at the end."""


def pytest_collection_modifyitems(items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::")[0], len(rank)))


@pytest.fixture(scope="session")
def tests_output(tmp_path_factory):
    """The output folder of this session's tests (`balking.store.paths.output_root`)."""
    return tmp_path_factory.mktemp("output")


@pytest.fixture(autouse=True)
def own_output(monkeypatch, tests_output):
    """Every test writes its figures and tables to the session's own folder, never to the
    `$BALKING_OUTPUT` of `make test`, which holds what the notebooks nbval runs write, for
    tools/outputs.py to compare with the committed ones (a test that wants another folder
    sets its own)."""
    monkeypatch.setenv("BALKING_OUTPUT", str(tests_output))


@pytest.fixture(autouse=True)
def no_remembered_runs(monkeypatch):
    """Every test computes its runs (the notebooks that nbval runs may read
    $BALKING_CACHE; a test that wants a cache sets its own)."""
    monkeypatch.delenv("BALKING_CACHE", raising=False)


def _assert_mean(values, expected, n_se=5.0, max_rel_se=0.01):
    """Assert that the mean of independent replicates `values` is within `n_se` standard
    errors of `expected`, and that the standard error is below `max_rel_se` of
    |expected| (so that the comparison has the power to fail)."""
    values = np.asarray(values, dtype=float)
    assert values.size >= 3, "need at least 3 replicates to estimate a standard error"
    mean = values.mean()
    se = values.std(ddof=1) / np.sqrt(values.size)
    assert se <= max_rel_se * abs(expected), (
        f"standard error {se:.3g} too large for a test against {expected:.6g}")
    assert abs(mean - expected) <= n_se * se, (
        f"mean {mean:.6g} is {abs(mean - expected) / se:.1f} standard errors "
        f"from {expected:.6g} (se {se:.3g}, {values.size} replicates)")


@pytest.fixture
def assert_mean():
    """The check `assert_mean(values, expected, n_se=5, max_rel_se=0.01)`."""
    return _assert_mean


def _assert_proportion(successes, trials, p, n_se=5.0):
    """Assert that successes / trials is within `n_se` binomial standard errors of `p`."""
    se = np.sqrt(p * (1 - p) / trials)
    assert abs(successes / trials - p) <= n_se * se, (
        f"{successes}/{trials} = {successes / trials:.5f}, expected {p:.5f} +- {n_se} x {se:.2g}")


@pytest.fixture
def assert_proportion():
    """The check `assert_proportion(successes, trials, p, n_se=5)` (binomial)."""
    return _assert_proportion

