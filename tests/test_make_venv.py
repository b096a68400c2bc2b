"""`make venv` and the interpreter it is given: a PYTHON that does not run is named in the
error, and a venv built with another interpreter than an explicit PYTHON is rebuilt.

No venv is built: the venvs here are folders whose `bin/python` only says which
interpreter it stands for, and `make -n` shows what make would do.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from balking.store.paths import ROOT
from clones import user_environment

THIS_PYTHON = os.path.realpath(sys._base_executable)


def script(path: Path, body: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"#!/bin/sh\n{body}\n")
    path.chmod(0o755)
    return path


def fake_venv(folder: Path, interpreter: str) -> Path:
    """A built venv (stamp newer than its inputs) whose python reports `interpreter`."""
    script(folder / "bin" / "python", f"echo {interpreter}")
    (folder / ".installed").touch()
    return folder


def make(*args) -> subprocess.CompletedProcess:
    return subprocess.run(["make", "--no-print-directory", *args], cwd=ROOT,
                          env=user_environment(), capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("python, said", [
    ("/nonexistent/python3.12", "No such file or directory"),
    ("SHIM", "pyenv: python3.12: command not found"),
    ("OLD", "it is Python 3.9.1"),
], ids=["missing", "shim", "old"])
def test_a_python_that_does_not_run_is_named(tmp_path, python, said):
    if python == "SHIM":
        python = script(tmp_path / "shim" / "python3.12",
                        'echo "pyenv: python3.12: command not found" >&2; exit 127')
    elif python == "OLD":  # this Python, telling the check it is 3.9.1
        python = script(tmp_path / "old" / "python3.9",
                        f'exec {sys.executable} -c "import sys; sys.version_info = (3, 9, 1); '
                        f'sys.version = \'3.9.1\'; exec(sys.argv[1])" "$2"')
    result = make(f"PYTHON={python}", f"VENV={tmp_path / 'venv'}", "venv")
    assert result.returncode != 0
    assert f"venv: PYTHON={python} does not run a Python 3.11 or later" in result.stderr
    assert said in result.stderr
    assert not (tmp_path / "venv").exists()


def test_a_venv_of_the_given_python_is_kept(tmp_path):
    venv = fake_venv(tmp_path / "venv", THIS_PYTHON)
    result = make("-n", f"PYTHON={sys.executable}", f"VENV={venv}", "venv")
    assert "Nothing to be done" in result.stdout, result.stdout


def test_a_venv_of_another_python_is_rebuilt_with_the_given_one(tmp_path):
    venv = fake_venv(tmp_path / "venv", "/opt/other/bin/python3.11")
    result = make("-n", f"PYTHON={sys.executable}", f"VENV={venv}", "venv")
    assert f"{sys.executable} -m venv --clear {venv}" in result.stdout, result.stdout


def test_without_an_explicit_python_the_venv_is_kept(tmp_path):
    venv = fake_venv(tmp_path / "venv", "/opt/other/bin/python3.11")
    result = make("-n", f"VENV={venv}", "venv")
    assert "Nothing to be done" in result.stdout, result.stdout
