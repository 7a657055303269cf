"""The deck observation pipeline: the ship's motion-sensor stream, the forecaster's
history ring buffer, the forecast schedule and the forecast's age.

One :class:`DeckObserver` per environment, fed in one of two ways:

* realistic sensing (the ``-v1`` ids): the ship's MRU reaches the UAV over the
  data link (:class:`~ship_landing_env.sim.sensors.ShipMotionLink`). Entries
  12–17 are the newest delivered packet, and every packet whose sample time is
  ``forecaster.dt`` after the last history row becomes the next row: one stream
  for the observation and the forecaster. The age (entry 18) includes the link's
  latency.
* ideal sensing (``-v0``, kept exactly): the first release's stream, the true
  motion plus MRU-class noise, with entries 12–17 drawn every control step and
  the history rows drawn at their sample times.

The sensor has been running before the episode starts, so :meth:`DeckObserver.reset`
fills the whole history with samples from before the start.

A forecaster that satisfies :class:`predictors.base.TruthForecaster` (the oracle)
is bound to the episode's true deck model at reset and asked by the time of the
last sample instead of by the history: evaluation only."""

from __future__ import annotations

import textwrap
from typing import Any

import numpy as np
from numpy.typing import NDArray

from predictors._validation import check_integer, check_number
from predictors.base import Forecaster, TruthForecaster
from predictors.limits import DT_MAX_S, DT_MIN_S, HORIZON_MAX, WINDOW_MAX
from predictors.registry import forecaster_entries, forecaster_entry, forecaster_names
from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.envs import config as cfg
from ship_landing_env.obs import FORECAST_SCALE
from ship_landing_env.sim.sensors import Measurement

__all__ = [
    "DeckObserver",
    "ObserverAttributes",
    "check_spread_forecaster",
    "fill_forecaster_names",
    "resolve_forecaster",
    "spread_forecaster_text",
]

_NO_FORECASTER_DT = 0.5
"""Sample interval of the (unused) history when the env has no forecaster (s)."""
_EPS_S = 1e-9
_FLOAT32_OVERFLOW = float(np.finfo(np.float32).max) + 2.0**103
"""Magnitudes from here up round to infinity when cast to float32 (the observation's
dtype): half a unit in the last place above float32's largest value."""


def resolve_forecaster(value: Any) -> Forecaster | None:
    """A :class:`~predictors.Forecaster` from a name of :mod:`predictors.registry`
    (``predictors.forecaster_names(privileged=True)``: the names
    ``load_forecaster`` builds and ``"oracle"``), an instance, or ``None``.

    Raises ``ValueError`` naming the field for an unknown name (with the nearest
    names) or an object that is not a forecaster."""
    if value is None:
        return None
    if isinstance(value, str):
        # any registered name, the oracle too: the env binds it to each episode's deck
        entry = forecaster_entry(value, "forecaster", tail=", a Forecaster instance or None")
        made: Forecaster = entry.make()
        _check_forecaster_sizes(made, repr(value))
        return made
    if not isinstance(value, Forecaster):
        missing = [a for a in ("dt", "window", "horizon", "predict") if not hasattr(value, a)]
        raise ValueError(
            "forecaster: expected a name, None or a predictors.Forecaster (dt, window, "
            f"horizon, predict); {type(value).__name__} lacks {', '.join(missing)}"
        )
    _check_forecaster_sizes(value, type(value).__name__)
    return value


def _check_forecaster_sizes(fc: Forecaster, name: str) -> None:
    """The bounds of :mod:`predictors.limits` on a forecaster's ``dt`` (0.01-10 s),
    ``window`` (1-100,000) and ``horizon`` (1-10,000); the error names ``name``."""
    try:
        check_number("forecaster.dt", fc.dt, DT_MIN_S, DT_MAX_S)
        check_integer("forecaster.window", fc.window, 1, WINDOW_MAX)
        check_integer("forecaster.horizon", fc.horizon, 1, HORIZON_MAX)
    except ValueError as err:
        raise type(err)(f"{err} (forecaster {name})") from None


def spread_forecaster_text() -> str:
    """``"ar_long, kalman, ... and lstm_ar_blend"``: the registered forecasters with
    a spread (``predict_distribution``), for messages and docstrings."""
    names = [e.name for e in forecaster_entries() if e.distribution]
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def fill_forecaster_names(cls: type, indent: str = "\n      ") -> None:
    """Put the registered forecaster names into ``cls``'s docstring, in place of
    ``{forecaster_names}`` and ``{spread_forecasters}``, wrapped to 80 columns with
    ``indent`` (no-op under ``python -OO``)."""
    if not cls.__doc__:
        return

    def names(entries: list[str]) -> str:
        return indent.join(textwrap.wrap(", ".join(f"``{n}``" for n in entries), 72))

    spread = [e.name for e in forecaster_entries() if e.distribution]
    cls.__doc__ = cls.__doc__.replace(
        "{forecaster_names}", names(list(forecaster_names()))
    ).replace("{spread_forecasters}", names(spread))


