"""Results kept on disk and found again by what produced them.

Two stores. `remembered` keeps the results of single runs (`train` and `evaluate`, per
seed, and the searches of `balking.studies.search`) in the folder `$BALKING_CACHE`, if that is
set (`make figures` and `make test` set it to `.cache/runs` in the repository, which git
ignores; the runs of another source are removed once no study works there and none
changed for `PRUNE_AGE_DAYS`: `prunable`), so that a run made again with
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

Each table's file is listed in the study's index (`<name>-<digest>.json`, written last)
with its sha256, its columns and its number of rows; a table is read only when its file
matches all three. The index also records what its tables are (`identity`: the study's
name, digest, inputs, the source digest and the versions); an index that records another
than the study asks for (a copy under another entry's name) is not read: a
`StrayEntryWarning` names it and the tables are computed again. A file that does not
match its index (a truncated or edited table, an index that is not one) raises
`CorruptCache`, naming the file and how to clear it: never is a wrong table read. A kept
run that cannot be read back (truncated, or not a run) is dropped with a
`CorruptRunWarning` and computed again; one that records another run than it is asked for
(its call, the versions and the source, or a job's study, function and arguments) is
dropped with a `StrayEntryWarning`.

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
import io
import json
import os
import pickle
import platform
import shutil
import tempfile
import threading
import time
import warnings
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
    """The package's modules that compute.

    Returns
    -------
    list of pathlib.Path
        Every `.py` file under `balking/`, at any depth, but those of the subpackages in
        `NOT_COMPUTING`, in the order of their paths relative to the package.
    """
    found = []
    for folder, subfolders, files in os.walk(PACKAGE):
        here = Path(folder)
        if here == PACKAGE:
            subfolders[:] = [s for s in subfolders if s not in NOT_COMPUTING]
        subfolders[:] = [s for s in subfolders if s != "__pycache__"]
        found += [here / f for f in files if f.endswith(".py")]
    return sorted(found, key=lambda p: p.relative_to(PACKAGE).as_posix())


def source_digest() -> str:
    """The digest of the code of the package's modules that compute (`source_files`).

    Each file's relative path and syntax tree, without the docstrings of its module,
    classes and functions, in the order of their paths: an edit of a comment or of such
    a docstring keeps the kept results. A constant's or a field's docstring counts. The
    digest is computed again only when a file's modification time or size changes.

    A process computes with the code it imported, so the digest of files changed since
    then would key its results by code that did not make them: such a change (of a file's
    modification time or size, or a file added or removed, since `balking` was imported)
    raises `SourceChanged` instead.

    Returns
    -------
    str
        A sha256, 64 hexadecimal digits.

    Raises
    ------
    SourceChanged
        If a computing module changed on disk since this process imported `balking`.

    Examples
    --------
    >>> len(source_digest())
    64
    """
    files = tuple((p.relative_to(PACKAGE).as_posix(), p, *_stamp(p)) for p in source_files())
    if PACKAGE == _IMPORTED[0]:
        now = {name: (mtime, size) for name, _, mtime, size in files}
        if now != _IMPORTED[1]:
            changed = sorted(n for n in now.keys() | _IMPORTED[1].keys()
                             if now.get(n) != _IMPORTED[1].get(n))
            raise SourceChanged(
                f"balking's source changed on disk since this process imported it "
                f"({', '.join(changed)} in {PACKAGE}): restart the Python process (in "
                f"Jupyter, the kernel), so that the code that runs is the code its results "
                f"are kept under")
    with _PARSING:
        return _digest_of(files)


class SourceChanged(RuntimeError):
    """The package's computing modules on disk are not those this process imported (see
    `source_digest`): nothing is read from or kept in the caches until it restarts."""


def _stamp(path: Path) -> tuple[int, int]:
    status = path.stat()
    return status.st_mtime_ns, status.st_size


_IMPORTED = (PACKAGE, {p.relative_to(PACKAGE).as_posix(): _stamp(p) for p in source_files()})
"""The package's folder and each computing module's (modification time, size) when this
module was imported, with `balking`: the code this process runs."""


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
    """Python's and the computing libraries' versions.

    Returns
    -------
    dict of str to str
        "python" and each of `LIBRARIES` to its version; read once per process.
    """
    from importlib.metadata import version
    return {"python": platform.python_version(), **{lib: version(lib) for lib in LIBRARIES}}


def digest(name: str, inputs: dict) -> str:
    """The digest of a study's tables: its name, inputs, the source and the versions.

    Parameters
    ----------
    name : str
        The study's name: letters, digits and '-', not empty.
    inputs : dict
        Everything the tables depend on but the code and the libraries' versions, as JSON
        (a value JSON cannot write counts by its `repr`).

    Returns
    -------
    str
        The first 16 hexadecimal digits of the sha256 of `name`, `inputs`,
        `source_digest()` and `versions()`.

    Raises
    ------
    ValueError
        If `name` is not a non-empty string of letters, digits and '-'.
    TypeError
        If `inputs` is not a dict.

    Examples
    --------
    >>> len(digest("claims", {"seeds": 20}))
    16
    >>> digest("claims", {"seeds": 20}) == digest("claims", {"seeds": 21})
    False
    """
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
    """Write `data` at `path` so that no reader ever sees a part of it.

    Parameters
    ----------
    path : pathlib.Path
        The file; its folder is made if missing.
    data : bytes
        What the file holds: written to a temporary file beside it, then renamed into place.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


