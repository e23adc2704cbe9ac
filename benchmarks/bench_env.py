"""Env-steps per second of the Python envs, stepped with fixed actions.

    python benchmarks/bench_env.py [--repeats 7] [--steps 3000]

Prints the median over repeats. One env-step = one cycle of one match.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import sos_soccer_env


def bench_parallel(steps: int) -> float:
    env = sos_soccer_env.parallel_env()
    env.reset(seed=0)
    fixed = {a: np.array([60.0, 10.0, 100.0, 0.0], np.float32) for a in env.possible_agents}
    start = time.perf_counter()
    for _ in range(steps):
        if not env.agents:
            env.reset()
        env.step(fixed)
    return steps / (time.perf_counter() - start)


def bench_team(steps: int) -> float:
    env = sos_soccer_env.SoccerTeamEnv(opponent="still")
    env.reset(seed=0)
    fixed = np.tile(np.array([60.0, 10.0, 100.0, 0.0], np.float32), (11, 1))
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, _, _ = env.step(fixed)
        if terminated:
            env.reset()
    return steps / (time.perf_counter() - start)


def bench_aec(steps: int) -> float:
    env = sos_soccer_env.env()
    env.reset(seed=0)
    fixed = np.array([60.0, 10.0, 100.0, 0.0], np.float32)
    n = len(env.possible_agents)
    start = time.perf_counter()
    for _ in range(steps * n):
        if not env.agents:
            env.reset()
        agent = env.agent_selection
        # After the final whistle each agent's last turn takes None (PettingZoo's rule).
        env.step(None if env.terminations[agent] or env.truncations[agent] else fixed)
    return steps / (time.perf_counter() - start)


def bench_vector(steps: int, num_envs: int = 64) -> float:
    env = sos_soccer_env.vector_env(num_envs, copy=False)
    env.reset(seed=0)
    fixed = np.tile(np.array([60.0, 10.0, 100.0, 0.0], np.float32), (num_envs, 22, 1))
    start = time.perf_counter()
    for _ in range(steps):
        env.step(fixed)
    return steps * num_envs / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    print(f"sos-soccer Python env benchmark (11 v 11, fixed actions, median of {args.repeats})")
    for name, fn, steps in [
        ("parallel_env() dict API", bench_parallel, args.steps),
        ("SoccerTeamEnv vs still", bench_team, args.steps),
        ("env() AEC, 22 agent turns", bench_aec, args.steps // 10),
        ("vector_env(64), copy=False", bench_vector, args.steps // 10),
        # As many steps as vector_env(64): at a quarter of them a repeat lasted
        # about 40 ms, too short to measure on a shared machine.
        ("vector_env(256), copy=False", lambda s: bench_vector(s, 256), args.steps // 10),
    ]:
        fn(steps // 10)
        rate = statistics.median(fn(steps) for _ in range(args.repeats))
        print(f"  {name:28} {rate:>10.0f} env-steps/s ({rate * 22:>10.0f} agent-steps/s)")


if __name__ == "__main__":
    main()
