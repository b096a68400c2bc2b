"""The package as `pip install .` gives it: what it declares, and the README's example run
from an installed copy, outside the checkout, which the run leaves as it was."""

import ast
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from clones import share_compiled_kernel

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
EXTRA_OF_MODULE = {"report/figures.py": "figures",
                   **{f"env/{name}.py": "env" for name in ("__init__", "aec", "parallel",
                                                            "team", "views", "registration",
                                                            "render")}}
"""The modules that need an optional extra; every other module needs the base only."""
OPTIONAL = ("matplotlib", "seaborn", "ipywidgets", "gymnasium", "pettingzoo", "balking.report.figures",
            "balking.env")
"""What `import balking` and the README's example must not load."""
NUMBA_CACHE = (".nbi", ".nbc")
"""numba's cache files, which `cache=True` writes beside the installed module when it can."""
PROBE = f"""
import json, sys
import balking
print("PROBE " + json.dumps({{"file": balking.__file__,
                             "loaded": [m for m in {OPTIONAL!r} if m in sys.modules]}}))
"""


def readme_example() -> str:
    """The first ```python block of README.md."""
    blocks = re.findall(r"^```python\n(.*?)^```", (ROOT / "README.md").read_text(), re.S | re.M)
    assert blocks, "README.md has no ```python block"
    return blocks[0]


def names(requirements) -> set[str]:
    """The distributions `requirements` name, balking's own extras expanded."""
    out = set()
    for r in map(Requirement, requirements):
        if r.name == "balking":
            for extra in r.extras:
                out |= names(PYPROJECT["optional-dependencies"][extra])
        else:
            out.add(r.name.lower())
    return out


def third_party_imports(path: Path) -> set[str]:
    """Top-level names of the modules `path` imports at module level (in a `try` too: an
    optional import that names its extra), its own package's and the standard library's
    left out."""
    found = set()
    body = ast.parse(path.read_text()).body
    for node in body + [n for t in body if isinstance(t, ast.Try) for n in t.body]:
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            found.add(node.module.split(".")[0])
    return {n for n in found if n not in sys.stdlib_module_names and n != "balking"}


def listing(folder: Path) -> dict[str, tuple[int, int]]:
    """Size and modification time of every file below `folder`, numba's cache left out."""
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file() and p.suffix not in NUMBA_CACHE}


MODULES = sorted((ROOT / "balking").rglob("*.py"))


def module_id(path: Path) -> str:
    return path.relative_to(ROOT / "balking").as_posix()


@pytest.mark.parametrize("module", MODULES, ids=module_id)
def test_each_module_imports_only_what_its_requirements_declare(module):
    extra = EXTRA_OF_MODULE.get(module_id(module))
    declared = names(PYPROJECT["dependencies"])
    if extra:
        declared |= names(PYPROJECT["optional-dependencies"][extra])
    missing = {n for n in third_party_imports(module) if n.lower() not in declared}
    assert not missing, f"{module.name} imports {missing}, not declared for it"


def test_the_extras_are_declared_and_all_takes_them_all_but_the_deep_rl_one():
    extras = {name: names(reqs) for name, reqs in PYPROJECT["optional-dependencies"].items()}
    assert {"matplotlib", "seaborn"} <= extras["figures"]
    assert {"jupyter", "papermill", "ipywidgets", "ipykernel", "matplotlib"} <= extras["notebooks"]
    assert {"gymnasium", "pettingzoo"} <= extras["env"]
    assert {"pytest", "nbval", "hypothesis", "nbformat", "papermill"} <= extras["test"]
    heavy = extras["rl"] - extras["env"]  # torch comes only when asked for by name
    assert set().union(*extras.values()) - heavy == extras["all"]
    assert "stable-baselines3" in heavy and not heavy & extras["all"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """balking installed without dependencies into a fresh folder, built from a copy of
    the files a source distribution holds (so the build writes nothing in the checkout).

    The build is isolated, as `make venv`'s is: the venv's setuptools cannot build a
    wheel without the `wheel` package, so pip takes setuptools from the registry or its
    cache. The copy shares the checkout's compiled kernel (`share_compiled_kernel`)."""
    src, target = tmp_path_factory.mktemp("src"), tmp_path_factory.mktemp("site")
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src)
    shutil.copytree(ROOT / "balking", src / "balking",
                    ignore=shutil.ignore_patterns("__pycache__"))
    pip = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                          "--target", str(target), str(src)], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr
    share_compiled_kernel(target / "balking")
    return target


@pytest.mark.slow
def test_the_installed_copy_runs_the_readme_example_and_stays_unchanged(installed,
                                                                        tmp_path):
    before = listing(installed)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    env = {**os.environ, "PYTHONPATH": str(installed), "BALKING_OUTPUT": str(tmp_path / "out")}
    run = subprocess.run([sys.executable, "-c", readme_example() + PROBE], cwd=cwd, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    probe = json.loads(run.stdout.split("PROBE ", 1)[1])
    assert Path(probe["file"]).is_relative_to(installed), probe["file"]
    assert probe["loaded"] == [], f"the example loaded optional modules {probe['loaded']}"
    after = listing(installed)
    written = sorted(f for f in before.keys() | after.keys() if before.get(f) != after.get(f))
    assert not written, f"the run wrote into the installed package: {written}"


@pytest.mark.slow
def test_the_installed_copy_carries_the_license_and_the_extras(installed):
    (info,) = installed.glob("balking-*.dist-info")
    metadata = (info / "METADATA").read_text()
    assert set(re.findall(r"^Provides-Extra: (\S+)$", metadata, re.M)) == set(
        PYPROJECT["optional-dependencies"])
    assert "MIT License" in "".join(p.read_text() for p in info.rglob("LICENSE"))
