"""The seaborn plots of balking.report.figures draw what the tables beside them hold: bars and
lines at the mean over seeds, error bars and bands at +-1 standard error of the mean, as
`balking.studies.stats` computes them without seaborn."""

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from balking import IndependentLearners, Scenario, train  # noqa: E402
from balking.report.figures import PALETTE, bars, mean_line  # noqa: E402
from balking.studies.stats import learning_curve, smoothed, summary  # noqa: E402

MODELS = ["FIFO", "SJF", "IL-O", "Naor", "always-balk"]


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


@pytest.fixture(scope="module")
def per_seed():
    """One row per model and seed, as the notebooks' per-seed means."""
    rng = np.random.default_rng(1)
    return pd.DataFrame({"model": np.repeat(MODELS, 12), "seed": np.tile(np.arange(12), 5),
                         "idle_time": rng.normal(150, 10, 60) + np.repeat(np.arange(5), 12)})


@pytest.fixture(scope="module")
def learning():
    """A short learning phase of IL-O on four seeds."""
    return train(Scenario(), IndependentLearners(observe_queue=True), 40, seeds=4)


def error_bar_ends(lines):
    """(x, low, high) of each error bar seaborn's barplot drew as a line."""
    return [(np.nanmean(x), np.nanmin(y), np.nanmax(y))
            for x, y in (line.get_data() for line in lines)]


def test_bars_stand_at_the_mean_with_sem_error_bars_in_order(ax, per_seed):
    bars(ax, per_seed, "idle_time", MODELS)
    table = summary(per_seed, by="model", metrics="idle_time").set_index("model").loc[MODELS]
    patches = [p for container in ax.containers for p in container]
    assert [p.get_x() + p.get_width() / 2 for p in patches] == pytest.approx(range(5))
    assert [p.get_height() for p in patches] == pytest.approx(table["mean"].to_list())
    ends = error_bar_ends(ax.lines)
    assert [e[0] for e in ends] == pytest.approx(range(5))
    assert [e[1] for e in ends] == pytest.approx((table["mean"] - table["sem"]).to_list())
    assert [e[2] for e in ends] == pytest.approx((table["mean"] + table["sem"]).to_list())
    assert [matplotlib.colors.to_hex(p.get_facecolor()) for p in patches] == [
        PALETTE[m].lower() for m in MODELS]
    assert [t.get_text() for t in ax.get_xticklabels()] == MODELS


def test_bars_set_the_models_apart_hatched_after_a_gap(ax, per_seed):
    bars(ax, per_seed, "idle_time", MODELS, apart=("Naor", "always-balk"), apart_label="extra")
    patches = [p for container in ax.containers for p in container]
    assert [p.get_x() + p.get_width() / 2 for p in patches] == pytest.approx(
        [0, 1, 2, 3.6, 5.2])
    assert [p.get_hatch() for p in patches] == [None, None, None, "//", "//"]
    assert [t.get_text() for t in ax.get_xticklabels()] == MODELS
    assert [t.get_text() for t in ax.texts] == ["extra"]


def test_mean_line_draws_the_learning_curve_and_its_sem_band(ax, learning):
    curve = learning_curve(learning, window=5)
    mean_line(ax, smoothed(learning, window=5), "episode", "smoothed", PALETTE["IL-O"], "IL-O")
    (line,) = ax.lines
    x, y = line.get_data()
    assert list(x) == curve["episode"].to_list()
    assert y == pytest.approx(curve["mean"].to_numpy())
    (band,) = ax.collections
    vertices = pd.DataFrame(band.get_paths()[0].vertices, columns=["x", "y"])
    edges = vertices.groupby("x")["y"].agg(["min", "max"])
    assert edges["min"].to_numpy() == pytest.approx((curve["mean"] - curve["sem"]).to_numpy())
    assert edges["max"].to_numpy() == pytest.approx((curve["mean"] + curve["sem"]).to_numpy())
    assert line.get_label() == "IL-O"


def test_mean_line_with_error_bars_draws_them_at_one_sem(ax, per_seed):
    frame = per_seed.assign(level=per_seed["model"].map({m: i for i, m in enumerate(MODELS)}))
    mean_line(ax, frame, "level", "idle_time", "black", "all", error_bars=True, marker="o")
    table = summary(frame, by="level", metrics="idle_time")
    (errors,) = ax.containers
    segments = errors.lines[2][0].get_segments()
    assert [s[0][1] for s in segments] == pytest.approx((table["mean"] - table["sem"]).to_list())
    assert [s[1][1] for s in segments] == pytest.approx((table["mean"] + table["sem"]).to_list())


def test_smoothed_is_each_seeds_moving_average(learning):
    smooth = smoothed(learning, window=5)
    one = smooth[smooth["seed"] == 2]
    raw = learning[learning["seed"] == 2].sort_values("episode")["team_reward"].to_numpy()
    assert one["smoothed"].iloc[10] == pytest.approx(raw[8:13].mean())
    assert one["smoothed"].iloc[0] == pytest.approx(raw[:3].mean())
    assert len(smooth) == len(learning)
    assert list(smooth.columns) == ["policy", "seed", "episode", "team_reward", "smoothed"]


def test_bars_draw_only_the_values_in_order(ax, per_seed):
    bars(ax, per_seed, "idle_time", ["IL-O", "FIFO"])
    table = summary(per_seed, by="model", metrics="idle_time").set_index("model")
    patches = [p for container in ax.containers for p in container]
    assert [p.get_height() for p in patches] == pytest.approx(
        table.loc[["IL-O", "FIFO"], "mean"].to_list())
    assert [t.get_text() for t in ax.get_xticklabels()] == ["IL-O", "FIFO"]
