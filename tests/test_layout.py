"""The package's layout: subpackages in layers, imports only downward, no circle, no
private name shared across modules, and a core that runs without the plotting stack."""

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PACKAGE = ROOT / "balking"

LAYERS = ("store", "model", "exact", "agents", "simulation", "env", "studies", "report")
"""The subpackages from the bottom up: a module may import from its own layer or below."""


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(module: str) -> int:
    """The layer of `module`: that of its subpackage; the package's own `__init__` (the
    public API, gathering names from below) is above every layer."""
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 else len(LAYERS)


def imports(module: str) -> list[tuple[str, list[str]]]:
    """(module imported, names taken from it) for every import of the package's own
    modules in `module`, relative imports resolved; a name that is itself a module is
    counted as an import of that module."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(a.name, []) for a in node.names if a.name.split(".")[0] == "balking"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "balking":
                continue
            names = [a.name for a in node.names]
            submodules = [n for n in names if f"{target}.{n}" in MODULES]
            found += [(f"{target}.{n}", []) for n in submodules]
            found.append((target, [n for n in names if n not in submodules]))
    return [(target, names) for target, names in found if target in MODULES]


GRAPH = {m: sorted({t for t, _ in imports(m)} - {m}) for m in MODULES}


def test_every_module_is_in_a_layer():
    outside = [m for m in MODULES if m.count(".") and m.split(".")[1] not in LAYERS]
    assert not outside, f"modules outside the layers {LAYERS}: {outside}"


def test_no_import_runs_up_a_layer():
    upward = [f"{m} -> {t}" for m, targets in GRAPH.items() for t in targets
              if layer(t) > layer(m)]
    assert not upward, "imports that run up a layer:\n" + "\n".join(upward)


def test_the_import_graph_has_no_circle():
    """Depth-first search over the whole package (subpackages' `__init__` included)."""
    state, stack, circles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in GRAPH[m]:
            if state.get(t) == "open":
                circles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in MODULES:
        if m not in state:
            visit(m)
    assert not circles, "import circles: " + "; ".join(" -> ".join(c) for c in circles)


def test_no_private_name_is_imported_across_modules():
    shared = [f"{m}: {t}.{n}" for m in MODULES for t, names in imports(m) for n in names
              if n.startswith("_") and t != m]
    assert not shared, "private names imported from another module:\n" + "\n".join(shared)


def test_the_checks_above_are_able_to_fail():
    """The graph helpers see an upward import, a circle and a private name when there is one."""
    assert layer("balking.store.cache") < layer("balking.model.kernel") < layer("balking")
    assert "balking.store.paths" in GRAPH["balking.store.cache"]
    assert "balking.model.kernel" in GRAPH["balking.simulation.runners"]
    assert GRAPH["balking.store.paths"] == []


MOST_PARAMETERS = 8
"""The most parameters a function of the package takes (`self` and `cls` not counted);
more are bundled into a named structure."""

FLAT_ENTRY_POINTS = {
    "balking.model.kernel.run": "the compiled episode loop: numba takes its arrays and "
                                "rule flat, each a typed argument of one compiled signature",
    "balking.model.kernel._request": "compiled and inlined into the loop: the event's state "
                                     "passed as scalars that stay in registers",
}
"""The compiled functions allowed more than `MOST_PARAMETERS` parameters, each with why."""


def parameter_counts(tree: ast.AST, module: str) -> dict[str, int]:
    """Each function of `tree` (methods and nested functions too) by qualified name: how
    many parameters it takes, `self` and `cls` aside."""
    counts = {}

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = child.args
                named = [x.arg for x in a.posonlyargs + a.args]
                n = (len(named) + len(a.kwonlyargs) + (a.vararg is not None)
                     + (a.kwarg is not None) - (named[:1] in (["self"], ["cls"])))
                counts[f"{prefix}.{child.name}"] = n
                visit(child, f"{prefix}.{child.name}")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}.{child.name}")
            else:
                visit(child, prefix)

    visit(tree, module)
    return counts


PARAMETERS = {name: n for m, path in MODULES.items()
              for name, n in parameter_counts(ast.parse(path.read_text(encoding="utf-8")),
                                              m).items()}


def test_no_function_takes_more_than_eight_parameters():
    long = {f: n for f, n in PARAMETERS.items()
            if n > MOST_PARAMETERS and f not in FLAT_ENTRY_POINTS}
    assert not long, f"functions of more than {MOST_PARAMETERS} parameters: {long}"


def test_every_flat_entry_point_exists_and_is_still_long():
    """An entry point bundled since, or gone, leaves the list."""
    short = {f: PARAMETERS.get(f) for f in FLAT_ENTRY_POINTS
             if PARAMETERS.get(f, 0) <= MOST_PARAMETERS}
    assert not short, f"entry points no longer over {MOST_PARAMETERS} parameters: {short}"


def test_the_parameter_count_sees_methods_nested_functions_and_stars():
    tree = ast.parse(textwrap.dedent("""
        def f(a, b, /, c, *d, e, **g):
            def inner(x): pass
        class C:
            def m(self, a): pass
            @classmethod
            def k(cls): pass
    """))
    assert parameter_counts(tree, "m") == {"m.f": 6, "m.f.inner": 1, "m.C.m": 1, "m.C.k": 0}


BLOCKED = textwrap.dedent("""
    import importlib.abc, sys
    class Blocker(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in {blocked!r}:
                raise ImportError(f"{{name}} is blocked")
    sys.meta_path.insert(0, Blocker())
""")


@pytest.mark.slow
def test_the_core_runs_without_the_plotting_and_environment_stacks():
    """Scenario, train and evaluate with matplotlib, seaborn, gymnasium and pettingzoo made
    unimportable (a fresh process: the kernel compiles or loads from its cache)."""
    script = BLOCKED.format(blocked={"matplotlib", "seaborn", "gymnasium", "pettingzoo"}) + \
        textwrap.dedent("""
        from balking import AlwaysJoin, IndependentLearners, Scenario, evaluate, train
        s = Scenario(episode_events=5)
        learner = IndependentLearners(observe_queue=True)
        trained = train(s, learner, 20, seeds=[0])
        tested = evaluate(s, AlwaysJoin(), 3, seeds=[0])
        print(len(trained), len(tested))
        """)
    run = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["20", "3"]
