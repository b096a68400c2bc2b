"""Write the README's claims table from data/claims.csv (`make readme`), if it changed.

The table stands between the lines `<!-- claims:start -->` and `<!-- claims:end -->`;
`tests/test_readme.py` fails when it differs from what this script would write.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
START, END = "<!-- claims:start -->", "<!-- claims:end -->"


def _number(x) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def _interval(point, low, high) -> str:
    """`point [low, high]`, or `point` alone without an interval, or nothing."""
    ci = f" [{_number(low)}, {_number(high)}]" if _number(low) else ""
    return f"{_number(point)}{ci}"


def _text(x) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else str(x)


def claims_markdown(claims: pd.DataFrame) -> str:
    """The claims table as Markdown: one row per claim and reading."""
    lines = ["| claim | statement | reading | paper | measured [95 % CI] | ceiling [95 % CI] "
             "| ceiling policy | verdict | note |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in claims.itertuples(index=False):
        cells = [row.claim, row.statement, row.reading, _number(row.paper),
                 _interval(row.measured, row.ci_low, row.ci_high),
                 _interval(row.ceiling, row.ceiling_low, row.ceiling_high),
                 _text(row.ceiling_policy), f"**{row.verdict}**", row.note]
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


def updated(readme: str, claims: pd.DataFrame) -> str:
    """`readme` with the text between the claims markers replaced by the table."""
    head, sep, rest = readme.partition(START)
    _, sep2, tail = rest.partition(END)
    if not sep or not sep2:
        raise ValueError(f"the README has no {START} ... {END} block")
    return f"{head}{START}\n{claims_markdown(claims)}\n{END}{tail}"


def main() -> None:
    """Rewrite README.md (through a temporary file) if its table differs from the CSV."""
    readme = ROOT / "README.md"
    current = readme.read_text()
    text = updated(current, pd.read_csv(ROOT / "data" / "claims.csv"))
    if text == current:
        return
    tmp = readme.with_name(".README.md.tmp")
    tmp.write_text(text)
    tmp.replace(readme)
    print(f"readme: rewrote the claims table of {readme.name} from data/claims.csv")


if __name__ == "__main__":
    sys.exit(main())
