"""The committed outputs checked: a manifest of their digests, and a run's outputs compared
with them.

`outputs.py manifest` writes `data/MANIFEST.sha256`: one line `<sha256>  <path>` for every
file of figures/ and data/ (data/cache/ included, the manifest itself not), in the order
of their paths, in the format `sha256sum -c` reads. `make figures` writes it last, only
if it changed; tests/test_outputs.py checks the files against it, so that a file of
figures/ or data/ edited by hand fails the tests at once.

`outputs.py compare FOLDER` compares every table and figure that a run wrote to
`FOLDER/figures` and `FOLDER/data` (the notebooks nbval runs in `make test`, whose
`$BALKING_OUTPUT` is FOLDER) with the committed one of the same name: a table (.csv, and
the gzip'd CSV and JSON files of data/cache/) must hold the same rows as written, a
figure the same bytes. Left out of the comparison, by name, is what is measured rather
than computed (`MEASURED`). It prints, for each file that differs, its name and the first
differing row or byte (and the files with no committed counterpart), and exits 1 if any
does.
"""

from __future__ import annotations

import csv
import gzip
import hashlib
import io
import sys
from fnmatch import fnmatch
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("figures", "data")
MANIFEST = Path("data") / "MANIFEST.sha256"

MEASURED = {"data/learning-study.csv": ("seconds",),
            "data/cache/learning-study-*-tests.csv.gz": ("seconds",)}
"""Columns measured rather than computed, by file (a pattern): the learning study's wall
seconds of training, which no run repeats to the bit. They are left out of `compare`."""

SHOWN = 160
"""Characters of a differing row shown."""


def outputs(root: Path) -> list[str]:
    """The files of figures/ and data/ under `root` (paths relative to it, sorted), the
    manifest and hidden files left out."""
    found = [p for folder in FOLDERS for p in (root / folder).rglob("*")
             if p.is_file() and not p.name.startswith(".")]
    return sorted(name for name in (p.relative_to(root).as_posix() for p in found)
                  if name != MANIFEST.as_posix())


def manifest_text(root: Path = ROOT) -> str:
    """The manifest of the outputs under `root`, as `manifest` writes it."""
    return "".join(f"{hashlib.sha256((root / name).read_bytes()).hexdigest()}  {name}\n"
                   for name in outputs(root))


def read_manifest(root: Path = ROOT) -> dict[str, str]:
    """The manifest under `root`: path to sha256."""
    listed = {}
    for line in (root / MANIFEST).read_text().splitlines():
        digest, name = line.split("  ", 1)
        listed[name] = digest
    return listed


def manifest_differences(root: Path = ROOT) -> list[str]:
    """Each file under `root` that its manifest does not list as it is, in words."""
    listed = read_manifest(root)
    present = outputs(root)
    said = [f"{name}: not in {MANIFEST}" for name in present if name not in listed]
    said += [f"{name}: listed in {MANIFEST} but missing" for name in listed
             if name not in present]
    said += [f"{name}: its sha256 is not the one {MANIFEST} lists" for name in present
             if name in listed
             and hashlib.sha256((root / name).read_bytes()).hexdigest() != listed[name]]
    return said


def write_manifest(root: Path = ROOT) -> bool:
    """Write the manifest under `root` if it changed; whether it was written."""
    text, path = manifest_text(root), root / MANIFEST
    if path.is_file() and path.read_text() == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return True


def _rows(name: str, data: bytes) -> list[str]:
    """The rows of the table `name` holding `data`, its measured columns left out."""
    text = (gzip.decompress(data) if name.endswith(".gz") else data).decode()
    rows = text.splitlines()
    left_out = [c for pattern, columns in MEASURED.items() if fnmatch(name, pattern)
                for c in columns]
    if not left_out or not rows:
        return rows
    table = list(csv.reader(io.StringIO(text)))
    keep = [i for i, column in enumerate(table[0]) if column not in left_out]
    return [",".join(row[i] for i in keep if i < len(row)) for row in table]


def _clip(row: str) -> str:
    return row if len(row) <= SHOWN else row[:SHOWN] + "..."


def difference(name: str, made: bytes, committed: bytes) -> str | None:
    """How the output `name` a run made differs from the committed one, or None."""
    if name.endswith((".csv", ".csv.gz", ".json")):
        ours, theirs = _rows(name, made), _rows(name, committed)
        for i, (a, b) in enumerate(zip(ours, theirs), start=1):
            if a != b:
                return f"row {i} differs: made {_clip(a)!r}, committed {_clip(b)!r}"
        if len(ours) != len(theirs):
            return f"made {len(ours)} rows, committed {len(theirs)}"
        return None
    if made == committed:
        return None
    first = next((i for i, (a, b) in enumerate(zip(made, committed)) if a != b),
                 min(len(made), len(committed)))
    return (f"byte {first} differs (made {len(made)} bytes, committed {len(committed)}): "
            f"{made[first:first + 1]!r} against {committed[first:first + 1]!r}")


def compare(folder: Path, root: Path = ROOT) -> list[str]:
    """Each output under `folder` that is not the committed one under `root`, in words."""
    said = []
    for name in outputs(folder):
        committed = root / name
        if not committed.is_file():
            said.append(f"{name}: written by the run, but not committed (run make figures)")
            continue
        why = difference(name, (folder / name).read_bytes(), committed.read_bytes())
        if why:
            said.append(f"{name}: {why}")
    return said


def main(argv: list[str]) -> int:
    if argv == ["manifest"]:
        if write_manifest():
            print(f"figures: wrote {MANIFEST}")
        return 0
    if len(argv) == 2 and argv[0] == "compare":
        folder = Path(argv[1])
        compared = outputs(folder)
        said = compare(folder)
        for line in said:
            print(f"outputs: {line}", file=sys.stderr)
        print(f"outputs: {len(compared)} files the notebooks wrote compared with the committed "
              f"figures/ and data/: {len(said) or 'none'} differ"
              + (" (make figures makes the committed ones again)" if said else ""))
        return 1 if said else 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
