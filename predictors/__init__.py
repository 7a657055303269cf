"""Deck-motion forecasters. This package never imports the environment or torch
at import time; torch is needed only to train the LSTM (``predictors.lstm_train``).

Every forecaster is named in one table, :mod:`predictors.registry`:
:func:`load_forecaster` builds one by name, :func:`forecaster_names` lists them and
:func:`register_forecaster` adds one."""

from __future__ import annotations

from predictors._validation import ArgumentTypeError, describe  # noqa: F401
from predictors.ar_long import LongAutoRegressive, load_ar_long  # noqa: F401
from predictors.base import Forecaster, check_history
from predictors.baselines import AutoRegressive, LinearExtrapolation, Persistence
from predictors.kalman import HarmonicKalman, load_kalman  # noqa: F401
from predictors.linear_direct import (  # noqa: F401
    LinearDirect,
    load_linear_irregular,
    load_linear_ss5,
)
from predictors.oracle import OracleForecaster
from predictors.registry import (
    DEFAULT_AR_ORDER,
    forecaster_names,
    load_forecaster,
    register_forecaster,
    unregister_forecaster,
)
from predictors.window import (
    DEFAULT_WINDOW_PREDICTOR,
    PathWindowPredictor,
    WindowLimits,
    load_window_predictor,
    window_predictor_names,
)

__all__ = [
    "DEFAULT_AR_ORDER",
    "DEFAULT_WINDOW_PREDICTOR",
    "PathWindowPredictor",
    "WindowLimits",
    "load_window_predictor",
    "window_predictor_names",
    "AutoRegressive",
    "Forecaster",
    "HarmonicKalman",
    "LinearDirect",
    "LinearExtrapolation",
    "LongAutoRegressive",
    "OracleForecaster",
    "Persistence",
    "check_history",
    "forecaster_names",
    "load_forecaster",
    "register_forecaster",
    "unregister_forecaster",
]
