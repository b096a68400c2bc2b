"""Steps of tools/make_figures.py on their own: which kept tables a run supersedes,
merging the outputs of one stream, stripping, and one run of a notebook at a time."""

import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from balking.store.paths import ROOT

spec = importlib.util.spec_from_file_location("make_figures", ROOT / "tools" / "make_figures.py")
make_figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_figures)

OLD, NEW = "0123456789abcdef", "fedcba9876543210"


def test_a_study_written_under_a_new_digest_supersedes_its_old_tables_only():
    written = {f"data/cache/learning-study-grid-{NEW}-tests.csv.gz",
               f"data/cache/learning-study-grid-{NEW}.json", "data/curve.csv"}
    present = written | {f"data/cache/learning-study-grid-{OLD}-tests.csv.gz",
                         f"data/cache/learning-study-grid-{OLD}.json",
                         f"data/cache/learning-study-long-{OLD}.json",
                         f"data/cache/landscape-{OLD}-claims.csv.gz", "data/cache/notes.txt"}
    assert make_figures.superseded(written, present) == {
        f"data/cache/learning-study-grid-{OLD}-tests.csv.gz",
        f"data/cache/learning-study-grid-{OLD}.json"}
    assert make_figures.superseded({"data/curve.csv"}, present) == set()


def test_consecutive_outputs_of_one_stream_become_one(tmp_path):
    cell = nbformat.v4.new_code_cell("print(1); print(2)")
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="a\n"),
                    nbformat.v4.new_output("stream", name="stdout", text="b\n"),
                    nbformat.v4.new_output("stream", name="stderr", text="c\n"),
                    nbformat.v4.new_output("stream", name="stdout", text="d\n")]
    nb = nbformat.v4.new_notebook(cells=[cell])
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    make_figures.coalesce(path)
    outputs = nbformat.read(path, as_version=4).cells[0].outputs
    assert [(o.name, o.text) for o in outputs] == [("stdout", "a\nb\n"), ("stderr", "c\n"),
                                                   ("stdout", "d\n")]


def test_stripping_drops_the_volatile_keys_and_leaves_the_standard_streams_open(tmp_path):
    cell = nbformat.v4.new_code_cell("print(1)", execution_count=1)
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    cell.metadata["papermill"] = {"duration": 0.5}
    nb = nbformat.v4.new_notebook(cells=[cell], metadata={"papermill": {"duration": 1.0}})
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    make_figures.strip(path)
    stripped = nbformat.read(path, as_version=4)
    assert "papermill" not in stripped.metadata
    assert "papermill" not in stripped.cells[0].metadata
    assert stripped.cells[0].execution_count == 1 and stripped.cells[0].outputs == cell.outputs
    assert not sys.stdout.buffer.closed and not sys.stdin.closed
    print("stdout still takes writes")


# --- one run of a notebook at a time, and nothing cut short installed ---

def small_notebook(path, *sources):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, path)
    return path


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    """A folder standing for the repository: notebooks/ and its stamps."""
    monkeypatch.setattr(make_figures, "ROOT", tmp_path)
    (tmp_path / "notebooks" / ".stamps").mkdir(parents=True)
    return tmp_path


def stamped(checkout):
    """A package module, environment.txt, a notebook and its stamp as a run writes it (no
    outputs), each file dated an hour before the stamp."""
    (checkout / "balking").mkdir()
    (checkout / "balking" / "kernel.py").write_text("RATE = 1\n")
    (checkout / "environment.txt").write_text("numpy==2.0\n")
    notebook = small_notebook(checkout / "notebooks" / "nb.ipynb", "x = 1")
    stamp = checkout / "notebooks" / ".stamps" / "nb"
    stamp.write_text(json.dumps({"notebook": "notebooks/nb.ipynb", "outputs": {},
                                 "depends": make_figures.dependencies(notebook)}))
    for path in (checkout / "balking" / "kernel.py", checkout / "environment.txt", notebook):
        os.utime(path, (stamp.stat().st_mtime - 3600,) * 2)
    return notebook, stamp


def test_a_stamp_records_the_digests_of_what_its_run_depends_on(checkout, monkeypatch):
    monkeypatch.chdir(checkout)
    notebook, stamp = stamped(checkout)
    assert sorted(make_figures.dependencies(notebook)) == [
        "balking/kernel.py", "environment.txt", "notebooks/nb.ipynb"]
    assert make_figures.stale(stamp) is None


@pytest.mark.parametrize("edit, named", [
    (lambda root: (root / "balking" / "kernel.py").write_text("RATE = 2\n"), "balking/kernel.py"),
    (lambda root: (root / "balking" / "streams.py").write_text("\n"), "balking/streams.py"),
    (lambda root: (root / "environment.txt").write_text("numpy==2.1\n"), "environment.txt"),
    (lambda root: small_notebook(root / "notebooks" / "nb.ipynb", "x = 2"), "notebooks/nb.ipynb"),
])
def test_an_edit_that_keeps_the_old_timestamps_reruns_the_notebook(checkout, monkeypatch, capsys,
                                                                   edit, named):
    """An edit whose file keeps a time before the stamp's (as `cp -p`, `rsync -a` or
    `tar x` leave it), which make's timestamps miss, deletes the stamp, naming the file."""
    monkeypatch.chdir(checkout)
    notebook, stamp = stamped(checkout)
    edit(checkout)
    for path in checkout.rglob("*"):
        if path.is_file() and path != stamp:
            os.utime(path, (stamp.stat().st_mtime - 3600,) * 2)
    make_figures.check([stamp])
    assert not stamp.exists()
    assert capsys.readouterr().out == (
        f"figures: {named} changed since nb ran (by content, whatever the timestamps): "
        f"running nb again\n")


