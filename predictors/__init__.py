"""Deck-motion forecasters. This package never imports the environment or torch
at import time; torch is needed only to train the LSTM."""

from __future__ import annotations

from typing import Any

from predictors.base import Forecaster, check_history
from predictors.baselines import Persistence
from predictors.oracle import OracleForecaster

__all__ = ["Forecaster", "OracleForecaster", "Persistence", "check_history", "forecaster_names", "load_forecaster"]

_NAMES = ("persistence",)


def forecaster_names() -> tuple[str, ...]:
    """Names accepted by :func:`load_forecaster`."""
    return _NAMES


def load_forecaster(name: str, **kwargs: Any) -> Forecaster:
    """Build a forecaster by name (see :func:`forecaster_names`)."""
    if name == "persistence":
        return Persistence(**kwargs)
    raise ValueError(f"name: unknown forecaster {name!r}; allowed: {', '.join(_NAMES)}")
