"""The README's computed tables are those data/claims.csv and data/learning-gaps.csv hold."""

import importlib.util

import pandas as pd
import pytest

from balking.studies.claims import VERDICTS
from balking.store.paths import ROOT

spec = importlib.util.spec_from_file_location("readme", ROOT / "tools" / "readme.py")
readme = importlib.util.module_from_spec(spec)
spec.loader.exec_module(readme)


def test_the_readme_tables_match_data():
    text = (ROOT / "README.md").read_text()
    assert readme.updated(text, readme.tables()) == text, "run `make readme` after `make figures`"


def test_the_table_has_every_claim_under_both_readings():
    claims = pd.read_csv(ROOT / "data" / "claims.csv")
    assert len(claims) == 22
    assert set(claims.claim) == {f"C{i}" for i in range(1, 12)}
    assert set(claims.reading) == {"literal", "rates"}
    assert set(claims.verdict) <= set(VERDICTS)
    text = (ROOT / "README.md").read_text()
    for row in claims.itertuples():
        assert f"| {row.claim} | {row.statement} | {row.reading} |" in text


def test_the_table_shows_each_size_claims_ceiling_and_policy():
    claims = pd.DataFrame([
        {"claim": "C1", "statement": "s", "reading": "literal", "paper": 68.0,
         "measured": 17.26, "ci_low": 15.8, "ci_high": 18.6, "ceiling": 39.37,
         "ceiling_low": 36.7, "ceiling_high": 41.9, "ceiling_policy": "thresholds (4, -1, -1)",
         "verdict": "out of reach", "note": "a | b"},
        {"claim": "C11", "statement": "t", "reading": "rates", "paper": float("nan"),
         "measured": 79579.2, "ci_low": float("nan"), "ci_high": float("nan"),
         "ceiling": float("nan"), "ceiling_low": float("nan"), "ceiling_high": float("nan"),
         "ceiling_policy": float("nan"), "verdict": "not applicable", "note": "n"}])
    lines = readme.claims_markdown(claims).splitlines()
    assert lines[0].count("|") == lines[3].count("|") == lines[2].count("|") - 1 == 10
    assert lines[2] == ("| C1 | s | literal | 68 | 17.3 [15.8, 18.6] | 39.4 [36.7, 41.9] | "
                        "thresholds (4, -1, -1) | **out of reach** | a \\| b |")
    assert lines[3] == "| C11 | t | rates |  | 7.96e+04 |  |  | **not applicable** | n |"


def test_a_readme_without_markers_is_refused():
    with pytest.raises(ValueError, match="claims:start"):
        readme.updated("# no table here\n", {"claims": pd.DataFrame()})


def test_make_readme_writes_only_a_changed_table(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    for csv in ("claims.csv", "learning-gaps.csv"):
        (tmp_path / "data" / csv).write_bytes((ROOT / "data" / csv).read_bytes())
    current = (ROOT / "README.md").read_text()
    (tmp_path / "README.md").write_text(current)
    monkeypatch.setattr(readme, "ROOT", tmp_path)
    before = (tmp_path / "README.md").stat().st_mtime_ns
    readme.main()
    assert (tmp_path / "README.md").stat().st_mtime_ns == before
    stale = current.replace("| C1 | IL-O", "| C1 | old IL-O", 1)
    assert stale != current
    (tmp_path / "README.md").write_text(stale)
    readme.main()
    assert (tmp_path / "README.md").read_text() == current
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "data"]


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
