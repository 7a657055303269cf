"""Ship kinematics of the ``-v2`` sea: the pad's six-dof pose from a :class:`ShipSeaDeck`.

:class:`ShipKinematics` gives what :class:`~ship_landing_env.deck.kinematics.DeckKinematics`
gives (``state(t) = (h, θ, φ, ḣ, θ̇, φ̇)`` of the centre of gravity G: what the sensors,
forecasters and rest logic see) and, in :meth:`ShipKinematics.pose`, the pose of the pad
with everything the ship does:

* G moves by surge ``x_s`` (forward), sway ``y_s`` (to port) and heave ``h``;
* the attitude is ``R = Rz(ψ)·Ry(θ)·Rx(φ)`` (yaw ψ bow to port, pitch θ bow down, roll
  φ starboard down: the conventions of :mod:`ship_landing_env.deck` with yaw added in
  the usual z-y-x order, Fossen 2011 §2.2); capytaine's rotations (about x forward,
  y to port, z up, right-handed) are the same signs;
* the pad sits at the lever arm ``(x_p, y_p)`` from G and ``deck_height_m`` above it,
  ``r = R·(x_p, y_p, d)``. G rests at world ``(0, 0, −d)``, so the pad rests at
  ``(x_p, y_p, 0)`` as with :func:`~ship_landing_env.deck.kinematics.deck_pose`.

Sideways, the pad moves by ``y_s + x_p·ψ − d·φ`` (small angles): sway, yaw times the
55-m lever arm, and roll times the deck height. The pad frame (origin at the pad centre
on the deck surface, axes of the deck) is the ship body's frame, as in ``-v1``.

Evaluation: the unit phasors ``e^{iωt}`` of all distinct frequencies live on the physics
grid (``t_anchor + n/240`` s) and are advanced by exact rotations, recomputed from
scratch every ``_RESYNC_STEPS`` steps, as in ``deck.kinematics._PhasorClock``; one
matrix product gives the position, rate and acceleration of all six dofs (and the jerk
of heave, pitch, roll for the feed-forward's Taylor step) at a grid time, and a
first-order Taylor step carries them over a round-off offset from the grid. These exact
values (``state``, ``pose``, ``pad_vertical_acceleration``) agree with the model's own
:meth:`~ship_landing_env.deck.CompositeSineDeck.motion` and ``rates`` to round-off.
:meth:`ShipKinematics.poses` / ``states`` at the consecutive substep times of a control
step interpolate between exact nodes at most 8 steps (1/30 s) apart with the quintic
Hermite polynomial of their positions, rates and accelerations (value and derivative);
its error, ``(ωh)⁶/46080`` of a component's amplitude, is ≈ 4e-12 m here. So one
exact evaluation is needed per control step, not one per substep.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ship_landing_env import FLIGHT_DECK_LEVER_ARM
from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import GRID_DT, DeckPose
from ship_landing_env.deck.pad import pad_vertical_acceleration_small_angle
from ship_landing_env.validation import check_number, check_vector

__all__ = ["DECK_HEIGHT_ABOVE_G_M", "ShipKinematics", "pad_pose"]

Vec3 = tuple[float, float, float]

DECK_HEIGHT_ABOVE_G_M = 4.17
"""Flight deck above the centre of gravity (m): the deck's 5.0 m above the waterline
(the freeboard the wind model places the deck at, ``Wind(deck_height_m=5.0)``, about a
Knox-class frigate's freeboard aft) less G's 0.83 m above the waterline in the hull
metadata of ``assets/ship/frigate_raos.json`` (``centre_of_gravity_m``)."""

_OFF_GRID_TOL = 1e-8  # s: farther from the grid than this, evaluate directly
_RESYNC_STEPS = 480  # grid steps between exact recomputations of the phasors
_MAX_JUMP = 256  # largest forward grid jump taken by rotation
# dof columns of the value rows: 0 heave, 1 pitch, 2 roll, 3 sway, 4 yaw, 5 surge; a row
# holds positions [0:6], rates [6:12], accelerations [12:18], jerks of h, θ, φ [18:21]
_N6 = 6
HERMITE_SPAN_STEPS = 8
_COEF_INDEX = np.concatenate([np.arange(0, 18), 21 + np.arange(0, 18)])
"""Largest node spacing (physics steps, 1/30 s) of :meth:`ShipKinematics.poses`."""


def _hermite_basis(s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quintic Hermite basis at ``s`` ∈ [0, 1], (len(s), 6): weights of
    (f₀, h f₀′, h² f₀″, f₁, h f₁′, h² f₁″)."""
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    return np.stack([
        1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5,
        0.5 * (s2 - 3 * s3 + 3 * s4 - s5), 10 * s3 - 15 * s4 + 6 * s5,
        -4 * s3 + 7 * s4 - 3 * s5, 0.5 * (s3 - 2 * s4 + s5),
    ], axis=1)  # fmt: skip


def _hermite_slope(s: NDArray[np.float64]) -> NDArray[np.float64]:
    """d/ds of :func:`_hermite_basis`."""
    s2, s3, s4 = s * s, s * s * s, s * s * s * s
    return np.stack([
        -30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4,
        0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4), 30 * s2 - 60 * s3 + 30 * s4,
        -12 * s2 + 28 * s3 - 15 * s4, 0.5 * (3 * s2 - 8 * s3 + 5 * s4),
    ], axis=1)  # fmt: skip


