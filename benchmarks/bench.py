"""Speed of the simulator and learners against the machine's limit.

Run with `make bench` (or `.venv/bin/python benchmarks/bench.py`). Everything runs in
one process, side by side, each measurement repeated in turns and its best kept, after a
warm-up that compiles or loads the cached kernel; on one core in the thread's CPU time
(`CLOCK`), the step-by-step environments and the workload on every core in wall time:

- one core: the minimal loop (below), the test phase of FIFO and IL-O training in loops
  specialized to them (`specialized.py`, checked equal to the kernel to the last bit:
  the kernel's draws and heap, their scalars in local variables, IL-O's operator a ring
  of release times), IL-O, IL-U and TL training, FIFO
  and IL-O test phase, in nanoseconds per decision and as a fraction of the minimal
  loop's speed; each of IL-O, IL-U, TL training and the FIFO test phase both through
  `train` or `evaluate` and as the compiled loop alone (`kernel_only`, `fixed_only`),
  and the share of the loop's speed that the call keeps;
- IL-O training in a dedicated loop of the paper's scenario (`dedicated.py`, checked for
  the kernel's statistics: it draws as it needs and keeps its working boats in a list),
  and the kernel's speed as a share of it and of the specialized IL-O loop;
- TL against its own limit (`team_limit.py`): the minimal loop finding its rows in TL's
  trained table;
- scaling: IL-O and TL training and FIFO with 5, 20, 50 and 500 boats (6 tasks each), on
  as many decisions for each fleet (400 000 at most);
- operators: IL-O training and FIFO with c = 1 .. 4 operators, at 5 and 50 boats;
- the step-by-step environments (PettingZoo with its usual wrappers, Gymnasium);
- the fixed cost of a call, and the paper's whole workload on every core.

The minimal loop does only what no simulation of this model can skip: for each decision
the draws the model needs (two exponentials and three uniforms of the environment, one
uniform of the agent; and, per episode, one exponential per task) and one Q-value read
and written. It simulates nothing; it bounds how fast a decision can be.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np
from numba import njit

import balking as b
import dedicated
import specialized
import team_limit
from balking.env import TeamEnv, env
from balking.model import kernel
from balking.model.kernel import environment
from balking.model.streams import streams
from balking.simulation import runners


@njit(cache=True, nogil=True)
def minimal_loop(rng_env, rng_agent, episodes, decisions, tasks, Q):
    """The irreducible work of `episodes` episodes of `decisions` decisions."""
    total = 0.0
    for _ in range(episodes):
        for _ in range(tasks):
            total += rng_env.standard_exponential()
        for _ in range(decisions):
            gap = rng_env.standard_exponential()
            length = rng_env.standard_exponential()
            row = int(rng_env.random() * Q.shape[0])
            fail = rng_env.random() < 0.5
            action = int(rng_env.random() < 0.5) if rng_agent.random() < 0.1 else 0
            r = gap - length if fail else gap
            Q[row, action] += 0.1 * (r - Q[row, action])
    return total + Q.sum()


CLOCK = time.thread_time
"""The clock of the one-core measurements: the calling thread's CPU time, in which every
one of them runs (`train` and `evaluate` start no thread for one seed), so that the
time others take of a shared machine's cores is not counted (their share of the caches
and of the memory's bandwidth still is)."""


def best(run, repeat: int) -> float:
    """Best time by `CLOCK` over `repeat` calls of run()."""
    times = []
    for _ in range(repeat):
        t0 = CLOCK()
        run()
        times.append(CLOCK() - t0)
    return min(times)


def decisions_of(run) -> int:
    """The decisions of run(): a table's column, or a count itself."""
    result = run()
    return result if isinstance(result, int) else int(result["decisions"].sum())


