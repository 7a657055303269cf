"""What the landing-window probability costs per env step.

Flies the ``window`` rule on ``--env`` (built with ``forecaster="ar_long",
forecast_spread=True``) for ``--steps`` steps, keeping every observation, then times
the rule's probability on those observations in their order (as the rule meets them:
the forecast changes every ``dt``, the lead every step) and reports microseconds per
env step, amortised, with one BLAS thread. The env's own forecaster call is timed by
``scripts/benchmark.py`` and is not counted here.

Run: ``python -m scripts.studies.window_benchmark`` (about 10 s on 2 cores).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

for _k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_k, "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import tyro  # noqa: E402

import ship_landing_env  # noqa: E402, F401
from agents.envinfo import env_facts  # noqa: E402
from agents.policies.scripted import ScriptedPolicy  # noqa: E402
from ship_landing_env.obs import unpack_observation  # noqa: E402


@dataclass
class Args:
    """Time the window probability per env step."""

    env: str = "ShipLanding/TimingIrregular-v2"
    """Env id."""
    steps: int = 6_000
    """Env steps whose observations are timed."""
    repeats: int = 3
    """Timed passes over the observations (the best is reported)."""
    seed: int = 0
    """Seed of the episodes."""


def main(args: Args) -> dict[str, float]:
    env = gym.make(args.env, forecaster="ar_long", forecast_spread=True)
    facts = env_facts(env)
    policy = ScriptedPolicy("window", facts)
    obs, _ = env.reset(seed=args.seed)
    rows = []
    for _ in range(args.steps):
        rows.append(unpack_observation(obs, facts.layout))
        obs, _, term, trunc, _ = env.step(0)  # hold: every step asks the probability
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    lead = facts.descent_duration_s
    best = np.inf
    for _ in range(args.repeats):
        policy._window._last = None
        t = time.perf_counter()
        for o in rows:
            policy.allows_landing(o, lead)
        best = min(best, time.perf_counter() - t)
    per_step = best / len(rows) * 1e6
    print(f"{args.env}: window probability {per_step:.1f} µs per env step, amortised")
    return {"per_step_us": per_step}


if __name__ == "__main__":
    main(tyro.cli(Args))
