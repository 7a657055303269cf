"""Estimators: from delayed, noisy measurements to the state at the current time.

Both keep their state at the time the newest measurement was *taken* (its ``stamp_s``)
and predict it forward to the requested time, which compensates the latency. Lifecycle:
``reset(t0, measurement=None)``; ``update(t, measurement)`` once per control step with the
sensor's newest delivered :class:`~ship_landing_env.sim.sensors.Measurement` (``None``, or a
held one already fused, is ignored); ``estimate(t)``. No randomness.

* :class:`PadVerticalKalman` — the pad's vertical motion from the ship link's
  ``[h, θ, φ, ḣ, θ̇, φ̇]``, for the controller's feed-forward.
* :class:`RelativeStateEstimator` — UAV − pad position and velocity from the nav sensor.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from ship_landing_env.deck.pad import pad_height, pad_vertical_velocity
from ship_landing_env.sim.sensors import Measurement, RelativeNavParams, ShipLinkParams
from ship_landing_env.validation import check_number, check_vector

__all__ = ["PadEstimate", "PadKalmanParams", "PadVerticalKalman", "RelativeEstimate"]
__all__ += ["RelativeEstimatorParams", "RelativeStateEstimator"]
__all__ += ["pad_height_m", "pad_vertical_velocity_mps"]

_EPS_S = 1e-9
_MIN_VAR = 1e-12
"""Floor of a measurement variance (m², (m/s)²): an ideal sensor still gives a gain ≤ 1."""
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def pad_height_m(deck: Sequence[float], lever_arm_m: tuple[float, float]) -> float:
    """Height of the pad at ``lever_arm_m = (x fwd, y port)`` from ``deck = [h, θ, φ, …]``:
    :func:`ship_landing_env.deck.pad.pad_height` (``h − x·sin θ + y·cos θ·sin φ``), in
    plain floats."""
    return pad_height(deck[0], deck[1], deck[2], lever_arm_m)


def pad_vertical_velocity_mps(deck: Sequence[float], lever_arm_m: tuple[float, float]) -> float:
    """Time derivative of :func:`pad_height_m` from ``deck = [h, θ, φ, ḣ, θ̇, φ̇]``:
    :func:`ship_landing_env.deck.pad.pad_vertical_velocity`, in plain floats."""
    _, th, ph, dh, dth, dph = deck[:6]
    return pad_vertical_velocity(th, ph, dh, dth, dph, lever_arm_m)


class PadEstimate(NamedTuple):
    """The pad's vertical motion at the requested time."""

    height_m: float
    velocity_mps: float
    acceleration_mps2: float


