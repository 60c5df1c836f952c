"""Steps per second from Python: sonarq.Env, the Gymnasium wrapper, VecEnv, and sonarq.train,
against Gymnasium's CartPole-v1 in the same run. Not a test: run it with the wheel installed,
``.venv/bin/python benches/python_step.py`` (or ``make bench-py``), and read the table.
"""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable

import gymnasium
import numpy as np
import sonarq
import sonarq.gym

REPEATS = 5


def rate(run: Callable[[], int]) -> float:
    """Median steps per second over ``REPEATS`` runs of ``run`` (which returns its step count)."""
    rates = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        steps = run()
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def env_step(n: int = 50_000) -> int:
    env = sonarq.Env("corridor", seed=0)
    env.reset()
    actions = np.random.default_rng(0).integers(0, 3, n).tolist()
    for a in actions:
        _, _, failure, _ = env.step(a)
        if failure:
            env.recover()
    return n


def gym_step(env_id: str, n: int = 30_000) -> Callable[[], int]:
    def run() -> int:
        env = gymnasium.make(env_id).unwrapped
        env.reset(seed=0)
        actions = np.random.default_rng(0).integers(0, env.action_space.n, n).tolist()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        return n

    return run


def vec_step(envs: int, steps: int) -> Callable[[], int]:
    def run() -> int:
        vec = sonarq.VecEnv("corridor", envs, seed=0)
        vec.reset()
        actions = np.random.default_rng(0).integers(0, 3, (steps, envs))
        for a in actions:
            vec.step(a)
        return envs * steps

    return run


def train(n: int = 200_000) -> int:
    sonarq.train(world="corridor", steps=n, seed=0, record="off")
    return n


def main() -> None:
    rows = [
        ("sonarq.Env.step (p2dx, 5-ray cones)", rate(env_step)),
        ("sonarq/Corridor-v0 via Gymnasium (.unwrapped)", rate(gym_step("sonarq/Corridor-v0"))),
        ("CartPole-v1 (.unwrapped)", rate(gym_step("CartPole-v1"))),
        ("VecEnv n=1 (env-steps)", rate(vec_step(1, 20_000))),
        ("VecEnv n=64 (env-steps)", rate(vec_step(64, 1_000))),
        ("VecEnv n=1024 (env-steps)", rate(vec_step(1024, 100))),
        ("sonarq.train (agent + sim, Rust loop)", rate(train)),
    ]
    cartpole = rows[2][1]
    machine = platform.processor() or platform.machine()
    print(f"# sonarq {sonarq.__version__}, Python {platform.python_version()}, {machine}")
    print(f"| what | steps/s (median of {REPEATS}) | vs CartPole-v1 |")
    print("|---|---:|---:|")
    for name, r in rows:
        print(f"| {name} | {r:,.0f} | {r / cartpole:.2f}x |")


if __name__ == "__main__":
    main()
