"""`make figures` in a fresh clone, on small notebooks of its own (NOTEBOOKS=...).

Each notebook saves one figure and its table, then sleeps or fails as its defaults say:
the tests check what a run installs and records, that nothing is done twice, that a
changed or deleted output reruns its notebook, that a failed or killed run changes
nothing, and that SIGTERM leaves no papermill or kernel process behind.
"""

import hashlib
import json
import os
import signal
import subprocess
import time

import nbformat
import psutil
import pytest

from clones import VENV, clone_repository, git_status, snapshot, user_environment

pytestmark = pytest.mark.slow
"""Every test here runs `make figures` in a fresh clone."""

TINY = """from balking.report.notebook import record_defaults

label: str = "{label}"  # the label of the figure and its table
fail: bool = {fail}  # raise after saving
seconds: int = {seconds}  # sleep after saving

record_defaults(namespace=globals())"""

SAVE = """import time

import matplotlib.pyplot as plt
import pandas as pd

from balking.report.figures import save

fig, ax = plt.subplots()
ax.plot([0, 1], [0, 1])
_ = save(fig, label, data=pd.DataFrame({"x": [1, 2]}))
print("saved", label)"""

END = """time.sleep(seconds)
if fail:
    raise RuntimeError("failing on purpose")"""


def add_notebook(repo, name, label, fail=False, seconds=0) -> str:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell(TINY.format(label=label, fail=fail, seconds=seconds),
                                          metadata={"tags": ["parameters"]}),
                nbformat.v4.new_code_cell(SAVE), nbformat.v4.new_code_cell(END)]
    nbformat.write(nb, repo / "notebooks" / f"{name}.ipynb")
    return f"notebooks/{name}.ipynb"


def make_figures(repo, notebook, **popen):
    args = ["make", "--no-print-directory", "figures", f"NOTEBOOKS={notebook}", f"VENV={VENV}"]
    if popen:
        return subprocess.Popen(args, cwd=repo, env=user_environment(), **popen)
    return subprocess.run(args, cwd=repo, env=user_environment(), capture_output=True,
                          text=True, timeout=300)