class _DelayedFilter:
    """The shared lifecycle; the state lives at ``_t``, when the newest fused sample was taken."""

    def reset(self, t0: float, measurement: Measurement | None = None) -> None:
        """Forget everything: the prior at ``t0``, then ``measurement`` if given."""
        self._t, self._stamp = t0, -math.inf
        self._prior()
        if measurement is not None:
            self.update(measurement.stamp_s, measurement)

    def update(self, t: float, measurement: Measurement | None) -> bool:
        """Fuse ``measurement`` (taken by ``t``) if it is new; returns whether it was."""
        if measurement is None or measurement.stamp_s <= self._stamp + _EPS_S:
            return False
        if measurement.stamp_s > t + _EPS_S:
            raise ValueError(f"measurement: taken at {measurement.stamp_s} s, after t = {t} s")
        self._fuse(measurement.stamp_s - self._t, measurement.values)
        self._t = self._stamp = measurement.stamp_s
        return True

    def _prior(self) -> None:
        raise NotImplementedError

    def _fuse(self, dt: float, values: tuple[float, ...]) -> None:
        raise NotImplementedError


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class PadKalmanParams:
    """Parameters of :class:`PadVerticalKalman` (SI units)."""

    lever_arm_m: tuple[float, float] = (0.0, 0.0)
    """Pad position (x forward, y to port) from the ship's centre of rotation."""
    height_noise_m: float = 0.05
    """1σ of the pad height computed from one delivered sample."""
    velocity_noise_mps: float | None = None
    """1σ of the pad vertical velocity from the MRU's rates; ``None``: fuse heights only."""
    jerk_psd: float = 0.3
    """q, spectral density of the white jerk (m²/s⁵); tuned on sines of 0.6–1.2 rad/s, 1 m."""
    omega_radps: float = 0.0
    """ω₀ of the model; 0: acceleration is a random walk (see the class docstring)."""
    initial_std: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """Prior 1σ of height (m), velocity (m/s) and acceleration (m/s²) at reset."""

    def __post_init__(self) -> None:
        arm = [("x", -200.0, 200.0), ("y", -200.0, 200.0)]
        _set(self, "lever_arm_m", check_vector("pad_kalman.lever_arm_m", self.lever_arm_m, arm))
        std = [("height", 1e-6, 100.0), ("velocity", 1e-6, 100.0), ("acceleration", 1e-6, 100.0)]
        _set(self, "initial_std", check_vector("pad_kalman.initial_std", self.initial_std, std))
        for name, lo, hi in (("height_noise_m", 0.0, 1.0), ("velocity_noise_mps", 0.0, 1.0),
                             ("jerk_psd", 1e-6, 1e3), ("omega_radps", 0.0, 5.0)):  # fmt: skip
            value = getattr(self, name)
            if value is not None or name != "velocity_noise_mps":
                _set(self, name, check_number(f"pad_kalman.{name}", value, lo, hi))

    @classmethod
    def for_link(
        cls, link: ShipLinkParams, lever_arm_m: tuple[float, float] = (0.0, 0.0), **kw: Any
    ) -> PadKalmanParams:
        """Noise from the link's figures, rates used; an angle error σ adds σ·|lever arm| (small
        angles); the heave floor is used, not the 5 % of |h|. ``kw`` overrides fields."""
        arm = math.hypot(*lever_arm_m)
        z = math.hypot(link.heave_noise_m, arm * link.angle_noise_rad)
        v = math.hypot(link.heave_rate_noise_mps, arm * link.angle_rate_noise_radps)
        return replace(cls(lever_arm_m, z, v), **kw)


