"""The steps of `make figures`: run one notebook, and check what earlier runs wrote.

`make_figures.py run NOTEBOOK STAMP` executes NOTEBOOK with papermill at its default
parameters, with `BALKING_OUTPUT` pointing to a fresh folder `STAMP.run/`. Only when every
cell succeeded does it strip the notebook's volatile metadata, move the figures and tables
(data/cache/ included) into the repository's figures/ and data/ and the executed notebook
over NOTEBOOK, remove the files its previous run wrote and this one did not (and the
tables of data/cache/ that the ones it wrote supersede: the same study under another
digest), and write STAMP: the files the run wrote, with their sha256. Consecutive
outputs of one stream are merged into one, so that how the kernel flushed its output
does not change the notebook. A failed run, or one stopped by
SIGTERM or SIGINT (which stop papermill; the kernel is then killed and waited for),
changes nothing there and removes its folder.

One run of a notebook at a time: a run holds the lock `STAMP.lock` (an flock, released when
its process ends, however it ends; the file holds the holder's pid) from before it makes its
folder until it has installed its outputs. A second run of the same notebook is refused at
once, naming the pid that holds it, and changes nothing; `check` leaves alone the folder of
a run that holds its lock. Before installing, the executed notebook is checked to be the
notebook, every code cell executed: a notebook cut short is never installed. A notebook or
stamp path that is not valid UTF-8 (which a notebook cannot hold) is refused before
anything is written.

A stamp also records what its run depended on (`dependencies`): the sha256 of the
notebook's cells (their kinds and sources: not the outputs a run writes into it), of each
module of the package and of environment.txt, taken before the run started.

`make_figures.py check STAMP...` deletes each stamp whose recorded files are missing or
changed, or whose dependencies' digests are no longer those of the files on disk (an
edit make's timestamps miss: a file copied with its old time, a stamp dated in the
future), saying which, so that make runs its notebook again; and the folders of runs
that were killed. It writes nothing when there is nothing to mend.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import io
import json
import os
import re
import shutil
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUTPUT_FOLDERS = ("figures", "data")
NBSTRIPOUT_KEYS = "metadata.papermill cell.metadata.papermill cell.metadata.execution"
CACHED = re.compile(r"data/cache/(?P<study>.+)-(?P<digest>[0-9a-f]{16})(-[^/]+)?\.(csv\.gz|json)")
"""A table of data/cache/ (`balking.store.cache.stored`): its study's name and digest."""


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_folder(stamp: Path) -> Path:
    return stamp.with_name(f"{stamp.name}.run")


def _relative(path: Path) -> str:
    """`path` relative to the root if it lies below it (as make names the notebooks)."""
    try:
        return path.absolute().relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


def notebook_digest(notebook: Path) -> str:
    """The sha256 of the kinds and sources of `notebook`'s cells: what a run executes,
    not the outputs the run writes back into it."""
    cells = json.loads(notebook.read_text())["cells"]
    text = json.dumps([(c["cell_type"], "".join(c["source"]) if isinstance(c["source"], list)
                        else c["source"]) for c in cells])
    return hashlib.sha256(text.encode()).hexdigest()


def dependencies(notebook: Path) -> dict[str, str]:
    """What a run of `notebook` depends on, each with its sha256: the notebook's cells
    (`notebook_digest`), every module of the package and environment.txt."""
    package = sorted(p for p in (ROOT / "balking").rglob("*.py")
                     if "__pycache__" not in p.parts)
    return {_relative(notebook): notebook_digest(notebook),
            **{_relative(p): sha256(p) for p in [*package, ROOT / "environment.txt"]
               if p.is_file()}}


def changed_dependencies(recorded: dict, notebook: Path) -> list[str]:
    """The dependencies whose digest differs from the one `recorded`, or that appeared
    or disappeared since (paths relative to the root, sorted)."""
    now = dependencies(notebook)
    return sorted(n for n in now.keys() | recorded.keys() if now.get(n) != recorded.get(n))


def stale(stamp: Path) -> str | None:
    """Why the outputs recorded in `stamp` no longer stand, or None."""
    try:
        record = json.loads(stamp.read_text())
        outputs, depends = record["outputs"], record["depends"]
        notebook = ROOT / record["notebook"]
        if not (isinstance(outputs, dict) and isinstance(depends, dict)):
            raise TypeError
    except (ValueError, KeyError, TypeError):
        return f"{stamp} lists no outputs or no digests of what its run depended on"
    if not notebook.is_file():
        return f"its notebook {notebook} is gone"
    if changed := changed_dependencies(depends, notebook):
        shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3
                                          else "")
        return f"{shown} changed since {stamp.name} ran (by content, whatever the timestamps)"
    for name, digest in outputs.items():
        path = ROOT / name
        if not path.is_file():
            return f"{name} was deleted since {stamp.name} wrote it"
        if sha256(path) != digest:
            return f"{name} changed since {stamp.name} wrote it"
    return None


