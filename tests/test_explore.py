"""notebooks/explore.ipynb: stored without outputs, left out of nbval, and run headless by
papermill at its default starting values and at others, where what its live output widget
shows must be the package's numbers."""

import ast
import re
import subprocess
import sys
import time
from pathlib import Path
from queue import Empty

import nbformat
import papermill
import pytest
from jupyter_client.asynchronous import AsyncKernelClient
from jupyter_client.channels import AsyncZMQSocketChannel
from jupyter_client.manager import AsyncKernelManager
from traitlets import Type

from balking import (AlwaysJoin, IndependentLearners, Scenario, evaluate, mm1k,
                     naor_thresholds, train)

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
EXPLORER = NOTEBOOKS / "explore.ipynb"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
CELL_TIMEOUT = 300
"""Seconds a cell of the explorer may take headless before the run fails: a few normally,
some 20 more where it compiles the kernel, and several times that on a machine whose cores
other processes share (60 s failed there). A hang still fails, after five minutes."""
SLICE = 0.5
"""Seconds the kernel's client waits on its shell socket at a time (`SlicedChannel`)."""


class SlicedChannel(AsyncZMQSocketChannel):
    """A shell channel that waits for a message SLICE seconds at a time, up to its timeout,
    looking at the socket afresh each time. Waiting once for the whole timeout, nbclient
    sometimes does not wake when the reply comes and waits the timeout out
    (jupyter/nbclient#312, open): here about one run in eight of the explorer on a loaded
    machine, at the cell that displays its widgets, then went on with the reply."""

    async def get_msg(self, timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = SLICE if deadline is None else min(SLICE, max(0.0, deadline - time.monotonic()))
            try:
                return await super().get_msg(timeout=left)
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise


class SlicedClient(AsyncKernelClient):
    shell_channel_class = Type(SlicedChannel)


class SlicedManager(AsyncKernelManager):
    """A kernel manager whose clients wait on the shell channel in slices."""

    def client(self, **kwargs):
        self.client_factory = SlicedClient
        return super().client(**kwargs)


def run_explorer(parameters: dict, path: Path):
    """The explorer executed by papermill into `path`, its kernel's client waiting in
    slices (`SlicedChannel`)."""
    return papermill.execute_notebook(
        EXPLORER, path, parameters=parameters, kernel_name="python3", cwd=NOTEBOOKS,
        progress_bar=False, execution_timeout=CELL_TIMEOUT, kernel_manager_class=SlicedManager)


def widget_outputs(nb) -> list[dict]:
    """The outputs held by the Output widgets the notebook's cells display."""
    state = nb.metadata["widgets"][WIDGET_STATE]["state"]
    shown = [o["data"][WIDGET_VIEW]["model_id"] for c in nb.cells if c.cell_type == "code"
             for o in c.outputs if WIDGET_VIEW in o.get("data", {})]
    return [o for model in shown if state[model]["model_name"] == "OutputModel"
            for o in state[model]["state"]["outputs"]]


def test_the_explorer_is_stored_without_outputs():
    nb = nbformat.read(EXPLORER, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] and c.execution_count is None for c in code)
    assert "widgets" not in nb.metadata
    assert nb.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.slow
def test_nbval_does_not_collect_the_explorer():
    run = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "--nbval",
                          "-p", "no:cacheprovider", str(NOTEBOOKS)],
                         capture_output=True, text=True, cwd=NOTEBOOKS.parent)
    assert "01_naor_analysis.ipynb" in run.stdout, run.stdout + run.stderr
    assert "explore.ipynb" not in run.stdout


@pytest.mark.slow
@pytest.mark.parametrize("parameters", [{}, {"reading": "rates", "n_boats": 3, "lam": 0.4}],
                         ids=["defaults", "rates-3-boats"])
def test_the_explorer_shows_the_package_numbers(parameters, tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "out"))
    monkeypatch.setenv("BALKING_PROGRESS", "0")
    nb = run_explorer(parameters, tmp_path / "explore.ipynb")
    outputs = widget_outputs(nb)
    errors = [o for o in outputs if o["output_type"] == "error"]
    assert not errors, [f"{e['ename']}: {e['evalue']}" for e in errors]
    text = "".join(o["text"] for o in outputs if o["output_type"] == "stream")
    s = Scenario(**{k: v for k, v in parameters.items() if k in ("reading", "n_boats", "lam")})

    shown = re.search(r"Naor thresholds per event type: (\([-\d, ]*\))", text)
    assert shown and ast.literal_eval(shown[1]) == naor_thresholds(s), text
    q = mm1k(s.lam, s.mu, s.n_boats)
    assert (f"K = {s.n_boats}, always join: L = {q.L:.3f}, W = {q.W:.3f}, "
            f"balking probability = {q.balk_prob:.3f}") in text
    assert re.search(r"IL-O trained: 8 seeds x 4000 episodes in \d+\.\d\d s", text)
    learner = IndependentLearners(observe_queue=True)
    train(s, learner, 4000, seeds=8)
    expected = {"FIFO": evaluate(s, AlwaysJoin(), episodes=30, seeds=8),
                "IL-O": evaluate(s, learner, episodes=30)}
    shown = dict(re.findall(r"idle time per test episode, (FIFO|IL-O): (\d+\.\d+) \+-", text))
    assert shown == {m: f"{f.idle_time.mean():.2f}" for m, f in expected.items()}, text
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 1
    assert not (tmp_path / "out").exists(), "the explorer saved files"
