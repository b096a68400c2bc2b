"""The book's math as MathML, converted from its LaTeX when the book is built (by
latex2mathml): the browser lays MathML out itself, so the pages need no MathJax, which
would come from a network address, and nothing runs to show an equation."""

from __future__ import annotations

from docutils import nodes
from latex2mathml.converter import convert


def visit_inline(self, node) -> None:
    """Write an inline formula (`$...$` in the notebooks' prose) as inline MathML."""
    self.body.append(convert(node.astext()))
    raise nodes.SkipNode


def visit_block(self, node) -> None:
    """Write a displayed formula (`$$...$$`) as block MathML."""
    self.body.append(f'<div class="math">{convert(node.astext(), display="block")}</div>')
    raise nodes.SkipNode


def setup(app):
    """Register the renderer, chosen by `html_math_renderer = "mathml"`."""
    app.add_html_math_renderer("mathml", (visit_inline, None), (visit_block, None))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