def lock_file(stamp: Path) -> Path:
    """The lock of the runs of `stamp`'s notebook (see the module's docstring)."""
    return stamp.with_name(f"{stamp.name}.lock")


class Busy(Exception):
    """Another run holds the lock of this notebook (the message names its pid)."""


@contextmanager
def locked(stamp: Path):
    """Hold the lock of `stamp`'s notebook; `Busy`, naming the holder's pid, if another
    process holds it."""
    path = lock_file(stamp)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as error:
            if error.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
            raise Busy(f"{stamp.name} is being made by another run, pid {holder} (it holds "
                       f"{path}); wait for it to end, or stop it (kill {holder})") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)


def check(stamps: list[Path]) -> None:
    """Delete the stamps whose outputs no longer stand, and the folders of killed runs
    (not those of runs that still hold their lock)."""
    for stamp in stamps:
        if stamp.is_file() and (reason := stale(stamp)):
            print(f"figures: {reason}: running {stamp.name} again")
            stamp.unlink()
    for folder in {stamp.parent for stamp in stamps}:
        for run in folder.glob("*.run"):
            try:
                with locked(run.with_name(run.name.removesuffix(".run"))):
                    shutil.rmtree(run)
            except Busy as error:
                print(f"figures: {run} left alone: {error}")


@contextmanager
def stderr_to(log: Path):
    """File descriptor 2 (this process's and the kernel's stderr) goes to `log`."""
    saved = os.dup(2)
    with log.open("w") as f:
        os.dup2(f.fileno(), 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


class CellFailed(Exception):
    """A cell of the notebook raised (the message is papermill's, with the traceback)."""


def execute(notebook: Path, executed: Path, output: Path, log: Path) -> None:
    """Run `notebook` into `executed` with its figures and tables going to `output`."""
    import papermill  # here, not above: `check` does without its second of imports

    os.environ["BALKING_OUTPUT"] = str(output)
    try:
        with stderr_to(log):
            papermill.execute_notebook(notebook, executed, kernel_name="python3",
                                       cwd=notebook.parent, progress_bar=False)
    except papermill.PapermillExecutionError as error:
        raise CellFailed(str(error)) from None
    coalesce(executed)
    strip(executed)


def coalesce(path: Path) -> None:
    """Merge the consecutive outputs of one stream in each cell of the notebook `path`."""
    import nbformat
    from nbconvert.preprocessors.coalescestreams import CoalesceStreamsPreprocessor

    nb = nbformat.read(path, as_version=4)
    nb, _ = CoalesceStreamsPreprocessor().preprocess(nb, {})
    nbformat.write(nb, path)


def strip(path: Path) -> None:
    """nbstripout's command line on the notebook `path`, run in this process: nbformat is
    loaded here already, and loading it is most of what a separate nbstripout costs. It
    wraps the buffers of stdin and stdout in text streams that close them when dropped,
    so it gets stand-ins, which it does not use when it strips a file in place."""
    from nbstripout import main

    saved = sys.argv, sys.stdin, sys.stdout
    sys.argv = ["nbstripout", "--keep-output", "--keep-count", "--extra-keys", NBSTRIPOUT_KEYS,
                str(path)]
    sys.stdin = sys.stdout = io.TextIOWrapper(io.BytesIO())
    try:
        main()
    except SystemExit as error:
        raise RuntimeError(f"nbstripout could not strip {path} (exit status {error.code})")
    finally:
        sys.argv, sys.stdin, sys.stdout = saved


def superseded(written: set[str], present: set[str]) -> set[str]:
    """The tables of data/cache/ among `present` (paths relative to the root) that the
    `written` ones supersede: those of a study written now, under another digest."""
    now = {}
    for name in written:
        if m := CACHED.fullmatch(name):
            now.setdefault(m["study"], set()).add(m["digest"])
    return {name for name in present if (m := CACHED.fullmatch(name))
            and m["study"] in now and m["digest"] not in now[m["study"]]}


def stop_children() -> None:
    """Kill the processes this one started and that still run (papermill's kernel, if
    papermill was stopped before it shut it down), and wait for them."""
    import psutil

    children = psutil.Process().children(recursive=True)
    for child in children:
        child.kill()
    psutil.wait_procs(children, timeout=10)


def cut_short(notebook: Path, executed: Path) -> str | None:
    """Why `executed` is not `notebook` run to its end, or None: its cells must be the
    notebook's, and every code cell that holds code must have been executed."""
    import nbformat

    source, run = (nbformat.read(p, as_version=4) for p in (notebook, executed))
    if [(c.cell_type, c.source) for c in run.cells] != [(c.cell_type, c.source)
                                                         for c in source.cells]:
        return f"{executed}'s cells are not {notebook}'s"
    left = [i for i, c in enumerate(run.cells)
            if c.cell_type == "code" and c.source.strip() and c.get("execution_count") is None]
    return f"{executed}'s code cells {left} were not executed" if left else None


def recorded(stamp: Path) -> set[str]:
    """The outputs `stamp` lists (none if there is no readable stamp)."""
    try:
        return set(json.loads(stamp.read_text())["outputs"])
    except (OSError, ValueError, KeyError, TypeError):
        return set()


def install(notebook: Path, executed: Path, output: Path, stamp: Path, start: float,
            depends: dict[str, str]) -> None:
    """Move the run's figures, tables and notebook into place, remove what the notebook's
    previous run wrote and this one did not, and write `stamp` (with `depends`, what the
    run depended on: `dependencies` before it started)."""
    previous, outputs = recorded(stamp), {}
    for path in sorted(p for folder in OUTPUT_FOLDERS for p in (output / folder).rglob("*")):
        if path.is_file() and not path.name.startswith("."):
            name = str(path.relative_to(output))
            outputs[name] = sha256(path)
            (ROOT / name).parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, ROOT / name)
    cache = ROOT / "data" / "cache"
    present = {str(p.relative_to(ROOT)) for p in cache.iterdir()} if cache.is_dir() else set()
    for name in (previous - set(outputs)) | superseded(set(outputs), present):
        (ROOT / name).unlink(missing_ok=True)
    shutil.copymode(notebook, executed)
    os.replace(executed, notebook)
    record = stamp.with_name(f".{stamp.name}.tmp")
    record.write_text(json.dumps({"notebook": str(notebook), "depends": depends,
                                  "outputs": outputs}, indent=1))
    os.replace(record, stamp)
    # Both get the start time: a package file edited during the run makes them stale.
    for path in (notebook, stamp):
        os.utime(path, (start, start))


