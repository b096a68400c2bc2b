"""A deep-RL baseline: Stable-Baselines3's PPO (or DQN) trained on the team environment,
scored on the test episodes of the paper's policies and learners.

Needs the `rl` extra (`pip install "balking[rl]"`: stable-baselines3, torch). The agent
trains on `gymnasium.make("balking/TeamFlat-v0")`: the team's joint state with N_q and the
decision's index, as a flat Box, on the training streams of `--train-seed` (never the test
set); it is then run greedily, through `balking.simulation.external.ExternalPolicy`, on the
test streams of seeds 0 .. 29, which FIFO, Naor, IL-O, TL (trained 4000 episodes per seed),
the best threshold rule and the exact optimum (where one exists) meet too, and
`balking.studies.compare.comparison` pairs them by seed.

    python examples/train_ppo.py --steps 150000 --out data/ppo-baseline.csv

One core (torch's threads set to 1); the command, budget, wall time and library versions
are columns of the table written.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

import gymnasium

import balking.env  # noqa: F401  (registers the balking/ ids)
from balking import Scenario
from balking.simulation.external import ExternalPolicy
from balking.studies.compare import comparison

ENV_ID = "balking/TeamFlat-v0"
FEATURES = ("n_q", "decision")
"""The team view's optional entries in `ENV_ID` (see `balking.env.registration.IDS`)."""


def train(algorithm: str, steps: int, seed: int, train_seed: int):
    """`algorithm` ("ppo" or "dqn", Stable-Baselines3's defaults) trained `steps` decisions
    on the training streams of `train_seed`."""
    import torch
    from stable_baselines3 import DQN, PPO

    torch.set_num_threads(1)
    env = gymnasium.make(ENV_ID, scenario=Scenario())
    make = {"ppo": PPO, "dqn": DQN}[algorithm]
    model = make("MlpPolicy", env, seed=seed, device="cpu", verbose=0)
    model.env.seed(train_seed)  # the model's seed also seeds its env's next reset: override
    model.learn(total_timesteps=steps)
    return model


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algorithm", choices=("ppo", "dqn"), default="ppo")
    parser.add_argument("--steps", type=int, default=150_000,
                        help="training decisions (default 150000)")
    parser.add_argument("--seed", type=int, default=0, help="the learner's seed")
    parser.add_argument("--train-seed", type=int, default=0,
                        help="the seed whose training streams it learns on")
    parser.add_argument("--test-seeds", type=int, default=30)
    parser.add_argument("--episodes", type=int, default=30, help="test episodes per seed")
    parser.add_argument("--train-episodes", type=int, default=4000,
                        help="learning episodes per seed of IL-O and TL (the paper's 4000)")
    parser.add_argument("--out", type=Path, help="write the comparison table here (CSV)")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be >= 1, got {args.steps}")
    import stable_baselines3
    import torch

    t0 = time.perf_counter()
    model = train(args.algorithm, args.steps, args.seed, args.train_seed)
    wall = time.perf_counter() - t0
    name = args.algorithm.upper()
    act = lambda observation: model.predict(observation, deterministic=True)[0]
    table = comparison(Scenario(), {name: ExternalPolicy(act, view="team", features=FEATURES,
                                                         name=name)},
                       episodes=args.episodes, seeds=args.test_seeds,
                       train_episodes=args.train_episodes)
    table = table.assign(
        algorithm=name, timesteps=args.steps, learner_seed=args.seed,
        train_seed=args.train_seed, train_seconds=round(wall, 1),
        versions=f"stable-baselines3 {stable_baselines3.__version__}, torch "
                 f"{torch.__version__}, gymnasium {gymnasium.__version__}",
        command=shlex.join(["python", "examples/train_ppo.py", *(argv or sys.argv[1:])]))
    shown = table[table.metric == "team_reward"]
    print(f"{name}, {args.steps} decisions on one core in {wall:.0f} s; test team reward "
          f"per episode, mean over {args.test_seeds} seeds:")
    print(shown[shown.policy == name][["reference", "mean", "sem", "difference",
                                       "difference_sem"]].round(2).to_string(index=False))
    print(shown.drop_duplicates("policy")[["policy", "mean", "sem"]].round(2)
          .to_string(index=False))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.out, index=False, float_format="%.6g")
        print(f"written {args.out}")


if __name__ == "__main__":
    main()
