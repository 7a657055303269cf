"""When a policy touches down relative to the deck's rest periods.

For each episode the policy flies to its end, and for every touchdown the true
deck motion (the env's own sea model, as its judge reads it) gives:

* ``ratios``: the largest roll, pitch and pad vertical-speed rest ratios over
  the touchdown and the securing time after it (the deck is at rest where all
  three are ≤ 1);
* ``nearest_rest_offset_s``: the smallest time shift (negative: earlier) within
  ±``max_offset_s`` at which a touchdown would have met a rest period, or None.

A policy that lands outside rest periods mostly a little *after* them is late;
one whose offsets scatter both ways is guessing. Example::

    python -m scripts.studies.touchdown_timing --policy e2e_scratch_landing_v1 \\
        --episodes 60 --seed 20000 --out results/rl/probes/touchdown_timing/e2e_scratch.jsonl
"""

from __future__ import annotations

import collections
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.jsontext import json_text
from scripts._cli import LandingEpisodes

__all__ = ["Args", "main", "nearest_rest_offset"]

CHANNELS = ("roll", "pitch", "vz")


@dataclass
class Args(LandingEpisodes):
    """Score where a policy's touchdowns fall relative to the deck's rest periods."""

    max_offset_s: float = 8.0
    """Largest time shift searched for a rest period (s, 0.1..60)."""
    out: str | None = None
    """Write one JSON line per episode here (and a summary JSON beside it)."""


def nearest_rest_offset(env: Any, time_s: float, max_offset_s: float) -> float | None:
    """The smallest shift ``s`` (0.1-s steps, the earlier one first on a tie) with a
    touchdown at ``time_s + s`` inside a rest period; None within ±``max_offset_s``."""
    for d in np.arange(0.0, max_offset_s + 1e-9, 0.1):
        for s in (-d, d):
            if time_s + s >= 0 and max(env.unwrapped.touchdown_rest_ratios(time_s + s)) <= 1.0:
                return round(float(s), 1)
    return None


def _summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    outside = [r for r in rows if r["outcome"] == "outside_rest_period"]
    offsets = [r["nearest_rest_offset_s"] for r in outside]
    found = [o for o in offsets if o is not None]
    return {
        "episodes": len(rows),
        "outcomes": dict(collections.Counter(r["outcome"] for r in rows)),
        "outside_rest_worst_channel": dict(
            collections.Counter(CHANNELS[int(np.argmax(r["ratios"]))] for r in outside)
        ),
        "outside_rest_earlier": sum(o < 0 for o in found),
        "outside_rest_later": sum(o > 0 for o in found),
        "outside_rest_none_near": len(offsets) - len(found),
        "outside_rest_median_offset_s": round(float(np.median(found)), 2) if found else None,
    }


def main(args: Args) -> dict[str, Any]:
    """Fly the episodes, print one line each and the summary; return the summary."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401
    from agents.evaluation.run import run_episode
    from agents.policies import make_policy
    from ship_landing_env.validation import check_number

    args.check()
    check_number("max_offset_s", args.max_offset_s, 0.1, 60.0)
    env = gym.make(args.env_id)
    judge: Any = env.unwrapped  # the LandingEnv, whose touchdown_rest_ratios judges
    policy = make_policy(args.policy, env)
    rows: list[dict[str, Any]] = []
    for i in range(args.episodes):
        result = run_episode(env, policy, i, args.seed + i)
        row: dict[str, Any] = {"seed": args.seed + i, "outcome": result.outcome}
        t = result.touchdown.get("time_s")
        if t is not None:
            row["touchdown_s"] = round(t, 2)
            row["ratios"] = [round(x, 3) for x in judge.touchdown_rest_ratios(t)]
            row["nearest_rest_offset_s"] = nearest_rest_offset(env, t, args.max_offset_s)
        rows.append(row)
        print(f"[{i + 1}/{args.episodes}] {json.dumps(row)}", flush=True)
    env.close()
    summary = {"policy": args.policy, "env_id": args.env_id, "seed": args.seed, **_summary(rows)}
    print(json.dumps(summary, indent=2))
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("".join(json.dumps(r) + "\n" for r in rows))
        out.with_suffix(".summary.json").write_text(json_text(summary))
    return summary


if __name__ == "__main__":
    main(tyro.cli(Args))