class CorruptCache(RuntimeError):
    """A file of the caches that is not what was written there (truncated, edited, or not
    written by `stored` or `remembered`); the message names it and how to clear it."""


class CorruptRunWarning(RuntimeWarning):
    """A kept run could not be read back: it was dropped and is computed again."""


class StrayEntryWarning(RuntimeWarning):
    """A kept file does not record what it is asked for (another study, digest, inputs,
    source or versions: a copy under another entry's name, a bad merge): it is not read,
    and the tables or the run are computed again."""


INDEX_FORMAT = 3
"""Version of a study's index: {"format": 3, "identity": {"study", "digest", "inputs",
"source", "versions"}, "tables": {table: {"sha256", "columns", "rows"}}} (an index of
another format, or another shape, is refused)."""


def _as_json(value):
    """`value` as JSON reads it back (a value JSON cannot write by its `repr`), so that a
    recorded identity compares equal to the one computed."""
    return json.loads(json.dumps(value, sort_keys=True, default=repr))


def identity(name: str, inputs: dict) -> dict:
    """What a study's index records of the tables it lists.

    Parameters
    ----------
    name : str
        The study's name.
    inputs : dict
        Its inputs (as `digest` takes them).

    Returns
    -------
    dict
        "study", "digest" (`digest(name, inputs)`), "inputs" (as JSON reads them back),
        "source" (`source_digest()`) and "versions" (`versions()`).
    """
    return {"study": name, "digest": digest(name, inputs), "inputs": _as_json(inputs),
            "source": source_digest(), "versions": versions()}


def _mismatch(recorded, expected: dict) -> list[str]:
    """The fields of `expected` that `recorded` does not hold as they are."""
    recorded = recorded if isinstance(recorded, dict) else {}
    return [k for k in expected if recorded.get(k) != expected[k]]


def _corrupt(path: Path, files: list[Path], why: str) -> CorruptCache:
    """The error for the kept file `path` of a study whose files are `files`."""
    listed = " ".join(dict.fromkeys(str(f) for f in [path, *files]))
    return CorruptCache(
        f"{path}: {why}: it is not what was kept, and no table was read. Remove the "
        f"study's files (rm {listed}) to compute it again; in a checkout, "
        f"`git checkout -- {FOLDER.as_posix()}` restores the committed ones")


