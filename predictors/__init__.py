"""Deck-motion forecasters. This package never imports the environment or torch
at import time; torch is needed only to train the LSTM (``predictors.lstm_train``)."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from predictors._validation import ArgumentTypeError, describe
from predictors.ar_long import LongAutoRegressive, load_ar_long
from predictors.base import Forecaster, check_history
from predictors.baselines import AutoRegressive, LinearExtrapolation, Persistence
from predictors.kalman import HarmonicKalman, load_kalman
from predictors.linear_direct import LinearDirect, load_linear_irregular, load_linear_ss5
from predictors.oracle import OracleForecaster

__all__ = [
    "DEFAULT_AR_ORDER",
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
]

_NAMES = (
    "lstm",
    "ar",
    "persistence",
    "linear",
    "ar_long",
    "kalman",
    "linear_direct",
    "linear_irregular",
    "lstm_sea",
    "lstm_sea_long",
    "lstm_ar_blend",
)


def forecaster_names() -> tuple[str, ...]:
    """Names accepted by :func:`load_forecaster`."""
    return _NAMES


DEFAULT_AR_ORDER = 12
"""Order of ``load_forecaster("ar")`` (see its docstring)."""

_BASELINES: dict[str, Callable[..., Forecaster]] = {
    "ar": AutoRegressive,
    "persistence": Persistence,
    "linear": LinearExtrapolation,
    "ar_long": load_ar_long,
    "kalman": load_kalman,
    "linear_direct": load_linear_ss5,
    "linear_irregular": load_linear_irregular,
}


def load_forecaster(name: str, **kwargs: Any) -> Forecaster:
    """Build a forecaster by name (see :func:`forecaster_names`).

    ``"lstm"`` loads the shipped multi-horizon weights (dt 0.5 s, window 40,
    horizon 20) into the torch-free runtime; ``path=`` loads another export.
    ``"ar"``, ``"persistence"`` and ``"linear"`` take ``dt``, ``window``,
    ``horizon`` (and ``order``, ``ridge`` for AR). ``"ar"`` defaults to order
    :data:`DEFAULT_AR_ORDER` = 12, the best order at most leads and channels of
    ``scripts/forecast_benchmark.py`` on noisy sea-state-5 windows; the class's own
    default, 8 = 2K for four noise-free sines, is the paper's one-step case.

    Forecasters for irregular seas (long history; settings chosen on irregular
    validation seas by ``python -m scripts.forecast_validation``; each also has
    ``predict_distribution(history) -> (mean, std)``):

    * ``"ar_long"``: :class:`LongAutoRegressive`, AR fitted on a long history
      window (``assets/forecaster/ar_long.json``; keywords ``dt``, ``window``,
      ``horizon``, ``order``, ``ridge``, ``std_scale``, ``refit_every``, ``path``
      override it; ``refit_every`` is how many successive windows one fit serves);
    * ``"kalman"``: :class:`HarmonicKalman`, a Kalman filter on a few damped
      resonant modes per channel (``assets/forecaster/kalman.json``);
    * ``"linear_direct"``: :class:`LinearDirect` fitted by least squares on the
      shipped LSTM's training data (window 40; ``path=`` loads another file);
    * ``"linear_irregular"``: the same fitted on irregular sea-state-5 seas;
    * ``"lstm_sea"``: the composite LSTM trained for real seas (irregular seas of
      sea states 3–7 and the sine seas, the data link's noise; window and history
      in ``assets/forecaster/lstm_sea.json``) with a calibrated spread head;
    * ``"lstm_sea_long"``: the same LSTM whose initial state comes from a spectral
      summary of a long history (``assets/forecaster/lstm_sea_long.json``;
      ``context_every``: how many successive windows one summary serves);
    * ``"lstm_ar_blend"``: :class:`~predictors.blend.BlendForecaster`, a gated mix of
      ``lstm_sea_long`` and ``ar_long`` per lead and channel, weighted by their own
      spreads (``assets/forecaster/lstm_ar_blend.json``, fitted by
      ``python -m scripts.train_blend_forecaster``).

    An unknown name or keyword raises ``ValueError``; the classes check the
    values (numbers must be numbers: no bools, no strings).
    """
    if not isinstance(name, str):
        raise ArgumentTypeError(f"name: must be one of {', '.join(_NAMES)}, got {describe(name)}")
    if name not in _NAMES:
        raise ValueError(f"name: unknown forecaster {name!r}; allowed: {', '.join(_NAMES)}")
    build: Callable[..., Forecaster]
    if name == "lstm":
        from predictors.lstm import load_lstm

        build = load_lstm
    elif name == "lstm_sea":
        from predictors.lstm import load_lstm_sea

        build = load_lstm_sea
    elif name == "lstm_sea_long":
        from predictors.lstm import load_lstm_sea_long

        build = load_lstm_sea_long
    elif name == "lstm_ar_blend":
        from predictors.blend import load_lstm_ar_blend

        build = load_lstm_ar_blend
    else:
        build = _BASELINES[name]
    allowed = list(inspect.signature(build).parameters)
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise ValueError(
            f"load_forecaster({name!r}): unknown keyword(s) {unknown}; "
            f"allowed: {', '.join(allowed)}"
        )
    if name == "ar":
        kwargs = {"order": DEFAULT_AR_ORDER, **kwargs}
    return build(**kwargs)
