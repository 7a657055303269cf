"""Deck rest periods: when the deck is quiet enough to land on.

The deck is *at rest* when |roll| ≤ ``max_roll_rad``, |pitch| ≤ ``max_pitch_rad``
and the pad point's vertical speed is ≤ ``max_pad_vertical_speed_mps``. A rest
period is a run of at-rest time. A touchdown at ``t`` lies *inside a rest
period* when the deck is at rest at ``t`` and stays at rest until
``t + securing_time_s``.

This module is the one definition of these rules for everything that needs them:
the touchdown judge, the deck statistics, and the agents' forecast-window and
reactive rules. The pad point's height and vertical velocity are those of
:mod:`ship_landing_env.deck.pad` (re-exported here):

* :func:`pad_height_from_motion` and :func:`pad_vertical_velocity_from_motion`:
  the pad point at a lever arm, from [heave, pitch, roll] (and their rates);
* :func:`rest_ratios`: ``|roll|/max_roll``, ``|pitch|/max_pitch`` and
  ``|vz_pad|/max_vz`` — the deck is at rest where all three are ≤ 1;
  :func:`within_rest_limits` compares them with limits (1, or a safety margin);
  :func:`at_rest` is the two together;
* :func:`landing_in_rest_period`: the window ``[t, t + securing_time_s]`` inside
  one rest period; :func:`rest_window_ok` applies it to a deck model.

Defaults (``docs/design.md``): roll 3°, pitch 2°, pad vertical speed 1.0 m/s, securing
time 2 s. For reference, NATO STANAG 4154 gives 2.5° / 1.5° / 1.0 m/s (RMS) as
ship-motion limits for helicopter operations.

Sampled series follow one rule: a rest period runs from its first at-rest sample
to its last at-rest sample. A period still open at the end of a series ends at
the last sample, so a touchdown whose securing time runs past the series end is
*not* confirmed (``landing_in_rest_period`` returns False).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ship_landing_env.deck.pad import (
    _channels,
    pad_height_from_motion,
    pad_vertical_velocity_from_motion,
)
from ship_landing_env.validation import check_number

if TYPE_CHECKING:
    from ship_landing_env.deck.models import CompositeSineDeck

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


@dataclass(frozen=True)
class RestCriteria:
    """Limits that define a deck at rest (SI units)."""

    max_roll_rad: float = math.radians(3.0)
    max_pitch_rad: float = math.radians(2.0)
    max_pad_vertical_speed_mps: float = 1.0
    securing_time_s: float = 2.0

    def __post_init__(self) -> None:
        for name, lo_open, hi in (
            ("max_roll_rad", True, math.pi / 2),
            ("max_pitch_rad", True, math.pi / 2),
            ("max_pad_vertical_speed_mps", True, 20.0),
            ("securing_time_s", False, 60.0),
        ):
            v = check_number(name, getattr(self, name), 0.0, hi, lo_open=lo_open)
            object.__setattr__(self, name, v)  # numpy scalars stored as float

    @classmethod
    def from_degrees(
        cls,
        max_roll_deg: float = 3.0,
        max_pitch_deg: float = 2.0,
        max_pad_vertical_speed_mps: float = 1.0,
        securing_time_s: float = 2.0,
    ) -> RestCriteria:
        """Build criteria with the angle limits given in degrees."""
        return cls(
            math.radians(max_roll_deg),
            math.radians(max_pitch_deg),
            max_pad_vertical_speed_mps,
            securing_time_s,
        )


def rest_ratios(
    roll: ArrayLike,
    pitch: ArrayLike,
    pad_vertical_velocity: ArrayLike,
    criteria: RestCriteria | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Each rest quantity as a fraction of its limit: ``(|roll|/max_roll_rad,
    |pitch|/max_pitch_rad, |vz_pad|/max_pad_vertical_speed_mps)``. The deck is at
    rest where all three are ≤ 1 (:func:`within_rest_limits`)."""
    c = criteria or RestCriteria()
    return (
        np.abs(roll) / c.max_roll_rad,
        np.abs(pitch) / c.max_pitch_rad,
        np.abs(pad_vertical_velocity) / c.max_pad_vertical_speed_mps,
    )