def check_spread_forecaster(forecaster: Forecaster | None, spread: Any) -> bool:
    """``forecast_spread``: whether the env passes the forecast's spread on.

    True needs a forecaster with a spread: one with ``predict_distribution``
    (an LSTM export only with its Gaussian head, ``gaussian`` true) or the
    oracle (spread zero). Raises ``ValueError`` naming the field otherwise."""
    if not isinstance(spread, (bool, np.bool_)):
        raise ValueError(f"forecast_spread: expected True or False, got {spread!r}")
    if not spread:
        return False
    if forecaster is None:
        raise ValueError("forecast_spread: True needs a forecaster (forecaster is None)")
    if isinstance(forecaster, TruthForecaster):
        return True
    name = type(forecaster).__name__
    if not callable(getattr(forecaster, "predict_distribution", None)):
        raise ValueError(
            f"forecast_spread: True needs a forecaster with predict_distribution; {name} has "
            f"none ({spread_forecaster_text()} have one)"
        )
    if getattr(forecaster, "gaussian", True) is False:
        raise ValueError(
            f"forecast_spread: True needs a forecaster with a spread; this {name} export has "
            "no spread head (config.gaussian is false)"
        )
    return True


class DeckObserver:
    """Sensor stream, history and forecast of the deck, for one environment.

    Parameters
    ----------
    forecaster:
        The resolved forecaster (:func:`resolve_forecaster`) or ``None``.
    noise_std:
        Sensor noise standard deviations of ``[h, θ, φ]`` (m, rad, rad); the rates
        get the same figures per second.
    spread:
        Also keep the forecast's standard deviations (:attr:`forecast_std`), from
        the forecaster's ``predict_distribution`` (zero for the oracle, which
        knows the future); :func:`check_spread_forecaster` says which qualify.
    name:
        The name the forecaster was resolved from (``"ar_long"``), or ``None``
        for an instance or no forecaster. A policy may read it, for example to
        pick margins tuned for that forecaster.
    """

    def __init__(
        self,
        forecaster: Forecaster | None,
        noise_std: NDArray[np.float64],
        spread: bool = False,
        name: str | None = None,
    ) -> None:
        self.forecaster = forecaster
        self.name = name
        self.truth = isinstance(forecaster, TruthForecaster)
        self.spread = check_spread_forecaster(forecaster, spread)
        if forecaster is None:
            self.dt, self.window, self.horizon = _NO_FORECASTER_DT, 1, 0
        else:
            self.dt = float(forecaster.dt)
            self.window, self.horizon = int(forecaster.window), int(forecaster.horizon)
        self.noise_std = np.asarray(noise_std, dtype=np.float64)
        self._noise6 = np.tile(self.noise_std, 2)
        self._scale = np.asarray(FORECAST_SCALE, dtype=np.float64)
        self.history = np.zeros((self.window, 3))
        self.measured = np.zeros(6)
        self.forecast = np.zeros((self.horizon, 3))
        """The latest forecast, scaled by :data:`~ship_landing_env.obs.FORECAST_SCALE`."""
        self.forecast_std = np.zeros((self.horizon, 3))
        """Its standard deviations, scaled the same (zeros unless ``spread``)."""
        self.last_sample_t = 0.0
        self._rng = np.random.default_rng(0)

    def reset(
        self,
        model: CompositeSineDeck,
        t0: float,
        rng: np.random.Generator,
        link: Measurement | None = None,
        states: NDArray[np.float64] | None = None,
    ) -> None:
        """Fill the history with the sensor's samples up to ``t0`` and forecast.

        Ideal sensing (``link=None``, the ``-v0`` stream): rows at
        ``t0 − dt·(window−1) … t0`` from the true motion plus the MRU's noise.
        Realistic sensing: ``t0`` is the sample time of the data link's first
        packet ``link`` (``t_reset − latency``), which becomes the newest row;
        ``states`` are the true ``[h, θ, φ, ḣ, θ̇, φ̇]`` at the older rows' times
        (:meth:`history_times`), measured with the MRU's noise."""
        self._rng = rng
        self._model = model
        if self.truth:
            self.forecaster.bind(model.motion)  # type: ignore[union-attr]
        if link is None:
            self.history = model.motion(self.history_times(t0))
            if np.any(self.noise_std):
                self.history = self.history + rng.normal(size=self.history.shape) * self.noise_std
        else:
            noise = rng.standard_normal((self.window, 6)) * self._noise6
            self.history = (np.asarray(states, dtype=np.float64) + noise)[:, :3]
            self.measured = np.asarray(link.values, dtype=np.float64)
            self.history[-1] = self.measured[:3]
        self.last_sample_t = float(t0)
        self._forecast()

    def measure(self, state: Any) -> None:
        """Ideal sensing: entries 12–17 are the true deck state plus the MRU's
        noise, drawn every control step (the first release's stream; its
        history samples are separate draws at the sample times)."""
        self.measured = self._rng.standard_normal(6) * self._noise6 + state

    def history_times(self, t0: float) -> NDArray[np.float64]:
        """Sample times of the history that :meth:`reset` fills before ``t0``."""
        steps = np.arange(self.window - 1, -1, -1, dtype=np.float64)
        return np.asarray(float(t0) - self.dt * steps, dtype=np.float64)

    def update(self, t: float) -> None:
        """Ideal sensing: take the history samples due by time ``t`` (true motion
        plus the MRU's noise) and forecast again after a new one."""
        new = False
        while t >= self.last_sample_t + self.dt - _EPS_S:
            self.last_sample_t += self.dt
            self.history[:-1] = self.history[1:]
            m = self._model.motion(self.last_sample_t)
            if np.any(self.noise_std):
                m = m + self._rng.normal(size=m.shape) * self.noise_std
            self.history[-1] = m
            new = True
        if new:
            self._forecast()

    def receive(self, link: Measurement) -> None:
        """Realistic sensing: the ship's data link delivered ``link`` (held between
        packets). Entries 12–17 show it; when its sample time is a history sample
        later than the last one, its motion is appended and forecast from."""
        self.measured = np.asarray(link.values, dtype=np.float64)
        if link.stamp_s < self.last_sample_t + self.dt - _EPS_S:
            return
        self.last_sample_t = link.stamp_s
        self.history[:-1] = self.history[1:]
        self.history[-1] = self.measured[:3]
        self._forecast()

    def age(self, t: float) -> float:
        """Time since the newest history sample (s)."""
        return t - self.last_sample_t

    def _forecast(self) -> None:
        fc = self.forecaster
        if fc is None:
            return
        name = type(fc).__name__
        if self.truth:
            raw = fc.forecast_at(self.last_sample_t)  # type: ignore[attr-defined]
        elif self.spread:
            raw, sd = fc.predict_distribution(self.history)  # type: ignore[attr-defined]
            sd = cfg.check_forecast(sd, self.horizon, f"{name} (predict_distribution std)")
            if np.any(sd < 0):
                raise ValueError(f"forecaster {name}: predict_distribution returned a std < 0")
            self.forecast_std = _fits_float32(
                sd / self._scale, f"{name} (predict_distribution std)"
            )
        else:
            raw = fc.predict(self.history)
        self.forecast = _fits_float32(
            cfg.check_forecast(raw, self.horizon, name) / self._scale, name
        )


