"""Write the README's computed tables (`make readme`), if they changed.

Each table stands between the lines `<!-- NAME:start -->` and `<!-- NAME:end -->` and is
rendered from a table of `data/` (`BLOCKS`): the claims (`data/claims.csv`) and the
learning study's gaps (`data/learning-gaps.csv`). `tests/test_readme.py` fails when the
README differs from what this script would write.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent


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


def _reward_and_gap(row) -> str:
    """A learner's test reward ± its standard error, and (its gap to the reference)."""
    return f"{row.reward:.1f} ± {row.reward_sem:.1f} ({row.optimum - row.reward:.1f})"


def learning_markdown(gaps: pd.DataFrame) -> str:
    """The learning study's summary as Markdown: per problem and learner, the test reward
    and gap to the reference under the paper's rule and under the best rule found, and,
    on the queue-only problem, the gap of the best policy the learner's state can express
    (for TL, IL-O's: an upper bound). Of the rows of a problem and learner, the first is
    the paper's rule, the last the best rule found (as notebook 09 writes them)."""
    lines = ["| problem | learner | paper's rule, 4000 episodes: reward (gap) | best rule found "
             "| its reward (gap) | representation gap |",
             "| --- | --- | --- | --- | --- | --- |"]
    for (problem, learner), rows in gaps.groupby(["problem", "learner"], sort=False):
        paper, best = rows.iloc[0], rows.iloc[-1]
        represented = ("" if problem != "queue-only" else
                       f"{'at most ' if not bool(best.exact) else ''}{best.representation_gap:.2f}")
        lines.append(f"| {problem} | {learner} | {_reward_and_gap(paper)} | `{best.setting}`, "
                     f"{int(best.episodes)} episodes | {_reward_and_gap(best)} | {represented} |")
    return "\n".join(lines)


BLOCKS = {"claims": ("claims.csv", claims_markdown),
          "learning": ("learning-gaps.csv", learning_markdown)}
"""Each computed block of the README: the table of data/ it is rendered from, and how."""


def updated(readme: str, tables: dict[str, pd.DataFrame]) -> str:
    """`readme` with the text of each block of `tables` (by block name) rendered anew."""
    for name, table in tables.items():
        start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
        head, sep, rest = readme.partition(start)
        _, sep2, tail = rest.partition(end)
        if not sep or not sep2:
            raise ValueError(f"the README has no {start} ... {end} block")
        readme = f"{head}{start}\n{BLOCKS[name][1](table)}\n{end}{tail}"
    return readme


def tables() -> dict[str, pd.DataFrame]:
    """The tables of data/ that the README's blocks are rendered from."""
    return {name: pd.read_csv(ROOT / "data" / csv) for name, (csv, _) in BLOCKS.items()}


def main() -> None:
    """Rewrite README.md (through a temporary file) if a block differs from its table."""
    readme = ROOT / "README.md"
    current = readme.read_text()
    text = updated(current, tables())
    if text == current:
        return
    tmp = readme.with_name(".README.md.tmp")
    tmp.write_text(text)
    tmp.replace(readme)
    print(f"readme: rewrote the computed tables of {readme.name} from data/")


if __name__ == "__main__":
    sys.exit(main())
