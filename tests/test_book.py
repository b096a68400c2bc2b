"""The book (`make book`): its tables of contents take every document and notebook, its
packages are pinned, and, built with warnings as errors, it shows in a real browser.

The browser test builds the book into a temporary folder and opens every page in headless
Chromium (tests/browser.py): no console error, every image displayed, every internal link
and anchor found, nothing fetched from the network, the notebooks' formulas as MathML. It
skips only where Chromium is not installed (`apt-get install chromium`; .ci/run installs
it).
"""

from __future__ import annotations

import fnmatch
import importlib
import inspect
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
VENV = Path(sys.prefix)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from browser import read_book  # noqa: E402
from test_api_docs import MODULES, assignment_doc, plain, public_names  # noqa: E402

TOCTREE = re.compile(r"^```\{toctree\}\n(.*?)^```", re.MULTILINE | re.DOTALL)
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)$")


def chromium() -> Path | None:
    """The system's Chromium, if installed."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    return Path(found) if found else None


def toctree_entries(text: str) -> list[str]:
    """The entries (documents or glob patterns, from the source root) of the toctrees of
    a MyST page."""
    return [line.strip().lstrip("/") for block in TOCTREE.findall(text)
            for line in block.splitlines() if line.strip() and not line.startswith(":")]


def outside_toctree(entries: list[str], documents: list[str]) -> list[str]:
    """The documents (paths from the root, without suffix) that no entry takes."""
    return [d for d in documents if not any(fnmatch.fnmatchcase(d, e) for e in entries)]


def reference_names(module) -> list[str]:
    """The full names that the API reference page of `module` must document: its public
    functions and classes defined there, and the public constants whose assignment a
    docstring follows (a constant without one is left out by autodoc)."""
    names = []
    for name in public_names(module):
        obj = getattr(module, name)
        if inspect.isclass(obj) or inspect.isfunction(plain(obj)):
            if getattr(obj, "__module__", None) == module.__name__:
                names.append(f"{module.__name__}.{name}")
        elif assignment_doc(module, name):
            names.append(f"{module.__name__}.{name}")
    return names


def book_documents() -> list[str]:
    """The documents and the numbered notebooks the book must hold, without suffix."""
    paths = [*(ROOT / "docs").glob("*.md"), *(ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")]
    return sorted(p.relative_to(ROOT).with_suffix("").as_posix() for p in paths)


def test_every_document_and_notebook_is_in_the_books_toctree():
    entries = toctree_entries((BOOK / "index.md").read_text(encoding="utf-8"))
    documents = book_documents()
    assert "docs/model" in documents and "notebooks/05_claims" in documents
    missing = outside_toctree(entries, documents)
    assert not missing, f"book/index.md's toctrees do not take {missing}"


def test_the_toctree_check_finds_a_missing_document():
    """A document that no entry takes is reported (the check above can fail)."""
    text = "```{toctree}\n:glob:\n\n/notebooks/[0-9][0-9]_*\n/docs/model\n```\n"
    assert toctree_entries(text) == ["notebooks/[0-9][0-9]_*", "docs/model"]
    assert outside_toctree(toctree_entries(text), ["docs/model", "docs/data",
                                                   "notebooks/01_naor_analysis"]) == ["docs/data"]


def test_the_books_packages_are_pinned_and_add_to_the_environment():
    pins = {}
    for line in (BOOK / "requirements.txt").read_text(encoding="utf-8").splitlines():
        if line and not line.startswith("#"):
            match = PIN.match(line)
            assert match, f"book/requirements.txt: not a pin name==version: {line!r}"
            pins[match.group(1).lower()] = match.group(2)
    environment = {PIN.match(line).group(1).lower() for line in
                   (ROOT / "environment.txt").read_text(encoding="utf-8").splitlines()
                   if PIN.match(line)}
    extra = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))[
        "project"]["optional-dependencies"]["docs"]
    direct = {re.match(r"[A-Za-z0-9._-]+", r).group(0).lower() for r in extra}
    assert {"sphinx", "myst-nb", "sphinx-book-theme", "numpydoc", "latex2mathml",
            "playwright"} <= direct
    assert direct <= set(pins), f"the docs extra names {direct - set(pins)}, not pinned"
    assert not set(pins) & environment, (
        f"book/requirements.txt pins again what environment.txt pins: {set(pins) & environment}")


@pytest.fixture(scope="module")
def built_book(tmp_path_factory) -> Path:
    """The book, built by `make book` into a temporary folder with the running venv (make
    is told the venv is up to date: it never rebuilds it under the tests)."""
    out = tmp_path_factory.mktemp("book") / "html"
    stamps = [f"-o{VENV / '.installed'}", f"-o{VENV / '.book-installed'}"]
    result = subprocess.run(["make", "--no-print-directory", *stamps, "book", f"VENV={VENV}",
                             f"BOOK_DIR={out}"], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, f"make book failed:\n{result.stdout}\n{result.stderr}"
    assert not re.search(r"WARNING|ERROR", result.stderr), result.stderr
    return out


@pytest.mark.slow
def test_the_book_builds_without_a_warning_and_documents_every_public_name(built_book):
    """Every module has its page in the API reference, and every public function, class
    and documented constant (of the public names that tests/test_api_docs.py reads and
    docs/api.md lists) its entry on its module's page."""
    missing = []
    for module_name in ["balking", *MODULES]:
        page = built_book / "book" / "_generated" / f"{module_name}.html"
        if not page.is_file():
            missing.append(f"{module_name}: no page")
            continue
        anchors = set(re.findall(r'id="([^"]+)"', page.read_text(encoding="utf-8")))
        module = importlib.import_module(module_name)
        if module_name != "balking":
            missing += [name for name in reference_names(module) if name not in anchors]
    assert not missing, f"the API reference lacks {missing}"