def within_rest_limits(
    ratios: ArrayLike, limits: float | Sequence[float] = 1.0, axis: int = -1
) -> NDArray[np.bool_]:
    """True where every :func:`rest_ratios` entry along ``axis`` (roll, pitch, pad
    vertical speed, in that order) is ≤ its limit: 1 is the rest criteria, a
    smaller limit demands headroom (one number, or one per quantity)."""
    r = np.moveaxis(np.asarray(ratios), axis, -1)  # compared in the wider dtype: exact
    if r.shape[-1:] != (3,):
        raise ValueError(f"ratios: axis {axis} must hold 3 quantities, got shape {r.shape}")
    return np.all(r <= np.asarray(limits), axis=-1)


def at_rest(
    motion: ArrayLike,
    pad_vertical_velocity: ArrayLike,
    criteria: RestCriteria | None = None,
    limits: float | Sequence[float] = 1.0,
) -> NDArray[np.bool_]:
    """Mark at-rest samples. ``motion`` is ``(..., 3)`` [heave, pitch, roll];
    ``pad_vertical_velocity`` is ``(...)`` in m/s; ``limits`` as in
    :func:`within_rest_limits` (default: the criteria themselves)."""
    m = _channels("motion", motion)
    vz = np.asarray(pad_vertical_velocity, dtype=np.float64)
    ratios = np.stack(np.broadcast_arrays(*rest_ratios(m[..., 2], m[..., 1], vz, criteria)), -1)
    return within_rest_limits(ratios, limits)


def rest_periods(times: ArrayLike, mask: ArrayLike) -> list[tuple[float, float]]:
    """Runs of at-rest samples as ``(start, end)`` times (first and last at-rest sample)."""
    t = np.asarray(times)  # only its shape and values (as float) are used
    m = np.asarray(mask, dtype=bool)
    if t.ndim != 1 or t.shape != m.shape:
        raise ValueError(f"times/mask: must be 1-D of equal length, got {t.shape} and {m.shape}")
    if t.size == 0:
        return []
    edges = np.diff(np.concatenate([[0], m, [0]]))  # ints: +1 where a run starts
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return [(float(t[s]), float(t[e])) for s, e in zip(starts, ends)]


def rest_fraction(mask: ArrayLike) -> float:
    """Fraction of samples at rest."""
    m = np.asarray(mask, dtype=bool)
    if m.size == 0:
        raise ValueError("mask: must hold at least one sample")
    return float(m.mean())


def landing_in_rest_period(
    t: float, periods: Sequence[tuple[float, float]], securing_time_s: float = 2.0
) -> bool:
    """True when ``[t, t + securing_time_s]`` lies inside one rest period (edges inclusive)."""
    if not math.isfinite(t):
        raise ValueError(f"t: touchdown time must be finite, got {t!r}")
    if not (math.isfinite(securing_time_s) and securing_time_s >= 0):
        raise ValueError(
            f"securing_time_s: must be a finite number >= 0 s, got {securing_time_s!r}"
        )
    eps = 1e-9
    return any(s - eps <= t and t + securing_time_s <= e + eps for s, e in periods)


# --- helpers on a deck model (continuous time, sampled finely) -------------


