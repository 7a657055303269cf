"""Checks of the values a saved agent's sidecar (``NAME.json`` / ``train.json``,
see :class:`~agents.policies.sb3.SB3Policy`) gives its replay: each bad value is a
``ValueError`` naming the agent, the key and what is allowed."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

from agents.policies.scripted import LandingFlight

__all__ = ["DECISION_INTERVAL_MAX_S", "decision_interval", "flight_keywords"]

DECISION_INTERVAL_MAX_S = 60.0
"""Largest sidecar ``decision_interval_s`` (s); it must be in ``(0, 60]``."""


def _number(value: Any) -> float | None:
    """``value`` as a float if it is a JSON number (not a bool) that fits one."""
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return None
    try:
        return float(value)
    except OverflowError:  # an integer of hundreds of digits
        return None


def decision_interval(path: Path, value: Any) -> float:
    """The sidecar's ``decision_interval_s``: a number in ``(0, 60]`` s, else
    ``ValueError`` naming the agent and the range."""
    number = _number(value)
    if number is None or not (0.0 < number <= DECISION_INTERVAL_MAX_S):
        raise ValueError(
            f"policy {path}: decision_interval_s must be a number of seconds in "
            f"(0, {DECISION_INTERVAL_MAX_S:g}], got {value!r}"
        )
    return float(value)


_FLIGHT_FIELDS = {f.name: f for f in dataclasses.fields(LandingFlight)}


def flight_keywords(path: Path, value: Any) -> dict[str, Any]:
    """The sidecar's ``flight``: an object of :class:`LandingFlight` fields (finite
    numbers; ``follow_deck`` true or false), else ``ValueError`` naming the key."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"policy {path}: flight must be a JSON object, got {value!r}")
    unknown = sorted(set(value) - set(_FLIGHT_FIELDS))
    if unknown:
        raise ValueError(
            f"policy {path}: flight has no key {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(_FLIGHT_FIELDS)}"
        )
    for key, v in value.items():
        if key == "follow_deck":
            if not isinstance(v, bool):
                raise ValueError(f"policy {path}: flight.follow_deck must be true or false")
        elif (number := _number(v)) is None or not math.isfinite(number):
            raise ValueError(f"policy {path}: flight.{key} must be a finite number, got {v!r}")
    return dict(value)
