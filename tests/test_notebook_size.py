"""The numbered notebooks call and plot: their computations live in tested package
functions, so each holds at most `MAX_LINES` lines of code and `MAX_FUNCTIONS` helpers of
its own (plots, printing)."""

import ast

import nbformat
import pytest

from balking.store.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

MAX_LINES = 250
"""Most lines of code cells a notebook may hold."""

MAX_FUNCTIONS = 5
"""Most functions a notebook may define."""


def code_of(path) -> list[str]:
    return [c.source for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_a_notebook_calls_and_plots(path):
    cells = code_of(path)
    lines = sum(len(source.splitlines()) for source in cells)
    functions = [node.name for source in cells for node in ast.walk(ast.parse(source))
                 if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))]
    assert lines <= MAX_LINES, f"{path.name}: {lines} lines of code"
    assert len(functions) <= MAX_FUNCTIONS, f"{path.name} defines {functions}"


def test_the_notebooks_are_found():
    assert len(NOTEBOOKS) == 10
