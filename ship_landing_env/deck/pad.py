"""Pad geometry: the height, vertical velocity and vertical acceleration of the deck
point at a lever arm, from the deck motion [heave, pitch, roll].

This module holds the one formula of each; everything that needs the pad's vertical
motion calls it: the deck models
(:meth:`~ship_landing_env.deck.models.CompositeSineDeck.pad_height`), the rest rules
and the touchdown judge (:mod:`ship_landing_env.deck.rest`), the ship-state
estimators (:mod:`ship_landing_env.sim.estimators`, in plain floats), the kinematics'
feed-forward (:mod:`ship_landing_env.deck.kinematics`,
:mod:`ship_landing_env.sim.ship_kinematics`) and the agents' forecast rules.

Frames are those of :mod:`ship_landing_env.deck`: attitude ``R = Ry(θ)·Rx(φ)``, the pad
at ``(x fwd, y port)`` in the deck plane, so its height above the centre of rotation's
rest position is ``h − x·sin θ + y·cos θ·sin φ`` (``≈ h − x·θ + y·φ`` for small
angles).

The scalar functions (:func:`pad_height`, :func:`pad_vertical_velocity`) take the
``sin`` and ``cos`` to use: :func:`math.sin` for plain floats (the estimators' hot
path), :func:`numpy.sin` for arrays (:func:`pad_height_from_motion`). Both evaluate the
same expression in the same order, so the two give the same bits on the same inputs as
far as their ``sin``/``cos`` agree.

The whole pad frame (position, attitude and velocity of a rigid deck) is
:func:`~ship_landing_env.deck.kinematics.deck_pose`'s, which rotates the lever arm by
the full attitude matrix; its height agrees with :func:`pad_height` to round-off
(``tests/deck/test_pad.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "pad_height",
    "pad_height_from_motion",
    "pad_vertical_acceleration_small_angle",
    "pad_vertical_velocity",
    "pad_vertical_velocity_from_motion",
]

_Trig = Callable[[Any], Any]


def pad_height(
    heave: Any,
    pitch: Any,
    roll: Any,
    lever_arm: Sequence[Any],
    sin: _Trig = math.sin,
    cos: _Trig = math.cos,
) -> Any:
    """Height (m) of the deck point at ``lever_arm = (x fwd, y port)`` (m):
    ``h − x·sin θ + y·cos θ·sin φ``. Floats with the default ``math`` functions;
    arrays with ``sin=np.sin, cos=np.cos``."""
    x, y = lever_arm
    return heave - x * sin(pitch) + y * cos(pitch) * sin(roll)


def pad_vertical_velocity(
    pitch: Any,
    roll: Any,
    heave_rate: Any,
    pitch_rate: Any,
    roll_rate: Any,
    lever_arm: Sequence[Any],
    sin: _Trig = math.sin,
    cos: _Trig = math.cos,
) -> Any:
    """Vertical velocity (m/s) of the deck point at ``lever_arm``: the time derivative
    of :func:`pad_height`, ``ḣ − x·cos θ·θ̇ + y·(−sin θ·sin φ·θ̇ + cos θ·cos φ·φ̇)``."""
    x, y = lever_arm
    return (
        heave_rate
        - x * cos(pitch) * pitch_rate
        + y * (-sin(pitch) * sin(roll) * pitch_rate + cos(pitch) * cos(roll) * roll_rate)
    )


def pad_vertical_acceleration_small_angle(
    heave_acc: float, pitch_acc: float, roll_acc: float, lever_arm: Sequence[float]
) -> float:
    """Small-angle vertical acceleration (m/s²) of the deck point at ``lever_arm``,
    ``ḧ − x·θ̈ + y·φ̈``: the feed-forward of vertical tracking."""
    return heave_acc - lever_arm[0] * pitch_acc + lever_arm[1] * roll_acc


def _channels(name: str, motion: ArrayLike) -> NDArray[np.float64]:
    m = np.asarray(motion, dtype=np.float64)
    if m.shape[-1:] != (3,):
        raise ValueError(f"{name}: last axis must hold 3 channels, got shape {m.shape}")
    return m


def _lever_xy(lever_arm: Sequence[float]) -> tuple[float, float]:
    if len(lever_arm) != 2:
        raise ValueError(f"lever_arm: expected (x fwd, y port) in m, got {lever_arm!r}")
    return float(lever_arm[0]), float(lever_arm[1])


def pad_height_from_motion(
    motion: ArrayLike, lever_arm: Sequence[float] = (0.0, 0.0)
) -> NDArray[np.float64]:
    """Height (m) of the deck point at ``lever_arm = (x fwd, y port)`` (m) from deck
    motion ``(..., 3)`` [heave m, pitch rad, roll rad] (:func:`pad_height` on arrays).
    Shape ``motion.shape[:-1]``."""
    arm = _lever_xy(lever_arm)
    m = _channels("motion", motion)
    return pad_height(m[..., 0], m[..., 1], m[..., 2], arm, np.sin, np.cos)


def pad_vertical_velocity_from_motion(
    motion: ArrayLike, rates: ArrayLike, lever_arm: Sequence[float] = (0.0, 0.0)
) -> NDArray[np.float64]:
    """Vertical velocity (m/s) of the deck point at ``lever_arm`` from deck motion and
    its rates ``(..., 3)`` [m/s, rad/s, rad/s] (:func:`pad_vertical_velocity` on
    arrays): the time derivative of :func:`pad_height_from_motion`."""
    arm = _lever_xy(lever_arm)
    m, r = _channels("motion", motion), _channels("rates", rates)
    return pad_vertical_velocity(
        m[..., 1], m[..., 2], r[..., 0], r[..., 1], r[..., 2], arm, np.sin, np.cos
    )