def kernel_only(scenario: b.Scenario, make, episodes: int, seed: int = 0):
    """A function that runs the compiled loop alone (`balking.model.kernel.run`, in one
    call) on `episodes` training episodes of seed `seed` of a new learner `make()`, and
    returns their decisions: what `train` adds around it (the checks, the chunks and
    their progress, the result table, the threads) left out."""
    env = environment(scenario)
    phase, factors = np.zeros(episodes, np.int64), np.ones((episodes, 2))
    out = np.empty((episodes, len(kernel.METRICS)))

    def run():
        learner = make()
        table = learner.table(seed, scenario)
        key = np.zeros(table.arrays.keys.shape[1], np.int64)
        kernel.run(env, kernel.new_sim(env), phase, factors, *streams(seed, "train")[:3],
                   table.arrays, table.spec, learner.rule, True, 0, key, out)
        return int(out[:, kernel.METRICS.index("decisions")].sum())
    return run


def fixed_only(scenario: b.Scenario, policy: b.Policy, episodes: int, seed: int = 0):
    """A function that runs the compiled loop of a fixed policy's test episodes
    (`balking.simulation.runners.run_fixed`) without `evaluate`'s checks, table and
    threads, and returns their decisions."""
    env = environment(scenario)
    join = runners.policy_array(policy, scenario)
    phase, factors = np.zeros(episodes, np.int64), np.ones((episodes, 2))

    def run():
        out = runners.run_fixed(env, join, phase, factors, streams(seed, "test"))
        return int(out[:, kernel.METRICS.index("decisions")].sum())
    return run


def one_core(episodes: int, repeat: int) -> None:
    s = b.Scenario()
    learners = {"IL-O": lambda: b.IndependentLearners(observe_queue=True),
                "IL-U": b.IndependentLearners, "TL": b.TeamLearner}
    trained = b.IndependentLearners(observe_queue=True)
    b.train(s, trained, 4000, seeds=[0])
    fifo = replace(s, discipline="fifo")
    specialized.check(s, 1000, 0)
    print("the dedicated IL-O loop against train (means over 16 seeds x 2000 episodes):")
    print(dedicated.check().to_string(index=False))
    runs = {"FIFO specialized": lambda: specialized.run(fifo, episodes, 0),
            "IL-O specialized": lambda: specialized.train(
                s, b.IndependentLearners(observe_queue=True), episodes, 0),
            "dedicated IL-O": lambda: dedicated.run(episodes, 0)}
    for name, make in learners.items():
        runs[f"kernel {name}"] = kernel_only(s, make, episodes)
        runs[f"train {name}"] = lambda make=make: b.train(s, make(), episodes, seeds=[0])
    runs["kernel FIFO"] = fixed_only(fifo, b.AlwaysJoin(), episodes)
    runs["test FIFO"] = lambda: b.evaluate(fifo, b.AlwaysJoin(), episodes, seeds=[0])
    runs["test IL-O"] = lambda: b.evaluate(s, trained, episodes, seeds=[0])
    counts = {name: decisions_of(run) for name, run in runs.items()}
    Q = np.zeros((525, 2))
    rngs = [np.random.default_rng(k) for k in (1, 2)]
    n_minimal = episodes * s.episode_events
    minimal_loop(*rngs, 10, s.episode_events, s.n_locations, Q)
    times = {name: [] for name in ["minimal loop", *runs]}
    for _ in range(repeat):  # in turns, so that a slow moment hits every measurement
        times["minimal loop"].append(best(
            lambda: minimal_loop(*rngs, episodes, s.episode_events, s.n_locations, Q), 1))
        for name, run in runs.items():
            times[name].append(best(run, 1))
    per = {name: min(ts) / (n_minimal if name == "minimal loop" else counts[name])
           for name, ts in times.items()}
    limit = per["minimal loop"]
    print(f"one core, {episodes} episodes of the paper's scenario, best of {repeat} turns "
          f"(CPU time of the thread):")
    print(f"  {'run':16s} {'ns/decision':>12s} {'million/s':>10s} {'of the limit':>13s} "
          f"{'of the kernel':>14s} {'of dedicated':>13s} {'of specialized':>15s}")
    alone = {f"train {name}": f"kernel {name}" for name in learners}
    alone["test FIFO"] = "kernel FIFO"
    for name, p in per.items():
        of_kernel = f"{per[alone[name]] / p:14.2f}" if name in alone else " " * 14
        training = name.endswith(" IL-O") and name != "test IL-O"
        of_dedicated = f"{per['dedicated IL-O'] / p:13.2f}" if training else ""
        of_specialized = f"{per['IL-O specialized'] / p:15.2f}" if training else ""
        print(f"  {name:16s} {p * 1e9:12.1f} {1e-6 / p:10.2f} {limit / p:13.2f} {of_kernel} "
              f"{of_dedicated} {of_specialized}")
    print("  (kernel X: the compiled loop alone, in one call; train/test X: the same "
          "episodes through train or evaluate; FIFO specialized: the same metrics as test "
          "FIFO, and IL-O specialized the same metrics and table as train IL-O, from loops "
          "written for them, their scalars in local variables; dedicated IL-O: IL-O "
          "training in a loop written for the paper's scenario, drawing as it needs, its "
          "working boats a list, checked for the same statistics above)")


