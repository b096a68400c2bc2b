"""The package's docstrings are written to be read by `help()` as well: there `|z|` is an
absolute value, while reStructuredText would read it as a substitution that no page
defines. Before numpydoc and autodoc read a docstring, every bar outside an inline literal
(double backquotes) is escaped, so that it is printed as written."""

from __future__ import annotations

import re

LITERAL = re.compile(r"(``.+?``)")


def escape_bars(line: str) -> str:
    """`line` with each `|` outside a ``literal`` escaped."""
    parts = LITERAL.split(line)
    return "".join(part if i % 2 else part.replace("|", "\\|") for i, part in enumerate(parts))


def on_docstring(app, what, name, obj, options, lines: list[str]) -> None:
    """autodoc's hook: escape the bars of the docstring `lines` of `name` in place."""
    lines[:] = [escape_bars(line) for line in lines]


def setup(app):
    """Register the hook before numpydoc's (which runs at the default priority, 500)."""
    app.connect("autodoc-process-docstring", on_docstring, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