def model_at_rest(
    model: CompositeSineDeck,
    t: ArrayLike,
    criteria: RestCriteria | None = None,
    lever_arm: Sequence[float] = (0.0, 0.0),
) -> NDArray[np.bool_]:
    """At-rest mask of a deck model at time(s) ``t`` (its motion evaluated once: what
    ``model.pad_vertical_velocity`` computes from it, bit for bit)."""
    from ship_landing_env.deck.models import CompositeSineDeck

    motion = model.motion(t)
    arm = tuple(float(v) for v in np.asarray(lever_arm, dtype=float).ravel())
    plain = (
        getattr(type(model), "pad_vertical_velocity", None)
        is CompositeSineDeck.pad_vertical_velocity
    )
    if not plain or len(arm) != 2 or not all(math.isfinite(v) for v in arm):
        # another model's own pad velocity, or a bad lever arm (its own error)
        return at_rest(motion, model.pad_vertical_velocity(t, lever_arm), criteria)
    vz = pad_vertical_velocity_from_motion(motion, model.rates(t), arm)
    return at_rest(motion, vz, criteria)


def rest_window_ok(
    model: CompositeSineDeck,
    t: float,
    criteria: RestCriteria | None = None,
    lever_arm: Sequence[float] = (0.0, 0.0),
    resolution_s: float = 0.02,
) -> bool:
    """True when a touchdown at ``t`` lies inside a rest period of the model: the
    deck is at rest from ``t`` through ``t + securing_time_s`` (sampled every
    ``resolution_s``, both ends included; :func:`landing_in_rest_period` on the
    sampled rest periods)."""
    c = criteria or RestCriteria()
    if not math.isfinite(t):
        raise ValueError(f"t: touchdown time must be finite, got {t!r}")
    n = max(2, int(math.ceil(c.securing_time_s / resolution_s)) + 1)
    ts = np.linspace(t, t + c.securing_time_s, n)
    periods = rest_periods(ts, model_at_rest(model, ts, c, lever_arm))
    return landing_in_rest_period(t, periods, c.securing_time_s)


def model_rest_periods(
    model: CompositeSineDeck,
    duration_s: float,
    criteria: RestCriteria | None = None,
    lever_arm: Sequence[float] = (0.0, 0.0),
    dt: float = 0.05,
    t0: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.bool_], list[tuple[float, float]]]:
    """Sample a model over ``[t0, t0 + duration_s]``: ``(times, mask, periods)``."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s: must be a finite number > 0, got {duration_s!r}")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a finite number > 0, got {dt!r}")
    times = np.asarray(t0 + np.arange(int(round(duration_s / dt)) + 1) * dt, dtype=np.float64)
    mask = model_at_rest(model, times, criteria, lever_arm)
    return times, mask, rest_periods(times, mask)


def first_usable_rest(
    model: CompositeSineDeck,
    duration_s: float,
    criteria: RestCriteria | None = None,
    lever_arm: Sequence[float] = (0.0, 0.0),
    dt: float = 0.05,
    t0: float = 0.0,
) -> float | None:
    """Earliest touchdown time in ``[t0, t0 + duration_s]`` that lies inside a rest
    period (at rest for the whole securing time), or None if the sea offers none."""
    c = criteria or RestCriteria()
    span = duration_s + c.securing_time_s
    if not (math.isfinite(span) and span > 0):
        raise ValueError(f"duration_s: must be a finite number > 0, got {duration_s!r}")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a finite number > 0, got {dt!r}")
    times = np.asarray(t0 + np.arange(int(round(span / dt)) + 1) * dt, dtype=np.float64)
    mask = np.zeros(len(times), dtype=bool)
    # sampled a block at a time, stopping at the first usable rest: the runs found so
    # far keep their starts as more samples come, so the first run that is long enough
    # is the one a whole record gives (each sample's motion to round-off: a block's
    # matrix product may sum in another order than the whole record's)
    for lo in range(0, len(times), _USABLE_REST_BLOCK):
        hi = min(lo + _USABLE_REST_BLOCK, len(times))
        mask[lo:hi] = model_at_rest(model, times[lo:hi], c, lever_arm)
        for start, end in rest_periods(times[:hi], mask[:hi]):
            if end - start >= c.securing_time_s and start <= t0 + duration_s:
                return start
    return None


_USABLE_REST_BLOCK = 200
"""Samples per block of :func:`first_usable_rest` (10 s at its 0.05-s default)."""
