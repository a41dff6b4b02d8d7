#!/usr/bin/env python3
"""Step throughput of the Python bindings (python/README.md reports the numbers).

    PYTHONPATH=<build>/python /usr/bin/python3 python/bench_throughput.py [--seconds 3]

parallel_env: dict-in/dict-out PettingZoo steps per second (constant actions, reset on end).
JointActionEnv: Gymnasium steps per second. _auvtrack.TrackingEnv: the compiled env alone, for
the wrappers' overhead. VectorEnv(64): agent-team decisions per second
(num_envs × steps / time) through the zero-copy batched interface, with 1 and 2 threads.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import sys

import numpy as np

# python/ holds the package's sources without the compiled module: import the built package
# from PYTHONPATH, not the sources next to this script.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]

import auvtrack  # noqa: E402


def timed(fn, seconds: float) -> tuple[int, float]:
    """Calls fn() until `seconds` have passed; returns (calls, elapsed)."""
    calls, start = 0, time.perf_counter()
    while True:
        for _ in range(100):
            fn()
        calls += 100
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls, elapsed


def bench_parallel(seconds: float) -> float:
    env = auvtrack.parallel_env("paper")
    env.reset(seed=0)
    actions = {a: np.zeros(1, dtype=np.float32) for a in env.possible_agents}

    def step():
        if not env.agents:
            env.reset()
        env.step(actions)

    calls, elapsed = timed(step, seconds)
    return calls / elapsed


def bench_core(seconds: float) -> float:
    """The compiled TrackingEnv alone (step + observations), no Python wrapper."""
    env = auvtrack._auvtrack.TrackingEnv(auvtrack.load_scenario("paper"))
    env.reset(0)
    actions = np.zeros(env.num_agents)

    def step():
        if env.done:
            env.reset(0)
        env.step(actions)
        env.observations()

    calls, elapsed = timed(step, seconds)
    return calls / elapsed


def bench_joint(seconds: float) -> float:
    env = auvtrack.JointActionEnv("paper")
    env.reset(seed=0)
    action = np.zeros(3, dtype=np.float32)
    state = {"done": False}

    def step():
        if state["done"]:
            env.reset()
        _, _, terminated, truncated, _ = env.step(action)
        state["done"] = terminated or truncated

    calls, elapsed = timed(step, seconds)
    return calls / elapsed


def bench_vector(num_envs: int, threads: int, seconds: float) -> float:
    venv = auvtrack.VectorEnv(num_envs, "paper", seed=0, num_threads=threads)
    venv.reset()
    actions = np.zeros((num_envs, venv.num_agents), dtype=np.float32)
    calls, elapsed = timed(lambda: venv.step(actions), seconds)
    return calls * num_envs / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    parser.add_argument("--num-envs", type=int, default=64)
    args = parser.parse_args()
    load_before = os.getloadavg()
    cpu = platform.processor() or platform.machine()
    print(f"auvtrack {auvtrack.__version__}, Python {platform.python_version()}, "
          f"numpy {np.__version__}, {os.cpu_count()} CPUs ({cpu})")
    print(f"load average before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
    print(f"_auvtrack.TrackingEnv.step:        {bench_core(args.seconds):10.0f} steps/s")
    print(f"parallel_env('paper').step:        {bench_parallel(args.seconds):10.0f} steps/s")
    print(f"JointActionEnv('paper').step:      {bench_joint(args.seconds):10.0f} steps/s")
    for threads in (1, 2):
        rate = bench_vector(args.num_envs, threads, args.seconds)
        print(f"VectorEnv({args.num_envs}, num_threads={threads}).step: {rate:10.0f} decisions/s")
    load_after = os.getloadavg()
    print(f"load average after:  {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")


if __name__ == "__main__":
    main()
