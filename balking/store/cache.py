"""Results kept on disk and found again by what produced them.

Two stores. `remembered` keeps the results of single runs (`train` and `evaluate`, per
seed, and the searches of `balking.studies.search`) in the folder `$BALKING_CACHE`, if that is
set (`make figures` and `make test` set it to `.cache/runs` in the repository, which git
ignores; only the runs of the current source are kept), so that a run made again with
the same arguments on the same code is read back instead: `make test` re-executes the
notebooks that `make figures` just ran without simulating again. The runs of a study
computing its tables are not kept: the study's tables are. `stored` keeps a study's tables
in the repository, committed:

A study whose runs take minutes keeps its tables in `data/cache/`, committed with the
repository, under its name and a digest of everything that produced them: its inputs,
the package's source and the versions of the libraries that compute. `stored(name,
inputs, compute)` reads those tables when a file of that digest exists and otherwise
computes them and writes the file; any change to an input or to the code gives another
digest, so that a table computed by other code is never read. Floats are written with
all their digits, so a table read back equals the table computed; the files are gzip'd
CSV with a fixed timestamp, so the same tables give the same bytes.

Tables are read from the output folder (`balking.store.paths.output_root()`) or, in a
checkout, from the repository's `data/cache/`, and always written to the output folder:
`make figures` moves them into the repository with the notebook's other outputs and drops
those no run used any more.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import gzip
import hashlib
import json
import os
import pickle
import platform
import shutil
import tempfile
import threading
import zlib
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from .paths import ROOT, output_root

PACKAGE = Path(__file__).resolve().parents[1]
FOLDER = Path("data") / "cache"
LIBRARIES = ("numpy", "numba", "scipy", "pandas")


NOT_COMPUTING = ("env", "report")
"""Subpackages that compute no result kept here (step-by-step drivers, plots, notebook
helpers); every other module of the package, at any depth, is in the source digest."""


def source_files() -> list[Path]:
    """The package's modules that compute: every `.py` file under `balking/`, at any
    depth, but those of the subpackages in `NOT_COMPUTING`, in the order of their paths."""
    found = []
    for folder, subfolders, files in os.walk(PACKAGE):
        here = Path(folder)
        if here == PACKAGE:
            subfolders[:] = [s for s in subfolders if s not in NOT_COMPUTING]
        subfolders[:] = [s for s in subfolders if s != "__pycache__"]
        found += [here / f for f in files if f.endswith(".py")]
    return sorted(found, key=lambda p: p.relative_to(PACKAGE).as_posix())


def source_digest() -> str:
    """sha256 of the code of the package's modules that compute (`source_files`), file by
    file in the order of their paths: of their relative paths and syntax trees without
    docstrings, so that an edit of a comment or a docstring keeps the kept results."""
    files = tuple((p.relative_to(PACKAGE).as_posix(), p, *_stamp(p)) for p in source_files())
    with _PARSING:
        return _digest_of(files)


def _stamp(path: Path) -> tuple[int, int]:
    status = path.stat()
    return status.st_mtime_ns, status.st_size


_PARSING = threading.Lock()
"""Held while parsing: `ast.parse` from several threads at once fails in CPython 3.11
(SystemError: AST constructor recursion depth mismatch), and runs of `evaluate` call
`source_digest` from a thread pool."""


@functools.lru_cache(maxsize=8)
def _digest_of(files: tuple) -> str:
    h = hashlib.sha256()
    for name, path, _, _ in files:
        h.update(name.encode())
        h.update(_code(path.read_text()).encode())
    return h.hexdigest()


def _code(source: str) -> str:
    """The syntax tree of `source` without its docstrings, as text."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree)


@functools.cache
def versions() -> dict[str, str]:
    """Python's and the computing libraries' versions."""
    from importlib.metadata import version
    return {"python": platform.python_version(), **{lib: version(lib) for lib in LIBRARIES}}


