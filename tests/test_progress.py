"""Progress bars are opt-in: `progress=True` or BALKING_PROGRESS=1, never under TQDM_DISABLE."""

import pytest

from balking import AlwaysJoin, Scenario, evaluate
from balking.simulation.runners import _show_progress


@pytest.fixture(autouse=True)
def no_progress_variables(monkeypatch):
    monkeypatch.delenv("BALKING_PROGRESS", raising=False)
    monkeypatch.delenv("TQDM_DISABLE", raising=False)


@pytest.mark.parametrize("env, progress, shown", [
    ({}, None, False),
    ({}, True, True),
    ({}, False, False),
    ({"BALKING_PROGRESS": "1"}, None, True),
    ({"BALKING_PROGRESS": "1"}, False, False),
    ({"BALKING_PROGRESS": "0"}, None, False),
    ({"BALKING_PROGRESS": "yes"}, None, False),
    ({"TQDM_DISABLE": "1"}, True, False),
    ({"TQDM_DISABLE": "1", "BALKING_PROGRESS": "1"}, None, False),
    ({"TQDM_DISABLE": ""}, True, True),
])
def test_when_a_bar_is_shown(monkeypatch, env, progress, shown):
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    assert _show_progress(progress) is shown


@pytest.mark.parametrize("progress", ["no", 1, 0, 1.0])
def test_progress_must_be_none_or_a_bool(progress):
    with pytest.raises(TypeError, match="progress must be None or a bool"):
        evaluate(Scenario(), AlwaysJoin(), episodes=1, seeds=1, progress=progress)


def test_no_bar_by_default(capfd):
    evaluate(Scenario(), AlwaysJoin(), episodes=2, seeds=2)
    assert capfd.readouterr().err == ""


def test_a_bar_when_asked(capfd):
    evaluate(Scenario(), AlwaysJoin(), episodes=2, seeds=2, progress=True)
    assert "evaluate" in capfd.readouterr().err
