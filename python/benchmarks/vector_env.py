"""Steps per second of gepbot's native vector environment against Gymnasium's CartPole-v1,
as a SyncVectorEnv and as its numpy-vectorised CartPoleVectorEnv, at the same N on one core.

    python python/benchmarks/vector_env.py [N] [SECONDS]

Each environment is stepped with random actions (drawn ahead, outside the timing) for about
SECONDS seconds after a short warm-up; a step of N worlds counts N steps.
"""

import sys
import time

import gymnasium
import numpy as np

import gepbot  # noqa: F401  (registers gepbot/*-v0)


def rate(env, n, seconds):
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    space = env.single_action_space
    actions = [rng.integers(0, space.n, size=n) for _ in range(256)]
    for k in range(20):
        env.step(actions[k % 256])
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(10):
            env.step(actions[calls % 256])
            calls += 1
    return calls * n / (time.perf_counter() - start)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 3.0
    rows = [
        ("gepbot/ObstacleAvoidance-v0, native vector env", gymnasium.make_vec("gepbot/ObstacleAvoidance-v0", num_envs=n, vectorization_mode="vector_entry_point")),
        ("gepbot/ObstacleAvoidance-v0, SyncVectorEnv", gymnasium.make_vec("gepbot/ObstacleAvoidance-v0", num_envs=n, vectorization_mode="sync")),
        ("CartPole-v1, SyncVectorEnv", gymnasium.make_vec("CartPole-v1", num_envs=n, vectorization_mode="sync")),
        ("CartPole-v1, CartPoleVectorEnv (numpy)", gymnasium.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")),
    ]
    print(f"| environment (N = {n}) | steps per second |")
    print("|---|---|")
    for name, env in rows:
        print(f"| {name} | {rate(env, n, seconds):,.0f} |", flush=True)


if __name__ == "__main__":
    main()
