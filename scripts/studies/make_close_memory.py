"""Resident memory growth over repeated ``gym.make`` / ``reset`` / ``close`` cycles, per id:
the per-env native cost a long evaluation or training run pays when it builds envs
again and again. Example::

    OMP_NUM_THREADS=1 python -m scripts.studies.make_close_memory --cycles 1000

The target is growth under 5 MB over 1,000 cycles. Before the UAV was loaded from a
pre-merged URDF (``assets/vehicles/tiltrotor_merged.urdf``), PyBullet 3.2.7 kept about
90 KB per load of the merged source, 90 MB over 1,000 cycles. RSS is read from
``/proc/self/statm`` (Linux); elsewhere from ``resource.getrusage``'s peak.
"""

from __future__ import annotations

import gc
import os
import resource
import sys
import warnings
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import tyro

import ship_landing_env  # noqa: F401

TARGET_MB = 5.0
"""Most growth allowed over 1,000 cycles (scaled linearly for other counts)."""


@dataclass
class Args:
    """Measure RSS growth over make/reset/close cycles."""

    env_ids: tuple[str, ...] = ("ShipLanding/Landing-v1", "ShipLanding/LandingIrregular-v2")
    """Ids to cycle."""
    cycles: int = 1000
    """Measured cycles per id (after 20 warm-up cycles)."""


def rss_mb() -> float:
    """This process's resident memory, MB."""
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6
    except OSError:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return peak / (1e6 if sys.platform == "darwin" else 1e3)


def _cycle(env_id: str, seed: int) -> None:
    env: Any = gym.make(env_id)
    env.reset(seed=seed)
    env.close()


def main(args: Args) -> dict[str, dict[str, float]]:
    if args.cycles < 1:
        raise SystemExit("--cycles: must be an integer >= 1")
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Gymnasium's out-of-date note for older ids
        for env_id in args.env_ids:
            for s in range(20):
                _cycle(env_id, s)
            gc.collect()
            before = rss_mb()
            for s in range(args.cycles):
                _cycle(env_id, 1000 + s)
                if (s + 1) % max(1, args.cycles // 10) == 0:
                    print(f"{env_id}: {s + 1}/{args.cycles} cycles", file=sys.stderr, flush=True)
            gc.collect()
            grown = rss_mb() - before
            limit = TARGET_MB * args.cycles / 1000
            out[env_id] = {"cycles": args.cycles, "growth_mb": grown, "limit_mb": limit}
            verdict = "met" if grown < limit else "NOT met"
            print(
                f"{env_id}: RSS +{grown:.2f} MB over {args.cycles} make/reset/close cycles "
                f"({1e3 * grown / args.cycles:.1f} KB each; target < {limit:.2f} MB: {verdict})"
            )
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
