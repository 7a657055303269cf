"""Record ``docs/landing.gif``: a Timing-v0 landing timed from the observation's forecast.

The rule reads only the observation (through ``unpack_observation``): commit
when every forecast row between touchdown (``descent_duration_s`` after now) and
the end of the securing time, widened by 0.5 s on both sides, shows the deck at
rest with 20 % headroom (``ship_landing_env.deck.rest.at_rest`` with limits 0.8; the
pad's vertical speed is the difference of consecutive forecast pad heights,
``ship_landing_env.deck.rest.pad_height_from_motion``). The demo uses the oracle
forecaster, the evaluation upper bound.

Run from the repository root: ``python -m scripts.studies.landing_gif`` (``--help`` lists
the options).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import tyro
from PIL import Image

import ship_landing_env  # noqa: F401  (registers the ids)
from ship_landing_env.deck.rest import at_rest, pad_height_from_motion
from ship_landing_env.obs import unpack_observation

ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Args:
    """Record docs/landing.gif: a Timing-v0 landing timed from the observation's forecast."""

    seed: int = 3
    """Episode seed."""
    forecaster: str = "oracle"
    """Forecaster of the env (oracle: the evaluation upper bound)."""
    fps: int = 10
    """GIF frame rate (the env runs at 30 Hz; every third step is drawn)."""
    lead_s: float = 3.0
    """Seconds of station keeping shown before the commit."""
    width: int = 400
    """GIF width in pixels (4:3)."""
    out: Path = ROOT / "docs" / "landing.gif"
    """Where the GIF goes."""


def deck_quiet_ahead(env: gym.Env, obs: np.ndarray) -> bool:
    """Whether the forecast shows the deck at rest over touchdown + securing time."""
    u: Any = env.unwrapped
    o = unpack_observation(obs, u.layout)
    t_rows = (np.arange(u.forecast_horizon) + 1) * u.forecast_dt - o.forecast_age_s
    t_td = u.descent_duration_s
    window = (t_rows >= t_td - 0.5) & (t_rows <= t_td + u.rest.securing_time_s + 0.5)
    # pad vertical speed at row k: (z_k - z_{k-1}) / dt; the first row has none (0)
    pad_vz = np.diff(pad_height_from_motion(o.forecast, u.lever_arm), prepend=np.nan)
    pad_vz = np.nan_to_num(pad_vz / u.forecast_dt)
    return bool(np.all(at_rest(o.forecast[window], pad_vz[window], u.rest, 0.8)))


def choose_actions(args: Args) -> list[int]:
    """Fly the episode without rendering; return the actions taken."""
    env = gym.make("ShipLanding/Timing-v0", forecaster=args.forecaster)
    obs, _ = env.reset(seed=args.seed)
    u: Any = env.unwrapped
    actions: list[int] = []
    while True:
        lead_over = len(actions) * u.control_dt >= args.lead_s
        commit = 1 not in actions and lead_over and deck_quiet_ahead(env, obs)
        actions.append(int(commit))
        obs, _, term, trunc, _ = env.step(actions[-1])
        if term or trunc:
            env.close()
            return actions


def main(args: Args) -> dict[str, object]:
    actions = choose_actions(args)
    # replay the same seed (the env is deterministic), drawing only the end
    env = gym.make("ShipLanding/Timing-v0", forecaster=args.forecaster, render_mode="rgb_array")
    env.reset(seed=args.seed)
    hz = int(env.unwrapped.control_hz)  # type: ignore[attr-defined]
    every = max(1, hz // args.fps)
    first = actions.index(1) - int(args.lead_s * hz) if 1 in actions else 0
    frames: list[np.ndarray] = []
    info: dict = {}

    def frame() -> np.ndarray:
        return np.asarray(env.render(), dtype=np.uint8)

    for i, a in enumerate(actions):
        _, _, _, _, info = env.step(a)
        if i >= first and (i - first) % every == 0:
            frames.append(frame())
    frames += [frame()] * args.fps  # hold the touchdown for a second
    env.close()
    size = (args.width, args.width * 3 // 4)
    images = [
        Image.fromarray(f).resize(size, Image.Resampling.LANCZOS).quantize(colors=64)
        for f in frames
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(
        args.out, save_all=True, append_images=images[1:], duration=int(1000 / args.fps), loop=0
    )
    result = {
        "outcome": info.get("outcome"),
        "touchdown": info.get("touchdown"),
        "frames": len(frames),
    }
    print(result)
    return result


if __name__ == "__main__":
    main(tyro.cli(Args))
