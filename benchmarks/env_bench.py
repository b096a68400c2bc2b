"""The step-by-step environments against the cheapest environments of their APIs.

Side by side in one process, alternated, best of `--repeat` turns of `--seconds` each:

- the wrapped PettingZoo AEC env (`balking.env.env`) against `MinimalAEC`, five boats
  that observe, act and collect rewards as ours do but simulate nothing, in the same
  wrappers (`AssertOutOfBoundsWrapper`, `OrderEnforcingWrapper`);
- the PettingZoo parallel env (`balking.env.parallel_env`) against `MinimalParallel`;
- `gymnasium.make("balking/Team-v0")` and `balking/TeamFlat-v0` against
  `gymnasium.make("CartPole-v1")`, each with the wrappers `make` adds.

Each line gives decisions (env steps) per second and the ratio to the reference. All
drive the same join-always policy (CartPole: action 0). Run with
`python benchmarks/env_bench.py` (a few seconds per pair).
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils import AgentSelector, wrappers

import balking.env
from balking import Scenario

N_AGENTS = 5
EPISODE_STEPS = 20
"""The minimal envs' size: the paper's five boats and 20 decisions an episode."""


class MinimalAEC(AECEnv):
    """Five agents taking turns for 20 steps, observing a 3-entry MultiDiscrete; every
    dict the API requires is kept as ours keeps it, and nothing is simulated."""

    metadata = {"name": "minimal_v0", "render_modes": [], "is_parallelizable": False}

    def __init__(self):
        super().__init__()
        self.possible_agents = [f"boat_{b}" for b in range(N_AGENTS)]
        space = spaces.MultiDiscrete([4, 7, 6])
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}
        self.render_mode = None

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    def observe(self, agent):
        return np.array([0, 1, self._steps % 6], dtype=np.int64)

    def reset(self, seed=None, options=None):
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self._selector = AgentSelector(self.agents)
        self.agent_selection = self._selector.next()
        self._steps = 0

    def step(self, action):
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        self._cumulative_rewards[agent] = 0.0
        self._steps += 1
        self.rewards = {a: 0.0 for a in self.agents}
        self.rewards[agent] = -1.0
        self.infos = {a: {} for a in self.agents}
        if self._steps == EPISODE_STEPS:
            self.terminations = {a: True for a in self.agents}
        self.agent_selection = self._selector.next()
        self._accumulate_rewards()


class MinimalParallel(ParallelEnv):
    """Five agents acting together for 20 steps, one of them counting, nothing simulated."""

    metadata = {"name": "minimal_parallel_v0", "render_modes": []}

    def __init__(self):
        self.possible_agents = [f"boat_{b}" for b in range(N_AGENTS)]
        space = spaces.MultiDiscrete([4, 7, 6])
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    def _observations(self):
        return {a: np.array([0, 1, self._steps % 6], dtype=np.int64)
                for a in self.possible_agents}

    def reset(self, seed=None, options=None):
        self.agents = self.possible_agents[:]
        self._steps = 0
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions):
        self._steps += 1
        done = self._steps == EPISODE_STEPS
        rewards = {a: 0.0 for a in self.agents}
        rewards[self.agents[self._steps % N_AGENTS]] = -1.0
        out = (self._observations(), rewards, {a: done for a in self.agents},
               {a: False for a in self.agents}, {a: {} for a in self.agents})
        if done:
            self.agents = []
        return out


def wrapped(aec):
    return wrappers.OrderEnforcingWrapper(wrappers.AssertOutOfBoundsWrapper(aec))


def aec_rate(make, seconds: float) -> float:
    e, steps = make(), 0
    e.reset(seed=0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for agent in e.agent_iter():
            observation, reward, done, truncated, info = e.last()
            e.step(None if done else 0)
            steps += 1
        e.reset()
    return steps / (time.perf_counter() - t0)


def parallel_rate(make, seconds: float) -> float:
    e, steps = make(), 0
    e.reset(seed=0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        while e.agents:
            e.step({a: 0 for a in e.agents})
            steps += 1
        e.reset()
    return steps / (time.perf_counter() - t0)


def gym_rate(make, seconds: float) -> float:
    e, steps = make(), 0
    e.reset(seed=0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        observation, reward, terminated, truncated, info = e.step(0)
        steps += 1
        if terminated or truncated:
            e.reset()
    return steps / (time.perf_counter() - t0)


def side_by_side(rate, ours: dict, reference, seconds: float, repeat: int) -> None:
    """Best rate of each env over `repeat` alternated turns; ratios to the reference."""
    best = {name: 0.0 for name in (*ours, "reference")}
    for _ in range(repeat):
        for name, make in (*ours.items(), ("reference", reference)):
            best[name] = max(best[name], rate(make, seconds))
    print(f"  reference: {best['reference']:,.0f} steps/s")
    for name in ours:
        print(f"  {name}: {best[name]:,.0f} steps/s, {best[name] / best['reference']:.2f} "
              f"of the reference")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="length of a turn")
    parser.add_argument("--repeat", type=int, default=3, help="turns per env")
    args = parser.parse_args()
    s = Scenario()
    for warm in (balking.env.env(s), balking.env.parallel_env(s), balking.env.TeamEnv(s)):
        warm.reset(seed=0)  # compile or load the stepping functions
    print("PettingZoo AEC, wrapped (reference: MinimalAEC in the same wrappers):")
    side_by_side(aec_rate, {"balking.env.env": lambda: balking.env.env(s)},
                 lambda: wrapped(MinimalAEC()), args.seconds, args.repeat)
    print("PettingZoo parallel (reference: MinimalParallel):")
    side_by_side(parallel_rate, {"balking.env.parallel_env": lambda: balking.env.parallel_env(s)},
                 MinimalParallel, args.seconds, args.repeat)
    print("Gymnasium through gymnasium.make (reference: CartPole-v1):")
    side_by_side(gym_rate, {env_id: (lambda env_id=env_id: gymnasium.make(env_id))
                            for env_id in balking.env.IDS},
                 lambda: gymnasium.make("CartPole-v1"), args.seconds, args.repeat)


if __name__ == "__main__":
    main()
