"""The observation layout of every ShipLanding environment, in ONE place.

An observation is a flat ``float32`` vector:

========  ==============================  =========================================
indices   block                           content
========  ==============================  =========================================
0–2       ``pos_rel_pad_m``               UAV centre of mass − pad centre (m), level
                                          pad-heading frame (x ship forward, y port,
                                          z up; the ship keeps heading 0, so these
                                          are the world axes through the pad)
3–5       ``vel_rel_pad_mps``             UAV velocity − pad-point velocity (m/s), same frame
6–8       ``attitude_rad``                UAV roll, pitch, yaw (ZYX Euler, world)
9–11      ``body_rates_radps``            UAV body rates p, q, r (body frame)
12–14     ``deck_measured``               deck heave (m), pitch, roll (rad) from the sensor
15–17     ``deck_rates_measured``         their rates (m/s, rad/s, rad/s), sensor
18        ``forecast_age_s``              time since the last forecaster sample (s)
19…       ``forecast``                    ``horizon × 3`` rows, row k = motion at
                                          ``(k+1)·forecast_dt − forecast_age_s`` from
                                          now, channels [heave, pitch, roll] divided by
                                          :data:`FORECAST_SCALE`
…         ``forecast_spread=True`` only   ``forecast_std``: the forecaster's standard
                                          deviation of each forecast entry, same rows
                                          and scaling (:attr:`ObservationLayout.spread`)
…         Timing-v0 only                  ``committed`` (0/1), ``descent_elapsed_s``
========  ==============================  =========================================

Use :func:`unpack_observation` instead of raw indices; it returns SI values
(the forecast unscaled).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BASE_SIZE",
    "FORECAST_SCALE",
    "ObservationLayout",
    "Observation",
    "unpack_observation",
]

FORECAST_SCALE: tuple[float, float, float] = (1.0, float(np.radians(2.0)), float(np.radians(3.0)))
"""Divisors of the forecast channels in the observation: heave 1 m, pitch 2°, roll 3°
(the default rest limits, so a scaled angle within ±1 is inside them)."""

POS, VEL, ATT, RATES, DECK, DECK_RATES = (slice(i, i + 3) for i in range(0, 18, 3))
FORECAST_AGE = 18
BASE_SIZE = 19
"""Entries before the forecast block."""

_BASE_ROWS: tuple[tuple[str, str, str], ...] = (
    ("UAV x − pad x (forward)", "m", "level pad-heading"),
    ("UAV y − pad y (port)", "m", "level pad-heading"),
    ("UAV z − pad z (up)", "m", "level pad-heading"),
    ("UAV vx − pad vx", "m/s", "level pad-heading"),
    ("UAV vy − pad vy", "m/s", "level pad-heading"),
    ("UAV vz − pad vz", "m/s", "level pad-heading"),
    ("UAV roll", "rad", "ZYX Euler, world"),
    ("UAV pitch (positive nose down)", "rad", "ZYX Euler, world"),
    ("UAV yaw", "rad", "ZYX Euler, world"),
    ("UAV roll rate p", "rad/s", "body"),
    ("UAV pitch rate q", "rad/s", "body"),
    ("UAV yaw rate r", "rad/s", "body"),
    ("deck heave, measured", "m", "ship"),
    ("deck pitch, measured (bow down +)", "rad", "ship"),
    ("deck roll, measured (starboard down +)", "rad", "ship"),
    ("deck heave rate, measured", "m/s", "ship"),
    ("deck pitch rate, measured", "rad/s", "ship"),
    ("deck roll rate, measured", "rad/s", "ship"),
    ("age of the last forecaster sample", "s", "-"),
)
_WIND_ROWS = (
    ("wind over the deck, speed (ship's anemometer)", "m/s", "ship"),
    ("wind over the deck, cos of the direction it comes from (0 = bow)", "-", "ship"),
    ("wind over the deck, sin of that direction (+ from port)", "-", "ship"),
)
_TIMING_ROWS = (
    ("committed to the descent (0 or 1)", "-", "-"),
    ("time since commit (0 before)", "s", "-"),
)


@dataclass(frozen=True)
class ObservationLayout:
    """Sizes and offsets of one environment's observation."""

    horizon: int
    """Forecast rows (0 without a forecaster)."""
    timing: bool = False
    """Whether the Timing-v0 phase entries follow the forecast."""
    wind: bool = False
    """Whether the anemometer's three entries come last (envs with ``wind``)."""
    spread: bool = False
    """Whether the forecast's standard deviations follow the forecast (envs built
    with ``forecast_spread=True``)."""

    @property
    def forecast(self) -> slice:
        return slice(BASE_SIZE, BASE_SIZE + 3 * self.horizon)

    @property
    def forecast_std(self) -> slice:
        """The forecast's standard deviations (``horizon × 3``, scaled as the forecast)."""
        if not self.spread:
            raise AttributeError("forecast_std: only envs built with forecast_spread=True have it")
        return slice(self.forecast.stop, self.forecast.stop + 3 * self.horizon)

    @property
    def _forecast_end(self) -> int:
        return BASE_SIZE + 3 * self.horizon * (2 if self.spread else 1)

    @property
    def committed(self) -> int:
        return self._after("committed", 0)

    @property
    def descent_elapsed(self) -> int:
        return self._after("descent_elapsed_s", 1)

    def _after(self, name: str, k: int) -> int:
        if not self.timing:
            raise AttributeError(f"{name}: only Timing-v0 observations have it")
        return self._forecast_end + k

    @property
    def wind_over_deck(self) -> slice:
        """The anemometer entries (speed m/s, cos and sin of the direction)."""
        if not self.wind:
            raise AttributeError("wind_over_deck: only envs with wind have it")
        end = self.size
        return slice(end - 3, end)

    @property
    def size(self) -> int:
        return self._forecast_end + (2 if self.timing else 0) + (3 if self.wind else 0)

    def rows(self) -> list[tuple[int, str, str, str]]:
        """(index, meaning, unit, frame) of every entry."""
        out = [(i, m, u, f) for i, (m, u, f) in enumerate(_BASE_ROWS)]
        chans = (("heave", "m"), ("pitch", "rad"), ("roll", "rad"))
        for block in ("", " std") if self.spread else ("",):  # the forecast, then its spread
            for k in range(self.horizon):
                for c, (name, unit) in enumerate(chans):
                    scale = f"{FORECAST_SCALE[c]:.4g} {unit}"
                    out.append((len(out), f"forecast row {k} {name}{block} / {scale}", "-", "ship"))
        if self.timing:
            for m, u, f in _TIMING_ROWS:
                out.append((len(out), m, u, f))
        if self.wind:
            for m, u, f in _WIND_ROWS:
                out.append((len(out), m, u, f))
        return out

    def markdown_table(self) -> str:
        """The observation table for an environment docstring (min −∞, max ∞)."""
        lines = ["| Index | Meaning | Min | Max | Unit | Frame |", "|---|---|---|---|---|---|"]
        lines += [f"| {i} | {m} | -inf | inf | {u} | {f} |" for i, m, u, f in self.rows()]
        return "\n".join(lines)


