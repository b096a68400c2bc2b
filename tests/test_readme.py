"""The computed tables of the README and docs/ are those data/claims.csv and
data/learning-gaps.csv hold, and the README is one a newcomer reads in a few minutes."""

import importlib.util
import re

import pandas as pd
import pytest

from balking.studies.claims import VERDICTS
from balking.store.paths import ROOT

spec = importlib.util.spec_from_file_location("readme", ROOT / "tools" / "readme.py")
readme = importlib.util.module_from_spec(spec)
spec.loader.exec_module(readme)

README_WORDS = 2000
"""Most words the README may hold outside code blocks and comments (tables included)."""
COMMANDS_WITHIN = 40
"""Line of the README by which `make figures` and `make test` must both have come."""


@pytest.mark.parametrize("page", sorted(readme.PAGES))
def test_the_computed_tables_match_data(page):
    text = (ROOT / page).read_text()
    assert readme.updated(text, readme.tables(readme.PAGES[page])) == text, (
        "run `make readme` after `make figures`")


def test_the_tables_have_every_claim_under_both_readings():
    claims = pd.read_csv(ROOT / "data" / "claims.csv")
    assert len(claims) == 22
    assert set(claims.claim) == {f"C{i}" for i in range(1, 12)}
    assert set(claims.reading) == {"literal", "rates"}
    assert set(claims.verdict) <= set(VERDICTS)
    detail = (ROOT / "docs" / "claims.md").read_text()
    for row in claims.itertuples():
        assert f"| {row.claim} | {row.statement} | {row.reading} |" in detail
    summary = (ROOT / "README.md").read_text()
    for claim, rows in claims.groupby("claim"):
        line = next(li for li in summary.splitlines()
                    if li.startswith(f"| {claim} | {rows.statement.iloc[0]} |"))
        assert [f"**{v}**" in cell for v, cell in
                zip(rows.verdict, line.split(" | ")[2:])] == [True, True], line


def test_the_verdicts_give_each_size_claim_its_value_and_best_found():
    claims = pd.DataFrame([
        {"claim": "C1", "statement": "s", "reading": "literal", "paper": 68.0,
         "measured": 17.26, "ci_low": 15.8, "ci_high": 18.6, "ceiling": 39.37,
         "ceiling_low": 36.7, "ceiling_high": 41.9, "ceiling_policy": "p",
         "upper_bound": 41.35, "upper_bound_low": 41.35, "upper_bound_high": 41.35,
         "bound_method": "exact optimum", "verdict": "out of reach", "note": "n"},
        {"claim": "C1", "statement": "s", "reading": "rates", "paper": 68.0,
         "measured": 10.75, "ci_low": 8.62, "ci_high": 13.0, "ceiling": 39.37,
         "ceiling_low": 36.7, "ceiling_high": 41.9, "ceiling_policy": "p",
         "upper_bound": 41.35, "upper_bound_low": 41.35, "upper_bound_high": 41.35,
         "bound_method": "exact optimum", "verdict": "direction only", "note": "n"},
        {"claim": "C4", "statement": "a | b", "reading": "literal", "paper": float("nan"),
         "measured": 71.2, "ci_low": 68.0, "ci_high": 74.4, "ceiling": float("nan"),
         "ceiling_low": float("nan"), "ceiling_high": float("nan"),
         "ceiling_policy": float("nan"), "upper_bound": float("nan"),
         "upper_bound_low": float("nan"), "upper_bound_high": float("nan"),
         "bound_method": float("nan"), "verdict": "reproduced", "note": "n"}])
    lines = readme.verdicts_markdown(claims).splitlines()
    assert lines[0] == "| claim | the paper says | literal reading | rates reading |"
    assert lines[2] == ("| C1 | s | **out of reach**: 17.3 % [15.8, 18.6], best found 39.4 %, "
                        "bound 41.4 % | **direction only**: 10.8 % [8.62, 13], best found "
                        "39.4 %, bound 41.4 % |")
    assert lines[3] == "| C4 | a \\| b | **reproduced** |  |"


def prose(text: str) -> str:
    """`text` without its fenced code blocks and HTML comments."""
    text = re.sub(r"^(```|~~~).*?^\1", "", text, flags=re.S | re.M)
    return re.sub(r"<!--.*?-->", "", text, flags=re.S)


def test_the_readme_is_short_and_starts_with_the_two_commands():
    text = (ROOT / "README.md").read_text()
    words = len(prose(text).split())
    assert 500 < words <= README_WORDS, f"the README holds {words} words outside code"
    head = text.splitlines()[:COMMANDS_WITHIN]
    for command in ("make figures", "make test"):
        assert any(line.startswith(command) for line in head), command


def test_prose_drops_code_and_comments():
    assert prose("a b\n```sh\nc d e\n```\n<!-- f\ng -->h").split() == ["a", "b", "h"]


