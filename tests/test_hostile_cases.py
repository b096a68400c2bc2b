"""What a hostile new user tries: nothing ends in a wrong result or a silent one.

Sizes too large for memory are refused, naming the parameter and the memory it would
need, before anything is allocated (checked in a process whose address space is capped,
where an allocation would fail); a fleet larger than its locations is refused as a matter
of n_boats; the notebooks' helpers survive Run All twice in one live kernel; an output
folder that cannot take the figures is refused in the parameter check, naming
BALKING_OUTPUT; a missing optional library names the extra to install. (The caches' and
the make step's cases are in test_cache.py and test_make_figures_steps.py.)
"""

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from jupyter_client.manager import start_new_kernel

from balking import Scenario
from balking.report.notebook import (check_parameters, field, integer, real, record_defaults,
                                     run_parameters)
from balking.store.paths import ROOT

ADDRESS_SPACE = 6 * 2**30
"""Bytes of address space of the process that tries the oversized runs: room to import the
package and numba, far less than a list of 10**9 seeds (some 36 GB)."""


def capped(code: str) -> dict:
    """What `code` (which sets `result`) gives in a fresh process of ADDRESS_SPACE bytes."""
    script = textwrap.dedent("""
        import json, resource, sys
        resource.setrlimit(resource.RLIMIT_AS, ({cap}, {cap}))
        sys.path.insert(0, {root!r})
        outcomes = {{}}
        def attempt(name, call):
            try:
                call()
                outcomes[name] = "ran"
            except BaseException as error:
                outcomes[name] = f"{{type(error).__name__}}: {{error}}"
    """).format(cap=ADDRESS_SPACE, root=str(ROOT)) + textwrap.dedent(code) + (
        "\nprint(json.dumps(outcomes))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_a_billion_seeds_is_refused_with_the_memory_it_would_need_before_allocating():
    outcomes = capped("""
        from balking import AlwaysJoin, IndependentLearners, Scenario, evaluate, train
        from balking.studies.experiments import test_phase
        attempt("train", lambda: train(Scenario(), IndependentLearners(), 1, seeds=10**9))
        attempt("evaluate", lambda: evaluate(Scenario(), AlwaysJoin(), 1, seeds=10**9))
        attempt("range", lambda: evaluate(Scenario(), AlwaysJoin(), 1, seeds=range(10**9)))
        attempt("study", lambda: test_phase(Scenario(), 10, 10**9, 10))
    """)
    for name in ("train", "evaluate", "range"):
        assert re.match(r"ValueError: episodes x seeds = 1 x 1000000000 rows need about "
                        r"\d+\.\d GiB for the result table", outcomes[name]), outcomes[name]
    assert outcomes["study"].startswith(
        "ValueError: seeds = 1000000000 (a list of 1000000000 seeds) would need 33.5 GiB"), \
        outcomes["study"]


def test_more_boats_than_locations_is_a_matter_of_n_boats():
    with pytest.raises(ValueError, match=r"^n_boats must be an integer in \[1, n_locations\] "
                                         r"= \[1, 30\] .*, got 50$"):
        Scenario(n_boats=50)
    with pytest.raises(ValueError, match=r"^n_locations must be an integer in \[n_boats, "
                                         r"10000000\] = \[5, 10000000\] .*, got 3$"):
        Scenario(n_locations=3)
    with pytest.raises(ValueError, match=r"^boats must be an integer in \[1, n_locations\]"):
        field("n_boats")("boats", 50)


# --- Run All twice in one live kernel ---

PARAMETERS = """\
from balking.report.notebook import record_defaults

rate: float = 0.5  # a rate
seeds: int = 3  # seeds

record_defaults(namespace=globals())
"""
COMPUTING = """\
from balking.report.notebook import check_parameters, integer, real

check_parameters(globals(), rate=real(0, 1), seeds=integer(1))

import numpy as np


class Widget:
    def __deepcopy__(self, memo):
        raise NotImplementedError("Widgets cannot be copied")


grid, widget, PALETTE = np.arange(5.0), Widget(), {"a": 1}
"""
WORDING = """\
from balking.report.notebook import run_parameters

print(run_parameters(globals()))
"""


@pytest.fixture(scope="module")
def kernel():
    """A live kernel importing this checkout's package."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    manager, client = start_new_kernel(kernel_name="python3", env=env)
    yield client
    client.stop_channels()
    manager.shutdown_kernel(now=True)


def run_all(client, injected: str) -> list[str]:
    """Run the cells as papermill would, the injected cell after the parameters: each
    cell's printed output, or its error."""
    said = []
    for source in (PARAMETERS, injected, COMPUTING, WORDING):
        out = []

        def hook(message):
            if message["msg_type"] == "stream":
                out.append(message["content"]["text"])

        reply = client.execute_interactive(source, timeout=120, output_hook=hook)
        content = reply["content"]
        said.append("".join(out) if content["status"] == "ok"
                    else f"{content['ename']}: {content['evalue']}")
    return said


def test_run_all_twice_in_a_live_kernel(kernel):
    """The second Run All sees the first's arrays and widgets: the parameters are still the
    parameters cell's names, compared safely, and a misspelt one is still named alone."""
    for _ in range(2):
        assert run_all(kernel, "seeds = 4\n") == [
            "", "", "", "the parameters seeds = 4 (default 3)\n"]
    said = run_all(kernel, "sedes = 4\n")
    assert said[2] == ("ValueError: unknown parameter(s) ['sedes']; this notebook's "
                       "parameters are ['rate', 'seeds']")


def test_run_parameters_compares_arrays_and_lists_of_them():
    ns = {"grid": np.arange(3.0), "pairs": [np.zeros(2)], "n": 1}
    record_defaults(ns)
    assert run_parameters(ns) == "the default parameters"
    ns["grid"] = np.arange(4.0)
    assert run_parameters(ns) == ("the parameters grid = array([0., 1., 2., 3.]) "
                                  "(default array([0., 1., 2.]))")


# --- the output folder, checked with the parameters ---

def parameters_with_output(monkeypatch, output) -> dict:
    monkeypatch.setenv("BALKING_OUTPUT", str(output))
    ns = {"seeds": 3}
    record_defaults(ns)
    return ns


def test_an_output_folder_that_is_a_file_is_refused_before_computing(monkeypatch, tmp_path):
    (tmp_path / "file").write_text("")
    for output in (tmp_path / "file", tmp_path / "file" / "below"):
        ns = parameters_with_output(monkeypatch, output)
        with pytest.raises(ValueError, match=r"^BALKING_OUTPUT must be a folder where the "
                                             r"figures and tables can be written, got '"):
            check_parameters(ns, seeds=integer(1))
    ns = parameters_with_output(monkeypatch, tmp_path / "to" / "be" / "made")
    assert check_parameters(ns, seeds=integer(1)) == {"seeds": 3}
    assert not (tmp_path / "to").exists()


def test_an_output_folder_that_cannot_be_written_is_refused(monkeypatch, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    output = locked if os.getuid() != 0 else Path("/proc/balking-output")
    ns = parameters_with_output(monkeypatch, output)
    try:
        with pytest.raises(ValueError, match=r"^BALKING_OUTPUT .* cannot be written"):
            check_parameters(ns, seeds=integer(1))
    finally:
        locked.chmod(0o700)


def test_each_problem_with_the_parameters_and_the_output_is_named_at_once(monkeypatch,
                                                                          tmp_path):
    (tmp_path / "file").write_text("")
    ns = parameters_with_output(monkeypatch, tmp_path / "file")
    ns["seeds"] = 0
    with pytest.raises(ValueError) as error:
        check_parameters(ns, seeds=integer(1))
    lines = str(error.value).splitlines()
    assert lines[0] == "2 problems with the parameters:"
    assert lines[1].startswith("BALKING_OUTPUT must be a folder")
    assert lines[2] == "seeds must be an integer >= 1, got 0"


# --- optional parts ---

def test_the_figures_without_matplotlib_name_the_extra_to_install():
    script = ("import sys; sys.modules['matplotlib'] = None; sys.path.insert(0, %r)\n"
              "import balking.report.figures\n" % str(ROOT))
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: balking.report.figures draws with matplotlib")
    assert last.endswith('pip install "balking[figures]"')


# --- the explorer ---

EXPLORER = ROOT / "notebooks" / "explore.ipynb"


def test_starting_values_off_the_explorers_sliders_are_refused_by_name(tmp_path, monkeypatch):
    """A slider would clamp them silently (lam 2.0 to 1.0, mu 1e-9 to 0.05), and the
    reading's menu holds only the two main readings: each is named, before any run."""
    import papermill

    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "out"))
    bad = {"lam": 2.0, "mu": 1e-9, "n_boats": 11, "reading": "mixed"}
    with pytest.raises(papermill.PapermillExecutionError) as error:
        papermill.execute_notebook(EXPLORER, tmp_path / "run.ipynb", parameters=bad,
                                   kernel_name="python3", cwd=EXPLORER.parent,
                                   progress_bar=False, execution_timeout=120)
    said = str(error.value)
    assert "4 problems with the parameters" in said
    for message in ("lam must be a number in [0.05, 1], got 2.0",
                    "mu must be a number in [0.05, 1], got 1e-09",
                    "n_boats must be an integer in [1, 10], got 11",
                    "reading must be one of ('literal', 'rates'), got 'mixed'"):
        assert message in said
    assert not (tmp_path / "out").exists()