def digest(name: str, inputs: dict) -> str:
    """The digest of a study's tables: its name, inputs, the source and the versions."""
    if not (isinstance(name, str) and name and name.replace("-", "").isalnum()):
        raise ValueError(f"name must be a non-empty string of letters, digits and '-', "
                         f"got {name!r}")
    if not isinstance(inputs, dict):
        raise TypeError(f"inputs must be a dict, got {type(inputs).__name__}")
    text = json.dumps([name, inputs, source_digest(), versions()], sort_keys=True,
                      default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _folders() -> list[Path]:
    return [output_root() / FOLDER, ROOT / FOLDER]


def _table(frame: pd.DataFrame) -> bytes:
    """`frame` as gzip'd CSV, floats in full (no name or time in the gzip header)."""
    return gzip.compress(frame.to_csv(index=False, float_format="%.17g").encode(), mtime=0)


def write_file(path: Path, data: bytes) -> None:
    """`data` at `path`, written beside it and renamed into place (a reader never sees a
    part of it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def stored(name: str, inputs: dict,
           compute: Callable[[], dict[str, pd.DataFrame]]) -> dict[str, pd.DataFrame]:
    """`compute()`'s tables (a dict of DataFrames by table name), or the copies kept
    under the digest of `name` and `inputs` (see the module's docstring)."""
    key = digest(name, inputs)
    for folder in _folders():
        index = folder / f"{name}-{key}.json"
        if index.is_file():
            tables = {t: pd.read_csv(folder / f"{name}-{key}-{t}.csv.gz")
                      for t in json.loads(index.read_text())}
            break
    else:
        with studying():
            tables = compute()
        if not (isinstance(tables, dict) and tables
                and all(isinstance(t, str) and t.isidentifier() for t in tables)
                and all(isinstance(f, pd.DataFrame) for f in tables.values())):
            raise TypeError("compute must return a non-empty dict of DataFrames by "
                            "identifier-like names")
    out = _folders()[0]
    for t, frame in tables.items():
        write_file(out / f"{name}-{key}-{t}.csv.gz", _table(frame))
    write_file(out / f"{name}-{key}.json", json.dumps(sorted(tables), indent=1).encode())
    return {t: pd.read_csv(out / f"{name}-{key}-{t}.csv.gz") for t in tables}


_STUDIES = [0]
"""Studies computing their tables in this process: the runs they make are not kept by
`remembered` (their tables are, by `stored`, and are what is read again)."""
_COUNTING = threading.Lock()


@contextlib.contextmanager
def studying():
    """Within this block the process counts as computing a study's tables: the runs it
    makes are not kept by `remembered` (a study's job run elsewhere, by
    `balking.studies.jobs`, enters it where it runs)."""
    with _COUNTING:
        _STUDIES[0] += 1
    try:
        yield
    finally:
        with _COUNTING:
            _STUDIES[0] -= 1


def in_study() -> bool:
    """Whether this process is computing a study's tables (`stored`, `studying`)."""
    return _STUDIES[0] > 0


def memo_folder() -> Path | None:
    """Where `remembered` keeps runs: a folder of `$BALKING_CACHE` for this source (none
    if it is not set)."""
    folder = os.environ.get("BALKING_CACHE")
    return Path(folder) / source_digest()[:16] if folder else None


def make_memo_folder() -> Path | None:
    """`memo_folder()`, made if it is not yet (and the runs kept for other sources then
    removed); None if `$BALKING_CACHE` is not set."""
    folder = memo_folder()
    if folder is not None and not folder.is_dir():
        folder.mkdir(parents=True, exist_ok=True)
        _prune(folder)
    return folder


def _prune(folder: Path) -> None:
    """Remove the runs kept for other sources than this one (they are never read again)."""
    for other in folder.parent.iterdir():
        if other.is_dir() and other != folder and len(other.name) == len(folder.name):
            shutil.rmtree(other, ignore_errors=True)


def remembered(call: Callable[[], tuple], compute: Callable[[], object],
               keep: Callable[[object], bool], spec: dict | None = None):
    """`compute()`, or the value kept for `call()` (a tuple of texts and numbers naming a
    run wholly: what it does and every input; a function, so that nothing is spent on it
    when no cache is set) on this source and these versions. A new value is kept if
    `keep(value)` and no study is computing its tables (`stored`); `spec`, if given, is
    how to run it again (`balking.studies.rerun.run_again(spec)`), kept beside it so that a cached value can be
    checked."""
    folder = memo_folder()
    if folder is None:
        return compute()
    text = json.dumps([list(call()), versions()], default=repr)
    path = folder / f"{hashlib.sha256(text.encode()).hexdigest()}.pkl.z"
    if path.is_file():
        return read_kept(path)["value"]
    value = compute()
    if keep(value) and not _STUDIES[0]:
        make_memo_folder()
        # zlib's fastest level: about a third of the size, for little of the run's time.
        write_file(path, zlib.compress(pickle.dumps({"spec": spec, "value": value}), 1))
    return value


def read_kept(path: Path) -> dict:
    """A run kept by `remembered`: {"spec": how to run it again or None, "value": it}."""
    return pickle.loads(zlib.decompress(Path(path).read_bytes()))


__all__ = ["source_files", "stored", "remembered", "read_kept", "memo_folder", "digest",
           "source_digest", "versions", "studying", "in_study", "write_file",
           "make_memo_folder"]
