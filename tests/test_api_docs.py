"""The public API is documented: numpydoc sections on every public function and class, the
examples in the docstrings run as written, and docs/api.md lists the public names.

A module's public names are those of its `__all__` and every function or class it
defines whose name does not start with an underscore (so a new public function is checked
even if `__all__` forgets it). For each public function, public method (and `__call__`)
the docstring must have:

- a "Parameters" section naming every argument (self and cls aside) and nothing else, when
  it takes arguments; for a class, its constructor's arguments (an argument a base class
  of the package documents may be left to it);
- a "Returns" (or "Yields") section when it returns a value, and none when it does not
  (`-> None`, or no `return` of a value in its source).

A public property needs a docstring. A class made by a call of `collections.namedtuple` is
documented by the docstring that follows its assignment, which must name every field. A
compiled step of `COMPILED_STEPS` needs a docstring only. `NOT_YET_CONVERTED` lists,
honestly, the modules whose docstrings are not yet in this form: each must still fail the
check (once it passes, it leaves the list, and the check holds it from then on).
"""

from __future__ import annotations

import ast
import doctest
import functools
import importlib
import inspect
import pkgutil
import re
import textwrap
from pathlib import Path

import pytest

import balking

ROOT = Path(__file__).resolve().parents[1]
API = ROOT / "docs" / "api.md"

NOT_YET_CONVERTED = ()
"""Modules whose public names do not all have numpydoc docstrings yet."""

COMPILED_STEPS = {
    "balking.model.kernel": (
        "start", "advance", "act", "reset", "step", "resume", "metrics", "tasks_left",
        "event_rate", "page_done", "turn_page", "borrow", "observe",
        "find", "insert", "choose", "joining", "successor_value", "update"),
}
"""The compiled functions, by module, that need a docstring but no sections: the kernel's
steps, for step-by-step drivers and the loop, which take the packed arrays that the
kernel's `Env` and `Sim` describe (docs/api.md lists them apart from its Python API)."""

MODULES = sorted(m.name for m in pkgutil.walk_packages(balking.__path__, "balking.")
                 if not m.ispkg)
"""Every module of the package (the subpackages' `__init__` files aside: they only
re-export)."""

CONVERTED = [m for m in MODULES if m not in NOT_YET_CONVERTED]

SECTION = re.compile(r"^(\w[\w ]*)\n-{3,}\n", re.MULTILINE)
"""A numpydoc section heading: a title line underlined with dashes."""

ENTRY = re.compile(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::.*)?$")
"""A Parameters entry's first line: `name : type` or `a, b : type` (or a bare name)."""


def sections(doc: str) -> dict[str, str]:
    """The numpydoc sections of a cleaned docstring: title -> body."""
    heads = list(SECTION.finditer(doc))
    return {h.group(1): doc[h.end(): heads[i + 1].start() if i + 1 < len(heads) else None]
            for i, h in enumerate(heads)}


def documented_parameters(body: str) -> set[str]:
    """The names a Parameters section documents (its unindented entry lines)."""
    names = set()
    for line in body.splitlines():
        if line and not line[0].isspace():
            match = ENTRY.match(line.strip())
            if match:
                names.update(n.strip().lstrip("*") for n in match.group(1).split(","))
    return names


def public_names(module) -> list[str]:
    """`__all__`, then the public functions and classes `module` defines."""
    names = list(getattr(module, "__all__", ()))
    for name, obj in vars(module).items():
        if (not name.startswith("_") and name not in names
                and (inspect.isclass(obj) or inspect.isfunction(plain(obj)))
                and getattr(obj, "__module__", None) == module.__name__):
            names.append(name)
    return names


def is_named_tuple(cls) -> bool:
    """Whether `cls` is a class made by a call of `collections.namedtuple` (whose own
    docstring is the generated one, "Name(field, ...)")."""
    return (issubclass(cls, tuple) and hasattr(cls, "_fields")
            and cls.__doc__ == f"{cls.__name__}({', '.join(cls._fields)})")


def assignment_doc(module, name: str) -> str | None:
    """The docstring that follows the assignment of `name` in the source of `module`."""
    body = ast.parse(inspect.getsource(module)).body
    for node, after in zip(body, body[1:]):
        if (isinstance(node, ast.Assign)
                and any(isinstance(t, ast.Name) and t.id == name for t in node.targets)
                and isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)):
            return inspect.cleandoc(after.value.value)
    return None


def named_tuple_problems(label: str, doc: str | None, fields) -> list[str]:
    """What the docstring `doc` of a named tuple lacks: a mention of each of `fields`."""
    if not doc:
        return [f"{label}: no docstring"]
    missing = [f for f in fields if not re.search(rf"\b{re.escape(f)}\b", doc)]
    return [f"{label}: its docstring does not name the fields {missing}"] if missing else []


def plain(obj):
    """The Python function behind a compiled (numba) or wrapped one."""
    return getattr(obj, "py_func", obj)


