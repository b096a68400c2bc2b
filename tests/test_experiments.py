"""Tests of the per-seed summaries on synthetic frames with known answers (no training),
and of the noise test's noise scale."""

import numpy as np
import pandas as pd
import pytest

from balking import IndependentLearners, Scenario, TeamLearner, evaluate, train
from balking.studies import experiments
from balking.studies.experiments import long_training, noise_test, per_seed
from balking.studies.stats import paired_change, summary


def learning_frame(lengths, seeds=3):
    """Episodes 0 .. n - 1 of each seed of each model in `lengths` (model -> n), with
    team_reward = 10 seed + episode."""
    rows = [(model, seed, e, 10.0 * seed + e)
            for model, n in lengths.items() for seed in range(seeds) for e in range(n)]
    return pd.DataFrame(rows, columns=["model", "seed", "episode", "team_reward"])


def test_per_seed_last_averages_the_final_episodes_of_each_group():
    means = per_seed(learning_frame({"A": 10, "B": 4}), last=3).set_index(["model", "seed"])
    assert len(means) == 6
    # A: episodes 7, 8, 9; B: episodes 1, 2, 3.
    assert means.loc[("A", 2), "team_reward"] == 28.0
    assert means.loc[("B", 0), "team_reward"] == 2.0


def test_per_seed_last_longer_than_the_run_takes_every_episode():
    frame = learning_frame({"A": 4})
    assert per_seed(frame, last=100).equals(per_seed(frame))


@pytest.mark.parametrize("last", [0, -1, 2.5, True, "500"])
def test_per_seed_rejects_a_bad_last(last):
    with pytest.raises(ValueError, match="last"):
        per_seed(learning_frame({"A": 4}), last=last)


def per_seed_frame(effects, seeds=4):
    """One row per (model, noise, seed): idle_time = 100 seed + effect of (model, noise),
    team_reward = -idle_time."""
    rows = [(model, noise, seed, 100.0 * seed + effect)
            for (model, noise), effect in effects.items() for seed in range(seeds)]
    frame = pd.DataFrame(rows, columns=["model", "noise", "seed", "idle_time"])
    frame["team_reward"] = -frame["idle_time"]
    return frame


EFFECTS = {("IL-O", 0.0): 1.0, ("IL-O", 0.5): 4.0, ("FIFO", 0.0): 2.0, ("FIFO", 0.5): 7.0}


def test_paired_change_removes_the_seed_effect():
    change = paired_change(per_seed_frame(EFFECTS), "noise", 0.0, by="model")
    assert len(change) == 8 and (change["noise"] == 0.5).all()
    by_model = change.groupby("model")
    assert by_model["idle_time"].agg(["min", "max"]).to_dict("index") == {
        "FIFO": {"min": 5.0, "max": 5.0}, "IL-O": {"min": 3.0, "max": 3.0}}
    assert (change["team_reward"] == -change["idle_time"]).all()
    # Paired, the seed-to-seed spread (100 a seed) cancels: the SEM of the change is 0.
    table = summary(change, by=["model", "noise"]).set_index(["model", "metric"])
    assert table.loc[("IL-O", "idle_time"), "mean"] == 3.0
    assert table.loc[("IL-O", "idle_time"), "sem"] == 0.0


def test_paired_change_keeps_the_row_order_and_drops_seeds_without_baseline():
    frame = per_seed_frame(EFFECTS).sample(frac=1.0, random_state=np.random.default_rng(1))
    frame = frame[~((frame["noise"] == 0.0) & (frame["seed"] == 3))]
    change = paired_change(frame, "noise", 0.0, by="model")
    expected = frame[(frame["noise"] != 0.0) & (frame["seed"] != 3)]
    assert list(zip(change["model"], change["seed"])) == list(zip(expected["model"],
                                                                  expected["seed"]))


def test_paired_change_checks_its_input():
    frame = per_seed_frame(EFFECTS)
    with pytest.raises(ValueError, match="baseline"):
        paired_change(frame, "noise", 0.25, by="model")
    with pytest.raises(ValueError, match="wait_time"):
        paired_change(frame, "noise", 0.0, metrics=("wait_time",), by="model")
    with pytest.raises(ValueError, match="one row per"):
        paired_change(frame, "noise", 0.0)  # two models share each seed's baseline


