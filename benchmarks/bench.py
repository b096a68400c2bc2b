"""Speed of the simulator and learners: decisions per second, and the paper's workload.

Run with `make bench`. One core: a single seed trained (or evaluated) for many episodes,
after a warm-up that compiles or loads the cached kernel. Both cores: the paper's whole
learning workload, TL, IL-U and IL-O, 30 seeds each, 4000 episodes each. Also the memory
held by TL's sparse table after 4000 episodes.
"""

from __future__ import annotations

import argparse
import time

import balking as b


def _rate(run, decisions_of, repeat: int) -> float:
    """Best decisions per second over `repeat` runs of `run()`."""
    best = 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        frame = run()
        best = max(best, decisions_of(frame) / (time.perf_counter() - t0))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50_000,
                        help="episodes of the one-core measurements (default 50000)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement, best kept")
    args = parser.parse_args()
    s = b.Scenario()
    learners = {"IL-O": lambda: b.IndependentLearners(observe_queue=True),
                "IL-U": lambda: b.IndependentLearners(observe_queue=False),
                "TL": b.TeamLearner}
    for make in learners.values():
        b.train(s, make(), 10, seeds=[0])
    decisions = lambda f: f["decisions"].sum()  # noqa: E731
    print(f"one core, {args.episodes} episodes of {s.episode_events} decisions, best of "
          f"{args.repeat}:")
    for name, make in learners.items():
        rate = _rate(lambda: b.train(s, make(), args.episodes, seeds=[0]), decisions, args.repeat)
        print(f"  train {name:5s} {rate / 1e6:6.2f} million decisions/s")
    trained = b.IndependentLearners(observe_queue=True)
    b.train(s, trained, 4000, seeds=[0])
    rate = _rate(lambda: b.evaluate(s, trained, args.episodes, seeds=[0]), decisions, args.repeat)
    print(f"  evaluate IL-O {rate / 1e6:5.2f} million decisions/s")
    rate = _rate(lambda: b.evaluate(s, b.AlwaysJoin(), args.episodes, seeds=[0]), decisions,
                 args.repeat)
    print(f"  evaluate FIFO {rate / 1e6:5.2f} million decisions/s")

    t0 = time.perf_counter()
    n = 0
    tl = None
    for name, make in learners.items():
        learner = make()
        n += b.train(s, learner, 4000, seeds=30)["decisions"].sum()
        tl = learner if name == "TL" else tl
    wall = time.perf_counter() - t0
    print(f"paper workload (3 learners x 30 seeds x 4000 episodes, {n / 1e6:.1f} million "
          f"decisions, both cores): {wall:.2f} s")
    sizes = [t.nbytes for t in tl.tables.values()]
    rows = [t.n_rows for t in tl.tables.values()]
    print(f"TL table after 4000 episodes: {max(rows)} states visited at most, "
          f"{max(sizes) / 2**20:.2f} MiB per seed at most")


if __name__ == "__main__":
    main()