def team(episodes: int, repeat: int) -> None:
    """TL against its own limit (`team_limit.team_loop`): the minimal loop, that loop
    finding its rows in TL's table, TL's kernel training, and TL acting greedily on the
    trained table (the compiled loop alone, one seed), alternated."""
    s = b.Scenario()
    learner = b.TeamLearner()
    b.train(s, learner, episodes, seeds=[0])
    table = learner.tables[0].arrays
    n = episodes * s.episode_events
    args = team_limit.setup(table, n)
    rngs = [np.random.default_rng(k) for k in (1, 2)]
    env = environment(s)
    phase, factors = np.zeros(episodes, np.int64), np.ones((episodes, 2))
    out = np.empty((episodes, len(kernel.METRICS)))
    key = np.zeros(table.keys.shape[1], np.int64)

    def acting():
        kernel.run(env, kernel.new_sim(env), phase, factors, *streams(0, "test")[:3], table,
                   learner.tables[0].spec, learner.rule, False, 0, key, out)
        return int(out[:, kernel.METRICS.index("decisions")].sum())

    Q = np.zeros((525, 2))

    def limit():
        minimal_loop(*rngs, episodes, s.episode_events, s.n_locations, Q)
        return n

    def team_loop():
        team_limit.team_loop(*rngs, episodes, s.episode_events, s.n_locations, *args)
        return n

    runs = {"minimal loop": limit, "team loop": team_loop,
            "kernel TL": kernel_only(s, b.TeamLearner, episodes),
            "kernel test TL": acting}
    counts = {name: run() for name, run in runs.items()}
    times = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            times[name].append(best(run, 1))
    per = {name: min(ts) / counts[name] for name, ts in times.items()}
    print(f"TL against its own limit, {episodes} episodes, best of {repeat} turns (CPU time "
          f"of the thread): its table "
          f"{int(table.size[0])} states, {learner.tables[0].nbytes / 2**20:.1f} MiB")
    print(f"  {'run':16s} {'ns/decision':>12s} {'of the limit':>13s} {'of the team loop':>17s}")
    for name, p in per.items():
        print(f"  {name:16s} {p * 1e9:12.1f} {per['minimal loop'] / p:13.2f} "
              f"{per['team loop'] / p:17.2f}")
    print("  (team loop: the minimal loop finding each decision's row in TL's trained "
          "table, by TL's hashing, states drawn with TL's visit frequencies)")