def returns_value(function) -> bool:
    """Whether `function` returns a value: by its annotation, else by its source."""
    annotation = inspect.signature(function).return_annotation
    if annotation is not inspect.Signature.empty:
        return annotation not in (None, "None")
    tree = ast.parse(textwrap.dedent(inspect.getsource(function)))
    body = tree.body[0]

    def walk(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda,
                                  ast.ClassDef)):
                continue
            if isinstance(child, (ast.Yield, ast.YieldFrom)) or (
                    isinstance(child, ast.Return) and child.value is not None):
                return True
            if walk(child):
                return True
        return False

    return walk(body)


def doc_problems(label: str, doc: str | None, args: list[str], returns: bool | None,
                 inherited: set[str] = frozenset()) -> list[str]:
    """What the docstring `doc` lacks for arguments `args` and, unless `returns` is None (a
    constructor), for a function that returns a value (`returns`) or not."""
    if not doc:
        return [f"{label}: no docstring"]
    parts, problems = sections(doc), []
    if args:
        if "Parameters" not in parts:
            problems.append(f"{label}: no Parameters section for {args}")
        else:
            named = documented_parameters(parts["Parameters"])
            missing = [a for a in args if a not in named and a not in inherited]
            extra = sorted(named - set(args))
            if missing:
                problems.append(f"{label}: Parameters does not name {missing}")
            if extra:
                problems.append(f"{label}: Parameters names {extra}, not arguments")
    documented = "Returns" in parts or "Yields" in parts
    if returns and not documented:
        problems.append(f"{label}: no Returns section")
    if returns is False and documented:
        problems.append(f"{label}: a Returns section, but it returns nothing")
    return problems


def function_problems(label: str, function, bound: bool = False) -> list[str]:
    """What the docstring of `function` lacks (`bound`: its first argument is self/cls)."""
    args = list(inspect.signature(function).parameters)
    return doc_problems(label, inspect.getdoc(function), args[1:] if bound else args,
                        returns_value(function))


def class_problems(label: str, cls) -> list[str]:
    """What the docstrings of `cls` (its constructor's arguments), its public methods and
    its properties lack."""
    inherited = set()
    for base in cls.__mro__[1:]:
        base_doc = inspect.getdoc(base) or ""
        if base.__module__.startswith("balking.") and "Parameters" in sections(base_doc):
            inherited |= documented_parameters(sections(base_doc)["Parameters"])
    try:
        args = list(inspect.signature(cls).parameters)
    except (TypeError, ValueError):  # a builtin's constructor (dict, KeyError)
        args = []
    problems = doc_problems(label, inspect.getdoc(cls), args, None, inherited)
    for name, member in vars(cls).items():
        if name.startswith("_") and name != "__call__":
            continue
        where = f"{label}.{name}"
        if isinstance(member, (property, functools.cached_property)):
            if not inspect.getdoc(getattr(cls, name)):
                problems.append(f"{where}: no docstring")
        elif isinstance(member, (classmethod, staticmethod)):
            problems += function_problems(where, member.__func__,
                                          isinstance(member, classmethod))
        elif inspect.isfunction(member):
            problems += function_problems(where, getattr(cls, name), True)
    return problems


def problems_of(module_name: str) -> list[str]:
    """What the docstrings of the public names of module `module_name` lack."""
    module = importlib.import_module(module_name)
    problems = []
    for name in public_names(module):
        obj = getattr(module, name)
        label = f"{module_name}.{name}"
        if inspect.isclass(obj) and is_named_tuple(obj):
            problems += named_tuple_problems(label, assignment_doc(module, name), obj._fields)
        elif inspect.isclass(obj):
            problems += class_problems(label, obj)
        elif name in COMPILED_STEPS.get(module_name, ()):
            if not inspect.getdoc(plain(obj)):
                problems.append(f"{label}: no docstring")
        elif inspect.isfunction(plain(obj)):
            problems += function_problems(label, plain(obj))
    return problems


@pytest.mark.parametrize("module_name", sorted(COMPILED_STEPS))
def test_the_compiled_steps_are_compiled_functions_of_their_module(module_name):
    module = importlib.import_module(module_name)
    wrong = [name for name in COMPILED_STEPS[module_name]
             if not inspect.isfunction(getattr(getattr(module, name, None), "py_func", None))]
    assert not wrong, f"not compiled functions of {module_name}: {wrong}"


@pytest.mark.parametrize("module_name", CONVERTED)
def test_public_names_have_numpydoc_sections(module_name):
    problems = problems_of(module_name)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("module_name", NOT_YET_CONVERTED)
def test_the_list_of_modules_not_yet_converted_is_honest(module_name):
    assert module_name in MODULES, f"{module_name} is not a module of the package"
    assert problems_of(module_name), (
        f"{module_name} passes the check: remove it from NOT_YET_CONVERTED")


