"""The deep-RL baseline: Stable-Baselines3's PPO and DQN, each on several training seeds,
scored on the test episodes of the paper's policies and learners
(`balking.studies.deep_rl.baseline`).

Needs the `rl` extra (docs/learning.md gives the CPU-only route for torch). Each run is a
job of `balking.studies.jobs`: with `$BALKING_CACHE` set (this script sets it to the
repository's `.cache/runs` if it is not), a finished run is kept, so that a stopped
baseline run again resumes at its next run; `$BALKING_SCHEDULER` sends the runs to a dask
cluster. The references (FIFO, Naor, IL-O, TL, the best threshold rule) are read from
their kept study (`balking.studies.compare.reference_means`) once computed.

    nice -n 10 python examples/train_ppo.py --out data/ppo-baseline.csv

writes the summary there and the runs beside it (`deep-rl-runs.csv`).
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algorithms", nargs="+", default=["PPO", "DQN"])
    parser.add_argument("--train-seeds", type=int, default=5,
                        help="training seeds per algorithm (0 .. n-1; default 5)")
    parser.add_argument("--timesteps", type=int, default=24_576,
                        help="training decisions per run (default 24576: 12 of PPO's rollouts)")
    parser.add_argument("--test-seeds", type=int, default=30)
    parser.add_argument("--episodes", type=int, default=30, help="test episodes per seed")
    parser.add_argument("--train-episodes", type=int, default=4000,
                        help="learning episodes per seed of IL-O and TL (the paper's 4000)")
    parser.add_argument("--out", type=Path, help="write the summary here (CSV)")
    args = parser.parse_args(argv)
    os.environ.setdefault("BALKING_CACHE", str(ROOT / ".cache" / "runs"))
    from balking import Scenario
    from balking.studies.deep_rl import baseline, rl_versions
    from balking.studies.experiments import Budget

    start = time.perf_counter()
    budget = Budget(args.train_episodes, args.test_seeds, args.episodes)
    tables = baseline(Scenario(), args.algorithms, args.train_seeds, args.timesteps, budget,
                      progress=True)
    wall = time.perf_counter() - start
    versions = ", ".join(f"{k} {v}" for k, v in rl_versions().items())
    command = shlex.join(["python", "examples/train_ppo.py", *(argv or sys.argv[1:])])
    summary = tables["summary"].assign(timesteps=args.timesteps, versions=versions,
                                       command=command)
    runs = tables["runs"].assign(timesteps=args.timesteps)
    shown = summary[(summary.metric == "team_reward") & (summary.reference.isin(["", "Naor"]))]
    print(f"{wall:.0f} s; test team reward per episode (95 % t intervals over the seeds of "
          f"`over`; difference: from Naor's rule on the same test episodes):")
    print(shown[["policy", "reference", "mean", "low", "high", "seeds", "over", "difference",
                 "difference_low", "difference_high"]].round(2).to_string(index=False))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        summary.to_csv(args.out, index=False, float_format="%.6g")
        runs.to_csv(args.out.with_name("deep-rl-runs.csv"), index=False, float_format="%.6g")
        print(f"written {args.out} and {args.out.with_name('deep-rl-runs.csv')}")


if __name__ == "__main__":
    main()