@pytest.mark.slow
def test_the_book_shows_in_a_browser(built_book, tmp_path):
    browser = chromium()
    if browser is None:
        pytest.skip("Chromium is not installed (apt-get install chromium): "
                    "the book is not opened in a browser")
    book = read_book(built_book, browser, tmp_path / "profile")
    assert not book.problems, "\n".join(book.problems)
    landing = book.pages[built_book / "book" / "index.html"]
    assert all(f"C{i}" in landing.text for i in range(1, 12)), "no verdict table"
    assert "out of reach" in landing.text and "reproduced" in landing.text
    assert any(src.endswith("/claims.png") and width > 0 for src, width in landing.images)
    naor = book.pages[built_book / "notebooks" / "01_naor_analysis.html"]
    assert naor.formulas > 10 and "\\lfloor" not in naor.text, "its formulas are not MathML"
    shown = {p.relative_to(built_book).as_posix() for p in book.pages}
    pages = {f"{d}.html" for d in book_documents()} | {"book/reference.html"}
    pages |= {f"book/_generated/{m}.html" for m in ["balking", *MODULES]}
    assert pages <= shown, f"pages not reached from the landing page: {sorted(pages - shown)}"


FAULTY_SITE = {
    "index.html": '<a href="good.html">good</a> <a href="gone.html">gone</a>'
                  ' <a href="good.html#nowhere">nowhere</a> <a href="good.html#here">here</a>'
                  ' <a href="https://example.org/">out, not fetched</a>',
    "good.html": '<p id="here">here</p><img src="missing.png" alt="missing">'
                 '<img src="http://example.invalid/remote.png" alt="remote">'
                 '<script>undefined_function();</script>',
}
"""A small site with one fault of each kind the browser check must report."""


@pytest.mark.slow
def test_the_browser_check_finds_what_is_wrong(tmp_path):
    browser = chromium()
    if browser is None:
        pytest.skip("Chromium is not installed (apt-get install chromium): "
                    "the check is not tried in a browser")
    site = tmp_path / "site"
    site.mkdir()
    for name, body in FAULTY_SITE.items():
        (site / name).write_text(f"<!DOCTYPE html><html><body>{body}</body></html>")
    problems = "\n".join(read_book(site, browser, tmp_path / "profile").problems)
    for expected in ("index.html: link to a missing file: ", "gone.html",
                     "index.html: link to a missing anchor: good.html#nowhere",
                     "good.html: image not shown: ", "missing.png",
                     "good.html: console: uncaught: ", "undefined_function",
                     "fetched from the network: http://example.invalid/remote.png"):
        assert expected in problems, f"not reported: {expected!r}\n{problems}"
    assert "#here" not in problems and "example.org" not in problems
