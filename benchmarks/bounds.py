"""Time of the full model's exact optimum at the paper's scenario (`balking.exact.bounds`).

Run with `.venv/bin/python benchmarks/bounds.py [--repeats N] [--operators C]`. It
measures, in seconds, the state space's construction (a Python loop over the 457 446
states of five boats of six tasks, done once per process, fleet and number of operators)
and one backward induction per objective after a warm-up that compiles or loads the
compiled stage loop, each the best of `--repeats` runs, with C FIFO operators (1, the
paper's, by default).
"""

from __future__ import annotations

import argparse
import time

import balking as b
from balking.exact import bounds
from balking.exact.optimal import OBJECTIVES


def best_of(repeats: int, f) -> float:
    """The least wall time of `repeats` calls of `f`."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--operators", type=int, default=1)
    args = parser.parse_args()
    s = b.Scenario(n_operators=args.operators)
    n, tasks = s.n_boats, max(s.tasks)

    def build():
        bounds._space.cache_clear()
        bounds._space(n, tasks, min(s.n_operators, n))

    print(f"state space ({bounds.state_count(n, tasks)} states): "
          f"{best_of(args.repeats, build):.2f} s")
    bounds.full_optimum(s, "idle_time")  # warm-up: compiles or loads the stage loop
    for objective in OBJECTIVES:
        seconds = best_of(args.repeats, lambda: bounds.full_optimum(s, objective))
        print(f"exact optimum, {objective}: {seconds:.2f} s")


if __name__ == "__main__":
    main()
