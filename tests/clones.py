"""Fresh clones of this repository, for the tests of what a new user runs in one."""

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from balking.figures import ROOT

VENV = Path(sys.prefix)
"""The virtual environment running the tests (make's VENV in a clone)."""


def clone_repository(folder: Path) -> Path:
    """A fresh `git clone` of this checkout's HEAD in `folder`, with `.venv` linking to the
    running venv (excluded from git) and make's venv inputs older than its stamp, so that
    make in the clone uses this venv as built."""
    if not (VENV / ".installed").is_file():
        pytest.skip(f"{VENV} was not built by `make venv`")
    repo = folder / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
    (repo / ".venv").symlink_to(VENV)
    with (repo / ".git" / "info" / "exclude").open("a") as exclude:
        exclude.write("/.venv\n")
    for name in ("environment.txt", "pyproject.toml"):
        os.utime(repo / name, (0, 0))
    return repo


def git_status(repo: Path, *paths: str) -> str:
    """`git status --porcelain` in `repo` (of `paths` only, if given)."""
    return subprocess.run(["git", "status", "--porcelain", "--", *paths], cwd=repo,
                          check=True, capture_output=True, text=True).stdout


def snapshot(repo: Path, *folders: str) -> dict:
    """Each file and folder below `folders` of `repo` (everything but .git if none) with its
    modification time and, for a file, its sha256."""
    paths = [p for folder in folders for p in (repo / folder).rglob("*")] if folders else [
        p for p in repo.rglob("*") if ".git" not in p.relative_to(repo).parts]
    return {str(p.relative_to(repo)): (p.lstat().st_mtime_ns,
                                       hashlib.sha256(p.read_bytes()).hexdigest()
                                       if p.is_file() and not p.is_symlink() else None)
            for p in paths}


def user_environment() -> dict:
    """This process's environment as a new user's shell would have it: without PYTHON,
    BALKING_OUTPUT, BALKING_PROGRESS and the variables of a make running the tests."""
    unset = {"PYTHON", "BALKING_OUTPUT", "BALKING_PROGRESS", "MAKEFLAGS", "MFLAGS", "MAKELEVEL"}
    return {k: v for k, v in os.environ.items() if k not in unset}
