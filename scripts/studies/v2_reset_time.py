"""Median ``env.reset()`` time (ms) of the ``-v2`` Irregular ids over seeded resets
after warm-up, optionally under cProfile. Example::

    OMP_NUM_THREADS=1 python -m scripts.studies.v2_reset_time --resets 200
"""

from __future__ import annotations

import cProfile
import pstats
import time
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import tyro

import ship_landing_env  # noqa: F401


@dataclass
class Args:
    """Time the resets of the v2 Irregular ids."""

    env_ids: tuple[str, ...] = ("ShipLanding/LandingIrregular-v2", "ShipLanding/TimingIrregular-v2")
    """Ids to time."""
    resets: int = 200
    """Timed resets per id (after 20 warm-up resets)."""
    profile: bool = False
    """Also print a cProfile of the resets."""


def main(args: Args) -> dict[str, float]:
    out = {}
    for env_id in args.env_ids:
        env: Any = gym.make(env_id)
        for s in range(20):
            env.reset(seed=s)
        if args.profile:
            prof = cProfile.Profile()
            prof.enable()
            for s in range(100, 100 + args.resets):
                env.reset(seed=s)
            prof.disable()
            pstats.Stats(prof).sort_stats("cumulative").print_stats(45)
        ms = []
        for s in range(1000, 1000 + args.resets):
            t = time.perf_counter()
            env.reset(seed=s)
            ms.append(1e3 * (time.perf_counter() - t))
        out[env_id] = float(np.median(ms))
        print(f"{env_id}: median reset {np.median(ms):.2f} ms (min {min(ms):.2f})")
        env.close()
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
