"""Write the computed tables of the README and docs/ (`make readme`), if they changed.

Each table stands between the lines `<!-- NAME:start -->` and `<!-- NAME:end -->` of its
page (`PAGES`) and is rendered from a table of `data/` (`BLOCKS`): the claims' verdicts in
the README and the claims in detail in docs/claims.md (both from `data/claims.csv`), and
the learning study's gaps in docs/learning.md (`data/learning-gaps.csv`).
`tests/test_readme.py` fails when a page differs from what this script would write.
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
    """The claims table as Markdown: one row per claim and reading. The ceiling of a size
    claim is the best value found (what some policy reaches, so the model allows at least
    that much), the upper bound what no policy passes in expectation (with its method)."""
    lines = ["| claim | statement | reading | paper | measured [95 % CI] "
             "| best found [95 % CI] | best-found policy | upper bound [95 % CI] | verdict "
             "| note |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in claims.itertuples(index=False):
        bound = _interval(row.upper_bound, row.upper_bound_low, row.upper_bound_high)
        cells = [row.claim, row.statement, row.reading, _number(row.paper),
                 _interval(row.measured, row.ci_low, row.ci_high),
                 _interval(row.ceiling, row.ceiling_low, row.ceiling_high),
                 _text(row.ceiling_policy),
                 f"{bound} ({row.bound_method})" if bound else "", f"**{row.verdict}**",
                 row.note]
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


def _verdict(row) -> str:
    """A claim's verdict under one reading; for a size claim (a percentage), with its
    measured value, interval, best found value and upper bound."""
    verdict = f"**{row.verdict}**"
    if not _number(row.ceiling):
        return verdict
    ci = f" [{_number(row.ci_low)}, {_number(row.ci_high)}]" if _number(row.ci_low) else ""
    bound = f", bound {_number(row.upper_bound)} %" if _number(row.upper_bound) else ""
    return (f"{verdict}: {_number(row.measured)} %{ci}, best found "
            f"{_number(row.ceiling)} %{bound}")


def verdicts_markdown(claims: pd.DataFrame) -> str:
    """The claims' verdicts as Markdown: one row per claim, a column per reading (in the
    order of `claims`), the size claims with their measured value, best found value and
    upper bound."""
    readings = list(dict.fromkeys(claims.reading))
    lines = ["| claim | the paper says | " + " | ".join(f"{r} reading" for r in readings) + " |",
             "| --- | --- | " + " | ".join("---" for _ in readings) + " |"]
    for claim, rows in claims.groupby("claim", sort=False):
        by_reading = {row.reading: _verdict(row) for row in rows.itertuples(index=False)}
        cells = [claim, rows.statement.iloc[0], *(by_reading.get(r, "") for r in readings)]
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


BLOCKS = {"verdicts": ("claims.csv", verdicts_markdown),
          "claims": ("claims.csv", claims_markdown),
          "learning": ("learning-gaps.csv", learning_markdown)}
"""Each computed block: the table of data/ it is rendered from, and how."""

PAGES = {"README.md": ("verdicts",), "docs/claims.md": ("claims",),
         "docs/learning.md": ("learning",)}
"""The blocks of each page, by its path from the repository's root."""


def updated(text: str, tables: dict[str, pd.DataFrame]) -> str:
    """`text` with the text of each block of `tables` (by block name) rendered anew."""
    for name, table in tables.items():
        start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
        head, sep, rest = text.partition(start)
        _, sep2, tail = rest.partition(end)
        if not sep or not sep2:
            raise ValueError(f"the page has no {start} ... {end} block")
        text = f"{head}{start}\n{BLOCKS[name][1](table)}\n{end}{tail}"
    return text


def tables(names) -> dict[str, pd.DataFrame]:
    """The tables of data/ that the blocks `names` are rendered from, by block name."""
    return {name: pd.read_csv(ROOT / "data" / BLOCKS[name][0]) for name in names}


def main() -> None:
    """Rewrite each page of `PAGES` (through a temporary file) if a block differs from
    its table."""
    for page, names in PAGES.items():
        path = ROOT / page
        current = path.read_text()
        text = updated(current, tables(names))
        if text == current:
            continue
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
        print(f"readme: rewrote the computed tables of {page} from data/")


if __name__ == "__main__":
    sys.exit(main())
