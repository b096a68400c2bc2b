"""Every number in the numbered notebooks' markdown cells stands in their outputs.

The commentary that quotes results is written by code cells (`balking.report.notebook.prose`), so
nbval compares it with a fresh run. A number left in a plain markdown cell must be one the
notebook's outputs show, or one of the paper's constants in `PAPER`, so that a result that
changes cannot leave a stale number in the prose.
"""

import copy
import re

import nbformat
import pytest

from balking.store.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

PAPER = {"0.25", "0.27", "0.37", "0.17", "5", "20", "30", "2150", "4000", "68", "56", "40"}
"""The paper's constants the markdown may state: lam, mu and the two changed mu; 5 boats,
20 events an episode, 30 seeds and test episodes, the change at episode 2150, 4000
learning episodes; the headline figures 68, 56 and 40 %."""

CODE = re.compile(r"```.*?```|`[^`]*`", re.S)
LINK = re.compile(r"\]\([^)]*\)|<https?://[^>]*>")
JOINED = re.compile(r"\b[A-Za-z_]\w*(?:[-/]\w+)+")
"""Names that hold digits: E1-100, M/M/1/K, mu-lambda-stdev-rew."""
NUMBER = re.compile(r"(?<![\w.])[-−]?\d+(?:\.\d+)?(?!\w|\.\d)")


def numbers(text: str) -> list[str]:
    """The numbers written in `text`, outside code, links and names holding digits."""
    for pattern in (CODE, LINK, JOINED):
        text = pattern.sub(" ", text)
    return [n.replace("−", "-") for n in NUMBER.findall(text)]


def output_text(output) -> str:
    if output.get("output_type") == "stream":
        return output.get("text", "")
    data = output.get("data", {})
    return "\n".join(v if isinstance(v, str) else "".join(v)
                     for k, v in data.items() if k.startswith("text/"))


def unsupported(nb) -> list[tuple[int, str]]:
    """(cell index, number) for each number of a markdown cell that no output shows and
    that is not in PAPER."""
    shown = {n.replace("−", "-") for c in nb.cells if c.cell_type == "code"
             for o in c.get("outputs", []) for n in NUMBER.findall(output_text(o))}
    return [(i, n) for i, c in enumerate(nb.cells) if c.cell_type == "markdown"
            for n in numbers(c.source) if n not in shown | PAPER]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_number_in_the_markdown_stands_in_the_outputs(path):
    assert unsupported(nbformat.read(path, as_version=4)) == []


def test_numbers_are_read_outside_code_links_and_names():
    text = ("IL-O earns −131.6 ± 1.3 (E1-100, M/M/1/K, C8, 01_naor, x2) by episode 2150. "
            "`-p seeds 10\n-p episodes 5` [a](figures/curve.png) 40/6 and -0.5, 17–21 %")
    assert numbers(text) == ["-131.6", "1.3", "2150", "40", "6", "-0.5", "17", "21"]


def test_a_wrong_number_in_a_markdown_cell_is_caught():
    nb = nbformat.read(ROOT / "notebooks" / "03_test_phase.ipynb", as_version=4)
    assert unsupported(nb) == []
    stale = copy.deepcopy(nb)
    (first, *_) = [i for i, c in enumerate(stale.cells) if c.cell_type == "markdown"]
    stale.cells[first].source += "\n\nIL-O earns -131.6 ± 1.3 per episode, 9 % above IL-U."
    assert unsupported(stale) == [(first, "-131.6"), (first, "1.3"), (first, "9")]


def test_a_number_only_a_markdown_output_shows_is_supported():
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("The gain is 8.6 %, the paper's 56 %."),
        nbformat.v4.new_code_cell("prose(...)", outputs=[nbformat.v4.new_output(
            "execute_result", data={"text/markdown": "gain 8.6 %"}, execution_count=1)]),
    ])
    assert unsupported(nb) == []
    nb.cells[1].outputs[0].data["text/markdown"] = "gain 8.7 %"
    assert unsupported(nb) == [(0, "8.6")]
