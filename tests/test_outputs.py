"""The committed figures/ and data/ against their manifest, and tools/outputs.py's comparison
of a run's outputs with the committed ones (what `make test` runs after nbval)."""

import gzip
import importlib.util
import shutil

import pytest

from balking.store.paths import ROOT

spec = importlib.util.spec_from_file_location("outputs", ROOT / "tools" / "outputs.py")
outputs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(outputs)


def test_every_committed_output_is_the_one_its_manifest_lists():
    """A file of figures/ or data/ edited, added or removed by hand (not by `make figures`,
    which writes the manifest) fails here."""
    assert outputs.manifest_differences() == []


@pytest.fixture
def copy(tmp_path):
    """figures/curve.png, data/curve.csv and the manifest, copied under tmp_path."""
    for name in ("figures/curve.png", "data/curve.csv"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, tmp_path / name)
    outputs.write_manifest(tmp_path)
    return tmp_path


@pytest.mark.parametrize("name, edit", [
    ("data/curve.csv", lambda text: text.replace("\n", "0\n", 5)),  # five values x 10
    ("figures/curve.png", lambda data: data + b"\0"),
])
def test_a_hand_edit_fails_the_manifest(copy, name, edit):
    assert outputs.manifest_differences(copy) == []
    path = copy / name
    if name.endswith(".csv"):
        path.write_text(edit(path.read_text()))
    else:
        path.write_bytes(edit(path.read_bytes()))
    assert outputs.manifest_differences(copy) == [
        f"{name}: its sha256 is not the one data/MANIFEST.sha256 lists"]


def test_a_file_added_or_removed_fails_the_manifest(copy):
    (copy / "data" / "extra.csv").write_text("x\n1\n")
    (copy / "figures" / "curve.png").unlink()
    assert sorted(outputs.manifest_differences(copy)) == [
        "data/extra.csv: not in data/MANIFEST.sha256",
        "figures/curve.png: listed in data/MANIFEST.sha256 but missing"]


def test_writing_the_manifest_again_changes_nothing(copy):
    assert outputs.write_manifest(copy) is False


def test_a_run_that_made_the_committed_outputs_compares_equal(tmp_path, copy):
    assert outputs.compare(copy) == []


def test_the_comparison_names_the_first_differing_row_and_byte(tmp_path):
    committed, made = tmp_path / "repo", tmp_path / "run"
    for root, rows, png in ((committed, ["x,y", "1,2", "3,4", "5,6"], b"\x89PNG-ab"),
                            (made, ["x,y", "1,2", "3,4.5", "5,6"], b"\x89PNG-ac")):
        (root / "data").mkdir(parents=True)
        (root / "figures").mkdir()
        (root / "data" / "t.csv").write_text("\n".join(rows) + "\n")
        (root / "figures" / "t.png").write_bytes(png)
    (made / "data" / "new.csv").write_text("x\n")
    assert outputs.compare(made, committed) == [
        "data/new.csv: written by the run, but not committed (run make figures)",
        "data/t.csv: row 3 differs: made '3,4.5', committed '3,4'",
        "figures/t.png: byte 6 differs (made 7 bytes, committed 7): b'c' against b'b'"]
    (made / "data" / "t.csv").write_text("x,y\n1,2\n")
    assert outputs.compare(made, committed)[1] == "data/t.csv: made 2 rows, committed 4"


def test_measured_columns_are_left_out_of_the_comparison(tmp_path):
    """The learning study's wall seconds differ from run to run; its other columns, and
    every column of another table, count."""
    committed, made = tmp_path / "repo", tmp_path / "run"
    for root, seconds in ((committed, "1.5"), (made, "2.25")):
        (root / "data" / "cache").mkdir(parents=True)
        (root / "data" / "learning-study.csv").write_text(f"reward,seconds\n-3.5,{seconds}\n")
        (root / "data" / "other.csv").write_text(f"reward,seconds\n-3.5,{seconds}\n")
        (root / "data" / "cache" / "learning-study-grid-0123456789abcdef-tests.csv.gz"
         ).write_bytes(gzip.compress(f"reward,seconds\n-3.5,{seconds}\n".encode(), mtime=0))
    assert outputs.compare(made, committed) == [
        "data/other.csv: row 2 differs: made '-3.5,2.25', committed '-3.5,1.5'"]
    (made / "data" / "learning-study.csv").write_text("reward,seconds\n-3.25,2.25\n")
    assert outputs.compare(made, committed)[0] == (
        "data/learning-study.csv: row 2 differs: made '-3.25', committed '-3.5'")
