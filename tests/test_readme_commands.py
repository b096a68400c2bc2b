"""The README's notebook commands, run as a new user would in a fresh clone: they work and
leave `git status` clean, and a notebook that fails leaves figures/ and data/ alone."""

import re
import subprocess

import pytest

from balking.store.paths import ROOT
from clones import clone_repository, git_status, snapshot, user_environment


def notebook_commands() -> list[str]:
    """The papermill command lines of the README's "Notebooks" section."""
    section = (ROOT / "README.md").read_text().split("\n## Notebooks\n")[1].split("\n## ")[0]
    blocks = re.findall(r"```sh\n(.*?)```", section, flags=re.S)
    return [line for block in blocks for line in block.splitlines() if "papermill" in line]


def run(command: str, repo, tmp_path) -> subprocess.CompletedProcess:
    """`command` in `repo`, with its /tmp/ paths moved into `tmp_path`."""
    return subprocess.run(["bash", "-c", command.replace("/tmp/", f"{tmp_path}/")], cwd=repo,
                          env=user_environment(), capture_output=True, text=True, timeout=600)


def test_the_readme_has_notebook_commands():
    commands = notebook_commands()
    assert len(commands) >= 2
    assert any("BALKING_OUTPUT=" in c for c in commands)
    assert any("BALKING_OUTPUT=" not in c for c in commands)


@pytest.mark.slow
def test_the_readme_commands_work_and_leave_git_status_clean(tmp_path):
    repo = clone_repository(tmp_path)
    for command in notebook_commands():
        result = run(command, repo, tmp_path)
        assert result.returncode == 0, f"{command}\n{result.stderr[-3000:]}"
        output = re.search(r"BALKING_OUTPUT=(\S+)", command)
        folder = (tmp_path / output[1].removeprefix("/tmp/") if output
                  else repo / "balking-output")
        assert list((folder / "figures").glob("*.png")), f"{command}: no figure in {folder}"
        assert git_status(repo) == "", f"{command} changed the clone"


@pytest.mark.slow
def test_a_failing_notebook_writes_nothing_even_into_the_repository(tmp_path):
    repo = clone_repository(tmp_path)
    before = snapshot(repo, "figures", "data")
    result = run(f'BALKING_OUTPUT={repo} .venv/bin/papermill -k python3 '
                 f'notebooks/02_learning_phase.ipynb /tmp/bad.ipynb -p seeds 2 '
                 f'-y "mu_after: [-1]"', repo, tmp_path)
    assert result.returncode != 0
    assert "mu_after[0] must be" in result.stderr
    assert snapshot(repo, "figures", "data") == before
    assert git_status(repo) == ""
