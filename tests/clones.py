"""Fresh clones of this repository, for the tests of what a new user runs in one."""

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from balking.store.paths import ROOT

VENV = Path(sys.prefix)
"""The virtual environment running the tests (make's VENV in a clone)."""


def clone_repository(folder: Path) -> Path:
    """A fresh `git clone` of this checkout's HEAD in `folder`, with `.venv` linking to the
    running venv (excluded from git) and make's venv inputs older than its stamp, so that
    make in the clone uses this venv as built; the clone shares this checkout's compiled
    kernel (`share_compiled_kernel`)."""
    if not (VENV / ".installed").is_file():
        pytest.skip(f"{VENV} was not built by `make venv`")
    repo = folder / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
    (repo / ".venv").symlink_to(VENV)
    with (repo / ".git" / "info" / "exclude").open("a") as exclude:
        exclude.write("/.venv\n")
    for name in ("environment.txt", "pyproject.toml"):
        os.utime(repo / name, (0, 0))
    share_compiled_kernel(repo / "balking")
    return repo


def share_compiled_kernel(package: Path) -> None:
    """Give the copy of the package in `package` this checkout's numba cache of the
    compiled kernel, if its kernel's source is the same, so that a test of what a new user
    runs does not compile again what the checkout has compiled (in a fresh checkout, the
    first test to need the kernel compiles it from scratch). numba keys its cache by the
    source file's modification time and size, and each function by its bytecode: the copy
    takes the time of the checkout's file. With no cache to share, the copy compiles."""
    source, copy = ROOT / "balking" / "model" / "kernel.py", package / "model" / "kernel.py"
    if copy.read_bytes() != source.read_bytes():
        return
    (copy.parent / "__pycache__").mkdir(exist_ok=True)
    for path in (source.parent / "__pycache__").glob("kernel.*.nb[ic]"):
        shutil.copy2(path, copy.parent / "__pycache__")
    stat = source.stat()
    os.utime(copy, ns=(stat.st_atime_ns, stat.st_mtime_ns))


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