def _fits_float32(scaled: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """``scaled`` (a forecast in observation units) unchanged if every entry stays
    finite in the float32 observation; ``ValueError`` naming the forecaster otherwise."""
    big = np.abs(scaled) >= _FLOAT32_OVERFLOW
    if big.any():
        rows = np.flatnonzero(big.any(axis=1)).tolist()
        raise ValueError(
            f"forecaster {name}: predict returned {int(big.sum())} values too large for the "
            f"float32 observation (rows {rows}; they would be infinite there)"
        )
    return scaled


class ObserverAttributes:
    """The env's public names for its :class:`DeckObserver`'s state (a mixin:
    ``env.unwrapped.forecaster``, ``forecast_dt``, ``history``, …)."""

    observer: DeckObserver

    @property
    def forecaster(self) -> Any:
        """The forecaster instance (``None`` without one)."""
        return self.observer.forecaster

    @property
    def forecaster_name(self) -> str | None:
        """The name the forecaster was given by (``forecaster="ar_long"``); ``None``
        for a forecaster passed as an instance, or none."""
        return self.observer.name

    @property
    def forecast_dt(self) -> float:
        """Spacing of history and forecast rows (s)."""
        return self.observer.dt

    @property
    def forecast_window(self) -> int:
        return self.observer.window

    @property
    def forecast_horizon(self) -> int:
        return self.observer.horizon

    @property
    def history(self) -> NDArray[np.float64]:
        """The forecaster's history: ``(window, 3)`` measured samples, oldest first."""
        return self.observer.history

    @property
    def last_sample_t(self) -> float:
        """Time of the newest history sample (s, deck-model time)."""
        return self.observer.last_sample_t
