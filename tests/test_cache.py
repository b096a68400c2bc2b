"""balking.store.cache: tables kept under the digest of what produced them."""

import time

import numpy as np
import pandas as pd
import pytest

from balking.store import cache


@pytest.fixture
def output(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    return tmp_path


def tables():
    rng = np.random.default_rng(0)
    return {"runs": pd.DataFrame({"x": rng.random(5) * 1e-3 + np.pi, "n": np.arange(5),
                                  "name": list("abcde"), "flag": [True, False] * 2 + [True],
                                  "gap": [0.1, np.nan, 2.0, -np.inf, 1 / 3]}),
            "summary": pd.DataFrame({"mean": [1 / 7]})}


def test_computed_once_then_read_back_exactly(output):
    calls = []

    def compute():
        calls.append(1)
        return tables()

    first = cache.stored("study", {"seeds": 3}, compute)
    second = cache.stored("study", {"seeds": 3}, compute)
    assert len(calls) == 1
    for name, frame in tables().items():
        pd.testing.assert_frame_equal(first[name], frame, check_exact=True)
        pd.testing.assert_frame_equal(second[name], frame, check_exact=True)
    files = sorted(p.name for p in (output / "data" / "cache").iterdir())
    key = cache.digest("study", {"seeds": 3})
    assert files == [f"study-{key}-runs.csv.gz", f"study-{key}-summary.csv.gz",
                     f"study-{key}.json"]


def test_other_inputs_or_code_are_another_digest(output, monkeypatch, tmp_path_factory):
    base = cache.digest("study", {"seeds": 3})
    assert cache.digest("study", {"seeds": 4}) != base
    assert cache.digest("other", {"seeds": 3}) != base
    copy = tmp_path_factory.mktemp("package")
    for path in cache.PACKAGE.rglob("*.py"):
        target = copy / path.relative_to(cache.PACKAGE)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(path.read_bytes())
    monkeypatch.setattr(cache, "PACKAGE", copy)
    assert cache.digest("study", {"seeds": 3}) == base
    scenario = copy / "model" / "scenario.py"
    scenario.write_text(scenario.read_text() + "\n# edited\n")
    assert cache.digest("study", {"seeds": 3}) == base  # a comment changes no result
    source = scenario.read_text()
    scenario.write_text(source.replace('"""The scenario:', '"""A scenario:', 1))
    assert cache.digest("study", {"seeds": 3}) == base  # nor does a docstring
    figures = copy / "report" / "figures.py"
    figures.write_text(figures.read_text() + "\nX = 1\n")
    assert cache.digest("study", {"seeds": 3}) == base  # nor a plotting module
    scenario.write_text(source + "\nX = 1\n")
    assert cache.digest("study", {"seeds": 3}) != base


def test_every_computing_module_at_any_depth_is_in_the_digest(monkeypatch, tmp_path):
    """A module in a subpackage, or in a subpackage of one, counts: adding one or editing
    its code moves the digest (a digest blind to it would read stale tables as current)."""
    for path in cache.PACKAGE.rglob("*.py"):
        target = tmp_path / path.relative_to(cache.PACKAGE)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(path.read_bytes())
    monkeypatch.setattr(cache, "PACKAGE", tmp_path)
    listed = {p.relative_to(tmp_path).as_posix() for p in cache.source_files()}
    every = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.py")}
    left_out = {p for p in every if p.split("/")[0] not in cache.NOT_COMPUTING}
    assert listed == left_out and "model/kernel.py" in listed and "studies/claims.py" in listed
    base = cache.source_digest()
    deep = tmp_path / "studies" / "deeper" / "module.py"
    deep.parent.mkdir()
    deep.write_text("X = 1\n")
    assert cache.source_digest() != base
    with_deep = cache.source_digest()
    deep.write_text("X = 2\n")
    assert cache.source_digest() != with_deep

def test_the_same_tables_give_the_same_bytes(tmp_path, monkeypatch):
    contents = []
    for run in ("a", "b"):
        monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path / run))
        cache.stored("study", {}, tables)
        folder = tmp_path / run / "data" / "cache"
        contents.append({p.name: p.read_bytes() for p in folder.iterdir()})
    assert contents[0] == contents[1]


@pytest.mark.parametrize("name, inputs, compute, error, match", [
    ("bad name", {}, tables, ValueError, "name must be"),
    ("study", [1], tables, TypeError, "inputs must be a dict"),
    ("study", {}, lambda: pd.DataFrame(), TypeError, "compute must return"),
    ("study", {}, lambda: {"no good": pd.DataFrame()}, TypeError, "compute must return"),
])
def test_bad_use(output, name, inputs, compute, error, match):
    with pytest.raises(error, match=match):
        cache.stored(name, inputs, compute)