class PadVerticalKalman(_DelayedFilter):
    """Kalman filter of the pad's vertical motion relative to the ship-fixed level.

    State ``x = [z, ż, z̈]`` (pad height, vertical velocity, acceleration); model ``ż = v,
    v̇ = a, ȧ = −ω₀²·v + w``, ``w`` white jerk of density ``jerk_psd``. With ``ω₀ = 0`` the
    acceleration is a random walk (Wiener-process acceleration: Bar-Shalom, Li & Kirubarajan,
    *Estimation with Applications to Tracking and Navigation*, 2001, §6.2); with ``ω₀ > 0`` a
    harmonic oscillator at ``ω₀`` about a slowly moving mean (``z̈ + ω₀²z = c``), the
    wave-frequency model of Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
    Control*, 2011, §8.2. Exact discretisation: closed-form Φ(Δt), Q by Gauss–Legendre
    quadrature (cached per Δt). Measured: the pad height from the delivered ``[h, θ, φ]``
    (:func:`pad_height_m`) and, with ``velocity_noise_mps`` set, the pad velocity from the
    rates (:func:`pad_vertical_velocity_mps`).
    """

    def __init__(self, params: PadKalmanParams | None = None) -> None:
        self.params = p = params or PadKalmanParams()
        self._r_z = max(p.height_noise_m**2, _MIN_VAR)
        self._r_v = None if p.velocity_noise_mps is None else max(p.velocity_noise_mps**2, _MIN_VAR)
        self._cache: dict[float, tuple[float, ...]] = {}
        self.reset(0.0)

    def _prior(self) -> None:
        sz, sv, sa = self.params.initial_std
        self._x = (0.0, 0.0, 0.0)
        self._p = (sz * sz, 0.0, 0.0, sv * sv, 0.0, sa * sa)  # P00 P01 P02 P11 P12 P22

    def _fuse(self, dt: float, deck: tuple[float, ...]) -> None:
        self._predict(dt)
        self._correct(0, pad_height_m(deck, self.params.lever_arm_m), self._r_z)
        if self._r_v is not None:
            self._correct(1, pad_vertical_velocity_mps(deck, self.params.lever_arm_m), self._r_v)

    def estimate(self, t: float) -> PadEstimate:
        """Height, vertical velocity and acceleration predicted to time ``t``."""
        s1, s2, c, w2 = _transition(t - self._t, self.params.omega_radps)
        z, v, a = self._x
        return PadEstimate(z + s1 * v + s2 * a, c * v + s1 * a, -w2 * s1 * v + c * a)

    def std(self) -> tuple[float, float, float]:
        """1σ of height, velocity and acceleration at the newest measurement's time."""
        p = self._p
        return math.sqrt(p[0]), math.sqrt(p[3]), math.sqrt(p[5])

    def _predict(self, dt: float) -> None:
        """``x ← Φx``, ``P ← (ΦP)Φᵀ + Q`` written out (``P`` symmetric, Φ as in the docstring)."""
        s1, s2, c, w2 = _transition(dt, self.params.omega_radps)
        (z, v, a), d, q = self._x, -w2 * s1, self._q(dt)
        p00, p01, p02, p11, p12, p22 = self._p
        self._x = (z + s1 * v + s2 * a, c * v + s1 * a, d * v + c * a)
        m00, m01 = p00 + s1 * p01 + s2 * p02, p01 + s1 * p11 + s2 * p12
        m02, m11, m12 = p02 + s1 * p12 + s2 * p22, c * p11 + s1 * p12, c * p12 + s1 * p22
        m21, m22 = d * p11 + c * p12, d * p12 + c * p22
        p00, p01, p02 = m00 + s1 * m01 + s2 * m02, c * m01 + s1 * m02, d * m01 + c * m02
        p11, p12, p22 = c * m11 + s1 * m12, d * m11 + c * m12, d * m21 + c * m22
        self._p = (p00 + q[0], p01 + q[1], p02 + q[2], p11 + q[3], p12 + q[4], p22 + q[5])

    def _correct(self, i: int, z: float, r: float) -> None:
        """Kalman update of state component ``i`` (0 or 1) measured as ``z``, variance ``r``."""
        p00, p01, p02, p11, p12, p22 = self._p
        c0, c1, c2 = (p00, p01, p02) if i == 0 else (p01, p11, p12)  # column i of P
        s = (p00 if i == 0 else p11) + r
        k0, k1, k2 = c0 / s, c1 / s, c2 / s
        (x0, x1, x2), y = self._x, z - self._x[i]
        self._x = (x0 + k0 * y, x1 + k1 * y, x2 + k2 * y)
        p00, p01, p02 = p00 - k0 * c0, p01 - k0 * c1, p02 - k0 * c2
        self._p = (p00, p01, p02, p11 - k1 * c1, p12 - k1 * c2, p22 - k2 * c2)

    def _q(self, dt: float) -> tuple[float, ...]:
        # Keyed by the exact interval: a rounded key served one episode's Q to the next
        # episode's slightly different interval, so a reused env drifted from a fresh one.
        if dt not in self._cache:
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[dt] = _process_noise(dt, self.params.omega_radps, self.params.jerk_psd)
        return self._cache[dt]


def _transition(dt: float, omega: float) -> tuple[float, float, float, float]:
    """``sin(ωΔ)/ω``, ``(1 − cos ωΔ)/ω²``, ``cos ωΔ`` and ``ω²`` (series for small ωΔ)."""
    w2, u = omega * omega, omega * dt
    if abs(u) < 1e-3:
        return dt * (1 - u * u / 6), dt * dt * (0.5 - u * u / 24), 1 - u * u / 2, w2
    return math.sin(u) / omega, (1 - math.cos(u)) / w2, math.cos(u), w2


def _process_noise(dt: float, omega: float, q: float) -> tuple[float, ...]:
    """``Q = q·∫₀^Δt g(s)g(s)ᵀ ds``, ``g = Φ(s)·e₃``, by 8-point Gauss–Legendre per radian."""
    edges = np.linspace(0.0, dt, max(1, math.ceil(abs(omega * dt))) + 1)
    cov = np.zeros((3, 3))
    for lo, hi in zip(edges[:-1], edges[1:]):
        for xi, wi in zip(_GL_X, _GL_W):
            s1, s2, c, _ = _transition(0.5 * (hi - lo) * (xi + 1.0) + lo, omega)
            g = np.array([s2, s1, c])
            cov += 0.5 * (hi - lo) * wi * np.outer(g, g)
    return tuple(q * float(cov[i, j]) for i, j in _UPPER)