def _entry(folder: Path, name: str, key: str,
           expected: dict) -> dict[str, pd.DataFrame] | None:
    """The tables kept in `folder` under `name` and `key`, each checked against the index
    (its sha256, columns and number of rows); `CorruptCache` if any does not match. None,
    with a `StrayEntryWarning`, if the index records another identity than `expected`."""
    index = folder / f"{name}-{key}.json"
    try:
        listed = json.loads(index.read_bytes())
        ok = (isinstance(listed, dict) and listed.get("format") == INDEX_FORMAT
              and isinstance(listed.get("identity"), dict)
              and isinstance(listed.get("tables"), dict) and listed["tables"]
              and all(isinstance(t, str) and t.isidentifier() and isinstance(v, dict)
                      and isinstance(v.get("sha256"), str)
                      and isinstance(v.get("columns"), list)
                      and type(v.get("rows")) is int for t, v in listed["tables"].items()))
    except (OSError, UnicodeDecodeError, ValueError):
        ok = False
    files = [index, *sorted(folder.glob(f"{name}-{key}-*.csv.gz"))]
    if not ok:
        raise _corrupt(index, files, f"the index is not a format-{INDEX_FORMAT} index of tables")
    if differ := _mismatch(listed["identity"], expected):
        warnings.warn(f"{index} records another {', '.join(differ)} than the study asked "
                      f"for ({name}, digest {key}): a copy under another entry's name is not "
                      f"read; the tables are computed again", StrayEntryWarning, stacklevel=4)
        return None
    tables = {}
    for t, expected in listed["tables"].items():
        path = folder / f"{name}-{key}-{t}.csv.gz"
        try:
            data = path.read_bytes()
        except OSError as error:
            raise _corrupt(path, files, f"it cannot be read ({error.strerror})") from None
        if hashlib.sha256(data).hexdigest() != expected["sha256"]:
            raise _corrupt(path, files, "its sha256 differs from the one in its index")
        try:
            frame = _frame(data)
        except (OSError, EOFError, zlib.error, UnicodeDecodeError, pd.errors.ParserError,
                pd.errors.EmptyDataError) as error:
            raise _corrupt(path, files, f"it is not a gzip'd CSV ({error})") from None
        if list(frame.columns) != expected["columns"] or len(frame) != expected["rows"]:
            raise _corrupt(path, files, f"it holds columns {list(frame.columns)} and "
                           f"{len(frame)} rows, where its index lists "
                           f"{expected['columns']} and {expected['rows']} rows")
        tables[t] = frame
    return tables


def _frame(data: bytes) -> pd.DataFrame:
    """The table of a file written by `_table`."""
    return pd.read_csv(io.BytesIO(data), compression="gzip")


def stored(name: str, inputs: dict,
           compute: Callable[[], dict[str, pd.DataFrame]]) -> dict[str, pd.DataFrame]:
    """`compute()`'s tables, or the copies kept under the digest of `name` and `inputs`.

    Parameters
    ----------
    name : str
        The study's name (letters, digits and '-').
    inputs : dict
        Everything the tables depend on but the code and the libraries' versions.
    compute : callable
        Returns the tables: a non-empty dict of DataFrames by identifier-like names.

    Returns
    -------
    dict of str to pandas.DataFrame
        The tables as read back from the files written to the output folder (see the
        module's docstring).

    Raises
    ------
    CorruptCache
        If a kept file of this digest does not match its index (see the module's
        docstring); the message names the file and how to clear it.

    Warns
    -----
    StrayEntryWarning
        If the index under this digest records another study, digest, inputs, source or
        versions (`identity`): the tables are computed again, not read.
    """
    expected = identity(name, inputs)
    key, tables = expected["digest"], None
    for folder in _folders():
        if (folder / f"{name}-{key}.json").is_file():
            tables = _entry(folder, name, key, expected)
            break
    if tables is None:
        with studying():
            tables = compute()
        if not (isinstance(tables, dict) and tables
                and all(isinstance(t, str) and t.isidentifier() for t in tables)
                and all(isinstance(f, pd.DataFrame) for f in tables.values())):
            raise TypeError("compute must return a non-empty dict of DataFrames by "
                            "identifier-like names")
    out, index, read = _folders()[0], {}, {}
    for t, frame in tables.items():
        data = _table(frame)
        read[t] = _frame(data)
        write_file(out / f"{name}-{key}-{t}.csv.gz", data)
        index[t] = {"sha256": hashlib.sha256(data).hexdigest(),
                    "columns": list(read[t].columns), "rows": len(read[t])}
    write_file(out / f"{name}-{key}.json",
               json.dumps({"format": INDEX_FORMAT, "identity": expected,
                           "tables": dict(sorted(index.items()))}, indent=1).encode())
    return read


_STUDIES = [0]
"""Studies computing their tables in this process: the runs they make are not kept by
`remembered` (their tables are, by `stored`, and are what is read again)."""
_COUNTING = threading.Lock()


@contextlib.contextmanager
def studying():
    """A block within which the process counts as computing a study's tables.

    The runs made within it are not kept by `remembered` (a study's job run elsewhere, by
    `balking.studies.jobs`, enters it where it runs).

    Returns
    -------
    contextlib.AbstractContextManager
        The block (`with studying(): ...`); it may be nested and entered from threads.
    """
    with _COUNTING:
        _STUDIES[0] += 1
    try:
        yield
    finally:
        with _COUNTING:
            _STUDIES[0] -= 1