def scaling(repeat: int) -> None:
    print("scaling: ns per decision, n boats with 6 tasks each and 4 n decisions an "
          "episode (the paper's 5 boats, 30 tasks, 20 decisions, scaled)")
    print(f"  {'boats':>6s} {'train IL-O':>12s} {'test FIFO':>12s} {'TL':>12s}")
    first = None
    for n in (5, 20, 50, 500):
        s = b.Scenario(n_boats=n, n_locations=6 * n, episode_events=4 * n)
        episodes = max(4, 100_000 // n)
        rows = []
        for run in (lambda: b.train(s, b.IndependentLearners(observe_queue=True), episodes,
                                    seeds=[0]),
                    lambda: b.evaluate(s, b.AlwaysJoin(), episodes, seeds=[0]),
                    lambda: b.train(s, b.TeamLearner(), episodes, seeds=[0])):
            d = decisions_of(run)
            rows.append(best(run, repeat) / d * 1e9)
        first = first or rows
        growth = " ".join(f"x{r / f:.1f}" for r, f in zip(rows, first))
        print(f"  {n:6d} " + " ".join(f"{r:12.1f}" for r in rows) + f"   ({growth} of 5 boats)")


def operators(repeat: int) -> None:
    print("operators: ns per decision with c operators, n boats with 6 tasks each and 4 n "
          "decisions an episode")
    print(f"  {'boats':>6s} {'c':>3s} {'train IL-O':>12s} {'test FIFO':>12s}")
    for n in (5, 50):
        first = None
        for c in (1, 2, 3, 4):
            s = b.Scenario(n_boats=n, n_locations=6 * n, episode_events=4 * n, n_operators=c)
            episodes = max(4, 100_000 // n)
            rows = []
            for run in (lambda: b.train(s, b.IndependentLearners(observe_queue=True),
                                        episodes, seeds=[0]),
                        lambda: b.evaluate(s, b.AlwaysJoin(), episodes, seeds=[0])):
                rows.append(best(run, repeat) / decisions_of(run) * 1e9)
            first = first or rows
            growth = " ".join(f"x{r / f:.2f}" for r, f in zip(rows, first))
            print(f"  {n:6d} {c:3d} " + " ".join(f"{r:12.1f}" for r in rows)
                  + f"   ({growth} of one operator)")


def environments(seconds: float) -> None:
    s = b.Scenario()
    for warm in (env(s), TeamEnv(s)):  # compile or load the stepping functions
        warm.reset(seed=0)
    for name, make in (("PettingZoo AEC (wrapped)", lambda: env(s)),):
        e, steps = make(), 0
        e.reset(seed=0)
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            for agent in e.agent_iter():
                observation, reward, done, truncated, info = e.last()
                e.step(None if done else 0)
                steps += 1
            e.reset()
        print(f"  {name}: {steps / (time.perf_counter() - t0):,.0f} steps/s")
    team, steps = TeamEnv(s), 0
    team.reset(seed=0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        observation, reward, done, truncated, info = team.step(0)
        steps += 1
        if done:
            team.reset()
    print(f"  Gymnasium TeamEnv: {steps / (time.perf_counter() - t0):,.0f} steps/s")


def fixed_costs(repeat: int) -> None:
    s = b.Scenario()
    trained = b.IndependentLearners(observe_queue=True)
    b.train(s, trained, 10, seeds=[0])
    for name, run in (("evaluate, 1 seed x 1 episode", lambda: b.evaluate(
            s, b.AlwaysJoin(), 1, seeds=[0])),
                      ("train, 1 seed x 1 episode", lambda: b.train(
                          s, b.IndependentLearners(observe_queue=True), 1, seeds=[0]))):
        run()
        print(f"  {name}: {best(run, repeat) * 1e3:.2f} ms")


def workload() -> None:
    s = b.Scenario()
    t0 = time.perf_counter()
    n, tl = 0, None
    for make in (lambda: b.IndependentLearners(observe_queue=True), b.IndependentLearners,
                 b.TeamLearner):
        learner = make()
        n += b.train(s, learner, 4000, seeds=30)["decisions"].sum()
        tl = learner
    wall = time.perf_counter() - t0
    print(f"paper workload (3 learners x 30 seeds x 4000 episodes, {n / 1e6:.1f} million "
          f"decisions, every core): {wall:.2f} s")
    sizes = [t.nbytes for t in tl.tables.values()]
    rows = [t.n_rows for t in tl.tables.values()]
    print(f"TL table after 4000 episodes: {max(rows)} states visited at most, "
          f"{max(sizes) / 2**20:.2f} MiB per seed at most")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20_000,
                        help="episodes of the one-core measurements (default 20000)")
    parser.add_argument("--repeat", type=int, default=5, help="turns per measurement")
    args = parser.parse_args()
    one_core(args.episodes, args.repeat)
    team(args.episodes, args.repeat)
    scaling(max(1, args.repeat // 2))
    operators(max(1, args.repeat // 2))
    print("step-by-step environments, one core:")
    environments(2.0)
    print("fixed cost of a call:")
    fixed_costs(args.repeat)
    workload()


if __name__ == "__main__":
    main()