class RelativeEstimate(NamedTuple):
    """UAV − pad position (m) and velocity (m/s), level frame, at the requested time."""

    position_m: tuple[float, float, float]
    velocity_mps: tuple[float, float, float]


@dataclass(frozen=True)
class RelativeEstimatorParams:
    """Parameters of :class:`RelativeStateEstimator` (1σ per horizontal / vertical axis)."""

    position_noise_m: tuple[float, float] = (0.014, 0.028)
    velocity_noise_mps: tuple[float, float] = (0.03, 0.05)
    accel_psd: float = 1.0
    """q, spectral density of the white relative acceleration (m²/s³)."""
    initial_std: tuple[float, float] = (1.0, 1.0)
    """Prior 1σ of position (m) and velocity (m/s) at reset."""

    def __post_init__(self) -> None:
        for name, lo, hi in (("position_noise_m", 0.0, 1.0), ("velocity_noise_mps", 0.0, 1.0),
                             ("initial_std", 1e-6, 100.0)):  # fmt: skip
            pair = [("horizontal", lo, hi), ("vertical", lo, hi)]
            _set(self, name, check_vector(f"relative.{name}", getattr(self, name), pair))
        _set(self, "accel_psd", check_number("relative.accel_psd", self.accel_psd, 1e-6, 1e3))

    @classmethod
    def for_nav(cls, nav: RelativeNavParams, **overrides: Any) -> RelativeEstimatorParams:
        """Noise levels from the sensor's figures (white and bias together)."""
        h = math.hypot(nav.horizontal_noise_m, nav.horizontal_bias_m)
        v = math.hypot(nav.vertical_noise_m, nav.vertical_bias_m)
        vel = (nav.horizontal_velocity_noise_mps, nav.vertical_velocity_noise_mps)
        return replace(cls((h, v), vel), **overrides)


class RelativeStateEstimator(_DelayedFilter):
    """Per-axis constant-velocity Kalman filter of the UAV − pad state (Bar-Shalom et al.
    2001, §6.2: white-noise acceleration), fed with position and velocity measured
    together; the estimate is predicted over the measurement's age, ``p + v·age``."""

    def __init__(self, params: RelativeEstimatorParams | None = None) -> None:
        self.params = p = params or RelativeEstimatorParams()
        rp = [max(s * s, _MIN_VAR) for s in p.position_noise_m]
        rv = [max(s * s, _MIN_VAR) for s in p.velocity_noise_mps]
        self._r = [(rp[0], rv[0]), (rp[0], rv[0]), (rp[1], rv[1])]
        self.reset(0.0)

    def _prior(self) -> None:
        sp, sv = self.params.initial_std
        self._axes = [[0.0, 0.0, sp * sp, 0.0, sv * sv] for _ in range(3)]  # p, v, P00, P01, P11

    def _fuse(self, dt: float, values: tuple[float, ...]) -> None:
        q = self.params.accel_psd
        for i, (axis, (rp, rv)) in enumerate(zip(self._axes, self._r)):
            x, v, p00, p01, p11 = axis
            x += dt * v  # predict
            p00 += dt * (2.0 * p01 + dt * p11) + q * dt**3 / 3.0
            p01 += dt * p11 + q * dt * dt / 2.0
            p11 += q * dt
            k0, k1, y = p00 / (p00 + rp), p01 / (p00 + rp), values[i] - x  # position
            x, v = x + k0 * y, v + k1 * y
            p00, p01, p11 = (1 - k0) * p00, (1 - k0) * p01, p11 - k1 * p01
            k0, k1, y = p01 / (p11 + rv), p11 / (p11 + rv), values[i + 3] - v  # velocity
            x, v = x + k0 * y, v + k1 * y
            p00, p01, p11 = p00 - k0 * p01, (1 - k1) * p01, (1 - k1) * p11
            axis[:] = (x, v, p00, p01, p11)

    def estimate(self, t: float) -> RelativeEstimate:
        """Position and velocity predicted to time ``t``."""
        dt = t - self._t
        (x, v, *_), (y, vy, *_), (z, vz, *_) = self._axes
        return RelativeEstimate((x + dt * v, y + dt * vy, z + dt * vz), (v, vy, vz))