def _cis(x: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``e^{ix}`` of real ``x`` from its cosine and sine (what ``np.exp(1j * x)`` gives,
    at a fraction of the cost of the complex exponential)."""
    out = np.empty(np.shape(x), dtype=np.complex128)
    out.real, out.imag = np.cos(x), np.sin(x)
    return out


def _powers(z: NDArray[np.complex128], count: int) -> NDArray[np.complex128]:
    """Rows ``z⁰ … z^{count−1}`` (count, K) by repeated multiplication."""
    out = np.empty((count, len(z)), dtype=np.complex128)
    out[0] = 1.0
    for j in range(1, count):
        np.multiply(out[j - 1], z, out=out[j])
    return out


def pad_pose(v: Sequence[float], lever_arm: tuple[float, float], deck_height_m: float) -> DeckPose:
    """Pose of the pad frame from one value row ``v`` (positions of heave, pitch, roll,
    sway, yaw, surge, then their rates), see the module docstring."""
    h, th, ph, y_s, ps, x_s, dh, dth, dph, dy, dps, dx = v[:12]
    xp, yp = lever_arm
    d = deck_height_m
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
    cy, sy = math.cos(ps), math.sin(ps)
    # R = Rz(ψ)·Ry(θ)·Rx(φ), row-major
    r00, r01, r02 = cy * ct, cy * st * sp - sy * cp, cy * st * cp + sy * sp
    r10, r11, r12 = sy * ct, sy * st * sp + cy * cp, sy * st * cp - cy * sp
    r20, r21, r22 = -st, ct * sp, ct * cp
    rx = r00 * xp + r01 * yp + r02 * d
    ry = r10 * xp + r11 * yp + r12 * d
    rz = r20 * xp + r21 * yp + r22 * d
    # ω = ψ̇ ẑ + Rz(ψ)·θ̇ ŷ + Rz(ψ)·Ry(θ)·φ̇ x̂
    wx = -sy * dth + cy * ct * dph
    wy = cy * dth + sy * ct * dph
    wz = dps - st * dph
    vel = (dx + wy * rz - wz * ry, dy + wz * rx - wx * rz, dh + wx * ry - wy * rx)
    ch, sh, cf, sf = math.cos(th / 2), math.sin(th / 2), math.cos(ph / 2), math.sin(ph / 2)
    qx, qy, qz, qw = ch * sf, sh * cf, -sh * sf, ch * cf  # q_y(θ) ⊗ q_x(φ)
    cz, sz = math.cos(ps / 2), math.sin(ps / 2)  # q_z(ψ) ⊗ …
    quat = (cz * qx - sz * qy, cz * qy + sz * qx, cz * qz + sz * qw, cz * qw - sz * qz)
    rot = (r00, r01, r02, r10, r11, r12, r20, r21, r22)
    return DeckPose((x_s + rx, y_s + ry, h - d + rz), quat, rot, vel, (wx, wy, wz))


def _channels(model: CompositeSineDeck) -> list[NDArray[np.float64]]:
    """The six dofs' components (heave, pitch, roll, sway, yaw, surge); a model
    without the extra channels has none there."""
    empty = np.zeros((0, 3))
    extra = [getattr(model, ch, None) for ch in ("sway", "yaw", "surge")]
    return [model.heave, model.pitch, model.roll] + [
        empty if e is None else np.asarray(e, dtype=float) for e in extra
    ]


def _phasor_amplitudes(
    comps: list[NDArray[np.float64]],
) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
    """Distinct frequencies and the summed ``a e^{iψ}`` of every dof at each, (K, 6).
    A ship sea's six channels share one frequency column (the fast path)."""
    w0 = comps[0][:, 1]
    if all(len(c) in (0, len(w0)) and (len(c) == 0 or np.array_equal(c[:, 1], w0)) for c in comps):
        amp = np.zeros((len(w0), _N6), dtype=np.complex128)
        for k, c in enumerate(comps):
            if len(c):
                amp[:, k] = c[:, 0] * _cis(c[:, 2])
        freq, inv = np.unique(w0, return_inverse=True)
        if len(freq) == len(w0):
            order = np.argsort(w0, kind="stable")
            return w0[order], amp[order]
        out = np.zeros((len(freq), _N6), dtype=np.complex128)
        for k in range(_N6):
            out[:, k] = np.bincount(inv, amp[:, k].real, len(freq)) + 1j * np.bincount(
                inv, amp[:, k].imag, len(freq)
            )
        return freq, out
    chan = np.repeat(np.arange(_N6), [len(c) for c in comps])
    stacked = np.concatenate(comps)
    freq, inv = np.unique(stacked[:, 1], return_inverse=True)
    z = stacked[:, 0] * _cis(stacked[:, 2])
    out = np.zeros((len(freq), _N6), dtype=np.complex128)
    for k in range(_N6):
        m = chan == k
        out[:, k] = np.bincount(inv[m], z[m].real, len(freq)) + 1j * np.bincount(
            inv[m], z[m].imag, len(freq)
        )
    return freq, out


def _sorted_phasors(
    model: CompositeSineDeck,
) -> tuple[NDArray[np.float64], NDArray[np.complex128]] | None:
    """The fast path of :func:`_phasor_amplitudes` for a ship sea that carries its complex
    amplitudes (``A = i·conj(X)`` of each component's motion ``X``, the same ``a e^{iψ}``
    to round-off without the arctangents and exponentials): sorted by frequency; None
    when the model has none or two components share a frequency."""
    pre = getattr(model, "_phasors", None)
    if pre is None:
        return None
    freq, amp = pre
    order = np.argsort(freq, kind="stable")
    w = freq[order]
    if len(w) > 1 and not bool(np.all(w[1:] > w[:-1])):
        return None
    return w, np.ascontiguousarray(amp.T)[:, order].T


def _value_matrix(
    w: NDArray[np.float64], ar: NDArray[np.float64], ai: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The (21, 2K) matrix of the 21 values from the phasors ``A = ar + i·ai`` (6, K).

    ``a sin(ωt + ψ) = Im(A e^{iωt})``, ``A = a e^{iψ}``: positions, rates, accelerations
    of the six dofs and jerks of heave, pitch, roll are ``Im(E·B)`` with ``B`` = ``A``,
    ``iωA``, ``−ω²A``, ``−iω³A``; with ``E`` viewed as (Re E, Im E) pairs, columns 2k of
    row r hold Im B and columns 2k + 1 Re B, stored transposed so that a row block is a
    column subset. The parts of ``B`` are the real products the complex ones reduce to
    (``iωA = −ω·ai + i ω·ar``, ``−iω³A = ω³·ai − i ω³·ar``)."""
    m = np.empty((21, len(w), 2))
    im, re = m[..., 0], m[..., 1]
    w2, w3 = w**2, w**3
    im[0:6], re[0:6] = ai, ar
    np.multiply(w, ar, out=im[6:12])
    np.negative(np.multiply(w, ai, out=re[6:12]), out=re[6:12])
    np.multiply(-w2, ai, out=im[12:18])
    np.multiply(-w2, ar, out=re[12:18])
    np.negative(np.multiply(w3, ar[:3], out=im[18:21]), out=im[18:21])
    np.multiply(w3, ai[:3], out=re[18:21])
    return m.reshape(21, 2 * len(w))


class ShipKinematics:
    """Motion of G and pose of the pad of a :class:`~ship_landing_env.seas.ShipSeaDeck`
    (or of any :class:`CompositeSineDeck`: missing sway, yaw, surge are zero).

    Parameters
    ----------
    model : CompositeSineDeck
        The deck model (channels of the centre of gravity).
    lever_arm : (float, float)
        Pad relative to G, (x forward, y port) in m, each in [−200, 200] (default
        :data:`~ship_landing_env.FLIGHT_DECK_LEVER_ARM`, (−55, 0)).
    deck_height_m : float
        Flight deck above G, 0–30 m (default :data:`DECK_HEIGHT_ABOVE_G_M`).
    grid_dt : float
        Physics step (s) of the phasor grid (default 1/240).
    """

    def __init__(
        self,
        model: CompositeSineDeck,
        lever_arm: Sequence[float] = FLIGHT_DECK_LEVER_ARM,
        deck_height_m: float = DECK_HEIGHT_ABOVE_G_M,
        grid_dt: float = GRID_DT,
    ) -> None:
        if not isinstance(model, CompositeSineDeck):
            raise ValueError(f"model: expected a CompositeSineDeck, got {type(model).__name__}")
        arm = check_vector(
            "lever_arm", lever_arm, (("x fwd m", -200.0, 200.0), ("y port m", -200.0, 200.0))
        )
        self.model = model
        self.lever_arm = (float(arm[0]), float(arm[1]))
        self.deck_height_m = check_number("deck_height_m", deck_height_m, 0.0, 30.0)
        self._dt = check_number("grid_dt", grid_dt, 0.0, 1.0, lo_open=True)
        pre = _sorted_phasors(model)
        self._w, amp = pre if pre is not None else _phasor_amplitudes(_channels(model))
        at = np.ascontiguousarray(amp.T)  # (6, K)
        self._amp_t = at
        self._mt = _value_matrix(self._w, at.real, at.imag)
        self._rot: dict[int, NDArray[np.complex128]] = {}
        self._stacks: dict[int, NDArray[np.complex128]] = {}
        self._anchor: float | None = None
        self._n = self._n_exact = 0
        self._z = np.empty(0, dtype=np.complex128)
        self._cache: dict[int, list[float]] = {}  # exact value rows by grid index
        self._arrays: dict[int, NDArray[np.float64]] = {}
        self._weight_cache: dict[int, NDArray[np.float64]] = {}
        self._scale_cache: dict[int, NDArray[np.float64]] = {}
        self._ramps: dict[int, NDArray[np.float64]] = {}
        self._last_t: float | None = None
        self._last_v: list[float] = []

    # --- the phasor grid -----------------------------------------------------------------
    def _exact(self, t: float) -> NDArray[np.complex128]:
        return _cis(self._w * t)

    def _rotation(self, k: int) -> NDArray[np.complex128]:
        r = self._rot.get(k)
        if r is None:
            r = self._rot[k] = _cis(self._w * (k * self._dt))
        return r

    def _rows(self, count: int) -> NDArray[np.complex128]:
        rows = self._stacks.get(count)
        if rows is None:
            rows = self._stacks[count] = np.stack([self._rotation(j) for j in range(count)])
        return rows

    def _grid(self, t: float) -> tuple[int, float]:
        if self._anchor is None:
            self._anchor = float(t)
            self._n = self._n_exact = 0
            self._z = self._exact(self._anchor)
        n = int(round((t - self._anchor) / self._dt))
        return n, float(t) - (self._anchor + n * self._dt)

    def _at_grid(self, n: int) -> NDArray[np.complex128]:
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

    def _node(self, n: int) -> list[float]:
        """The 21 exact values at grid index ``n`` (cached for the last few indices)."""
        v = self._cache.get(n)
        if v is None:
            v = self._cache[n] = self._node_array(n).tolist()
        return v

    def _node_array(self, n: int) -> NDArray[np.float64]:
        v = self._arrays.get(n)
        if v is None:
            if len(self._arrays) >= 8:
                self._arrays.clear()
                self._cache.clear()
            v = self._arrays[n] = self._mt @ self._at_grid(n).view(np.float64)
        return v

    def _values(self, t: float) -> list[float]:
        """The 21 values at ``t`` (positions, rates, accelerations of the six dofs and
        jerks of heave, pitch, roll), Taylor-corrected to ``t`` off the grid."""
        if t == self._last_t:  # state and pose of one time (the env asks for both)
            return self._last_v
        n, d = self._grid(t)
        if abs(d) > _OFF_GRID_TOL:
            v = (self._mt @ self._exact(float(t)).view(np.float64)).tolist()
        else:
            v = self._node(n)
            if d != 0.0:
                # sway, yaw and surge accelerations (15–17) need no correction: not in a sum
                v = [v[k] + v[k + 6] * d for k in range(15)] + v[15:]
        self._last_t, self._last_v = t, v
        return v

    def _hermite_rows(self, n0: int, count: int) -> list[list[float]]:
        """Positions and rates of the six dofs at the ``count`` consecutive grid times
        from index ``n0``, by quintic Hermite interpolation between exact nodes
        :data:`HERMITE_SPAN_STEPS` steps apart (the last node one step after the last
        time): the interpolant's value and derivative."""
        rows: list[list[float]] = []
        for start in range(0, count, HERMITE_SPAN_STEPS):
            c = min(HERMITE_SPAN_STEPS, count - start)
            na, nb = n0 + start, n0 + start + c
            ends = np.concatenate([self._node_array(na), self._node_array(nb)])
            coef = (ends[_COEF_INDEX] * self._coef_scale(c)).reshape(6, _N6)
            rows.extend((self._weights(c) @ coef).reshape(c, 2 * _N6).tolist())
        return rows

    def _weights(self, span: int) -> NDArray[np.float64]:
        """Hermite weights of a node interval of ``span`` steps at its grid offsets
        0 … span − 1, the value and the d/dt rows of each time interleaved."""
        w = self._weight_cache.get(span)
        if w is None:
            s = np.arange(span, dtype=float) / span
            w = np.empty((2 * span, 6))
            w[0::2] = _hermite_basis(s)
            w[1::2] = _hermite_slope(s) / (span * self._dt)
            self._weight_cache[span] = w
        return w

    def _coef_scale(self, span: int) -> NDArray[np.float64]:
        sc = self._scale_cache.get(span)
        if sc is None:
            hs = span * self._dt
            sc = self._scale_cache[span] = np.repeat([1.0, hs, hs * hs, 1.0, hs, hs * hs], _N6)
        return sc

    def _value_rows(self, times: ArrayLike, columns: NDArray[np.float64]) -> list[list[float]]:
        """Value rows (the first ``columns.shape[1]`` values) at many times."""
        ts = np.atleast_1d(np.asarray(times, dtype=float))
        count = len(ts)
        n0, _ = self._grid(float(ts[0]))
        assert self._anchor is not None
        offs = ts - (self._anchor + (n0 + np.arange(count)) * self._dt)
        if count <= _MAX_JUMP and float(np.abs(offs).max()) <= _OFF_GRID_TOL:
            z = self._at_grid(n0) * self._rows(count)
            k = columns.shape[1]
            v = z.view(np.float64) @ self._mt[: min(k + 6, 18)].T
            return (v[:, :k] + v[:, 6 : k + 6] * offs[:, None]).tolist()
        z = _cis(np.multiply.outer(ts, self._w))
        return (z.view(np.float64) @ columns).tolist()

    # --- what DeckKinematics gives ------------------------------------------------------------
    def state(self, t: float) -> tuple[float, float, float, float, float, float]:
        """``(h, θ, φ, ḣ, θ̇, φ̇)`` of G at time ``t`` (m, rad, m/s, rad/s)."""
        v = self._values(t)
        return v[0], v[1], v[2], v[6], v[7], v[8]

    def states(self, times: NDArray[np.float64]) -> list[list[float]]:
        """:meth:`state` at many times at once, as lists."""
        return [r[0:3] + r[6:9] for r in self._rows_at(times)]

    def positions(self, times: ArrayLike) -> NDArray[np.float64]:
        """``(h, θ, φ)`` of G at many times, (N, 3): what :meth:`states` gives in its
        first three columns, to round-off. Evenly spaced times (a history) are summed in
        blocks: with ``t = t₀ + (a·B + b)·Δ``, ``e^{iωt} = e^{iω(t₀ + aBΔ)}·e^{iωbΔ}``, both
        factors by exact rotations from one exponential each, and one matrix product over
        the components gives every block at once."""
        ts = np.atleast_1d(np.asarray(times, dtype=float)).reshape(-1)
        count = len(ts)
        step = (ts[-1] - ts[0]) / (count - 1) if count > 1 else 0.0
        ramp = ts[0] + step * np.arange(count)
        if count < 16 or step <= 0.0 or float(np.abs(ts - ramp).max()) > 1e-9:
            z = _cis(np.multiply.outer(ts, self._w))
            return np.asarray(z.view(np.float64) @ self._mt[:3].T)
        nb = int(math.ceil(math.sqrt(count)))
        na = -(-count // nb)
        inner = _powers(_cis(self._w * step), nb)  # e^{iωbΔ}, (B, K)
        outer = _powers(_cis(self._w * (-nb * step)), na)  # conj of e^{iωaBΔ}
        outer *= _cis(self._w * -ts[0])
        # Im(S·C) = Re S·Im C + Im S·Re C, C = A e^{iω(t₀ + aBΔ)}: G = i·conj(C) = Im C + i Re C
        at = self._amp_t[:3]
        amp = np.empty(at.shape, dtype=np.complex128)  # i·conj(A): parts swapped
        amp.real, amp.imag = at.imag, at.real
        g = np.multiply(amp[None], outer[:, None, :], order="C")  # (A, 3, K)
        out = inner.view(np.float64) @ g.view(np.float64).reshape(3 * na, -1).T  # (B, 3A)
        return np.ascontiguousarray(
            out.reshape(nb, na, 3).transpose(1, 0, 2).reshape(-1, 3)[:count]
        )

    def pad_vertical_acceleration(self, t: float, lever_arm: tuple[float, float]) -> float:
        """Small-angle vertical acceleration of the deck point at ``lever_arm``,
        ``ḧ − x θ̈ + y φ̈`` (m/s²), as :class:`DeckKinematics` gives it."""
        v = self._values(t)
        return pad_vertical_acceleration_small_angle(v[12], v[13], v[14], lever_arm)

    # --- the pad -----------------------------------------------------------------------------
    def extra_state(self, t: float) -> tuple[float, float, float, float, float, float]:
        """``(y_s, ψ, x_s, ẏ_s, ψ̇, ẋ_s)``: sway, yaw, surge of G and their rates."""
        v = self._values(t)
        return v[3], v[4], v[5], v[9], v[10], v[11]

    def pose(self, t: float) -> DeckPose:
        """Pose and velocity of the pad frame at time ``t``."""
        return pad_pose(self._values(t), self.lever_arm, self.deck_height_m)

    def poses(self, times: NDArray[np.float64]) -> list[DeckPose]:
        """:meth:`pose` at many times (the physics substeps of a control step)."""
        arm, d = self.lever_arm, self.deck_height_m
        return [pad_pose(r, arm, d) for r in self._rows_at(times)]

    def _rows_at(self, times: ArrayLike) -> list[list[float]]:
        """Positions and rates of the six dofs at ``times``: by Hermite interpolation
        when they are consecutive grid times (the substeps of a control step), else
        exactly."""
        ts = np.asarray(times, dtype=float).reshape(-1)
        count = len(ts)
        n0, d0 = self._grid(float(ts[0]))
        assert self._anchor is not None
        if abs(d0) <= _OFF_GRID_TOL and count <= 256:
            ramp = self._ramps.get(count)
            if ramp is None:
                ramp = self._ramps[count] = np.arange(count, dtype=np.float64) * self._dt
            t_grid = self._anchor + n0 * self._dt
            if float(np.abs(ts - ramp - t_grid).max()) <= _OFF_GRID_TOL:
                return self._hermite_rows(n0, count)
        return self._value_rows(ts, self._mt[:12].T)