def test_noise_test_reads_the_level_as_noise_scale_says():
    """With noise_scale "stdev" a level of 0.5 is the factor's standard deviation: the
    rates of IL-O's and FIFO's episodes spread sqrt(3) times wider than with a half-width
    of 0.5, on the same uniforms, beyond 1 +- 0.5 on some episode."""
    s = Scenario()
    learner = IndependentLearners(observe_queue=True)
    train(s, learner, 50, seeds=[0, 1], progress=False)
    half = noise_test(s, learner, [0.0, 0.5], 40)
    stdev = noise_test(s, learner, [0.0, 0.5], 40, noise_scale="stdev")
    for model in ("IL-O", "FIFO"):
        a, b = (f[(f.model == model) & (f.noise == 0.5)].lam / 0.25 - 1 for f in (half, stdev))
        np.testing.assert_allclose(b.to_numpy(), 3**0.5 * a.to_numpy(), rtol=1e-9)
        assert (b.abs() > 0.5).any() and (a.abs() <= 0.5).all()
    assert (stdev[stdev.noise == 0.0].lam == 0.25).all()


def test_long_training_tests_each_checkpoint_as_a_run_of_that_length_and_is_kept(
        tmp_path, monkeypatch):
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    s, seeds = Scenario(), [0, 1, 2]
    curve, tests = long_training(s, "TL", checkpoints=[8, 3], seeds=seeds, test_episodes=2,
                                 block=2)
    for n in (3, 8):
        trained = TeamLearner()
        train(s, trained, n, seeds)
        expected = evaluate(s, trained, 2).drop(columns="policy")
        got = tests[tests.trained_episodes == n].reset_index(drop=True)
        assert (got.model == "TL").all()
        pd.testing.assert_frame_equal(got[list(expected.columns)], expected,
                                      check_exact=True, check_dtype=False)
    # The blocks of 2 episodes of one run of 8, the block cut by the checkpoint at 3 whole.
    one_run = train(s, TeamLearner(), 8, seeds).assign(block_start=lambda f: f.episode // 2 * 2)
    blocks = one_run.groupby(["seed", "block_start"])[["team_reward", "idle_time"]].mean()
    assert list(zip(curve.seed, curve.block_start)) == list(blocks.index)
    assert curve.team_reward.to_numpy() == pytest.approx(blocks.team_reward.to_numpy(),
                                                         rel=1e-12)
    assert curve.idle_time.to_numpy() == pytest.approx(blocks.idle_time.to_numpy(), rel=1e-12)
    kept = sorted(p.name for p in (tmp_path / "data" / "cache").iterdir())
    key = kept[0].split("-")[2]
    assert kept == [f"long-training-{key}{end}"
                    for end in ("-curve.csv.gz", "-tests.csv.gz", ".json")]

    def never(*args):
        raise AssertionError("the kept tables should have been read")

    monkeypatch.setattr(experiments, "_long_training", never)
    again = long_training(s, "TL", [3, 8], seeds, 2, 2)
    assert again[0].equals(curve) and again[1].equals(tests)


@pytest.mark.parametrize("cores", [1, 2, 5])
def test_long_training_gives_the_same_tables_on_any_number_of_cores(tmp_path, monkeypatch,
                                                                    cores):
    """Its seeds are cut into a job per `os.cpu_count()` of them; the tables must not
    depend on that cut (rows in the order of the checkpoints, then the seeds)."""
    monkeypatch.setenv("BALKING_OUTPUT", str(tmp_path))
    s, seeds = Scenario(), [0, 1, 2, 3, 4]
    monkeypatch.setattr(experiments.os, "cpu_count", lambda: 1)
    one = experiments._long_training(s, "IL-O", [3, 6], seeds, 2, 2, None)
    monkeypatch.setattr(experiments.os, "cpu_count", lambda: cores)
    many = experiments._long_training(s, "IL-O", [3, 6], seeds, 2, 2, None)
    for a, b in zip(one, many):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    tests = many[1]
    assert list(tests.trained_episodes.unique()) == [3, 6]
    assert list(tests[tests.trained_episodes == 3].seed.unique()) == seeds
