"""The documentation keeps up with the repository: docs/data.md has a section for every
table in data/, and the relative links of the READMEs, CONTRIBUTING.md and docs/ lead to
files that exist."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", ROOT / "benchmarks" / "README.md", *DOCS]

PRODUCED = ("figures/", "data/")
"""Folders whose files `make figures` writes: a link into them is not checked here (a
table of data/ is checked against docs/data.md's sections instead)."""

LINK = re.compile(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)
CODE = re.compile(r"`[^`\n]*`")


def data_sections() -> set[str]:
    """The file names that the `### ` headings of docs/data.md name in backticks."""
    text = (ROOT / "docs" / "data.md").read_text(encoding="utf-8")
    headings = [line for line in text.splitlines() if line.startswith("### ")]
    return {name for line in headings for name in re.findall(r"`([^`]+)`", line)}


def test_every_data_table_has_a_section_in_the_codebook():
    tables = sorted(p.name for p in (ROOT / "data").glob("*.csv"))
    assert tables, "data/ holds no table"
    missing = [name for name in tables if name not in data_sections()]
    assert not missing, f"docs/data.md has no '### ' heading naming {missing}"


def links(page: Path) -> list[str]:
    """The link targets of a Markdown page, outside code blocks and code spans."""
    text = CODE.sub("", FENCE.sub("", page.read_text(encoding="utf-8")))
    return LINK.findall(text)


def repository_links(page: Path) -> list[tuple[str, str]]:
    """(link, path from the repository's root) of each relative link of `page` to a file:
    not a web address, a mail address or an anchor of the page itself."""
    out = []
    for link in links(page):
        if re.match(r"[a-z][a-z0-9+.-]*:", link, re.IGNORECASE) or link.startswith("#"):
            continue
        target = link.split("#", 1)[0].split("?", 1)[0]
        resolved = (page.parent / target).resolve()
        out.append((link, resolved.relative_to(ROOT).as_posix()
                    if resolved.is_relative_to(ROOT) else str(resolved)))
    return out


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_lead_to_files(page):
    broken = [(link, path) for link, path in repository_links(page)
              if not path.startswith(PRODUCED) and not (ROOT / path).exists()]
    assert not broken, f"{page.relative_to(ROOT)} links to missing files: {broken}"


def test_the_link_finder_sees_the_pages_links():
    """The checks above would pass on a finder that finds nothing."""
    found = {path for page in PAGES for _, path in repository_links(page)}
    assert {"docs/model.md", "docs/data.md", "docs/ambiguity-ledger.md", "LICENSE"} <= found


def anchors(page: Path) -> set[str]:
    """The anchors GitHub gives the headings of a Markdown page: lower case, punctuation
    dropped, spaces as hyphens."""
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    headings = re.findall(r"^#+ (.+)$", text, flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_links_to_a_heading_find_it(page):
    broken = []
    for link in links(page):
        if re.match(r"[a-z][a-z0-9+.-]*:", link, re.IGNORECASE) or "#" not in link:
            continue
        target, anchor = link.split("#", 1)
        target = (page.parent / target).resolve() if target else page
        if target.suffix == ".md" and anchor not in anchors(target):
            broken.append(link)
    assert not broken, f"{page.relative_to(ROOT)} links to missing headings: {broken}"


def test_anchors_are_github_s():
    assert {"the-papers-claims", "random-streams-and-common-random-numbers"} <= anchors(
        ROOT / "docs" / "model.md")
