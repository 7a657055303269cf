"""Reading a deck forecast for rest periods: will the deck be at rest at the
predicted touchdown time and for the securing time after it?

A forecast is ``(horizon, 3)`` or ``(B, horizon, 3)`` rows of [heave m, pitch rad,
roll rad]; row ``k`` is the motion ``(k + 1) * dt - age_s`` seconds from now, where
``age_s`` is the time since the last deck sample the forecaster saw. The pad's
vertical speed is the slope of a natural cubic spline through the forecast pad
heights; the angles are read along the same spline every 0.05 s, so a rest
period that starts between two forecast rows is located to within the spline's
error. The pad height, the normalised rest quantities and the limit test are
those of the environment's judge (:mod:`ship_landing_env.deck.rest`):
:func:`~ship_landing_env.deck.rest.pad_height_from_motion`,
:func:`~ship_landing_env.deck.rest.rest_ratios` and
:func:`~ship_landing_env.deck.rest.within_rest_limits`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors.window import spline_operators
from ship_landing_env.deck.rest import (
    RestCriteria,
    pad_height_from_motion,
    rest_ratios,
    within_rest_limits,
)

__all__ = [
    "RestMargins",
    "forecast_rest_ok",
    "rest_channel_profiles",
    "rest_margin_profile",
    "window_maxima",
]


@dataclass(frozen=True)
class RestMargins:
    """Safety margins on the rest criteria for an imperfect forecast.

    ``scale`` multiplies the angle limits (0.8 = demand 20 % headroom) and
    ``vz_scale`` the pad vertical-speed limit (``None``: ``scale``; a forecast's
    slope is less accurate than its value); ``lead_s`` and ``lag_s`` widen the
    checked window before the touchdown and after the securing time, to absorb
    error in the predicted touchdown time. ``spread_z`` > 0 demands rest across the
    forecast's interval: the deck must be at rest along the mean and along the
    mean ± ``spread_z`` standard deviations (all rows shifted together; it needs
    the forecast's spread, ``forecast_spread=True`` on the env)."""

    scale: float = 1.0
    lead_s: float = 0.0
    lag_s: float = 0.0
    vz_scale: float | None = None
    spread_z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("scale", "vz_scale"):
            v = getattr(self, name)
            if v is not None and not (0 < v <= 2):
                raise ValueError(f"{name}: must be in (0, 2], got {v!r}")
        if self.lead_s < 0 or self.lag_s < 0:
            raise ValueError(f"lead_s/lag_s: must be >= 0 s, got {self.lead_s}, {self.lag_s}")
        if not (0 <= self.spread_z <= 3):
            raise ValueError(
                f"spread_z: must be in [0, 3] standard deviations, got {self.spread_z!r}"
            )


def _batched(forecast: ArrayLike) -> tuple[NDArray[np.float64], bool]:
    f = np.asarray(forecast, dtype=np.float64)
    if f.ndim not in (2, 3) or f.shape[-1] != 3:
        raise ValueError(f"forecast: expected (horizon, 3) or (B, horizon, 3), got {f.shape}")
    return (f, True) if f.ndim == 3 else (f[None], False)


@lru_cache(maxsize=32)
def _spline_operators(
    n: int, dt: float, step: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The natural cubic spline through ``n`` rows ``dt`` apart as linear maps, ``(tau,
    values, slopes)`` at ``tau`` (every ``step`` s from the first row): the landing-window
    probability's own (:func:`predictors.window.spline_operators`), cached per shape."""
    return spline_operators(n, dt, step)


def rest_channel_profiles(
    forecast: ArrayLike,
    dt: float,
    criteria: RestCriteria,
    lever_arm: Sequence[float] = (0.0, 0.0),
    step: float = 0.05,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normalised ``|roll|/roll_max``, ``|pitch|/pitch_max`` and ``|vz_pad|/vz_max``
    along a natural cubic spline through the forecast rows, every ``step`` s.

    Returns ``(t, profiles)``: ``t`` (F,) seconds after the *last history sample*
    (the first row is at ``dt``), ``profiles`` (3, F) or (B, 3, F)."""
    f, batched = _batched(forecast)
    n = f.shape[1]
    if n < 3:
        raise ValueError(f"forecast: needs at least 3 rows for a spline, got {n}")
    tau, p, d = _spline_operators(n, float(dt), float(step))
    z = pad_height_from_motion(f, lever_arm)  # (B, n)
    prof = np.stack(rest_ratios(f[..., 2] @ p.T, f[..., 1] @ p.T, z @ d.T, criteria), axis=1)
    t = tau + float(dt)
    return t, (prof if batched else prof[0])


def rest_margin_profile(
    forecast: ArrayLike,
    dt: float,
    criteria: RestCriteria,
    lever_arm: Sequence[float] = (0.0, 0.0),
    step: float = 0.05,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Worst normalised rest margin ``max(|roll|/roll_max, |pitch|/pitch_max,
    |vz_pad|/vz_max)`` along the forecast spline (the deck is at rest where it is
    ≤ 1): ``(t, margin)`` with ``margin`` (F,) or (B, F); see
    :func:`rest_channel_profiles`."""
    t, prof = rest_channel_profiles(forecast, dt, criteria, lever_arm, step)
    return t, np.max(prof, axis=-2)


def window_maxima(
    t: ArrayLike, profiles: ArrayLike, start_s: ArrayLike, end_s: ArrayLike
) -> NDArray[np.float64]:
    """Per-channel maximum of ``profiles`` over the window ``[start_s, end_s]``.

    ``profiles`` is ``(C, F)`` or ``(B, C, F)`` sampled at ``t`` (``(F,)`` or
    ``(B, F)``, increasing); ``start_s``/``end_s`` are scalars or ``(B,)`` (one
    window per forecast, or several windows on one forecast). Returns ``(B, C)``.
    A window reaching outside ``t`` (before its first or past its last sample)
    gives ``+inf``: nothing there is known to be at rest. The one window test,
    shared by :func:`forecast_rest_ok` and the rest features of
    :mod:`agents.features.decisions`."""
    prof = np.asarray(profiles, dtype=np.float64)
    if prof.ndim == 2:
        prof = prof[None]
    lo = np.atleast_1d(np.asarray(start_s, dtype=np.float64))
    hi = np.atleast_1d(np.asarray(end_s, dtype=np.float64))
    tt = np.asarray(t, dtype=np.float64)
    if tt.ndim == 1:
        tt = tt[None]
    if len(tt) == 1 and len(prof) == 1 and lo.shape == hi.shape:
        fast = _maxima_on_one_time_axis(tt[0], prof[0], lo, hi)
        if fast is not None:
            return fast
    # (B, F) windows against (B, C, F) profiles, each side broadcast from length 1
    # (numpy's broadcasting, without materialising the broadcast copies)
    inside = (tt >= lo[:, None] - 1e-9) & (tt <= hi[:, None] + 1e-9)
    out = np.max(np.where(inside[:, None, :], prof, -np.inf), axis=-1)
    covered = (lo >= tt[:, 0] - 1e-9) & (hi <= tt[:, -1] + 1e-9)
    if not covered.all():
        out[np.broadcast_to(~covered, out.shape[:1])] = np.inf
    return out


def _maxima_on_one_time_axis(
    t: NDArray[np.float64],
    prof: NDArray[np.float64],
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
) -> NDArray[np.float64] | None:
    """:func:`window_maxima` of windows on one increasing time axis ``t`` (F,) and one
    forecast's ``prof`` (C, F): each window's samples are one index range, so its
    maximum is that slice's (the same values, so the same maximum); ``None`` when a
    window holds no sample (the general path handles it)."""
    i0 = np.searchsorted(t, lo - 1e-9, side="left")  # first t >= lo - 1e-9
    i1 = np.searchsorted(t, hi + 1e-9, side="right")  # first t > hi + 1e-9
    if not np.all(i1 > i0):
        return None
    if len(lo) == 1:
        out = prof[:, i0[0] : i1[0]].max(axis=-1)[None]
    else:  # every window's range at once: reduceat over (start, end) pairs
        padded = np.concatenate([prof, np.full((len(prof), 1), -np.inf)], axis=1)
        bounds = np.empty(2 * len(lo), dtype=np.intp)
        bounds[0::2], bounds[1::2] = i0, i1
        out = np.maximum.reduceat(padded, bounds, axis=1)[:, 0::2].T.copy()
    covered = (lo >= t[0] - 1e-9) & (hi <= t[-1] + 1e-9)
    if not covered.all():
        out[~covered] = np.inf
    return out


def forecast_rest_ok(
    forecast: ArrayLike,
    dt: float,
    touchdown_in_s: ArrayLike,
    criteria: RestCriteria,
    lever_arm: Sequence[float] = (0.0, 0.0),
    margins: RestMargins | None = None,
    age_s: ArrayLike = 0.0,
    std: ArrayLike | None = None,
) -> NDArray[np.bool_] | bool:
    """True where the forecast has the deck at rest over
    ``[touchdown - lead, touchdown + securing + lag]`` (seconds from now).

    The spline must be at rest everywhere in that window; a window reaching
    outside the forecast (before its first row or past its horizon) is never OK.
    With ``margins.spread_z`` > 0, ``std`` (the forecast's standard deviations,
    shaped as ``forecast``) is required and the splines through
    ``forecast ± spread_z · std`` must be at rest there too.
    Returns a bool for one forecast, a ``(B,)`` mask for a batch."""
    m = margins or RestMargins()
    f, batched = _batched(forecast)
    vz_scale = m.scale if m.vz_scale is None else m.vz_scale
    t, prof = rest_channel_profiles(f, dt, criteria, lever_arm)  # (F,), (B, 3, F)
    if m.spread_z > 0:
        if std is None:
            raise ValueError(
                f"std: margins.spread_z = {m.spread_z:g} needs the forecast's standard "
                "deviations (build the env with forecast_spread=True)"
            )
        sd = np.asarray(std, dtype=np.float64)
        if sd.shape != np.shape(forecast) or not np.all(np.isfinite(sd)) or np.any(sd < 0):
            raise ValueError(
                f"std: expected finite values >= 0 shaped as the forecast {np.shape(forecast)}, "
                f"got shape {sd.shape}"
            )
        sd = sd if batched else sd[None]
        for sign in (1.0, -1.0):
            _, p = rest_channel_profiles(f + sign * m.spread_z * sd, dt, criteria, lever_arm)
            prof = np.maximum(prof, p)
    b = prof.shape[0]
    t_td = np.broadcast_to(np.asarray(touchdown_in_s, dtype=float), (b,))
    age = np.broadcast_to(np.asarray(age_s, dtype=float), (b,))
    t_now = t[None, :] - age[:, None]  # (B, F) seconds from now
    worst = window_maxima(t_now, prof, t_td - m.lead_s, t_td + criteria.securing_time_s + m.lag_s)
    ok = within_rest_limits(worst, (m.scale, m.scale, vz_scale))
    return ok if batched else bool(ok[0])
