"""The notebooks' parameters: what papermill sees, and the checks that stop a bad run.

The rules of `balking.report.notebook` are tested directly; then every notebook runs with a bad
value of each of its parameters (several at once where they are independent) and must stop
in the cell after its parameters, naming each one, before writing anything: under papermill
in a kernel for a notebook's first run of bad values, and its cells as papermill
parameterizes them, in this process, for the others.
"""

import ast
import io
import math
import re
import tokenize

import nbformat
import papermill
import pytest
from papermill.parameterize import parameterize_notebook

from balking import Scenario
from balking.store.paths import ROOT
from balking.report.notebook import (check, check_parameters, each, field, integer, real,
                              record_defaults)

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def parameters_cell(path) -> tuple[int, str]:
    nb = nbformat.read(path, as_version=4)
    (index,) = [i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", [])]
    return index, nb.cells[index].source


def declared(source: str) -> list[dict]:
    """The annotated assignments of a parameters cell, read with ast and tokenize."""
    comments = {t.start[0]: t.string.lstrip("#").strip()
                for t in tokenize.generate_tokens(io.StringIO(source).readline)
                if t.type == tokenize.COMMENT}
    return [{"name": node.target.id, "inferred_type_name": ast.unparse(node.annotation),
             "default": ast.get_source_segment(source, node.value),
             "help": comments.get(node.lineno, "")}
            for node in ast.parse(source).body if isinstance(node, ast.AnnAssign)]


# --- what papermill sees ---

@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_papermill_lists_exactly_the_parameters_cell(path):
    _, source = parameters_cell(path)
    expected = declared(source)
    assert expected, "the parameters cell declares no annotated parameter"
    assert list(papermill.inspect_notebook(path).values()) == expected
    assert all(p["help"] for p in expected), "every parameter needs a comment"


def test_the_defaults_snapshot_is_not_a_parameter():
    source = "from x import f\n\nseeds: int = 30  # runs\n\nrecord_defaults(namespace=globals())\n"
    assert declared(source) == [{"name": "seeds", "inferred_type_name": "int",
                                 "default": "30", "help": "runs"}]


# --- the rules ---

def namespace(**injected) -> dict:
    ns = {}
    exec("rate: float = 0.5\ncount: int = 3\nnames: list = ['literal']\nword: str = 'a'\n", ns)
    record_defaults(ns)
    ns.update(injected)
    return ns


def scenario_says(field: str, value) -> str:
    """The Scenario's own message for `field` set to `value`."""
    with pytest.raises(ValueError) as error:
        Scenario(**{field: value})
    return str(error.value)


def problems(error) -> list[str]:
    lines = str(error.value).splitlines()
    return lines[1:] if len(lines) > 1 else lines


def test_defaults_pass_and_come_back():
    assert check_parameters(namespace(), count=integer(1), rate=real(0, 1)) == {
        "rate": 0.5, "count": 3, "names": ["literal"], "word": "a"}


def test_every_problem_is_named_in_one_error():
    with pytest.raises(ValueError) as error:
        check_parameters(namespace(count=0, rate=True, names=["x"], typo=1),
                         count=integer(1), rate=real(0), names=each(field("reading")))
    assert problems(error) == [
        "unknown parameter(s) ['typo']; this notebook's parameters are "
        "['count', 'names', 'rate', 'word']",
        "rate must be of type float like its default 0.5, got True",
        "count must be an integer >= 1, got 0",
        "names[0]" + scenario_says("reading", "x").removeprefix("reading")
        + " (it sets Scenario.reading)",
    ]


def test_an_int_may_replace_a_float_but_not_a_bool_an_int():
    assert check_parameters(namespace(rate=1))["rate"] == 1
    with pytest.raises(ValueError, match="count must be of type int"):
        check_parameters(namespace(count=False))


@pytest.mark.parametrize("rule, value, message", [
    (integer(1, 9), 10, "x must be an integer in [1, 9], got 10"),
    (integer(2), 1.5, "x must be an integer >= 2, got 1.5"),
    (real(0, open_low=True, open_high=True), 0, "x must be a number in (0, inf), got 0"),
    (real(0, open_high=True), math.inf, "x must be a number in [0, inf), got inf"),
    (real(0, 1, open_high=True), 1.0, "x must be a number in [0, 1), got 1.0"),
    (real(0, 1), math.nan, "x must be a number in [0, 1], got nan"),
    (real(0, 1), "0.5", "x must be a number in [0, 1], got '0.5'"),
    (each(integer(1)), [], "x must list at least 1 value(s), got []"),
    (each(integer(1)), [2, 2], "x must list distinct values, got [2, 2]"),
    (each(integer(1), including=[4]), [2], "x must include [4], got [2]"),
    (each(integer(1)), [1, 0], "x[1] must be an integer >= 1, got 0"),
])
def test_a_rule_names_the_parameter_and_what_it_allows(rule, value, message):
    with pytest.raises(ValueError) as error:
        check({"x": value}, x=rule)
    assert str(error.value) == message


def test_a_scenario_field_rule_gives_the_scenario_message_under_the_parameter_name():
    said = scenario_says("episode_events", 0)
    assert said.startswith("episode_events must be ")
    with pytest.raises(ValueError) as error:
        check({"sim_events": 0}, sim_events=field("episode_events"))
    assert str(error.value) == ("sim_events" + said.removeprefix("episode_events")
                                + " (it sets Scenario.episode_events)")


def test_a_notebook_without_the_snapshot_or_with_a_rule_for_no_parameter_is_refused():
    with pytest.raises(RuntimeError, match="record_defaults"):
        check_parameters({"seeds": 3})
    with pytest.raises(RuntimeError, match="rules for \\['seed'\\]"):
        check_parameters(namespace(), seed=integer(1))


# --- every notebook, bad values of every parameter ---

BAD = {  # per notebook, runs of bad values: each run's values fail together
    "01_naor_analysis": [
        {"lam": -0.25, "mu": 0, "rc_max": math.inf, "rc_points": 1, "k_max": 0,
         "sim_k_max": 0, "sim_events": 0, "sim_seeds": 1, "reading": "both", "episodes": 0,
         "seeds": 0, "episods": 3},
    ],
    "02_learning_phase": [
        {"seeds": 0, "episodes": 1, "mu_after": [-1], "e1_after": [1.5], "reading": "rate"},
        {"window": 4001, "change_at": 4000, "print_every": 0, "last": 5000},
    ],
    "03_test_phase": [
        {"reading": "x", "task_time": 0, "repair_factor": math.inf, "nq_counts": "all",
         "seeds": "ten", "episodes": 0, "test_episodes": 0},
    ],
    "04_noise": [
        {"reading": "", "task_time": -1.0, "repair_factor": True, "nq_counts": "x",
         "seeds": 0, "episodes": -5, "test_episodes": 0, "noise_levels": [0.2, 1.0]},
    ],
    "05_claims": [
        {"readings": [], "task_time": -1, "repair_factor": 0, "nq_counts": "x", "seeds": 1,
         "episodes": 199, "test_episodes": 0, "mu_after": [0.3, 0.3], "e1_after": [-0.1],
         "noise_levels": [0.5], "search_seeds": 0, "search_episodes": 0},
        {"change_at": 3950},
        {"seeds": 1001},
    ],
    "08_landscape": [
        {"readings": ["both"], "event_processes": [], "repair_factors": [0.0],
         "nq_counts_values": ["x"], "metrics": ["team_reward"], "seeds": 1, "episodes": 0,
         "test_episodes": 0, "search_seeds": 0, "search_episodes": 0,
         "choice_readings": ["rates", "rates"], "noise": 0.6},
    ],
    "06_sensitivity": [
        {"readings": ["literal", "literal"], "task_times": [-1], "repair_factors": [],
         "nq_counts_values": ["x"], "seeds": 1, "episodes": 0, "test_episodes": 0,
         "long_checkpoints": [0], "long_seeds": 0, "block": 0},
        {"training_episodes": [1000]},
    ],
    "07_environments": [
        {"reading": "x", "seeds": 1, "episodes": 0, "test_episodes": 0, "crn_seeds": 501,
         "crn_episodes": -1},
    ],
    "09_learning_study": [
        {"seeds": 1, "test_episodes": 0, "settings": ["paper", "fast"], "checkpoints": [1000],
         "long_checkpoints": [0], "tl_full_max": 0, "per_decade": 0, "search_seeds": 1,
         "search_episodes": 0, "validation_seeds": 1, "validation_episodes": 0},
        {"checkpoints": [10000, 4000]},
        {"long_checkpoints": [40000], "tl_full_max": 1000},
    ],
    "10_operators": [
        {"fleets": [0], "operators": [0], "most_fixed": 0, "tl_fleets": ["x"],
         "targets": [1.0], "reading": "x", "seeds": 1, "episodes": 0, "test_episodes": 0},
        {"operators": [2, 3]},
        {"fleets": [10, 5]},
        {"tl_fleets": [7]},
        {"most_fixed": 2},
    ],
    "explore": [
        {"lam": 0, "mu": -1, "n_boats": 0, "repair_factor": -2.0, "reading": "x",
         "episodes": 0, "seeds": 0, "test_episodes": 0},
    ],
}
CASES = [pytest.param(name, run, i == 0, marks=[pytest.mark.slow] if i == 0 else [],
                      id=f"{name}-{i}{'-papermill' * (i == 0)}")
         for name, runs in BAD.items() for i, run in enumerate(runs)]
"""Each run of bad values, and whether papermill runs it in a kernel (a notebook's first
run, slow) or its cells are run in this process as papermill gives them
(`run_in_process`)."""


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_parameter_has_a_bad_value_below(path):
    covered = {p for run in BAD[path.stem] for p in run}
    assert set(papermill.inspect_notebook(path)) <= covered


def run_in_process(path, bad) -> tuple[int, BaseException]:
    """The index of the cell of the parameterized notebook (papermill's own injection of
    `bad`) that raised, run cell by cell in one namespace up to the cell after the
    injected parameters, and its exception."""
    nb = nbformat.read(path, as_version=4)
    nb.metadata["papermill"] = {}
    nb = parameterize_notebook(nb, bad, kernel_name="python3")
    index, _ = parameters_cell(path)
    namespace = {"__name__": "__main__"}
    for i, cell in enumerate(nb.cells[:index + 3]):
        if cell.cell_type == "code":
            try:
                exec(compile(cell.source, f"<cell {i}>", "exec"), namespace)
            except Exception as error:
                return i, error
    pytest.fail(f"no cell up to {index + 2} raised")


@pytest.mark.parametrize("name, bad, kernel", CASES)
def test_bad_parameters_stop_the_notebook_in_its_check_cell(tmp_path, monkeypatch, name, bad,
                                                            kernel):
    path = ROOT / "notebooks" / f"{name}.ipynb"
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / "out"))
    if kernel:
        with pytest.raises(papermill.PapermillExecutionError) as error:
            papermill.execute_notebook(path, tmp_path / "run.ipynb", parameters=bad,
                                       kernel_name="python3", cwd=path.parent,
                                       progress_bar=False,
                                       execution_timeout=300)  # a hang fails, not blocks
        cell_index, ename, evalue = (error.value.cell_index, error.value.ename,
                                     error.value.evalue)
    else:
        monkeypatch.chdir(path.parent)
        cell_index, error = run_in_process(path, bad)
        ename, evalue = type(error).__name__, str(error)
    index, _ = parameters_cell(path)
    assert cell_index == index + 2, "not the cell after the injected parameters"
    assert ename == "ValueError"
    lines = evalue.splitlines()
    known = [p for p in bad if p in papermill.inspect_notebook(path)]
    for p in known:
        assert any(re.match(rf"{p}(\[\d+\])? must ", line) for line in lines), (p, lines)
    for p in set(bad) - set(known):
        assert any(line.startswith(f"unknown parameter(s) ['{p}']") for line in lines)
    assert len(lines) == (1 if len(bad) == 1 else len(bad) + 1), lines
    assert not (tmp_path / "out").exists(), "the notebook wrote before failing"
