"""Step rate and reset time of PyFlyt's ``QuadX-Hover-v4``, timed the way
``scripts/benchmark.py`` times our envs, for the comparison in its table.

PyFlyt pins its own dependencies, so run this in a separate virtual environment:

    python3.11 -m venv /tmp/pyflyt-venv && /tmp/pyflyt-venv/bin/pip install PyFlyt==0.29.0
    python scripts/benchmark.py --reference-python /tmp/pyflyt-venv/bin/python

It imports nothing of this project and prints one JSON object.
"""

from __future__ import annotations

import json
import sys
import time


def step_rate(env, steps: int, seed: int, block: int = 2000, warmup: int = 500) -> dict:
    """Env steps per second with random actions, timed in blocks (resets off the
    clock) after ``warmup`` untimed steps; the median block is the headline, the
    best block shows the uncontended speed on a shared machine. The one timing
    loop: ``scripts/benchmark.py`` times our envs with it too."""
    import numpy as np

    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(1000)]
    env.reset(seed=seed)
    for i in range(warmup):
        if any(env.step(actions[i % 1000])[2:4]):
            env.reset()
    rates = []
    for _ in range(max(1, steps // block)):
        elapsed, t = 0.0, time.perf_counter()
        for i in range(block):
            _, _, term, trunc, _ = env.step(actions[i % 1000])
            if term or trunc:
                elapsed += time.perf_counter() - t
                env.reset()
                t = time.perf_counter()
        elapsed += time.perf_counter() - t
        rates.append(block / elapsed)
    return {"median": float(np.median(rates)), "best": float(np.max(rates))}


def measure(env_id: str, steps: int, resets: int, block: int = 2000, seed: int = 0) -> dict:
    import gymnasium as gym
    import PyFlyt.gym_envs  # noqa: F401  (registers the PyFlyt ids)

    env = gym.make(env_id)
    rates = step_rate(env, steps, seed, block)
    t = time.perf_counter()
    for _ in range(resets):
        env.reset()
    reset_ms = (time.perf_counter() - t) / resets * 1e3
    env.close()
    import PyFlyt

    return {
        "env_id": env_id,
        "package": f"PyFlyt {getattr(PyFlyt, '__version__', '0.29')}",
        "steps_per_s": rates,
        "reset_ms": reset_ms,
    }


if __name__ == "__main__":
    n_steps = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    n_resets = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    print(json.dumps(measure("PyFlyt/QuadX-Hover-v4", n_steps, n_resets)))
