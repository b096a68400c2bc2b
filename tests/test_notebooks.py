"""Checks of the committed notebooks, which nbval then re-executes and compares.

nbval passes a notebook that was never executed, so these tests (no kernel) require each
notebooks/NN_*.ipynb to hold the outputs of one full, clean papermill run at its default
parameters, and the figures and tables its source saves to exist in the repository (the
parameters' checks: tests/test_notebook_parameters.py).
"""

import re

import nbformat
import pytest

from balking.store.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
SAVED = re.compile(r"\bsave\(\s*\w+\s*,\s*[\"']([^\"']+)[\"']")
TABLED = re.compile(r"\bsave_table\(\s*[^,()]+,\s*[\"']([^\"']+)[\"']")


def tags(cell) -> list[str]:
    return cell.get("metadata", {}).get("tags", [])


def code_cells(nb) -> list:
    return [c for c in nb.cells if c.cell_type == "code"]


def has_text(output) -> bool:
    return output.get("output_type") == "stream" or "text/plain" in output.get("data", {})


@pytest.fixture(params=NOTEBOOKS, ids=lambda p: p.name)
def notebook(request):
    return request.param, nbformat.read(request.param, as_version=4)


def test_notebooks_exist():
    assert NOTEBOOKS, "no notebooks/NN_*.ipynb found"


def test_kernel_is_python3(notebook):
    _, nb = notebook
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


def test_one_parameters_cell_and_default_parameters(notebook):
    _, nb = notebook
    assert sum("parameters" in tags(c) for c in nb.cells) == 1
    injected = [i for i, c in enumerate(nb.cells) if "injected-parameters" in tags(c)]
    assert not injected, f"cells {injected} hold parameters injected by papermill"


def test_executed_once_in_order(notebook):
    _, nb = notebook
    counts = [c.get("execution_count") for c in code_cells(nb)]
    assert counts == list(range(1, len(counts) + 1)), f"execution counts {counts}"


def test_has_text_output(notebook):
    _, nb = notebook
    assert any(has_text(o) for c in code_cells(nb) for o in c.get("outputs", []))


def test_saved_figures_and_tables_exist(notebook):
    _, nb = notebook
    source = "\n".join(c.source for c in code_cells(nb))
    expected = [f"figures/{label}.{ext}" for label in SAVED.findall(source)
                for ext in ("png", "pdf")]
    expected += [f"data/{label}.csv" for label in SAVED.findall(source) + TABLED.findall(source)]
    missing = [path for path in expected if not (ROOT / path).is_file()]
    assert not missing, f"missing outputs: {missing}"