def sha256(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


OUTPUTS = ["data/tiny.csv", "figures/tiny.pdf", "figures/tiny.png"]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A clone in which `make figures` ran notebooks/90_tiny.ipynb once."""
    repo = clone_repository(tmp_path_factory.mktemp("make-figures"))
    notebook = add_notebook(repo, "90_tiny", "tiny")
    result = make_figures(repo, notebook)
    assert result.returncode == 0, result.stdout + result.stderr
    return repo, notebook, result


def test_a_run_moves_its_outputs_in_and_records_them(made):
    repo, notebook, result = made
    assert f"figures: executing {notebook}" in result.stdout
    stamp = json.loads((repo / "notebooks" / ".stamps" / "90_tiny").read_text())
    assert stamp["outputs"] == {name: sha256(repo / name) for name in OUTPUTS}
    executed = nbformat.read(repo / notebook, as_version=4)
    assert [c.execution_count for c in executed.cells] == [1, 2, 3]
    assert "papermill" not in executed.metadata, "volatile metadata was not stripped"
    assert sorted(git_status(repo).split("\n")[:-1]) == [" M data/MANIFEST.sha256"] + [
        f"?? {p}" for p in [*OUTPUTS, notebook]]
    listed = (repo / "data" / "MANIFEST.sha256").read_text()
    assert all(f"{sha256(repo / name)}  {name}\n" in listed for name in OUTPUTS)
    assert not list((repo / "notebooks" / ".stamps").glob("*.run"))


def test_with_nothing_to_do_nothing_runs_and_nothing_is_written(made):
    repo, notebook, _ = made
    before = snapshot(repo)
    result = make_figures(repo, notebook)
    assert result.returncode == 0, result.stderr
    assert "executing" not in result.stdout
    assert snapshot(repo) == before


def test_the_folder_of_a_killed_run_is_ignored_by_git_then_removed(made):
    repo, notebook, _ = made
    left = repo / "notebooks" / ".stamps" / "93_killed.run" / "output" / "figures"
    left.mkdir(parents=True)
    (left / "half.png").write_bytes(b"\x89PNG")
    assert "93_killed" not in git_status(repo)
    result = make_figures(repo, notebook)
    assert result.returncode == 0, result.stderr
    assert not left.parent.parent.exists()


def test_with_nothing_to_do_a_read_only_checkout_is_fine(made):
    repo, notebook, _ = made
    script = (f"mount --bind {repo} {repo} && mount -o remount,ro,bind {repo} && "
              f"! touch {repo}/probe 2>/dev/null && "
              f"make --no-print-directory -C {repo} figures NOTEBOOKS={notebook} VENV={VENV}")
    try:
        result = subprocess.run(["unshare", "-m", "--propagation", "private", "sh", "-c", script],
                                capture_output=True, text=True, timeout=120)
    except FileNotFoundError:
        pytest.skip("no unshare here")
    if "mount:" in result.stderr or "unshare:" in result.stderr:
        pytest.skip(f"cannot mount the clone read-only here: {result.stderr.strip()}")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "executing" not in result.stdout


@pytest.mark.parametrize("name, damage, said", [
    ("figures/tiny.png", lambda path: path.write_bytes(b"not a figure"), "changed"),
    ("data/tiny.csv", lambda path: path.unlink(), "was deleted"),
], ids=["changed", "deleted"])
def test_a_changed_or_deleted_output_reruns_its_notebook(made, name, damage, said):
    repo, notebook, _ = made
    recorded = sha256(repo / name)
    damage(repo / name)
    result = make_figures(repo, notebook)
    assert result.returncode == 0, result.stderr
    assert f"figures: {name} {said} since 90_tiny wrote it: running 90_tiny again" in result.stdout
    assert f"figures: executing {notebook}" in result.stdout
    assert sha256(repo / name) == recorded


@pytest.mark.parametrize("future", [False, True], ids=["old-time", "future-stamp"])
def test_a_package_edit_that_timestamps_hide_reruns_the_notebook(made, future):
    """A package file edited but given back its old time (as `cp -p`, `rsync -a` or
    `tar x` leave it), or a stamp dated in the future: make's timestamps see nothing, the
    digests the stamp records do."""
    repo, notebook, _ = made
    stamp = repo / "notebooks" / ".stamps" / "90_tiny"
    module = repo / "balking" / "report" / "figures.py"
    module.write_text(module.read_text() + f"\n# edited, future stamp: {future}\n")
    os.utime(module, (stamp.stat().st_mtime - 60,) * 2)
    if future:
        os.utime(stamp, (time.time() + 86400,) * 2)
    try:
        result = make_figures(repo, notebook)
    finally:
        subprocess.run(["git", "checkout", "-q", "--", "balking"], cwd=repo, check=True)
    assert result.returncode == 0, result.stderr
    assert ("figures: balking/report/figures.py changed since 90_tiny ran (by content, "
            "whatever the timestamps): running 90_tiny again") in result.stdout
    assert f"figures: executing {notebook}" in result.stdout

def test_a_failed_run_changes_nothing(made):
    repo, _, _ = made
    notebook = add_notebook(repo, "91_fails", "naor-thresholds", fail=True)
    source = (repo / notebook).read_bytes()
    before = snapshot(repo, "figures", "data")
    result = make_figures(repo, notebook)
    assert result.returncode != 0
    assert f"figures: {notebook} FAILED (nothing changed)" in result.stderr
    assert "failing on purpose" in result.stderr
    assert snapshot(repo, "figures", "data") == before, "the failed run changed figures/ or data/"
    assert (repo / notebook).read_bytes() == source
    stamps = repo / "notebooks" / ".stamps"
    assert not (stamps / "91_fails").exists() and not list(stamps.glob("*.run"))


def descendants(pid) -> list[psutil.Process]:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def is_kernel(process) -> bool:
    try:
        return "ipykernel_launcher" in " ".join(process.cmdline())
    except psutil.Error:
        return False


def test_sigterm_stops_papermill_and_its_kernel(made):
    repo, _, _ = made
    notebook = add_notebook(repo, "92_sleeps", "sleepy", seconds=300)
    make = make_figures(repo, notebook, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                        text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not any(is_kernel(p) for p in descendants(make.pid)):
            assert make.poll() is None, make.communicate()
            assert time.monotonic() < deadline, "no kernel started"
            time.sleep(0.2)
        time.sleep(2)  # the notebook is sleeping now
        started = descendants(make.pid)
        make.send_signal(signal.SIGTERM)
        out, err = make.communicate(timeout=60)
    finally:
        if make.poll() is None:
            os.killpg(make.pid, signal.SIGKILL)
    assert make.returncode != 0
    left = [p for p in started if p.is_running()]  # a zombie counts: nobody waited for it
    assert not left, f"left behind: {left}"
    assert "interrupted (nothing changed)" in err
    assert not (repo / "figures" / "sleepy.png").exists()
    stamps = repo / "notebooks" / ".stamps"
    assert not (stamps / "92_sleeps").exists() and not list(stamps.glob("*.run"))
