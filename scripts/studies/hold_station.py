"""Hold station over the pad in wind: how well does the built-in controller hold?

Each hold flies a Timing env with action 0 (hold) for ``seconds`` at its station
height (4 m over the pad) in a head wind whose speed over the deck is ``wod_kn``
(the true wind at the table's 19.5-m reference height plus the ship's speed,
``sea_options["speed_kn"]`` fixed to ``ship_speed_kn`` on the irregular ids).
Per hold it records the RMS of the TRUE vertical velocity relative to the pad
(the command is to hold, so this is the vertical velocity error), after the
first ``settle_s``, the largest height error and whether the UAV touched the
ship (any episode end before the time is up). Example::

    python -m scripts.studies.hold_station --holds 100 --seed 313 \\
        --json results/eval/v2/hold_station.json
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import tyro

import ship_landing_env  # noqa: F401  (registers the environments)
from agents.evaluation.provenance import provenance
from agents.jsontext import json_text
from scripts._records import write_text
from ship_landing_env.deck import DEFAULT_SEA, preset_options


@dataclass
class Args:
    """Hold station in wind and measure the vertical velocity error."""

    env: str = "ShipLanding/TimingIrregular-v2"
    """A Timing id with wind."""
    holds: int = 100
    """Number of holds (one episode each, seeds seed, seed + 1, ...)."""
    seconds: float = 60.0
    """Length of each hold (s)."""
    wod_kn: float = 25.0
    """Wind over the deck (kn): true wind + ship speed, from the bow."""
    ship_speed_kn: float = 10.0
    """The ship's speed (kn), fixed for every hold."""
    direction_deg: float = 0.0
    """Where the true wind comes from, relative to the bow (°, + to port)."""
    settle_s: float = 5.0
    """Seconds left out of the RMS at the start of each hold."""
    seed: int = 313
    """First episode seed (313 is the v2 validation seed)."""
    json: str | None = None
    """Write per-hold records, the summary and provenance here."""


def env_kwargs(args: Args) -> dict[str, Any]:
    """The env keywords of a hold: the id's registered wind with a fixed speed and
    direction, and a fixed ship speed on the irregular ids."""
    registered = gym.spec(args.env).kwargs
    wind = dict(registered.get("wind") or {"turbulence": 1.0, "airwake": True})
    kwargs: dict[str, Any] = {"episode_seconds": args.seconds + 1.0}
    speed = args.wod_kn
    if "speed_kn" in preset_options(registered.get("sea", DEFAULT_SEA)):  # the ship's speed
        options = dict(registered.get("sea_options") or {})
        options["speed_kn"] = args.ship_speed_kn
        kwargs["sea_options"] = options
        speed = args.wod_kn - args.ship_speed_kn
    if speed < 0:
        raise ValueError(f"--wod-kn: must be at least --ship-speed-kn ({args.ship_speed_kn:g})")
    wind.update(speed_kn=speed, direction_deg=args.direction_deg)
    kwargs["wind"] = wind
    return kwargs


def hold(env: Any, seed: int, args: Args) -> dict[str, Any]:
    """One hold; its record."""
    u = env.unwrapped
    env.reset(seed=seed)
    steps = int(round(args.seconds * u.control_hz))
    settle = int(round(args.settle_s * u.control_hz))
    vz, dz = [], []
    outcome = None
    for k in range(steps):
        _, _, terminated, truncated, info = env.step(0)
        if terminated or truncated:
            outcome = info.get("outcome")
            break
        rel, vel = u.true_relative_state()
        if k >= settle:
            vz.append(vel[2])
            dz.append(rel[2] - u.hold_height_m)
    v = np.asarray(vz)
    return {
        "seed": seed,
        "steps": k + 1,
        "contact": outcome is not None,
        "outcome": outcome,
        "vz_rms_mps": float(math.sqrt(np.mean(v * v))) if v.size else None,
        "max_height_error_m": float(np.max(np.abs(dz))) if dz else None,
    }


def main(args: Args) -> dict[str, Any]:
    kwargs = env_kwargs(args)
    env = gym.make(args.env, **kwargs)
    rows = []
    start = time.perf_counter()
    for i in range(args.holds):
        rows.append(hold(env, args.seed + i, args))
        print(f"[hold {i + 1}/{args.holds}] vz rms {rows[-1]['vz_rms_mps']:.3f} m/s", flush=True)
    env.close()
    rms = [r["vz_rms_mps"] for r in rows if r["vz_rms_mps"] is not None]
    summary = {
        "holds": len(rows),
        "contacts": sum(r["contact"] for r in rows),
        "vz_rms_mps_pooled": float(math.sqrt(np.mean(np.square(rms)))) if rms else None,
        "vz_rms_mps_max": max(rms) if rms else None,
        "wall_s": time.perf_counter() - start,
    }
    out = {"args": vars(args), "env_kwargs": kwargs, "summary": summary, "holds": rows}
    out["provenance"] = provenance()
    print(json.dumps(summary, indent=2))
    if args.json:
        write_text(args.json, json_text(out))
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
