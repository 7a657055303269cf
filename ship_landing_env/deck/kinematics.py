"""Deck kinematics: pose and velocity of the pad frame from a deck model (formerly
``ship_landing_env.sim.deck_kinematics``, which still re-exports it).

Plain-float evaluation of a :class:`~ship_landing_env.deck.models.CompositeSineDeck`
(numpy costs more than the arithmetic for 12 sines). Models with more than
:data:`SMALL_MODEL_COMPONENTS` sines in a channel (irregular seas: hundreds)
take a numpy path instead, :class:`_PhasorClock`: the unit phasors ``e^{iωt}``
of all distinct frequencies are kept on the physics grid (``t_anchor + n/240``
s), advanced from one call to the next by exact rotations ``e^{iω·k/240}``,
recomputed from scratch every ``_RESYNC_STEPS`` grid steps, and carried to the
requested time by a first-order Taylor step when it lies off the grid by float
round-off. The results agree with the model's own evaluation to round-off
(≈ 1e-13 relative), at the cost of one phasor rotation and one small matrix
product per physics step instead of a trigonometric pass over every component.

Conventions are those of
:mod:`ship_landing_env.deck`: the ship's centre of rotation sits at world
``(0, 0, h)``, attitude ``R = Ry(θ)·Rx(φ)``; the pad is the deck point at the
lever arm ``(x, y)``. The ship body's frame is the pad frame (origin at the pad
centre on the deck surface, axes of the deck), which is what the ship URDF uses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.models import CompositeSineDeck
from ship_landing_env.deck.pad import pad_vertical_acceleration_small_angle

__all__ = ["GRID_DT", "SMALL_MODEL_COMPONENTS", "DeckKinematics", "DeckPose", "deck_pose"]

Vec3 = tuple[float, float, float]

SMALL_MODEL_COMPONENTS = 32
"""Models with at most this many sines per channel keep the plain-float path."""
GRID_DT = 1.0 / 240.0
"""Physics step (s): env times are ``t0 + k·GRID_DT`` up to float round-off."""
_OFF_GRID_TOL = 1e-8  # s: farther from the grid than this, evaluate directly
_RESYNC_STEPS = 480  # grid steps between exact recomputations of the phasors
_MAX_JUMP = 256  # largest forward grid jump taken by rotation


class _PhasorClock:
    """Many-component evaluation on the physics grid (see the module docstring)."""

    def __init__(self, comps: Sequence[NDArray[np.float64]], dt: float) -> None:
        chan = np.repeat(np.arange(3), [len(c) for c in comps])
        stacked = np.concatenate(comps)
        # channels that share a frequency share a phasor (an irregular sea's three
        # channels all run at the same encounter frequencies): a sin(ωt + ψ) =
        # Im(A e^{iωt}) with A = a e^{iψ} summed per (frequency, channel)
        self._w, inv = np.unique(stacked[:, 1], return_inverse=True)
        amp = np.zeros((len(self._w), 3), dtype=np.complex128)
        np.add.at(amp, (inv, chan), stacked[:, 0] * np.exp(1j * stacked[:, 2]))
        w = self._w[:, None]
        # columns: position, rate, acceleration, jerk of each channel
        b = np.concatenate([amp, 1j * w * amp, -(w**2) * amp, -1j * w**3 * amp], axis=1)
        # Im(E·B) with E = e^{iωt} viewed as interleaved (Re E, Im E) rows
        m12 = np.empty((2 * len(self._w), 12))
        m12[0::2], m12[1::2] = b.imag, b.real
        self._m12 = m12
        self._m9 = np.ascontiguousarray(m12[:, :9])
        self._m6 = np.ascontiguousarray(m12[:, :6])
        self._rot: dict[int, NDArray[np.complex128]] = {}
        self._stacks: dict[int, NDArray[np.complex128]] = {}
        self._dt = dt
        self._anchor: float | None = None
        self._n = 0  # grid index of the cached phasors
        self._n_exact = 0  # grid index of their last exact computation
        self._z = np.empty(0, dtype=np.complex128)
        self._n_vals: int | None = None  # grid index of the cached values
        self._vals: list[float] = []

    def _exact(self, t: float) -> NDArray[np.complex128]:
        return np.exp(1j * (self._w * t))

    def _rotation(self, k: int) -> NDArray[np.complex128]:
        r = self._rot.get(k)
        if r is None:
            r = self._rot[k] = np.exp(1j * self._w * (k * self._dt))
        return r

    def _rows(self, count: int) -> NDArray[np.complex128]:
        """Rotations by 0 … count − 1 grid steps, stacked (count, K)."""
        rows = self._stacks.get(count)
        if rows is None:
            rows = self._stacks[count] = np.stack([self._rotation(j) for j in range(count)])
        return rows

    def _grid(self, t: float) -> tuple[int, float]:
        """Nearest grid index and the offset of ``t`` from it (s)."""
        if self._anchor is None:
            self._anchor = float(t)
            self._n = self._n_exact = 0
            self._z = self._exact(self._anchor)
        n = int(round((t - self._anchor) / self._dt))
        return n, float(t) - (self._anchor + n * self._dt)

    def _at_grid(self, n: int) -> NDArray[np.complex128]:
        """Phasors at grid index ``n``, by rotation from the cache when close."""
        jump = n - self._n
        if jump == 0:
            return self._z
        if 0 < jump <= _MAX_JUMP and n - self._n_exact <= _RESYNC_STEPS:
            self._z = self._z * self._rotation(jump)
        else:
            assert self._anchor is not None
            self._z = self._exact(self._anchor + n * self._dt)
            self._n_exact = n
        self._n = n
        return self._z

    def _values(self, t: float) -> tuple[list[float], float]:
        """Position, rate, acceleration and jerk (12 values) at the grid point
        nearest ``t``, and the offset of ``t`` from it; exact at ``t`` (offset 0)
        when ``t`` is off the grid."""
        n, d = self._grid(t)
        if abs(d) > _OFF_GRID_TOL:
            return (self._exact(float(t)).view(np.float64) @ self._m12).tolist(), 0.0
        if n != self._n_vals:
            self._vals = (self._at_grid(n).view(np.float64) @ self._m12).tolist()
            self._n_vals = n
        return self._vals, d

    def state(self, t: float) -> tuple[float, float, float, float, float, float]:
        v, d = self._values(t)
        # first-order Taylor step over the round-off offset d (|d| ≤ 1e-8 s)
        return (
            v[0] + v[3] * d,
            v[1] + v[4] * d,
            v[2] + v[5] * d,
            v[3] + v[6] * d,
            v[4] + v[7] * d,
            v[5] + v[8] * d,
        )

    def states(self, times: NDArray[np.float64]) -> list[list[float]]:
        ts = np.asarray(times, dtype=float)
        count = len(ts)
        n0, _ = self._grid(float(ts[0]))
        assert self._anchor is not None
        offs = ts - (self._anchor + (n0 + np.arange(count)) * self._dt)
        if count <= _MAX_JUMP and float(np.abs(offs).max()) <= _OFF_GRID_TOL:
            z = self._at_grid(n0) * self._rows(count)
            v = z.view(np.float64) @ self._m9
            return (v[:, :6] + v[:, 3:9] * offs[:, None]).tolist()
        z = np.exp(1j * np.multiply.outer(ts, self._w))
        return (z.view(np.float64) @ self._m6).tolist()

    def pad_vertical_acceleration(self, t: float, lever_arm: tuple[float, float]) -> float:
        v, d = self._values(t)
        return pad_vertical_acceleration_small_angle(
            v[6] + v[9] * d, v[7] + v[10] * d, v[8] + v[11] * d, lever_arm
        )


class DeckKinematics:
    """Fast ``[h, θ, φ]`` and rates of a composite-sine deck at one time.

    Models with more than :data:`SMALL_MODEL_COMPONENTS` sines in a channel are
    evaluated by :class:`_PhasorClock` on the ``grid_dt`` grid; smaller ones
    (the paper's presets) by plain floats, exactly as before."""

    def __init__(self, model: CompositeSineDeck, grid_dt: float = GRID_DT) -> None:
        self.model = model
        comps = (model.heave, model.pitch, model.roll)
        big = max(len(c) for c in comps) > SMALL_MODEL_COMPONENTS
        self._fast = _PhasorClock(comps, grid_dt) if big else None
        if big:
            return
        self._chans = tuple(
            tuple((float(a), float(w), float(p), float(a * w)) for a, w, p in comp)
            for comp in comps
        )
        stacked = np.concatenate(comps)
        self._a, self._w, self._p = stacked[:, 0], stacked[:, 1], stacked[:, 2]
        self._aw = self._a * self._w
        sel = np.zeros((len(stacked), 3))
        sel[np.arange(len(stacked)), np.repeat(np.arange(3), [len(c) for c in comps])] = 1.0
        self._sel = sel

    def state(self, t: float) -> tuple[float, float, float, float, float, float]:
        """``(h, θ, φ, ḣ, θ̇, φ̇)`` at time ``t`` (m, rad, m/s, rad/s)."""
        if self._fast is not None:
            return self._fast.state(t)
        sin, cos = math.sin, math.cos
        x = [0.0, 0.0, 0.0]
        v = [0.0, 0.0, 0.0]
        for c, comp in enumerate(self._chans):
            xs = vs = 0.0
            for a, w, p, aw in comp:
                arg = w * t + p
                xs += a * sin(arg)
                vs += aw * cos(arg)
            x[c], v[c] = xs, vs
        return x[0], x[1], x[2], v[0], v[1], v[2]

    def states(self, times: NDArray[np.float64]) -> list[list[float]]:
        """:meth:`state` at many times at once (one numpy pass), as lists."""
        if self._fast is not None:
            return self._fast.states(times)
        arg = np.multiply.outer(times, self._w) + self._p
        pos = (np.sin(arg) * self._a) @ self._sel
        vel = (np.cos(arg) * self._aw) @ self._sel
        return np.concatenate([pos, vel], axis=1).tolist()

    def pad_vertical_acceleration(self, t: float, lever_arm: tuple[float, float]) -> float:
        """Small-angle vertical acceleration of the pad point, ``ḧ − x θ̈ + y φ̈``
        (m/s²): a feed-forward for vertical tracking."""
        if self._fast is not None:
            return self._fast.pad_vertical_acceleration(t, lever_arm)
        sin = math.sin
        acc = [0.0, 0.0, 0.0]
        for c, comp in enumerate(self._chans):
            s = 0.0
            for _, w, p, aw in comp:
                s -= aw * w * sin(w * t + p)
            acc[c] = s
        return pad_vertical_acceleration_small_angle(acc[0], acc[1], acc[2], lever_arm)


@dataclass(frozen=True)
class DeckPose:
    """Pad frame in the world: position, quaternion (x, y, z, w), rotation matrix
    (row-major 9-tuple), linear velocity of the pad point, angular velocity."""

    position: Vec3
    quaternion: tuple[float, float, float, float]
    rotation: tuple[float, ...]
    velocity: Vec3
    angular_velocity: Vec3


def deck_pose(state: Sequence[float], lever_arm: tuple[float, float] = (0.0, 0.0)) -> DeckPose:
    """Pose and velocity of the pad frame from ``(h, θ, φ, ḣ, θ̇, φ̇)``."""
    h, th, ph, dh, dth, dph = state
    xp, yp = lever_arm
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
    rot = (ct, st * sp, st * cp, 0.0, cp, -sp, -st, ct * sp, ct * cp)
    # r = R·(xp, yp, 0): pad offset from the centre of rotation, world frame
    rx, ry, rz = ct * xp + st * sp * yp, cp * yp, -st * xp + ct * sp * yp
    # ω = θ̇·ŷ + Ry(θ)·(φ̇·x̂)
    wx, wy, wz = dph * ct, dth, -dph * st
    vel = (wy * rz - wz * ry, wz * rx - wx * rz, dh + wx * ry - wy * rx)
    ch, sh, cf, sf = math.cos(th / 2), math.sin(th / 2), math.cos(ph / 2), math.sin(ph / 2)
    quat = (ch * sf, sh * cf, -sh * sf, ch * cf)  # q_y(θ) ⊗ q_x(φ)
    return DeckPose((rx, ry, h + rz), quat, rot, vel, (wx, wy, wz))
