"""Two steps of tools/make_figures.py on their own: which kept tables a run supersedes,
and merging the outputs of one stream."""

import importlib.util
import sys

import nbformat

from balking.store.paths import ROOT

spec = importlib.util.spec_from_file_location("make_figures", ROOT / "tools" / "make_figures.py")
make_figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_figures)

OLD, NEW = "0123456789abcdef", "fedcba9876543210"


def test_a_study_written_under_a_new_digest_supersedes_its_old_tables_only():
    written = {f"data/cache/learning-study-grid-{NEW}-tests.csv.gz",
               f"data/cache/learning-study-grid-{NEW}.json", "data/curve.csv"}
    present = written | {f"data/cache/learning-study-grid-{OLD}-tests.csv.gz",
                         f"data/cache/learning-study-grid-{OLD}.json",
                         f"data/cache/learning-study-long-{OLD}.json",
                         f"data/cache/landscape-{OLD}-claims.csv.gz", "data/cache/notes.txt"}
    assert make_figures.superseded(written, present) == {
        f"data/cache/learning-study-grid-{OLD}-tests.csv.gz",
        f"data/cache/learning-study-grid-{OLD}.json"}
    assert make_figures.superseded({"data/curve.csv"}, present) == set()


def test_consecutive_outputs_of_one_stream_become_one(tmp_path):
    cell = nbformat.v4.new_code_cell("print(1); print(2)")
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="a\n"),
                    nbformat.v4.new_output("stream", name="stdout", text="b\n"),
                    nbformat.v4.new_output("stream", name="stderr", text="c\n"),
                    nbformat.v4.new_output("stream", name="stdout", text="d\n")]
    nb = nbformat.v4.new_notebook(cells=[cell])
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    make_figures.coalesce(path)
    outputs = nbformat.read(path, as_version=4).cells[0].outputs
    assert [(o.name, o.text) for o in outputs] == [("stdout", "a\nb\n"), ("stderr", "c\n"),
                                                   ("stdout", "d\n")]


def test_stripping_drops_the_volatile_keys_and_leaves_the_standard_streams_open(tmp_path):
    cell = nbformat.v4.new_code_cell("print(1)", execution_count=1)
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    cell.metadata["papermill"] = {"duration": 0.5}
    nb = nbformat.v4.new_notebook(cells=[cell], metadata={"papermill": {"duration": 1.0}})
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    make_figures.strip(path)
    stripped = nbformat.read(path, as_version=4)
    assert "papermill" not in stripped.metadata
    assert "papermill" not in stripped.cells[0].metadata
    assert stripped.cells[0].execution_count == 1 and stripped.cells[0].outputs == cell.outputs
    assert not sys.stdout.buffer.closed and not sys.stdin.closed
    print("stdout still takes writes")