def test_the_top_level_api_is_documented():
    """Every function and class of `balking.__all__`, but those of a module not yet
    converted, which `test_the_list_of_modules_not_yet_converted_is_honest` keeps in
    view."""
    problems = []
    for name in balking.__all__:
        obj = getattr(balking, name)
        if getattr(obj, "__module__", None) in NOT_YET_CONVERTED:
            continue
        if inspect.isclass(obj):
            problems += class_problems(f"balking.{name}", obj)
        elif inspect.isfunction(plain(obj)):
            problems += function_problems(f"balking.{name}", plain(obj))
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("module_name", ["balking", *CONVERTED])
def test_docstring_examples_run(module_name):
    module = importlib.import_module(module_name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in doctest.DocTestFinder().find(module, module_name):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def api_names() -> set[str]:
    """The names docs/api.md writes in backticks (a dotted one also by its last part)."""
    spans = re.findall(r"`([^`\n]+)`", API.read_text(encoding="utf-8"))
    return set(spans) | {s.rsplit(".", 1)[-1] for s in spans}


def test_api_md_lists_every_top_level_name():
    missing = [name for name in balking.__all__ if name not in api_names()]
    assert not missing, f"docs/api.md does not list {missing}"


def test_api_md_has_a_section_per_module():
    headings = set(re.findall(r"^#+ .*?`(balking[\w.]*)`", API.read_text(encoding="utf-8"),
                              re.MULTILINE))
    missing = [m for m in MODULES if m not in headings]
    assert not missing, f"docs/api.md has no heading for {missing}"


def module_sections(text: str) -> dict[str, str]:
    """The text under each module's heading of docs/api.md, up to the next heading."""
    heads = list(re.finditer(r"^#+ .*?`(balking[\w.]*)`.*$", text, re.MULTILINE))
    ends = [h.start() for h in heads[1:]] + [len(text)]
    return {h.group(1): text[h.end():end] for h, end in zip(heads, ends)}


def unlisted(module, section: str) -> list[str]:
    """The public names of `module` that `section` does not write in backticks (alone or
    as the last part of a dotted name)."""
    spans = re.findall(r"`([^`\n]+)`", section)
    written = {s.rsplit(".", 1)[-1].split("(")[0] for s in spans}
    return [n for n in public_names(module) if n not in written]


@pytest.mark.parametrize("module_name", MODULES)
def test_api_md_lists_every_public_name_of_a_module_in_its_section(module_name):
    section = module_sections(API.read_text(encoding="utf-8")).get(module_name, "")
    missing = unlisted(importlib.import_module(module_name), section)
    assert not missing, f"docs/api.md's section on {module_name} does not list {missing}"


def test_the_section_check_finds_a_name_left_out():
    import balking.agents.registry as registry
    text = "## `balking.agents.registry`\n\n- `Model`, `names`: x.\n\n## `balking.x`\n- `register`"
    section = module_sections(text)["balking.agents.registry"]
    assert "register" in unlisted(registry, section) and "Model" not in unlisted(registry, section)


def test_the_check_finds_what_is_missing():
    def bare(x, y):
        return x + y

    def documented(x, y):
        """Add.

        Parameters
        ----------
        x, y : float
            The terms.

        Returns
        -------
        float
        """
        return x + y

    def stale(x):
        """Nothing.

        Parameters
        ----------
        x : int
        z : int

        Returns
        -------
        int
        """

    assert named_tuple_problems("Pair", "A pair: x, the first.", ("x", "y")) == [
        "Pair: its docstring does not name the fields ['y']"]
    assert named_tuple_problems("Pair", "x and y.", ("x", "y")) == []
    assert function_problems("bare", bare) == ["bare: no docstring"]
    assert function_problems("documented", documented) == []
    assert function_problems("stale", stale) == [
        "stale: Parameters names ['z'], not arguments",
        "stale: a Returns section, but it returns nothing"]


NUMPYDOC_SECTIONS = {"Parameters", "Returns", "Yields", "Receives", "Raises", "Warns",
                     "Other Parameters", "Attributes", "Methods", "See Also", "Notes",
                     "Warnings", "References", "Examples"}
"""The section titles numpydoc knows (its `NumpyDocString` sections but the summaries):
an unknown one, "Example" say, is dropped from the rendered reference."""


def docstrings_of(module) -> list[tuple[str, str]]:
    """(label, cleaned docstring) of each public name of `module` and of its classes'
    public methods."""
    found = []
    for name in public_names(module):
        obj = getattr(module, name)
        found.append((f"{module.__name__}.{name}", inspect.getdoc(plain(obj)) or ""))
        if inspect.isclass(obj):
            found += [(f"{module.__name__}.{name}.{m}", inspect.getdoc(plain(f)) or "")
                      for m, f in vars(obj).items()
                      if not m.startswith("_") and inspect.isfunction(plain(f))]
    return found


@pytest.mark.parametrize("module_name", MODULES)
def test_every_docstring_section_is_one_numpydoc_knows(module_name):
    module = importlib.import_module(module_name)
    unknown = [f"{label}: {title!r}" for label, doc in docstrings_of(module)
               for title in sections(doc) if title not in NUMPYDOC_SECTIONS]
    assert not unknown, "sections numpydoc does not know:\n" + "\n".join(unknown)
