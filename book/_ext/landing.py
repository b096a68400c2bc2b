"""The book's landing page takes the verdict table from data/claims.csv at build time.

`book/index.md` holds an empty `<!-- verdicts:start -->` ... `<!-- verdicts:end -->` block;
when Sphinx reads the page, the block is filled by the README's own renderer
(`tools/readme.py`), so the two tables are the same and neither is copied by hand.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def readme_tools():
    """The module tools/readme.py (tools/ is not a package)."""
    spec = importlib.util.spec_from_file_location("balking_readme_tools",
                                                  ROOT / "tools" / "readme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fill_verdicts(app, docname: str, source: list[str]) -> None:
    """Fill the verdicts block of the landing page (`docname` the root document) from
    data/claims.csv."""
    if docname != app.config.root_doc:
        return
    tools = readme_tools()
    source[0] = tools.updated(source[0], tools.tables(["verdicts"]))


def setup(app):
    """Register the handler that fills the landing page's verdict table."""
    app.connect("source-read", fill_verdicts)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
