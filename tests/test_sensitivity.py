"""Tests of the sensitivity study's tables: the optimal-gap table against the exact solver,
the trend of a learning curve on synthetic curves of known slope, and the long runs'
shape on a short run."""

import numpy as np
import pandas as pd
import pytest

from balking import Scenario
from balking.exact.optimal import policy_value, queue_only, solve
from balking.studies.experiments import Runs, per_seed, test_phase
from balking.agents import registry
from balking.studies.sensitivity import (OPTIMAL_COLUMNS, fixed_agreement, long_runs,
                                         model_summary, optimal_gap, trend)
from balking.studies.stats import summary


FIXED = registry.fixed_policies(registry.OPTIMAL_GAP)


@pytest.fixture(scope="module")
def gap_table():
    return optimal_gap({"literal": Scenario()}, episodes=20, seeds=2, test_episodes=2)


def test_optimal_gap_holds_the_exact_values_of_the_optimum_and_the_fixed_policies(gap_table):
    table, seed_means = gap_table
    assert list(table.columns) == OPTIMAL_COLUMNS
    rows = table.set_index("model")
    problem = queue_only(Scenario())
    optimum = solve(problem)
    assert rows.loc["optimal", "reward_exact"] == optimum.value
    assert rows.loc["optimal", "idle_exact"] == optimum.idle_time
    assert rows.loc["optimal", "gap"] == 0.0
    for name, policy in FIXED.items():
        value, idle = policy_value(problem, policy.join_table(problem))
        assert rows.loc[name, "reward_exact"] == value and rows.loc[name, "idle_exact"] == idle
    assert rows.loc[["TL", "IL-U", "IL-O", "SJF"], "reward_exact"].isna().all()


def test_optimal_gap_is_the_optimum_minus_the_mean_test_reward_over_seeds(gap_table):
    table, seed_means = gap_table
    means = seed_means["literal"].groupby("model").team_reward.mean()
    rows = table.set_index("model")
    for model in ("TL", "IL-U", "IL-O", "FIFO", "SJF", "Naor", "always-balk"):
        assert rows.loc[model, "reward"] == pytest.approx(means[model], rel=1e-12)
        assert rows.loc[model, "gap"] == pytest.approx(
            rows.loc["optimal", "reward_exact"] - means[model], rel=1e-12)
    # The optimum bounds the exact value of every fixed policy.
    assert (rows.loc[list(FIXED), "reward_exact"] <= rows.loc["optimal", "reward_exact"]).all()


def test_fixed_agreement_is_the_largest_z_of_the_fixed_policies():
    table = pd.DataFrame({
        "reading": "literal", "model": ["FIFO", "Naor", "IL-O"],
        "reward": [1.0, 2.0, 9.0], "reward_sem": [0.5, 1.0, 0.1],
        "reward_exact": [2.0, 2.5, np.nan], "idle": [3.0, 3.0, 0.0], "idle_sem": [1.0, 0.5, 1.0],
        "idle_exact": [3.0, 4.5, np.nan], "gap": 0.0})
    z_reward, z_idle = fixed_agreement(table, ["FIFO", "Naor"])
    assert z_reward == 2.0 and z_idle == 3.0
    with pytest.raises(ValueError, match="models"):
        fixed_agreement(table, ["SJF"])


def test_model_summary_summarises_the_per_seed_means_of_each_reading():
    rng = np.random.default_rng(3)
    test = pd.DataFrame({"model": np.repeat(["FIFO", "IL-O"], 6), "seed": np.tile([0, 0, 1, 1, 2, 2], 2),
                         "episode": np.tile([0, 1], 6), "team_reward": rng.normal(size=12),
                         "idle_time": rng.normal(size=12)})
    runs = Runs(Scenario(), pd.DataFrame(), test)
    out = model_summary({"literal": runs, "rates": runs})
    expected = summary(per_seed(test), "model", ("team_reward", "idle_time"))
    assert out.reading.tolist() == ["literal"] * 4 + ["rates"] * 4
    pd.testing.assert_frame_equal(out[out.reading == "rates"].drop(columns="reading")
                                  .reset_index(drop=True), expected)
    with pytest.raises(ValueError, match="runs"):
        model_summary({"literal": test})


def curves(slopes_head, slopes_tail, blocks=10, block=100):
    """Learning curves of seeds whose reward rises by `slopes_head[s]` per episode over
    the first 8 blocks and `slopes_tail[s]` over the last 2 (continuous at the kink)."""
    rows = []
    for seed, (head, tail) in enumerate(zip(slopes_head, slopes_tail)):
        kink = 0.8 * (blocks - 1) * block
        for k in range(blocks):
            x = k * block
            y = head * x if x < kink else head * kink + tail * (x - kink)
            rows.append(("literal", "TL", seed, x, y))
    return pd.DataFrame(rows, columns=["reading", "model", "seed", "block_start", "team_reward"])


def test_trend_fits_the_last_fifth_of_each_seed_per_10000_episodes():
    blocks = curves([5e-3, 5e-3, 5e-3], [1e-4, 2e-4, 3e-4])
    mean, sem = trend(blocks, "literal")
    slopes = np.array([1.0, 2.0, 3.0])  # per 10000 episodes
    assert mean == pytest.approx(slopes.mean(), rel=1e-9)
    assert sem == pytest.approx(slopes.std(ddof=1) / np.sqrt(3), rel=1e-9)
    # Fitting the whole curve sees the steeper head.
    assert trend(blocks, "literal", tail=1.0)[0] > 10


@pytest.mark.parametrize("kwargs, match", [({"tail": 0.0}, "tail"), ({"per": -1.0}, "per"),
                                           ({"reading": "rates"}, "reading and model")])
def test_trend_rejects_bad_arguments(kwargs, match):
    blocks = curves([1e-3, 1e-3], [1e-3, 1e-3])
    with pytest.raises(ValueError, match=match):
        trend(blocks, **{"reading": "literal", **kwargs})


def test_long_runs_puts_the_long_learner_beside_the_usual_runs():
    base = Scenario()
    usual = {"literal": test_phase(base, 30, 2, 2)}
    long = long_runs({"literal": base}, usual, checkpoints=[20, 40], seeds=2, test_episodes=2,
                     block=10)
    tested = long.seed_means.groupby("model").trained_episodes.unique()
    assert sorted(tested["TL"]) == [20, 40] and list(tested["IL-O"]) == [30]
    assert set(long.blocks.model) == {"TL", "IL-O"}
    assert long.blocks.query("model == 'TL'").block_start.max() == 30
    ilo = usual["literal"].test.query("model == 'IL-O'")
    row = long.test.query("model == 'IL-O' and metric == 'team_reward'").iloc[0]
    assert row["mean"] == pytest.approx(ilo.groupby("seed").team_reward.mean().mean(), rel=1e-12)
    assert {"team_reward_mean", "team_reward_sem", "idle_time_mean"} <= set(long.curve.columns)
    with pytest.raises(ValueError, match="runs"):
        long_runs({"rates": base}, usual, checkpoints=[20], seeds=2, test_episodes=2)
