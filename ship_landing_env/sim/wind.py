"""Wind over the deck: the ``wind`` spec, gusts, air forces, anemometer, :class:`Wind`.

Ship (pad) frame x forward, y to port, z up; the env's world frame moves with the ship's
mean forward motion, so the air's velocity in it *is* the wind over the deck (WOD); it is
the ship frame yawed by ``ship_heading_rad`` (0 in the env). Directions: where the wind
comes FROM, from the bow, + to port (0 head wind, π/2 from port, π from astern), for the true
wind, WOD and anemometer; velocities are air velocities. Sources: ``docs/wind/README.md``."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ship_landing_env.sim import airwake as air
from ship_landing_env.sim.vehicle import VehicleParams, body_drag
from ship_landing_env.validation import check_number

__all__ = ["Anemometer", "AnemometerParams", "Wind", "WindOverDeck", "WindSpec", "air_force"]
__all__ += ["body_air_velocity", "inflow_thrust_ratio", "relative_air_velocity"]
__all__ += ["WIND_SPEED_MAX_KN"]

Vec3 = tuple[float, float, float]
WindOverDeck = air.WindOverDeck
relative_air_velocity, body_air_velocity = air.relative_air_velocity, air.body_air_velocity
Value = float | tuple[float, float]
KNOT_MPS = 1852.0 / 3600.0
WIND_SPEED_MAX_KN = 60.0
"""Largest true wind speed of the ``wind`` option, kn (:class:`WindSpec` and the v2
:class:`~ship_landing_env.sim.marine_wind.MarineWindSpec`)."""
MIN_CONVECTION_MPS = 1.0  # floor of the UAV's speed through the frozen turbulence field
TURBULENCE_W20_KN = {"none": 0.0, "light": 15.0, "moderate": 30.0, "severe": 45.0}  # MIL-F-8785C
ROTOR_RADIUS_M = 0.1905  # 15-inch propellers (assets/vehicles/tiltrotor.yaml)
ROTOR_BLADE_K = 1.8  # σa/(4λ_h): solidity 0.1, lift slope 5.7, C_T 0.0125 (40 N, 7,600 rpm)
_KEYS = ("speed_kn", "direction_deg", "turbulence", "airwake")
_ZERO: Vec3 = (0.0, 0.0, 0.0)


def range_or_number(name: str, value: Any, lo: float, hi: float) -> Value:
    if not isinstance(value, (tuple, list)):
        return check_number(name, value, lo, hi)
    if len(value) != 2:
        raise ValueError(f"{name}: a range must be (lo, hi) inside [{lo}, {hi}], got {value!r}")
    a, b = (check_number(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(value))
    if a > b:
        raise ValueError(f"{name}: a range needs lo <= hi, got {value!r}")
    return a, b


def speed_and_direction(speed_kn: Any, direction_deg: Any) -> tuple[Value, Value]:
    """A wind option's ``speed_kn`` (0 to :data:`WIND_SPEED_MAX_KN`) and
    ``direction_deg`` (−360 to 360), each a number or a ``(lo, hi)`` range, checked."""
    return (
        range_or_number("wind.speed_kn", speed_kn, 0.0, WIND_SPEED_MAX_KN),
        range_or_number("wind.direction_deg", direction_deg, -360, 360),
    )


@dataclass(frozen=True)
class WindSpec:
    """The env's ``wind`` option. ``speed_kn``: true wind at 20 ft, in [0, 60] kn;
    ``direction_deg``: where it comes from, from the bow, + to port, in [−360, 360]; each a
    number or a ``(lo, hi)`` range drawn uniformly per episode. ``turbulence``: ``"none"``,
    ``"light"``/``"moderate"``/``"severe"`` (MIL-F-8785C: W20 = 15/30/45 kn whatever the
    wind) or k in [0, 5] (σ_w = k·0.1·W20, W20 the episode's true wind). ``airwake``: bool."""

    speed_kn: Value
    direction_deg: Value = 0.0
    turbulence: str | float = 1.0
    airwake: bool = True

    def __post_init__(self) -> None:
        put, t = object.__setattr__, self.turbulence
        speed, direction = speed_and_direction(self.speed_kn, self.direction_deg)
        put(self, "speed_kn", speed)
        put(self, "direction_deg", direction)
        if isinstance(t, str) and t not in TURBULENCE_W20_KN:
            allowed = "'none', 'light', 'moderate', 'severe' or a number in [0, 5]"
            raise ValueError(f"wind.turbulence: must be {allowed}, got {t!r}")
        if not isinstance(t, str):
            put(self, "turbulence", check_number("wind.turbulence", t, 0.0, 5.0))
        if not isinstance(self.airwake, (bool, np.bool_)):
            raise ValueError(f"wind.airwake: must be True or False, got {self.airwake!r}")
        put(self, "airwake", bool(self.airwake))

    @classmethod
    def from_spec(cls, value: Any) -> WindSpec | None:
        """``None`` or ``"calm"`` (no wind: returns None), a WindSpec, or a dict of fields."""
        if value is None or (isinstance(value, str) and value == "calm"):
            return None
        if isinstance(value, WindSpec):
            return value
        if not isinstance(value, Mapping):
            raise ValueError(f"wind: must be None, 'calm', a dict or a WindSpec, got {value!r}")
        for key in value:
            if key not in _KEYS:
                raise ValueError(f"wind: unknown key {key!r}; allowed: {', '.join(_KEYS)}")
        if "speed_kn" not in value:
            raise ValueError("wind.speed_kn: required, a number in [0, 60] kn or a (lo, hi) range")
        return cls(**value)

    def draw(self, rng: np.random.Generator) -> tuple[float, float]:
        """An episode's true wind (m/s; from, rad in (−π, π]): ranges drawn, speed first."""
        v = self.speed_kn, self.direction_deg
        s, d = (float(rng.uniform(*x)) if isinstance(x, tuple) else x for x in v)
        return s * KNOT_MPS, math.atan2(math.sin(math.radians(d)), math.cos(math.radians(d)))

    def sigma_w_mps(self, true_speed_mps: float) -> float:
        """σ_w = 0.1·W20 (m/s) given the episode's true wind."""
        t = self.turbulence
        return 0.1 * (TURBULENCE_W20_KN[t] * KNOT_MPS if isinstance(t, str) else t * true_speed_mps)


EDGEWISE_RATIO_MAX = 1e100
"""Edgewise speed over v_h beyond which :func:`inflow_thrust_ratio` returns its limit."""


def inflow_thrust_ratio(
    climb_mps: float, edgewise_mps: float, induced_hover_mps: float, blade_k: float = ROTOR_BLADE_K
) -> float:
    """T/T₀ of a fixed-pitch rotor at fixed ω in axial (climb: + along the thrust) and
    edgewise air-relative flow: blade-element thrust C_T = (σa/4)(θ − λ_c − λ_i) with
    Glauert's inflow C_T = 2λ_i √(μ² + (λ_c + λ_i)²) (Leishman, *Principles of Helicopter
    Aerodynamics*, 2006, ch. 2–3), over their hover values: ``f = 1 + (k/2)(1 − x − y) =
    y √(m² + (x + y)²)``, x = V_c/v_h, m = V_e/v_h, y = v_i/v_h. The vortex-ring state is
    not modelled: x is clamped to ≥ −0.5. Past m = 1e100 (stopping rotors, whose v_h → 0
    while the air still moves) the inflow y ≈ c/m is below round-off of c and f = c is
    returned exactly, where m² would overflow."""
    if induced_hover_mps <= 0.0:
        return 1.0
    x, h = climb_mps / induced_hover_mps, 0.5 * blade_k
    m = abs(edgewise_mps) / induced_hover_mps
    x = x if x > -0.5 else -0.5
    c = 1.0 + h * (1.0 - x)
    if c <= 0.0:  # climbing faster than the blades' pitch speed: no thrust
        return 0.0
    if m > EDGEWISE_RATIO_MAX:
        return c
    m2 = (edgewise_mps / induced_hover_mps) ** 2
    y = c / (math.sqrt(m2 + (x + 1.0) ** 2) + h)  # Newton on y√(m² + (x+y)²) + hy = c:
    for _ in range(3):  # three steps from here are within 1e-6 of f (tested)
        root = math.sqrt(m2 + (x + y) ** 2)
        y -= (y * root + h * y - c) / (root + y * (x + y) / root + h)
    return c - h * y


def air_force(
    vel_air_body: Sequence[float],
    rotor_speeds: Sequence[float],
    tilt: float,
    params: VehicleParams,
    *,
    rotor_radius_m: float = ROTOR_RADIUS_M,
    blade_k: float = ROTOR_BLADE_K,
) -> Vec3:
    """Body-frame force of the air beyond the rotors' ``k_f ω²``: the body drag of the
    air-relative velocity plus the thrust change ``(f − 1)·Σ k_f ω²`` along the nacelle axis
    ``(sin δ, 0, cos δ)``, f = :func:`inflow_thrust_ratio` at the mean rotor thrust, v_h =
    √(T/(2ρπR²)) (moments of the change neglected). Rotors stopped: the drag only."""
    vx, vy, vz = vel_air_body[0], vel_air_body[1], vel_air_body[2]
    fx, fy, fz = body_drag((vx, vy, vz), params)
    thrust = params.thrust_coefficient * sum([w * w for w in rotor_speeds])
    if thrust <= 0.0:
        return fx, fy, fz
    sd, cd = math.sin(tilt), math.cos(tilt)
    climb = vx * sd + vz * cd
    edge = math.sqrt(max(vx * vx + vy * vy + vz * vz - climb * climb, 0.0))
    area = math.pi * rotor_radius_m * rotor_radius_m
    v_h = math.sqrt(thrust / len(rotor_speeds) / (2.0 * params.air_density_kgpm3 * area))
    extra = (inflow_thrust_ratio(climb, edge, v_h, blade_k) - 1.0) * thrust
    return fx + extra * sd, fy, fz + extra * cd


@dataclass(frozen=True)
class AnemometerParams:
    """The ship's anemometer (relative wind at the masthead, clear of the airwake): readings
    at ``rate_hz`` of the vector average of 4-Hz samples over ``averaging_s`` (WMO's 3-s
    gust), 1σ noise 0.5 m/s and 3° (ship anemometers ±0.3 m/s or 1 %, ±3°, Young 2010, plus
    flow distortion); ``height_m`` above the sea sets its turbulence (a frigate's foremast)."""

    rate_hz: float = 1.0
    averaging_s: float = 3.0
    speed_noise_mps: float = 0.5
    direction_noise_rad: float = math.radians(3.0)
    height_m: float = 25.0

    def __post_init__(self) -> None:
        for f, lim in zip(fields(self), ((0.1, 4), (0.25, 600), (0, 5), (0, 0.5), (3, 300))):
            v = check_number(f"anemometer.{f.name}", getattr(self, f.name), *lim)
            object.__setattr__(self, f.name, v)


class Anemometer:
    """Relative wind ``(speed_mps, direction_rad)`` (from-direction, ship frame): the WOD
    plus its own masthead Dryden gusts (independent of the UAV's: no preview), averaged,
    sampled and noisy as :class:`AnemometerParams` says."""

    SAMPLE_HZ = 4.0

    def __init__(self, params: AnemometerParams | None = None) -> None:
        self.params = AnemometerParams() if params is None else params
        self.reading = (0.0, 0.0)

    def reset(self, gen: np.random.Generator, wod: WindOverDeck, sigma_w: float, t0: float) -> None:
        """Start at ``t0``, the averaging window already full."""
        p, v, (vx, vy) = self.params, wod.speed_mps, wod.velocity
        self._gen, self._mean, self._gust = gen, (vx, vy), air.DrydenGust(gen)
        self._su, _, self._lu, _ = air.dryden_scales(p.height_m, sigma_w)
        self._ds = max(v, MIN_CONVECTION_MPS) / self.SAMPLE_HZ
        self._axes = (vx / v, vy / v) if v > 0.0 else (-1.0, 0.0)
        self._buf: deque[tuple[float, float]] = deque(maxlen=round(p.averaging_s * self.SAMPLE_HZ))
        self._t_sample, self._t_out = t0 - p.averaging_s, t0
        self.read(t0)

    def read(self, t: float) -> tuple[float, float]:
        """The newest reading at ``t``."""
        if t + 1e-9 < self._t_sample:
            return self.reading
        p, (ex, ey), (mx, my), buf = self.params, self._axes, self._mean, self._buf
        while self._t_sample <= t + 1e-9:
            gu, gv, _ = self._gust.step(self._ds, self._lu, self._lu)
            buf.append((mx + self._su * (gu * ex - gv * ey), my + self._su * (gu * ey + gv * ex)))
            if self._t_sample >= self._t_out - 1e-9:
                self._t_out += 1.0 / p.rate_hz
                vx, vy = sum(b[0] for b in buf) / len(buf), sum(b[1] for b in buf) / len(buf)
                z0, z1 = self._gen.standard_normal(2).tolist()
                d = math.atan2(-vy, -vx) + p.direction_noise_rad * z1
                speed = abs(math.hypot(vx, vy) + p.speed_noise_mps * z0)
                self.reading = speed, math.atan2(math.sin(d), math.cos(d))
            self._t_sample += 1.0 / self.SAMPLE_HZ
        return self.reading


class Wind:
    """The wind component: mean WOD, airwake, Dryden gusts, anemometer (None: no wind).
    :meth:`velocity_at` once per control step (the env holds the air force over the
    substeps, like the drag). The unit gusts advance by the path through the air mass,
    ``ds = max(|Δp − W Δt|, 1 m/s·Δt)`` (frozen field convected at the WOD W, never at a
    speed that goes to zero), in wind axes (u along W, v to its left, w up), scaled by
    ``σ = √(σ_atm² + (I·|W|)²)``: σ_atm of :func:`dryden_scales` at the height above the sea
    (pad height + ``deck_height_m``), I the airwake's local turbulence intensity."""

    def __init__(
        self,
        spec: Any = None,
        *,
        deck_height_m: float = 5.0,
        airwake: air.AirwakeParams | None = None,
        anemometer: AnemometerParams | None = None,
    ) -> None:
        self.spec = WindSpec.from_spec(spec)
        self.deck_height_m = check_number("deck_height_m", deck_height_m, 0.0, 50.0)
        self.airwake_params, self.sensor = airwake, Anemometer(anemometer)
        self.wind_over_deck: WindOverDeck | None = None
        self._off = True

    def reset(
        self,
        rng: np.random.Generator,
        ship_speed_mps: float,
        ship_heading_rad: float,
        t0: float = 0.0,
    ) -> None:
        """Draw the episode's wind from ``rng``: speed, direction (if ranges), one seed for
        the gusts and the anemometer; ``t0`` starts the anemometer's clock."""
        spec = self.spec
        self._off = spec is None
        if spec is None:
            return
        speed, beta = spec.draw(rng)
        gen, sensor_gen = map(
            np.random.default_rng, np.random.SeedSequence(rng.integers(2**63)).spawn(2)
        )
        ship = check_number("ship_speed_mps", ship_speed_mps, 0.0, 30.0)
        wod = WindOverDeck(speed, beta, ship)
        self.wind_over_deck, self._sigma_w = wod, spec.sigma_w_mps(speed)
        self._c, self._s = math.cos(ship_heading_rad), math.sin(ship_heading_rad)
        self._v, self._mean = wod.speed_mps, wod.velocity
        self._axes = (self._mean[0] / self._v, self._mean[1] / self._v) if self._v else (-1.0, 0.0)
        aw = air.Airwake(self._v, wod.direction_rad, self.airwake_params) if spec.airwake else None
        self._wake = aw
        self._gust = air.DrydenGust(gen) if self._sigma_w > 0.0 or spec.airwake else None
        self._t: float | None = None
        self._p, self._last, self._z = _ZERO, _ZERO, math.inf
        self.sensor.reset(sensor_gen, wod, self._sigma_w, t0)

    def velocity_at(self, t: float, position_pad_frame: Sequence[float]) -> Vec3:
        """Air velocity (world axes, m/s) at time ``t`` (s, never decreasing) at a point of
        the pad frame (its motion with the deck counts as motion through the air mass)."""
        if self._off:
            return _ZERO
        if t == self._t:
            return self._last
        x, y, z = position_pad_frame
        ux, uy, uz, ti = self._wake.at(x, y, z) if self._wake else (*self._mean, 0.0, 0.0)
        gust, c, s = self._gust, self._c, self._s
        if gust is not None:
            if abs(z - self._z) > 0.05:  # scale lengths: refreshed every 5 cm of height
                self._z, self._scales = z, air.dryden_scales(z + self.deck_height_m, 1.0)
            r_uv, _, l_uv, l_w = self._scales
            if self._t is None:
                gu, gv, gw = gust.value()
            elif t < self._t:
                raise ValueError(f"velocity_at: t must not decrease, got {t} after {self._t}")
            else:
                dt, (vx, vy), (px, py, pz) = t - self._t, self._mean, self._p
                ds = math.sqrt((x - px - vx * dt) ** 2 + (y - py - vy * dt) ** 2 + (z - pz) ** 2)
                gu, gv, gw = gust.step(max(ds, MIN_CONVECTION_MPS * dt), l_uv, l_w)
            self._p, wake, (ex, ey) = (x, y, z), ti * self._v, self._axes
            s_uv, s_w = math.hypot(r_uv * self._sigma_w, wake), math.hypot(self._sigma_w, wake)
            ux, uy = ux + s_uv * (gu * ex - gv * ey), uy + s_uv * (gu * ey + gv * ex)
            uz += s_w * gw
        self._t = t
        self._last = out = (c * ux - s * uy, s * ux + c * uy, uz)
        return out

    def anemometer(self, t: float) -> tuple[float, float]:
        """The anemometer's newest ``(speed_mps, direction_rad)`` at ``t`` ((0, 0) calm)."""
        return (0.0, 0.0) if self._off else self.sensor.read(t)
