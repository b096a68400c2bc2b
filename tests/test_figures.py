"""Saving figures and tables: where they go, atomic and concurrent writes, no leftovers."""

import subprocess
import sys
import threading
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd
import pytest

from balking.report import figures
from balking.store.paths import ROOT


def files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


@pytest.fixture
def out(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    return tmp_path


def test_outputs_go_to_balking_output_else_to_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "elsewhere"))
    assert figures.output_root() == tmp_path / "elsewhere"
    monkeypatch.delenv("BALKING_OUTPUT")
    monkeypatch.chdir(tmp_path)
    assert figures.output_root() == tmp_path / "balking-output"


def test_save_writes_the_figure_and_its_table_and_nothing_else(out):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    paths = figures.save(fig, "line", data=pd.DataFrame({"x": [0, 1], "y": [1.0, 0.0]}))
    assert files(out) == ["data/line.csv", "figures/line.pdf", "figures/line.png"]
    assert sorted(str(p.relative_to(out)) for p in paths) == files(out)
    assert (out / "figures" / "line.png").read_bytes().startswith(b"\x89PNG")
    assert (out / "data" / "line.csv").read_text() == "x,y\n0,1\n1,0\n"


def test_two_writers_of_one_file_at_the_same_time_both_succeed(tmp_path):
    target = tmp_path / "data" / "same.csv"
    both_writing = threading.Barrier(2, timeout=10)
    temps, errors = [], []

    def writer(text):
        def write(path):
            temps.append(path)
            path.write_text(text)
            both_writing.wait()  # each has written its temporary file before either renames
        return write

    def save(text):
        try:
            figures._atomic([(target, writer(text))])
        except Exception as error:  # reported below
            errors.append(error)

    threads = [threading.Thread(target=save, args=(t,)) for t in ("first\n", "second\n")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(set(temps)) == 2, "the two writers shared a temporary file"
    assert target.read_text() in ("first\n", "second\n")
    assert files(tmp_path) == ["data/same.csv"]


SAVE_MANY = """
import sys
import matplotlib.pyplot as plt
import pandas as pd
from balking.report.figures import save
for i in range(15):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [i, int(sys.argv[1])])
    save(fig, "same", data=pd.DataFrame({"i": [i]}))
"""


@pytest.mark.slow
def test_two_processes_saving_one_label_both_succeed(out):
    runs = [subprocess.Popen([sys.executable, "-c", SAVE_MANY, str(k)],
                             stderr=subprocess.PIPE, text=True) for k in (1, 2)]
    errors = [run.communicate(timeout=120)[1] for run in runs]
    assert [run.returncode for run in runs] == [0, 0], errors
    assert files(out) == ["data/same.csv", "figures/same.pdf", "figures/same.png"]


def test_a_failing_writer_leaves_nothing_behind(tmp_path):
    target = tmp_path / "figures" / "broken.png"

    def write(path):
        path.write_bytes(b"\x89PNG half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        figures._atomic([(target, write)])
    assert files(tmp_path) == []


def test_a_failed_save_keeps_the_previous_files_and_writes_no_part_of_the_new(out):
    fig, ax = plt.subplots()
    figures.save(fig, "kept", data=pd.DataFrame({"x": [1]}))
    before = {name: (out / name).read_bytes() for name in files(out)}
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    savefig = fig.savefig

    def pdf_fails(path, format, **kwargs):
        savefig(path, format=format, **kwargs)
        if format == "pdf":
            raise RuntimeError("no PDF today")

    fig.savefig = pdf_fails
    with pytest.raises(RuntimeError, match="no PDF today"):
        figures.save(fig, "kept", data=pd.DataFrame({"x": [2]}))
    assert {name: (out / name).read_bytes() for name in files(out)} == before


def test_temporary_files_are_named_beside_their_target_and_ignored_by_git(tmp_path):
    seen = []
    figures._atomic([(tmp_path / "curve.png", lambda path: seen.append(path))])
    (temp,) = seen
    assert temp.parent == tmp_path and temp.name.startswith(".curve.png.")
    for folder in ("figures", "data"):
        ignored = subprocess.run(["git", "-C", str(ROOT), "check-ignore", "--no-index", "-q",
                                  f"{folder}/{temp.name}"])
        assert ignored.returncode == 0, f"git does not ignore {folder}/{temp.name}"