def test_the_source_digest_parses_in_one_thread_at_a_time(monkeypatch):
    """Runs of `evaluate` ask for the digest from a thread pool, and `ast.parse` from
    several threads at once can fail in CPython 3.11: parsing is serialised. Each parse
    here waits a little, so that without the lock the threads would overlap."""
    from concurrent.futures import ThreadPoolExecutor

    parse, inside, most = cache._code, [0], [0]

    def slow_parse(source):
        inside[0] += 1
        most[0] = max(most[0], inside[0])
        time.sleep(0.001)
        inside[0] -= 1
        return parse(source)

    def fresh(_):
        cache._digest_of.cache_clear()
        return cache.source_digest()

    expected = cache.source_digest()
    monkeypatch.setattr(cache, "_code", slow_parse)
    with ThreadPoolExecutor(4) as pool:
        digests = set(pool.map(fresh, range(8)))
    assert most[0] == 1, f"{most[0]} threads parsed at once"
    assert digests == {expected}


def kept_files(output, name="study", inputs=None):
    key = cache.digest(name, {} if inputs is None else inputs)
    folder = output / "data" / "cache"
    return folder / f"{name}-{key}.json", folder / f"{name}-{key}-runs.csv.gz"


def never():
    raise AssertionError("a corrupt entry must not be computed over silently")


@pytest.mark.parametrize("damage, says", [
    (lambda index, table: table.write_bytes(table.read_bytes()[:30]), "sha256 differs"),
    (lambda index, table: table.write_bytes(cache._table(pd.DataFrame({"a": [1], "b": [2]}))),
     "sha256 differs"),
    (lambda index, table: index.write_text("{not json"), "the index is not"),
    (lambda index, table: index.write_text('["runs", "summary"]'), "the index is not"),
    (lambda index, table: table.unlink(), "cannot be read"),
])
def test_a_damaged_entry_is_refused_naming_its_file(output, damage, says):
    """A truncated table, a valid gzip'd CSV of other columns, a garbage or old-format index
    and a missing table: each raises CorruptCache naming the file and how to clear it,
    and no table is returned or written."""
    cache.stored("study", {}, tables)
    index, table = kept_files(output)
    damage(index, table)
    before = {p.name: p.read_bytes() for p in index.parent.iterdir()}
    with pytest.raises(cache.CorruptCache, match=says) as error:
        cache.stored("study", {}, never)
    message = str(error.value)
    assert str(index) in message and "rm " in message and "git checkout" in message
    assert {p.name: p.read_bytes() for p in index.parent.iterdir()} == before


def test_a_table_that_does_not_match_its_index_is_refused(output):
    """The sha256 of the index matches, but its columns and rows are not the table's: the
    checks on the columns and the number of rows refuse it as well."""
    import json

    cache.stored("study", {}, tables)
    index, table = kept_files(output)
    listed = json.loads(index.read_text())
    other = cache._table(pd.DataFrame({"a": [1, 2], "b": [3, 4]}))
    table.write_bytes(other)
    listed["tables"]["runs"]["sha256"] = __import__("hashlib").sha256(other).hexdigest()
    index.write_text(json.dumps(listed))
    with pytest.raises(cache.CorruptCache, match=r"holds columns \['a', 'b'\] and 2 rows"):
        cache.stored("study", {}, never)


def test_the_index_lists_each_tables_checksum_columns_and_rows(output):
    import hashlib
    import json

    cache.stored("study", {}, tables)
    index, table = kept_files(output)
    listed = json.loads(index.read_text())
    assert listed["format"] == cache.INDEX_FORMAT and set(listed["tables"]) == {"runs", "summary"}
    assert listed["tables"]["runs"] == {"sha256": hashlib.sha256(table.read_bytes()).hexdigest(),
                                        "columns": ["x", "n", "name", "flag", "gap"], "rows": 5}


