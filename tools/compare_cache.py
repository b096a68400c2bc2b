"""Compare the study tables of data/cache/ in the work tree with those of a git revision.

    python tools/compare_cache.py [REV]        (REV: HEAD if not given)

A study's tables are kept under a digest of its inputs and of the package's source
(`balking.store.cache.stored`), so a change of the code recomputes them under a new name.
For each study and table whose files changed, this reads the new table and every table of
the same study and name at REV, and says which one it equals to the last bit (wall-time
columns, `seconds`, left out), or how it differs from each. Exits 1 if some new table
equals none of the old ones.
"""

from __future__ import annotations

import gzip
import io
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
CACHE = "data/cache"
WALL_TIME = ("seconds",)
NAME = re.compile(r"^(?P<study>.+?)-(?P<digest>[0-9a-f]{16})-(?P<table>[a-z_0-9]+)\.csv\.gz$")


def tables(paths) -> dict[tuple[str, str], dict[str, str]]:
    """{(study, table): {digest: path}} for the table files among `paths`."""
    out: dict[tuple[str, str], dict[str, str]] = {}
    for path in paths:
        m = NAME.match(Path(path).name)
        if m:
            out.setdefault((m["study"], m["table"]), {})[m["digest"]] = path
    return out


def read_at(rev: str, path: str) -> pd.DataFrame:
    blob = subprocess.run(["git", "show", f"{rev}:{path}"], cwd=ROOT, check=True,
                          capture_output=True).stdout
    return pd.read_csv(io.BytesIO(gzip.decompress(blob)))


def difference(old: pd.DataFrame, new: pd.DataFrame) -> str | None:
    """None if the frames are equal to the last bit but for wall times, else how they differ."""
    keep = [c for c in old.columns if c not in WALL_TIME]
    if list(old.columns) != list(new.columns):
        return f"columns {list(old.columns)} != {list(new.columns)}"
    try:
        pd.testing.assert_frame_equal(old[keep], new[keep], check_exact=True)
    except AssertionError as error:
        return " ".join(str(error).split())[:300]
    return None


def main(argv: list[str]) -> int:
    rev = argv[0] if argv else "HEAD"
    listed = subprocess.run(["git", "ls-tree", "-r", "--name-only", rev, CACHE], cwd=ROOT,
                            check=True, capture_output=True, text=True).stdout.split()
    before = tables(listed)
    after = tables(str(p.relative_to(ROOT)) for p in sorted((ROOT / CACHE).glob("*.csv.gz")))
    unmatched = 0
    for key in sorted(set(before) | set(after)):
        old, new = before.get(key, {}), after.get(key, {})
        added = {d: p for d, p in new.items() if d not in old}
        if not added:
            continue
        gone = {d: read_at(rev, p) for d, p in old.items() if d not in new}
        for digest, path in added.items():
            frame = pd.read_csv(ROOT / path)
            found = {d: difference(f, frame) for d, f in gone.items()}
            equal = [d for d, why in found.items() if why is None]
            if equal:
                print(f"{key[0]} {key[1]} {digest}: equal to {equal[0]} at {rev} "
                      f"({len(frame)} rows)")
            else:
                unmatched += 1
                print(f"{key[0]} {key[1]} {digest}: equal to no table at {rev}: "
                      + ("; ".join(f"{d}: {why}" for d, why in found.items()) or "new study"))
    return 1 if unmatched else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