@dataclass(frozen=True)
class Observation:
    """One observation in named SI fields (see the module table)."""

    pos_rel_pad_m: NDArray[np.float64]
    vel_rel_pad_mps: NDArray[np.float64]
    attitude_rad: NDArray[np.float64]
    """roll, pitch, yaw."""
    body_rates_radps: NDArray[np.float64]
    deck_measured: NDArray[np.float64]
    """heave m, pitch rad, roll rad."""
    deck_rates_measured: NDArray[np.float64]
    forecast_age_s: float
    forecast: NDArray[np.float64]
    """(horizon, 3) [heave m, pitch rad, roll rad], unscaled; row k is at
    ``(k+1)·forecast_dt − forecast_age_s`` seconds from now."""
    committed: bool | None = None
    """Timing-v0: whether the descent has been committed (None otherwise)."""
    descent_elapsed_s: float | None = None
    wind_over_deck: NDArray[np.float64] | None = None
    """Envs with wind: the anemometer's (speed m/s, cos, sin of the direction the
    wind comes from, 0 = bow, + from port); None otherwise."""
    forecast_std: NDArray[np.float64] | None = None
    """Envs built with ``forecast_spread=True``: the forecast's standard deviations,
    shaped and unscaled as :attr:`forecast`; None otherwise."""


def unpack_observation(obs: NDArray[np.floating], layout: ObservationLayout) -> Observation:
    """Split a flat observation into named SI fields."""
    o = np.array(obs, dtype=np.float64)  # one private copy: the fields are views of it
    if o.shape != (layout.size,):
        raise ValueError(f"obs: expected shape ({layout.size},) for {layout}, got {o.shape}")
    scale = _FORECAST_SCALE
    forecast = o[layout.forecast].reshape(layout.horizon, 3) * scale
    std = o[layout.forecast_std].reshape(layout.horizon, 3) * scale if layout.spread else None
    committed = bool(o[layout.committed] > 0.5) if layout.timing else None
    elapsed = float(o[layout.descent_elapsed]) if layout.timing else None
    return Observation(
        pos_rel_pad_m=o[POS],
        vel_rel_pad_mps=o[VEL],
        attitude_rad=o[ATT],
        body_rates_radps=o[RATES],
        deck_measured=o[DECK],
        deck_rates_measured=o[DECK_RATES],
        forecast_age_s=float(o[FORECAST_AGE]),
        forecast=forecast,
        committed=committed,
        descent_elapsed_s=elapsed,
        wind_over_deck=o[layout.wind_over_deck] if layout.wind else None,
        forecast_std=std,
    )


_FORECAST_SCALE = np.asarray(FORECAST_SCALE)
_FORECAST_SCALE.flags.writeable = False