def test_outputs_written_into_the_notebook_are_not_a_change(checkout, monkeypatch):
    monkeypatch.chdir(checkout)
    notebook, stamp = stamped(checkout)
    executed = nbformat.read(notebook, as_version=4)
    executed.cells[0].execution_count = 1
    executed.cells[0].outputs = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    nbformat.write(executed, notebook)
    assert make_figures.stale(stamp) is None


def test_a_stamp_without_the_digests_of_its_dependencies_is_stale(checkout, monkeypatch):
    monkeypatch.chdir(checkout)
    _, stamp = stamped(checkout)
    stamp.write_text(json.dumps({"notebook": "notebooks/nb.ipynb", "outputs": {}}))
    assert "no digests of what its run depended on" in make_figures.stale(stamp)

def test_a_second_run_of_a_notebook_is_refused_naming_the_run_that_holds_it(checkout, capsys):
    notebook = small_notebook(checkout / "notebooks" / "nb.ipynb", "x = 1")
    stamp = checkout / "notebooks" / ".stamps" / "nb"
    before = notebook.read_bytes()
    with make_figures.locked(stamp):
        (make_figures.run_folder(stamp) / "output").mkdir(parents=True)
        assert make_figures.run(notebook, stamp) == 75
        assert make_figures.run_folder(stamp).is_dir()  # the other run's folder is kept
    said = capsys.readouterr().err
    assert f"pid {os.getpid()}" in said and str(make_figures.lock_file(stamp)) in said
    assert notebook.read_bytes() == before and not stamp.exists()


def test_check_leaves_the_folder_of_a_run_in_progress(checkout, capsys):
    stamp = checkout / "notebooks" / ".stamps" / "nb"
    folder = make_figures.run_folder(stamp)
    folder.mkdir()
    with make_figures.locked(stamp):
        make_figures.check([stamp])
        assert folder.is_dir()
    assert f"pid {os.getpid()}" in capsys.readouterr().out
    make_figures.check([stamp])
    assert not folder.exists()


def test_an_executed_notebook_cut_short_is_found(tmp_path):
    notebook = small_notebook(tmp_path / "nb.ipynb", "x = 1", "", "y = 2")
    executed = nbformat.read(notebook, as_version=4)
    executed.cells[0].execution_count = 1
    nbformat.write(executed, tmp_path / "run.ipynb")
    assert make_figures.cut_short(notebook, tmp_path / "run.ipynb") == (
        f"{tmp_path / 'run.ipynb'}'s code cells [2] were not executed")
    executed.cells[2].execution_count = 2
    nbformat.write(executed, tmp_path / "run.ipynb")
    assert make_figures.cut_short(notebook, tmp_path / "run.ipynb") is None
    executed.cells[2].source = ""
    nbformat.write(executed, tmp_path / "run.ipynb")
    assert "are not" in make_figures.cut_short(notebook, tmp_path / "run.ipynb")


def test_a_path_that_is_not_utf8_is_refused_before_anything_is_written(checkout, capsys):
    notebook = small_notebook(checkout / "notebooks" / "nb.ipynb", "x = 1")
    bad = Path(os.fsdecode(os.fsencode(checkout / "notebooks" / ".stamps") + b"/nb\xff"))
    assert make_figures.run(notebook, bad) == 2
    assert "not valid UTF-8" in capsys.readouterr().err
    assert list((checkout / "notebooks" / ".stamps").iterdir()) == []


@pytest.mark.slow
def test_two_runs_at_once_one_installs_a_whole_notebook_the_other_is_refused(tmp_path):
    """The make step started twice on one notebook: the first runs it to its end and
    installs it, every cell executed; the second is refused, naming the first's pid."""
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools" / "make_figures.py").write_bytes(
        (ROOT / "tools" / "make_figures.py").read_bytes())
    (tmp_path / "notebooks" / ".stamps").mkdir(parents=True)
    notebook = small_notebook(tmp_path / "notebooks" / "nb.ipynb", "import time",
                              "time.sleep(4)", "print('done')")
    command = [sys.executable, "tools/make_figures.py", "run", "notebooks/nb.ipynb",
               "notebooks/.stamps/nb"]
    first = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    lock = tmp_path / "notebooks" / ".stamps" / "nb.lock"
    deadline = time.monotonic() + 60
    while not (lock.is_file() and lock.read_text().strip()) and time.monotonic() < deadline:
        time.sleep(0.05)
    second = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True)
    assert first.wait(timeout=300) == 0, first.communicate()[1]
    assert second.returncode == 75
    assert f"pid {first.pid}" in second.stderr
    installed = nbformat.read(notebook, as_version=4)
    assert all(c.execution_count for c in installed.cells)
    assert installed.cells[2].outputs[0]["text"] == "done\n"
