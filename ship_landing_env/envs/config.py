"""Keyword arguments of the ShipLanding environments: defaults and validation.

Every invalid value raises ``ValueError`` naming the field and its allowed range.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ship_landing_env.deck import CompositeSineDeck, preset_names, sensor_noise_std
from ship_landing_env.rest import RestCriteria

__all__ = [
    "CONTROL_RATES_HZ",
    "DEFAULT_FORECASTER",
    "LandingCriteria",
    "check_choice",
    "check_control_hz",
    "check_lever_arm",
    "check_range",
    "resolve_forecaster",
]

DEFAULT_FORECASTER = "lstm"
"""The forecaster an environment uses unless told otherwise: the shipped
multi-horizon LSTM (torch-free inference)."""

CONTROL_RATES_HZ: tuple[int, ...] = (10, 12, 15, 16, 20, 24, 30, 40, 48, 60, 80, 120, 240)
"""Divisors of the 240 Hz physics rate accepted as control rates."""


@dataclass(frozen=True)
class LandingCriteria:
    """Touchdown limits of a successful landing (DESIGN.md defaults)."""

    max_sink_rate_mps: float = 1.5
    """Sink rate relative to the deck at touchdown."""
    max_miss_distance_m: float = 1.0
    """Distance of the touchdown point from the pad centre, in the deck plane."""
    max_tilt_rad: float = math.radians(10.0)
    """Tilt of the UAV relative to the deck normal."""

    def __post_init__(self) -> None:
        check_range("landing_criteria.max_sink_rate_mps", self.max_sink_rate_mps, 0.0, 20.0)
        check_range("landing_criteria.max_miss_distance_m", self.max_miss_distance_m, 0.0, 20.0)
        check_range("landing_criteria.max_tilt_rad", self.max_tilt_rad, 0.0, math.pi / 2)


def check_range(name: str, value: Any, lo: float, hi: float, lo_open: bool = True) -> float:
    """``value`` as a float inside ``(lo, hi]`` (``[lo, hi]`` with ``lo_open=False``)."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    v = float(value) if ok else math.nan
    inside = (v > lo if lo_open else v >= lo) and v <= hi
    if not (ok and math.isfinite(v) and inside):
        bracket = "(" if lo_open else "["
        raise ValueError(f"{name}: must be a number in {bracket}{lo}, {hi}], got {value!r}")
    return v


def check_choice(name: str, value: Any, allowed: Sequence[Any]) -> Any:
    if value not in allowed:
        raise ValueError(f"{name}: must be one of {list(allowed)}, got {value!r}")
    return value


def check_control_hz(value: Any) -> int:
    if isinstance(value, bool) or value not in CONTROL_RATES_HZ:
        raise ValueError(
            f"control_hz: must be a divisor of 240 Hz in {list(CONTROL_RATES_HZ)}, got {value!r}"
        )
    return int(value)


def check_lever_arm(value: Any) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"lever_arm: expected (x fwd, y port) in m, got {value!r}") from None
    check_range("lever_arm[0] (x fwd)", x, -70.0, 70.0, lo_open=False)
    check_range("lever_arm[1] (y port)", y, -7.0, 7.0, lo_open=False)
    return x, y


def check_sea(value: Any) -> str | CompositeSineDeck:
    if isinstance(value, CompositeSineDeck):
        return value
    return check_choice("sea", value, preset_names())


def check_sensor_noise(value: Any) -> np.ndarray:
    """Noise level name, three standard deviations or None (errors name ``sensor_noise``)."""
    return sensor_noise_std(value)


def check_landing_criteria(value: Any) -> LandingCriteria:
    if value is None:
        return LandingCriteria()
    if isinstance(value, LandingCriteria):
        return value
    if isinstance(value, dict):
        return LandingCriteria(**value)
    raise ValueError(
        f"landing_criteria: expected a LandingCriteria, a dict of its fields or None, got {value!r}"
    )


def check_rest_criteria(value: Any) -> RestCriteria:
    if value is None:
        return RestCriteria()
    if isinstance(value, RestCriteria):
        return value
    if isinstance(value, dict):
        return RestCriteria(**value)
    raise ValueError(
        f"rest_criteria: expected a RestCriteria, a dict of its fields or None, got {value!r}"
    )


def resolve_forecaster(value: Any) -> Any:
    """Forecaster name, ``"oracle"``, an instance (``dt``, ``window``, ``horizon``,
    ``predict``) or ``None``; returns the instance, ``"oracle"`` or ``None``."""
    if value is None or value == "oracle":
        return value
    if isinstance(value, str):
        from predictors import forecaster_names, load_forecaster

        allowed = [*forecaster_names(), "oracle", None]
        check_choice("forecaster", value, allowed)
        return load_forecaster(value)
    for attr in ("dt", "window", "horizon", "predict"):
        if not hasattr(value, attr):
            raise ValueError(
                f"forecaster: an instance needs dt, window, horizon and predict; {attr} missing"
            )
    check_range("forecaster.dt", value.dt, 0.0, 10.0)
    check_range("forecaster.window", value.window, 0.0, 10_000)
    check_range("forecaster.horizon", value.horizon, 0.0, 10_000)
    return value
