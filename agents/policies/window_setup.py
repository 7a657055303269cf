"""What the window rules of :mod:`agents.policies.scripted` check and build: their
thresholds and the landing-window probability at an env's pad."""

from __future__ import annotations

import math
from typing import Any

from agents.envinfo import EnvFacts

__all__ = ["check_window_threshold", "window_predictor_for"]


def check_window_threshold(value: Any, name: str = "window_threshold") -> float:
    """A window rule's threshold, a probability in (0, 1); ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name}: a probability in (0, 1), got {value!r}")
    if not (math.isfinite(value) and 0.0 < value < 1.0):
        raise ValueError(f"{name}: a probability in (0, 1), got {value!r}")
    return float(value)


def window_predictor_for(facts: EnvFacts, who: str = "window", extra_s: float = 0.0) -> Any:
    """The landing-window probability for an env: the shipped paths of the env's
    forecaster (``ar_long``, or another of :func:`predictors.window_predictor_names`) at
    the env's pad and rest criteria (the window ``extra_s`` longer than the securing
    time); ``ValueError`` (naming ``who``) when the observation lacks what it reads (such
    a forecast and its spread)."""
    from predictors import load_window_predictor, window_predictor_names

    names = window_predictor_names()
    if not facts.layout.spread or facts.forecaster not in names:
        raise ValueError(
            f"{who}: {facts.env_id} must be built with forecaster='ar_long' (or another "
            f"with a window predictor: {', '.join(names)}) and forecast_spread=True (got "
            f"forecaster {facts.forecaster!r}, forecast_spread={facts.layout.spread})"
        )
    c = facts.criteria
    wp = load_window_predictor(
        facts.forecaster,
        lever_arm=facts.lever_arm,
        max_roll_rad=c.max_roll_rad,
        max_pitch_rad=c.max_pitch_rad,
        max_pad_vertical_speed_mps=c.max_pad_vertical_speed_mps,
        securing_time_s=c.securing_time_s + extra_s,
    )
    if abs(wp.dt - facts.forecast_dt_s) > 1e-9 or wp.horizon != facts.layout.horizon:
        raise ValueError(
            f"{who}: the env's forecast (dt {facts.forecast_dt_s:g} s, horizon "
            f"{facts.layout.horizon}) is not the window predictor's (dt {wp.dt:g} s, "
            f"horizon {wp.horizon})"
        )
    return wp