def in_study() -> bool:
    """Whether this process is computing a study's tables.

    Returns
    -------
    bool
        True within `stored`'s computing or a `studying` block.
    """
    return _STUDIES[0] > 0


def memo_folder() -> Path | None:
    """Where `remembered` keeps runs for this source.

    Returns
    -------
    pathlib.Path or None
        The folder of `$BALKING_CACHE` named by the first 16 digits of `source_digest()`,
        or None if `$BALKING_CACHE` is not set (no run is kept).
    """
    folder = os.environ.get("BALKING_CACHE")
    return Path(folder) / source_digest()[:16] if folder else None


def make_memo_folder() -> Path | None:
    """`memo_folder()`, made if it is not yet.

    Returns
    -------
    pathlib.Path or None
        The folder; when it is made, the folders of other sources that `prunable` allows
        are removed. None if `$BALKING_CACHE` is not set.
    """
    folder = memo_folder()
    if folder is not None and not folder.is_dir():
        folder.mkdir(parents=True, exist_ok=True)
        _prune(folder)
    return folder


PRUNE_AGE_DAYS = 7
"""The folder of another source is removed only when none of its files changed for this
many days: one `$BALKING_CACHE` may be shared by checkouts on other commits (a week: longer
than any study here takes, so that another checkout's work of the same week is kept)."""

UNFINISHED = ".unfinished"
"""The ending of the mark `unfinished` leaves in a folder while a study works there; a
folder holding one is never removed."""


def prunable(folder: Path, now: float) -> bool:
    """Whether the runs' folder of another source may be removed at time `now`.

    Parameters
    ----------
    folder : pathlib.Path
        A folder of `$BALKING_CACHE` (a source's runs and its `jobs/`).
    now : float
        The time, in seconds since the epoch.

    Returns
    -------
    bool
        False if a study working there has not finished (a file ending in `UNFINISHED`,
        at any depth: a study killed half-way resumes from its kept jobs) or if any of its
        files changed in the last `PRUNE_AGE_DAYS` days; else True.
    """
    files = [p for p in folder.rglob("*") if p.is_file()]
    if any(p.name.endswith(UNFINISHED) for p in files):
        return False
    return all(now - p.stat().st_mtime > PRUNE_AGE_DAYS * 86400 for p in files)


def _prune(folder: Path) -> None:
    """Remove the folders of the other sources than this one that `prunable` allows."""
    now = time.time()
    for other in folder.parent.iterdir():
        if (other.is_dir() and other != folder and len(other.name) == len(folder.name)
                and prunable(other, now)):
            shutil.rmtree(other, ignore_errors=True)


@contextlib.contextmanager
def unfinished(folder: Path, name: str):
    """A block within which a study works in `folder`, marked so that no other source's
    run prunes it (`prunable`).

    Parameters
    ----------
    folder : pathlib.Path
        Where the study keeps its work (`jobs/` of `memo_folder()`), made if missing.
    name : str
        The study's name.

    Returns
    -------
    contextlib.AbstractContextManager
        The block: the mark `<name>-<pid>.unfinished` is written on entering and removed
        when it ends normally; a block cut short (an error, a signal, a kill) leaves it.
    """
    make_memo_folder()
    mark = folder / f"{name}-{os.getpid()}{UNFINISHED}"
    write_file(mark, b"")
    yield
    mark.unlink(missing_ok=True)


def remembered(call: Callable[[], tuple], compute: Callable[[], object],
               keep: Callable[[object], bool], spec: dict | None = None):
    """`compute()`, or the value kept for `call()` on this source and these versions.

    Runs are kept in `memo_folder()` (nothing is kept, nor read, when `$BALKING_CACHE` is
    not set); the first run kept for a new source removes the folders of the others that
    `prunable` allows.

    Parameters
    ----------
    call : callable
        Returns a tuple of texts and numbers naming the run wholly: what it does and
        every input. A function, so that nothing is spent on it when no cache is set.
    compute : callable
        Computes the run's value.
    keep : callable
        ``keep(value)``: whether a new value is kept. Nothing is kept while a study is
        computing its tables (`stored`).
    spec : dict, optional
        How to run it again (`balking.studies.rerun.run_again(spec)`), kept beside the
        value so that a cached value can be checked.

    Returns
    -------
    object
        The value: read back, or computed.

    Warns
    -----
    CorruptRunWarning
        If the kept value cannot be read back (`read_kept` raises `CorruptCache`): it is
        removed and computed again.
    """
    folder = memo_folder()
    if folder is None:
        return compute()
    named = [list(call()), versions()]
    text = json.dumps(named, default=repr)
    path = folder / f"{hashlib.sha256(text.encode()).hexdigest()}.pkl.z"
    what = _as_json([*named, source_digest()])
    found, value = recall(path, what)
    if found:
        return value
    value = compute()
    if keep(value) and not _STUDIES[0]:
        keep_run(path, value, spec, what)
    return value


