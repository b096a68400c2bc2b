"""The README's claims table is the one data/claims.csv holds."""

import importlib.util

import pandas as pd
import pytest

from balking.claims import VERDICTS
from balking.figures import ROOT

spec = importlib.util.spec_from_file_location("readme", ROOT / "tools" / "readme.py")
readme = importlib.util.module_from_spec(spec)
spec.loader.exec_module(readme)


def test_the_readme_claims_table_matches_data_claims_csv():
    claims = pd.read_csv(ROOT / "data" / "claims.csv")
    text = (ROOT / "README.md").read_text()
    assert readme.updated(text, claims) == text, "run `make readme` after `make figures`"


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
        readme.updated("# no table here\n", pd.DataFrame())


def test_make_readme_writes_only_a_changed_table(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "claims.csv").write_bytes((ROOT / "data" / "claims.csv").read_bytes())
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