@pytest.fixture
def runs(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    return tmp_path / "runs"


@pytest.mark.parametrize("damage", [
    lambda data: data[: len(data) // 2],
    lambda data: b"",
    lambda data: __import__("zlib").compress(b"not a pickle"),
    lambda data: __import__("zlib").compress(__import__("pickle").dumps([1, 2])),
])
def test_a_damaged_kept_run_is_dropped_with_a_warning_and_computed_again(runs, damage):
    calls = []

    def compute():
        calls.append(1)
        return {"value": len(calls)}

    def call():
        return ("run", 1)

    assert cache.remembered(call, compute, keep=lambda v: True) == {"value": 1}
    [path] = runs.rglob("*.pkl.z")
    path.write_bytes(damage(path.read_bytes()))
    with pytest.warns(cache.CorruptRunWarning, match=str(path)):
        assert cache.remembered(call, compute, keep=lambda v: True) == {"value": 2}
    assert cache.read_kept(path)["value"] == {"value": 2}
    assert cache.remembered(call, compute, keep=lambda v: True) == {"value": 2}
    assert len(calls) == 2


@pytest.mark.parametrize("change", ["edited", "added", "removed"])
def test_a_source_changed_since_import_stops_both_caches(output, monkeypatch, tmp_path,
                                                         change):
    """A computing module edited, added or removed on disk after `balking` was imported
    (the code running is not the code on disk) raises SourceChanged naming it: no table is
    computed, read or written under a digest of code that did not make it, and no run is
    kept or read."""
    package, stamps = cache._IMPORTED
    stamps = dict(stamps)
    name = "model/scenario.py"
    if change == "edited":
        stamps[name] = (0, 0)
    elif change == "added":
        del stamps[name]
    else:
        stamps["model/gone.py"] = (0, 0)
        name = "model/gone.py"
    monkeypatch.setattr(cache, "_IMPORTED", (package, stamps))
    with pytest.raises(cache.SourceChanged, match=f"{name}.*restart the Python process"):
        cache.source_digest()
    calls = []
    with pytest.raises(cache.SourceChanged):
        cache.stored("study", {"seeds": 3}, lambda: calls.append(1) or tables())
    assert calls == [] and not any(output.rglob("*"))
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path / "runs"))
    with pytest.raises(cache.SourceChanged):
        cache.remembered(lambda: ("run", 1), lambda: calls.append(1) or 1, lambda v: True)
    assert calls == [] and not (tmp_path / "runs").exists()


def test_the_source_as_imported_is_the_source_on_disk():
    """In a process that changed nothing, the stamps taken at import are those on disk."""
    package, stamps = cache._IMPORTED
    assert package == cache.PACKAGE
    assert stamps == {p.relative_to(package).as_posix(): cache._stamp(p)
                      for p in cache.source_files()}


def test_an_entry_copied_under_another_entrys_name_is_not_read_as_its_tables(output):
    """The tables of inputs A copied under the digest of inputs B (a stray copy, a bad
    merge): reading B warns, naming the index and what it records otherwise, and computes
    B's own tables, which then replace the copy."""
    a = cache.stored("study", {"reading": "literal"},
                     lambda: {"t": pd.DataFrame({"x": [-295.3]})})
    folder = output / "data" / "cache"
    key_a, key_b = (cache.digest("study", {"reading": r}) for r in ("literal", "rates"))
    for path in folder.glob(f"study-{key_a}*"):
        (folder / path.name.replace(key_a, key_b)).write_bytes(path.read_bytes())
    with pytest.warns(cache.StrayEntryWarning,
                      match=rf"study-{key_b}\.json records another digest, inputs than"):
        b = cache.stored("study", {"reading": "rates"},
                         lambda: {"t": pd.DataFrame({"x": [2.6]})})
    assert a["t"].x.tolist() == [-295.3] and b["t"].x.tolist() == [2.6]
    again = cache.stored("study", {"reading": "rates"}, lambda: pytest.fail("computed again"))
    assert again["t"].x.tolist() == [2.6]


@pytest.mark.parametrize("field", ["study", "source", "versions"])
def test_an_index_recording_another_study_source_or_versions_is_not_read(output, field):
    import json

    cache.stored("study", {}, tables)
    index, _ = kept_files(output)
    listed = json.loads(index.read_text())
    listed["identity"][field] = "other"
    index.write_text(json.dumps(listed))
    with pytest.warns(cache.StrayEntryWarning, match=f"records another {field} than"):
        cache.stored("study", {}, lambda: {"t": pd.DataFrame({"x": [1]})})


def test_a_run_copied_under_another_runs_name_is_computed_again(tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_CACHE", str(tmp_path))

    def run(x):
        return cache.remembered(lambda: ("square", x), lambda: x * x, lambda v: True)

    assert run(2) == 4
    [two] = cache.memo_folder().glob("*.pkl.z")
    assert run(3) == 9
    [three] = set(cache.memo_folder().glob("*.pkl.z")) - {two}
    two.write_bytes(three.read_bytes())
    with pytest.warns(cache.StrayEntryWarning, match="records another run than the one asked"):
        assert (run(2), run(3)) == (4, 9)
    assert (run(2), run(3)) == (4, 9)