def keep_run(path: Path, value, spec: dict | None = None, what=None) -> None:
    """Keep `value` at `path` of `memo_folder()`, as `read_kept` reads it back.

    Parameters
    ----------
    path : pathlib.Path
        A `.pkl.z` file of `memo_folder()` (made if missing).
    value : object
        What is kept (pickled).
    spec : dict, optional
        How to run it again (`balking.studies.rerun.run_again`), kept beside it.
    what : object, optional
        What the run is (plain values: its call, the versions, the source digest), kept
        beside it so that `recall` reads it only for the same.
    """
    make_memo_folder()
    # zlib's fastest level: about a third of the size, for little of the run's time.
    write_file(path, zlib.compress(
        pickle.dumps({"spec": spec, "value": value, "identity": what}), 1))


def recall(path: Path, what=None) -> tuple[bool, object]:
    """The value kept at `path` by `keep_run`, if there is one that reads back.

    Parameters
    ----------
    path : pathlib.Path
        A `.pkl.z` file of `memo_folder()`.
    what : object, optional
        What the run must be (as `keep_run` was given it); None reads any.

    Returns
    -------
    found : bool
        Whether a value was read back.
    value : object
        It, or None.

    Warns
    -----
    CorruptRunWarning
        If the file does not read back (`read_kept` raises `CorruptCache`): it is removed,
        and the caller computes the value again.
    StrayEntryWarning
        If it records another run than `what` (a copy under another run's name): it is
        removed, and the caller computes the value again.
    """
    if not path.is_file():
        return False, None
    try:
        kept = read_kept(path)
    except CorruptCache as error:
        warnings.warn(f"{error}; it was removed and the run is computed again",
                      CorruptRunWarning, stacklevel=3)
        path.unlink(missing_ok=True)
        return False, None
    if what is not None and kept["identity"] != what:
        warnings.warn(f"{path} records another run than the one asked for (a copy under "
                      f"another run's name): it was removed and the run is computed again",
                      StrayEntryWarning, stacklevel=3)
        path.unlink(missing_ok=True)
        return False, None
    return True, kept["value"]


def read_kept(path: Path) -> dict:
    """A run kept by `remembered`.

    Parameters
    ----------
    path : path-like
        A `.pkl.z` file of `memo_folder()`.

    Returns
    -------
    dict
        {"spec": how to run it again or None, "value": the run's value, "identity": what
        the run is, as `keep_run` was given it, or None}.

    Raises
    ------
    CorruptCache
        If the file cannot be read back as a kept run (truncated, or another file): zlib's
        checksum and length guard its bytes.
    """
    path = Path(path)
    try:
        kept = pickle.loads(zlib.decompress(path.read_bytes()))
    # Unpickling other bytes may raise almost any exception; each means the same here.
    except Exception as error:  # noqa: BLE001
        raise CorruptCache(f"{path}: not a kept run ({type(error).__name__}: {error}); "
                           f"remove it (or the folder {path.parent}) to run it again") from None
    if not (isinstance(kept, dict) and set(kept) == {"spec", "value", "identity"}):
        raise CorruptCache(f"{path}: not a kept run (no spec, value and identity); remove it "
                           f"(or the folder {path.parent}) to run it again")
    return kept


__all__ = ["CorruptCache", "CorruptRunWarning", "StrayEntryWarning", "identity",
           "source_files", "stored", "remembered",
           "read_kept", "keep_run", "recall", "memo_folder", "prunable", "unfinished",
           "PRUNE_AGE_DAYS", "UNFINISHED", "digest", "source_digest", "versions", "studying",
           "in_study", "write_file", "make_memo_folder"]
