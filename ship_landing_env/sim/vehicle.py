"""Tilt-rotor vehicle: parameters and the physical effects, one short function each.

What is modelled: a 7-kg quad tilt-rotor in VTOL mode, four fixed-pitch rotors whose
nacelles tilt together (servo lag and rate limit), rotor speeds with a motor lag,
thrust ``k_f ω²`` and reaction torque, the body's flat-plate drag; the rotors'
thrust change in axial and edgewise flow (:func:`ship_landing_env.sim.wind.air_force`);
and on the ``-v2`` ids the wing's lift and drag in and out of the rotor wakes
(:mod:`ship_landing_env.sim.wing`). Not modelled: the air loads' moments, blade
flapping, rotor–wing interference beyond the wakes' download, ground effect and the
vortex-ring state (``docs/vehicle.md``).

Every function works on plain Python floats (numpy is slow for 3-vectors at
240 Hz). Frames: body x forward, y left, z up. A nacelle tilt ``δ`` rotates the
rotor axis about body y: axis ``(sin δ, 0, cos δ)``, so ``δ = 0`` is thrust up
and ``δ > 0`` tilts the thrust forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from assets import asset_path

__all__ = [
    "VehicleParams",
    "body_drag",
    "load_vehicle_params",
    "motor_lag",
    "rotor_wrench",
    "tilt_servo",
]

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class VehicleParams:
    """Physical parameters of the tilt-rotor (SI), read by key from the YAML."""

    mass_kg: float
    inertia_kgm2: Vec3
    rotor_positions_m: tuple[Vec3, ...]
    rotor_spin: tuple[int, ...]
    thrust_coefficient: float
    torque_to_thrust_m: float
    max_rotor_speed_radps: float
    motor_time_constant_s: float
    tilt_range_rad: tuple[float, float]
    tilt_time_constant_s: float
    tilt_rate_limit_radps: float
    drag_area_m2: Vec3
    air_density_kgpm3: float
    gear_height_m: float
    rotor_gains: tuple[tuple[float, float, float, float, float], ...] = field(
        init=False, repr=False, compare=False
    )
    """Derived: per rotor, what one unit of ω² adds to the rotor sums
    A = ΣT, B = ΣTy, C = ΣTx, E = ΣTz, D = −κΣsT (see :func:`rotor_wrench`)."""

    def __post_init__(self) -> None:
        positive = (
            "mass_kg",
            "thrust_coefficient",
            "torque_to_thrust_m",
            "max_rotor_speed_radps",
            "motor_time_constant_s",
            "tilt_time_constant_s",
            "tilt_rate_limit_radps",
            "air_density_kgpm3",
            "gear_height_m",
        )
        for name in positive:
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
        if len(self.rotor_positions_m) != len(self.rotor_spin) or not self.rotor_spin:
            raise ValueError("rotor_positions_m/rotor_spin: need one spin (+1/-1) per rotor")
        lo, hi = self.tilt_range_rad
        if not lo < hi:
            raise ValueError(f"tilt_range_rad: need lower < upper, got {self.tilt_range_rad}")
        kf, kappa = self.thrust_coefficient, self.torque_to_thrust_m
        gains = tuple(
            (kf, kf * y, kf * x, kf * z, -kf * kappa * s)
            for (x, y, z), s in zip(self.rotor_positions_m, self.rotor_spin)
        )
        object.__setattr__(self, "rotor_gains", gains)

    @property
    def max_thrust_n(self) -> float:
        """Thrust of one rotor at full speed (N)."""
        return self.thrust_coefficient * self.max_rotor_speed_radps**2

    @property
    def hover_rotor_speed_radps(self) -> float:
        """Rotor speed that holds the weight with all rotors level (rad/s)."""
        per_rotor = self.mass_kg * 9.81 / len(self.rotor_spin)
        return math.sqrt(per_rotor / self.thrust_coefficient)


def _vec3(x: Any) -> Vec3:
    a, b, c = (float(v) for v in x)
    return (a, b, c)


def load_vehicle_params(path: str | Path | None = None) -> VehicleParams:
    """Read a vehicle YAML (default: the shipped ``vehicles/tiltrotor.yaml``) by key."""
    p = Path(path) if path is not None else asset_path("vehicles", "tiltrotor.yaml")
    raw: dict[str, Any] = yaml.safe_load(p.read_text())
    lo, hi = raw["tilt_range_rad"]
    return VehicleParams(
        mass_kg=float(raw["mass_kg"]),
        inertia_kgm2=_vec3(raw["inertia_kgm2"]),
        rotor_positions_m=tuple(_vec3(r) for r in raw["rotor_positions_m"]),
        rotor_spin=tuple(int(s) for s in raw["rotor_spin"]),
        thrust_coefficient=float(raw["thrust_coefficient"]),
        torque_to_thrust_m=float(raw["torque_to_thrust_m"]),
        max_rotor_speed_radps=float(raw["max_rotor_speed_radps"]),
        motor_time_constant_s=float(raw["motor_time_constant_s"]),
        tilt_range_rad=(float(lo), float(hi)),
        tilt_time_constant_s=float(raw["tilt_time_constant_s"]),
        tilt_rate_limit_radps=float(raw["tilt_rate_limit_radps"]),
        drag_area_m2=_vec3(raw["drag_area_m2"]),
        air_density_kgpm3=float(raw["air_density_kgpm3"]),
        gear_height_m=float(raw["gear_height_m"]),
    )


def motor_lag(speeds: list[float], commands: list[float], alpha: float) -> list[float]:
    """First-order motor response, exact for a held command over one step:
    ``ω ← ω + α (ω_cmd − ω)`` with ``α = 1 − exp(−dt/τ)`` (PyFlyt's motor model,
    `PyFlyt/core/abstractions/motors.py`, in its exact discrete form)."""
    return [w + alpha * (c - w) for w, c in zip(speeds, commands)]


def motor_speeds_after(
    speeds: list[float], commands: list[float], alpha: float, n_steps: int
) -> list[float]:
    """:func:`motor_lag` applied ``n_steps`` times, in closed form."""
    decay = (1.0 - alpha) ** n_steps
    return [c + (w - c) * decay for w, c in zip(speeds, commands)]


def tilt_servo(
    angle: float, command: float, dt: float, tau: float, rate_limit: float, lo: float, hi: float
) -> float:
    """Tilt servo: first-order lag with a slew-rate limit and hard end stops
    (the standard rate-limited first-order actuator, e.g. Stevens & Lewis,
    *Aircraft Control and Simulation*, actuator models). The four nacelles are
    ganged on one collective tilt command, so one servo state drives them all.
    ``World.step`` inlines it per substep (``tests/sim/test_vehicle.py`` holds the two
    equal, bit for bit)."""
    target = lo if command < lo else hi if command > hi else command
    rate = (target - angle) / tau
    rate = -rate_limit if rate < -rate_limit else rate_limit if rate > rate_limit else rate
    angle += rate * dt
    return lo if angle < lo else hi if angle > hi else angle


Sums = tuple[float, float, float, float, float]


def wrench_from_sums(sums: Sums, tilt: float) -> tuple[float, float, float, float, float, float]:
    """Body-frame ``(Fx, Fy, Fz, τx, τy, τz)`` from the rotor sums at a common tilt ``δ``:
    ``F = A a`` with axis ``a = (sin δ, 0, cos δ)``, ``τ = Σ r × T a − Σ s κ T a``.
    ``World.step`` inlines it per substep, as :func:`tilt_servo`."""
    a, b, c, e, d = sums
    sd, cd = math.sin(tilt), math.cos(tilt)
    return a * sd, 0.0, a * cd, b * cd + d * sd, e * sd - c * cd, d * cd - b * sd


def rotor_wrench(
    speeds: list[float], tilt: float, params: VehicleParams
) -> tuple[float, float, float, float, float, float]:
    """Body-frame force and torque of all rotors at a common nacelle tilt ``δ``:
    thrust ``T = k_f ω²`` along the axis ``a = (sin δ, 0, cos δ)``, moment
    ``r × T a`` and reaction torque ``−s κ T a`` (``s = +1`` for a counter-clockwise
    rotor; momentum theory, e.g. Mahony, Kumar & Corke, IEEE RAM 2012, with the
    axis tilted)."""
    sums = [0.0] * 5
    for g, w in zip(params.rotor_gains, speeds):
        w2 = w * w
        for j in range(5):
            sums[j] += g[j] * w2
    return wrench_from_sums((sums[0], sums[1], sums[2], sums[3], sums[4]), tilt)


def rotor_sums_held(
    speeds: list[float], commands: list[float], alpha: float, n_steps: int, params: VehicleParams
) -> list[Sums]:
    """Rotor sums after each of ``n_steps`` motor-lag steps with a held command,
    in closed form: ``ω_k = c + d βᵏ`` (``β = 1 − α``, ``d = ω₀ − c``), so every
    sum is ``P + Q βᵏ + R β²ᵏ`` — identical to :func:`motor_lag` then
    :func:`rotor_wrench` step by step, at a fraction of the cost."""
    pa = pb = pc = pe = pd = qa = qb = qc = qe = qd = ra = rb = rc = re = rd = 0.0
    for (ga, gb, gc, ge, gd), w0, c in zip(params.rotor_gains, speeds, commands):
        d = w0 - c
        cc, cd2, dd = c * c, 2.0 * c * d, d * d
        pa, qa, ra = pa + ga * cc, qa + ga * cd2, ra + ga * dd
        pb, qb, rb = pb + gb * cc, qb + gb * cd2, rb + gb * dd
        pc, qc, rc = pc + gc * cc, qc + gc * cd2, rc + gc * dd
        pe, qe, re = pe + ge * cc, qe + ge * cd2, re + ge * dd
        pd, qd, rd = pd + gd * cc, qd + gd * cd2, rd + gd * dd
    beta, bk = 1.0 - alpha, 1.0
    out: list[Sums] = []
    for _ in range(n_steps):
        bk *= beta
        b2 = bk * bk
        out.append(
            (
                pa + qa * bk + ra * b2,
                pb + qb * bk + rb * b2,
                pc + qc * bk + rc * b2,
                pe + qe * bk + re * b2,
                pd + qd * bk + rd * b2,
            )
        )
    return out


def body_drag(vel_body: Vec3, params: VehicleParams) -> Vec3:
    """Quadratic drag per body axis, ``F_i = −½ ρ (C_d A)_i |v| v_i`` (Hoerner,
    *Fluid-Dynamic Drag*, with one drag area per axis)."""
    vx, vy, vz = vel_body
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    k = -0.5 * params.air_density_kgpm3 * speed
    ax, ay, az = params.drag_area_m2
    return k * ax * vx, k * ay * vy, k * az * vz
