"""What the policies and the evaluator read from a ShipLanding environment.

This is the one module that knows the environments' public attributes
(``layout``, ``forecast_dt``, ``rest``, ``lever_arm``, ``model``, ``t0``, ``t``,
``episode_seconds``, ``descent_duration_s``, ``params.gear_height_m``,
``limits.max_sink_rate_mps``) and the Landing-v0 action scaling; everything else
goes through :class:`EnvFacts`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.rest import RestCriteria, first_usable_rest
from ship_landing_env.obs import ObservationLayout, unpack_observation

__all__ = [
    "EnvFacts",
    "env_facts",
    "fill_trace_start",
    "record_step",
    "sea_has_usable_rest",
    "sim_time",
]


@dataclass(frozen=True)
class EnvFacts:
    """Constants of one environment instance that a policy needs."""

    env_id: str
    timing: bool
    layout: ObservationLayout
    forecast_dt_s: float
    criteria: RestCriteria
    lever_arm: tuple[float, float]
    control_dt_s: float
    touchdown_height_m: float
    """Height of the centre of mass over the pad when the gear touches (m)."""
    descent_duration_s: float = 0.0
    """Timing-v0: seconds from commit to touchdown (0 on Landing-v0)."""
    velocity_scale: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    """Landing-v0: (vx, vy, vz m/s, yaw rate rad/s) at action ±1."""
    forecaster: str | None = None
    """The name the env's forecaster was built from (``"ar_long"``); ``None`` for
    a forecaster instance or none."""
    hold_height_m: float = 0.0
    """Timing ids: the station height of the centre of mass over the pad (m)."""
    wave_off_height_m: float = 0.0
    """Timing-v2: the env takes action 2 (wave off) and its descent can be aborted
    while the gear is more than this high over the pad (m); 0: no wave-off."""

    def scale_velocity_command(
        self, vx: float, vy: float, vz: float, yaw_rate: float
    ) -> NDArray[np.float32]:
        """SI velocity command → Landing-v0 action in [-1, 1]^4."""
        a = np.array([vx, vy, vz, yaw_rate]) / np.asarray(self.velocity_scale)
        return np.minimum(np.maximum(a, -1.0), 1.0).astype(np.float32)


def env_facts(env: Any) -> EnvFacts:
    """Read :class:`EnvFacts` from a (possibly wrapped) ShipLanding env."""
    u = env.unwrapped
    if not hasattr(u, "layout"):
        raise ValueError(f"env: not a ShipLanding environment: {type(u).__name__}")
    env_id = u.spec.id if u.spec is not None else type(u).__name__
    timing = bool(u.layout.timing)
    scale: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    if not timing:
        from ship_landing_env.envs import landing

        h = landing.MAX_HORIZONTAL_SPEED_MPS
        scale = (h, h, landing.MAX_VERTICAL_SPEED_MPS, landing.MAX_YAW_RATE_RADPS)
    return EnvFacts(
        env_id=env_id,
        timing=timing,
        layout=u.layout,
        forecast_dt_s=float(u.forecast_dt),
        criteria=u.rest,
        lever_arm=(float(u.lever_arm[0]), float(u.lever_arm[1])),
        control_dt_s=float(u.control_dt),
        touchdown_height_m=float(u.params.gear_height_m),
        descent_duration_s=float(getattr(u, "descent_duration_s", 0.0)) if timing else 0.0,
        velocity_scale=scale,
        forecaster=getattr(u, "forecaster_name", None),
        hold_height_m=float(getattr(u, "hold_height_m", 0.0)) if timing else 0.0,
        wave_off_height_m=_wave_off_height(u) if timing else 0.0,
    )


def _wave_off_height(u: Any) -> float:
    """The final-phase height of a Timing env whose action space has a wave-off
    (``Discrete(3)``), else 0."""
    n = getattr(u.action_space, "n", 2)
    descent = getattr(u, "descent", None)
    if n != 3 or descent is None:
        return 0.0
    return float(descent.params.final_height_m)


def sim_time(env: Any) -> float:
    """Simulated seconds since the episode's reset."""
    return float(env.unwrapped.t)


def sea_label(env: Any) -> str:
    """The current episode's sea as its deck model names it."""
    return str(getattr(env.unwrapped.model, "name", "") or "")


def committed_index(env: Any) -> int | None:
    """Index of the ``committed`` entry of a Timing id's observation (None otherwise)."""
    layout = env.unwrapped.layout
    return int(layout.committed) if layout.timing else None


def sea_has_usable_rest(env: Any) -> bool:
    """Whether the current episode's sea offers a usable rest period (at rest for
    the whole securing time) inside its time limit, from the episode's start phase."""
    u = env.unwrapped
    t = first_usable_rest(u.model, float(u.episode_seconds), u.rest, u.lever_arm, t0=float(u.t0))
    return t is not None


# --- traces for plots -------------------------------------------------------------


def fill_trace_start(env: Any, trace: Any) -> None:
    """Episode constants a plot needs (call right after reset)."""
    u = env.unwrapped
    trace.deck, trace.deck_t0_s = u.model, float(u.t0)
    trace.lever_arm, trace.criteria = tuple(u.lever_arm), u.rest
    trace.forecast_dt_s = float(u.forecast_dt)
    trace.episode_s = float(u.episode_seconds)
    trace.touchdown_height_m = float(u.params.gear_height_m)
    trace.max_sink_rate_mps = float(u.limits.max_sink_rate_mps)
    trace.has_wind = bool(u.layout.wind)


def _is_descending(facts: EnvFacts, o: Any, action: Any) -> bool:
    if facts.timing:
        return bool(o.committed) or bool(np.asarray(action).reshape(()) == 1)
    a = np.asarray(action, dtype=float).reshape(-1)
    return bool(a[2] * facts.velocity_scale[2] < -0.2)


def record_step(env: Any, obs: NDArray[np.floating], action: Any, trace: Any) -> None:
    """Append one step; remember the forecast where the last descent began."""
    facts = getattr(trace, "_facts", None)
    if facts is None:
        facts = env_facts(env)
        trace._facts = facts
        trace._descending = False
    o = unpack_observation(np.asarray(obs), facts.layout)
    t = sim_time(env)
    trace.time_s.append(t)
    trace.height_over_pad_m.append(float(o.pos_rel_pad_m[2]))
    trace.sink_rate_mps.append(-float(o.vel_rel_pad_mps[2]))
    if o.wind_over_deck is not None:
        speed, cos_from, sin_from = (float(v) for v in o.wind_over_deck)
        trace.wind_over_deck_mps.append(speed)
        trace.wind_from_deg.append(math.degrees(math.atan2(sin_from, cos_from)))
    desc = _is_descending(facts, o, action)
    if desc and not trace._descending:
        trace.commit_time_s = t
        trace.forecast_at_commit = o.forecast.copy() if facts.layout.horizon else None
        trace.forecast_age_s = o.forecast_age_s
    trace._descending = desc