def test_the_table_shows_each_size_claims_ceiling_and_policy():
    claims = pd.DataFrame([
        {"claim": "C1", "statement": "s", "reading": "literal", "paper": 68.0,
         "measured": 17.26, "ci_low": 15.8, "ci_high": 18.6, "ceiling": 39.37,
         "ceiling_low": 36.7, "ceiling_high": 41.9, "ceiling_policy": "thresholds (4, -1, -1)",
         "upper_bound": 41.35, "upper_bound_low": 40.1, "upper_bound_high": 42.6,
         "bound_method": "exact optimum", "verdict": "out of reach", "note": "a | b"},
        {"claim": "C11", "statement": "t", "reading": "rates", "paper": float("nan"),
         "measured": 79579.2, "ci_low": float("nan"), "ci_high": float("nan"),
         "ceiling": float("nan"), "ceiling_low": float("nan"), "ceiling_high": float("nan"),
         "ceiling_policy": float("nan"), "upper_bound": float("nan"),
         "upper_bound_low": float("nan"), "upper_bound_high": float("nan"),
         "bound_method": float("nan"), "verdict": "not applicable", "note": "n"}])
    lines = readme.claims_markdown(claims).splitlines()
    assert lines[0].count("|") == lines[3].count("|") == lines[2].count("|") - 1 == 11
    assert "best found [95 % CI]" in lines[0] and "upper bound [95 % CI]" in lines[0]
    assert lines[2] == ("| C1 | s | literal | 68 | 17.3 [15.8, 18.6] | 39.4 [36.7, 41.9] | "
                        "thresholds (4, -1, -1) | 41.4 [40.1, 42.6] (exact optimum) | "
                        "**out of reach** | a \\| b |")
    assert lines[3] == "| C11 | t | rates |  | 7.96e+04 |  |  |  | **not applicable** | n |"


def test_a_page_without_markers_is_refused():
    with pytest.raises(ValueError, match="claims:start"):
        readme.updated("# no table here\n", {"claims": pd.DataFrame()})


def test_make_readme_writes_only_a_changed_table(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    for csv in {csv for csv, _ in readme.BLOCKS.values()}:
        (tmp_path / "data" / csv).write_bytes((ROOT / "data" / csv).read_bytes())
    current = {}
    for page in readme.PAGES:
        current[page] = (ROOT / page).read_text()
        (tmp_path / page).parent.mkdir(exist_ok=True)
        (tmp_path / page).write_text(current[page])
    monkeypatch.setattr(readme, "ROOT", tmp_path)
    before = {page: (tmp_path / page).stat().st_mtime_ns for page in readme.PAGES}
    readme.main()
    assert {page: (tmp_path / page).stat().st_mtime_ns for page in readme.PAGES} == before
    for page, old in (("README.md", "| C1 | IL-O"), ("docs/claims.md", "| C1 | IL-O"),
                      ("docs/learning.md", "| full | TL |")):
        stale = current[page].replace(old, f"{old} (stale)", 1)
        assert stale != current[page]
        (tmp_path / page).write_text(stale)
    readme.main()
    assert {page: (tmp_path / page).read_text() for page in readme.PAGES} == current
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "data", "docs"]
    assert sorted(p.name for p in (tmp_path / "docs").iterdir()) == ["claims.md", "learning.md"]


def test_the_learning_table_shows_the_paper_and_the_best_rule_of_each_learner():
    gaps = pd.DataFrame([
        {"learner": "IL-U", "setting": "paper", "episodes": 4000, "reward": -145.9,
         "reward_sem": 1.96, "optimum": -118.9, "representation_gap": 9.65, "exact": True,
         "problem": "queue-only"},
        {"learner": "IL-U", "setting": "visits-1", "episodes": 400000, "reward": -129.3,
         "reward_sem": 1.33, "optimum": -118.9, "representation_gap": 9.65, "exact": True,
         "problem": "queue-only"},
        {"learner": "TL", "setting": "paper", "episodes": 4000, "reward": -204.0,
         "reward_sem": 1.46, "optimum": -116.9, "representation_gap": float("nan"),
         "exact": float("nan"), "problem": "full"},
        {"learner": "TL", "setting": "gamma-0", "episodes": 100000, "reward": -168.3,
         "reward_sem": 1.43, "optimum": -116.9, "representation_gap": float("nan"),
         "exact": float("nan"), "problem": "full"}])
    lines = readme.learning_markdown(gaps).splitlines()
    assert lines[2] == ("| queue-only | IL-U | -145.9 ± 2.0 (27.0) | `visits-1`, 400000 episodes "
                        "| -129.3 ± 1.3 (10.4) | 9.65 |")
    assert lines[3] == ("| full | TL | -204.0 ± 1.5 (87.1) | `gamma-0`, 100000 episodes "
                        "| -168.3 ± 1.4 (51.4) |  |")