def not_utf8(path: Path) -> bool:
    """Whether `path`, made absolute, is not valid UTF-8 (papermill writes a notebook's
    paths into it, in UTF-8)."""
    try:
        str(path.absolute()).encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def run(notebook: Path, stamp: Path) -> int:
    """Execute `notebook`, if no other run holds its lock, and, if it succeeded, install
    its outputs; the exit status."""
    for what, path in (("notebook", notebook), ("stamp", stamp)):
        if not_utf8(path):
            print(f"figures: the {what} path {os.fsencode(path.absolute())!r} is not valid "
                  f"UTF-8 (a notebook records its paths in UTF-8): rename it; nothing was "
                  f"written", file=sys.stderr)
            return 2
    try:
        with locked(stamp):
            return run_locked(notebook, stamp)
    except Busy as error:
        print(f"figures: {notebook} not run: {error}", file=sys.stderr)
        return 75  # EX_TEMPFAIL: try again later


def run_locked(notebook: Path, stamp: Path) -> int:
    """`run`, the notebook's lock held."""
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    folder = run_folder(stamp).absolute()  # the kernel runs in the notebook's folder
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    executed, output, log = folder / notebook.name, folder / "output", folder / "log"
    start, depends = time.time(), dependencies(notebook)
    print(f"figures: executing {notebook}", flush=True)
    try:
        execute(notebook, executed, output, log)
        if why := cut_short(notebook, executed):
            raise RuntimeError(f"the executed notebook is cut short: {why}")
        # From here on SIGINT and SIGTERM wait for the end: the moves are not cut short.
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        install(notebook, executed, output, stamp, start, depends)
        return 0
    except KeyboardInterrupt:
        print(f"figures: {notebook} interrupted (nothing changed)", file=sys.stderr)
        return 130
    except CellFailed as error:
        print(f"figures: {notebook} FAILED (nothing changed): {error}", file=sys.stderr)
        return 1
    except Exception:
        said = log.read_text() if log.is_file() else "(none: it failed before papermill ran)"
        print(f"figures: {notebook} FAILED (nothing changed); its log:\n{said}",
              file=sys.stderr)
        raise
    finally:
        stop_children()
        shutil.rmtree(folder, ignore_errors=True)


def main(argv: list[str]) -> int:
    command, *paths = argv
    if command == "run" and len(paths) == 2:
        return run(Path(paths[0]), Path(paths[1]))
    if command == "check":
        check([Path(p) for p in paths])
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