def checkout_copy(tmp_path) -> Path:
    for name in ("tools/jupyter_explore_config.py", "notebooks/explore.ipynb",
                 ".gitattributes"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes((ROOT / name).read_bytes())
    return tmp_path


def with_outputs(path: Path):
    """The explorer as JupyterLab holds it after Run All: outputs, counts, widget state."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    for i, cell in enumerate(c for c in nb.cells if c.cell_type == "code"):
        cell.execution_count = i + 1
        cell.outputs = [nbformat.v4.new_output("stream", name="stderr", text="Traceback\n")]
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    return nb


def test_jupyterlab_saves_the_explorer_without_outputs(tmp_path):
    """The contents manager `make explore` configures saves the run explorer as stored."""
    import asyncio

    from traitlets.config.loader import PyFileConfigLoader

    root = checkout_copy(tmp_path)
    config = PyFileConfigLoader("jupyter_explore_config.py", path=str(root / "tools")).load_config()
    manager = config.ServerApp.contents_manager_class(root_dir=str(root))
    stored = (root / "notebooks" / "explore.ipynb").read_bytes()
    for path in ("notebooks/explore.ipynb", "other.ipynb"):
        model = {"type": "notebook", "format": "json",
                 "content": with_outputs(root / "notebooks" / "explore.ipynb")}
        asyncio.run(manager.save(model, path))
    assert (root / "notebooks" / "explore.ipynb").read_bytes() == stored
    assert "Traceback" in (root / "other.ipynb").read_text()  # other notebooks as they are


@pytest.mark.slow
def test_git_compares_the_explorer_without_its_outputs(tmp_path):
    """However the explorer was saved, with the clean filter `make explore` sets, git sees
    no change (`git diff` is empty, and adding it stores the same blob: git status, which
    takes a file of another size for changed without reading it, is clean once the file
    is added); a change of its code still shows."""
    import nbformat

    root = checkout_copy(tmp_path)

    def git(*args):
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              check=True).stdout

    git("init", "-q")
    git("config", "user.email", "a@b.c")
    git("config", "user.name", "a")
    git("config", "filter.explorer-outputs.clean",
        f'"{sys.executable}" -m nbstripout --keep-id')
    git("add", ".")
    git("commit", "-qm", "stored")
    path = root / "notebooks" / "explore.ipynb"
    nbformat.write(with_outputs(path), path)
    assert "Traceback" in path.read_text()
    assert git("diff") == ""
    git("add", "notebooks/explore.ipynb")
    assert git("status", "--porcelain") == ""
    nb = nbformat.read(path, as_version=4)
    nb.cells[-1].source += "\n"
    nbformat.write(nb, path)
    assert git("status", "--porcelain") == " M notebooks/explore.ipynb\n"


@pytest.mark.slow
@pytest.mark.parametrize("notebook, parameters", [
    ("01_naor_analysis", {"episodes": 20, "seeds": 2, "sim_events": 500, "sim_seeds": 2,
                          "rc_points": 50}),
    ("03_test_phase", {"episodes": 20, "seeds": 2, "test_episodes": 2}),
    ("explore", {"episodes": 20, "seeds": 2, "test_episodes": 2}),
])
def test_the_notebooks_run_all_twice_in_one_kernel(notebook, parameters, tmp_path):
    """Every code cell of the notebook, the parameters injected after its parameters cell
    as papermill does, twice in one live kernel: no cell fails either time."""
    import nbformat

    nb = nbformat.read(ROOT / "notebooks" / f"{notebook}.ipynb", as_version=4)
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "code":
            cells.append(cell.source)
            if "parameters" in cell.metadata.get("tags", []):
                cells.append("\n".join(f"{k} = {v!r}" for k, v in parameters.items()))
    env = {**os.environ, "PYTHONPATH": str(ROOT), "BALKING_OUTPUT": str(tmp_path),
           "MPLBACKEND": "agg"}
    manager, client = start_new_kernel(kernel_name="python3", env=env,
                                       cwd=str(ROOT / "notebooks"))
    failed = []
    try:
        for run in (1, 2):
            for i, source in enumerate(cells):
                content = client.execute_interactive(source, timeout=600,
                                                     output_hook=lambda m: None)["content"]
                if content["status"] != "ok":
                    failed.append(f"run {run}, cell {i}: {content['ename']}: "
                                  f"{content['evalue']}")
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    assert failed == []
