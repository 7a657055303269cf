"""The former path of :mod:`ship_landing_env.deck.rest` (deck rest periods), kept so
that ``from ship_landing_env.rest import ...`` goes on working: it re-exports every
public name of that module."""

from __future__ import annotations

from ship_landing_env.deck.rest import (
    RestCriteria,
    at_rest,
    first_usable_rest,
    landing_in_rest_period,
    model_at_rest,
    model_rest_periods,
    pad_height_from_motion,
    pad_vertical_velocity_from_motion,
    rest_fraction,
    rest_periods,
    rest_ratios,
    rest_window_ok,
    within_rest_limits,
)

__all__ = [
    "RestCriteria",
    "at_rest",
    "first_usable_rest",
    "landing_in_rest_period",
    "model_at_rest",
    "model_rest_periods",
    "pad_height_from_motion",
    "pad_vertical_velocity_from_motion",
    "rest_fraction",
    "rest_periods",
    "rest_ratios",
    "rest_window_ok",
    "within_rest_limits",
]
