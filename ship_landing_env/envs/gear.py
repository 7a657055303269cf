"""The landing gear of the ``-v2`` ids: its limits, the contact model that has them,
the sink rate measured at the gear, and the touchdown limits named after their source.

**The gear** (:class:`GearDesign`): four telescopic legs, each a spring strut with a
viscous damper, on the 7-kg tilt-rotor. Its hard-landing limit is *derived* from its
energy capacity. Over the stroke ``s`` the gear absorbs at most ``η·F·s``, with ``F =
n·m·g`` the limit gear load (``n`` the limit load factor, gear reaction over weight) and
``η`` the shock absorber's efficiency, the work it takes divided by ``F·s`` (Currey
1988, *Aircraft Landing Gear Design: Principles and Practices*, AIAA, ch. 5). It must
take the kinetic energy of the sink and the work of the weight less the rotor lift
``L·m·g`` over the stroke::

    ½·m·v² + (1 − L)·m·g·s = η·n·m·g·s   ⇒   v_limit = √(2·g·s·(η·n − (1 − L)))

which is the balance behind the effective-mass drop test of 14 CFR 27.725(d) and
29.725(d) (``W_e = W·(h + (1 − L)·d)/(h + d)``, ``½·m·v² = W·h``). Figures (defaults):

* ``n = 3.5``: the airframe's limit manoeuvring load factor of a rotorcraft, 14 CFR
  27.337(a) / 29.337(a) (+3.5 to −1.0), so that a landing at the gear limit loads the
  airframe no more than a limit manoeuvre. With no rotor lift the gear reaction factor
  and the inertia load factor of 27.725(d) (``n = n_j·W_e/W + L``) are the same.
* ``η = 0.80``: the lower end of the 80–90 % Currey (1988, ch. 5) gives for damped
  (oleo-pneumatic) struts; a bare steel spring leg is about 50 %.
* ``s = 0.11 m``: the smallest whole-centimetre stroke with which this gear passes the
  limit drop test of 14 CFR 29.725(a), a free drop of 8 in (0.2032 m, 2.00 m/s), under
  the rule's own assumption, rotor lift of 2/3 of the weight through the impact (14 CFR
  29.473(a)), at an inertia load factor ``n_gear + L`` of at most 3.5: it needs 0.105
  m. The 13-in drop of 14 CFR 27.725(a) (2.54 m/s) would need 0.171 m, more than half
  of the 0.28 m the legs stand below the fuselage (``assets/vehicles/tiltrotor.urdf``).
* ``L = 0``: no lift credit. The ``-v2`` ids cut the motors at first contact (the
  securing time of :mod:`ship_landing_env.envs.securing`), so the rotor thrust decays
  with the motor time constant (50 ms; thrust ∝ ω², so 25 ms) while the gear strokes.
  That decaying thrust, from hover thrust at contact, does 2.3 J of work in a drop at
  ``v_limit`` on the fitted contact below (the weight over 3.3 cm) and lowers the peak
  load from 3.5 to 3.34 g; it is not counted, which makes the limit conservative.

With these, ``v_limit = √(2 · 9.81 · 0.11 · (0.8 · 3.5 − 1)) = 1.97 m/s``.

**The contact model** (:meth:`GearDesign.contact_params`): PyBullet's soft contact is a
linear spring-damper per contact point, solved implicitly. Its stiffness and damping
(totals over the legs, as :class:`~ship_landing_env.envs.securing.GearParams`) are
fitted so that a drop at ``v_limit`` onto a fixed deck, with the motors off, peaks at
the limit load ``n·m·g``, at a damping ratio of one half (no rebound): 1931 N/m and
116 N·s/m for the default gear (static deflection 3.6 cm). A linear spring-damper at half
critical damping is an efficient absorber, η ≈ 0.96 (its damper carries the load early in
the stroke, while the spring has not yet built up), so it peaks at ``n·m·g`` after 8.4 cm
of the 11-cm stroke: the design stroke is never used up below ``v_limit``. The plain
reading, a spring reaching ``n·m·g`` at full stroke (``k = n·m·g/s`` = 2185 N/m) with
half-critical damping, peaks 6 % above the limit load at ``v_limit``. In PyBullet (240
Hz, implicit contact) the fitted gear peaks 1–6 % above ``n·m·g``, depending on where
in a physics step the contact begins (``tests/envs/test_gear.py``).

**Sink at the gear** (:func:`gear_sink_rate`): the UAV's velocity relative to the deck
at each gear contact point along the deck normal, with both bodies' rotation counted;
the touchdown record of ``-v0``/``-v1`` measures it at the centre of mass.

**Presets** (:data:`LANDING_CRITERIA_PRESETS`, :func:`landing_criteria_preset`): the
touchdown limits named after where their sink-rate limit comes from.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from assets import asset_path
from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.envs.securing import GearParams
from ship_landing_env.sim.world import UavState
from ship_landing_env.validation import check_integer, check_number

__all__ = [
    "GRAVITY_MPS2",
    "INCH_M",
    "LANDING_CRITERIA_PRESETS",
    "PART27_LIMIT_DROP_M",
    "PART29_LIMIT_DROP_M",
    "DropResponse",
    "GearDesign",
    "drop_sink_rate_mps",
    "gear_points_body",
    "gear_sink_rate",
    "landing_criteria_preset",
    "spring_damper_drop",
]

Vec3 = tuple[float, float, float]

GRAVITY_MPS2 = 9.81
"""Gravity of the simulator (``ship_landing_env.sim.world``), m/s². Standard gravity
(9.80665) would change the speeds below by 2.5e-4 relative."""
INCH_M = 0.0254
PART29_LIMIT_DROP_M = 8.0 * INCH_M
"""Free drop height of the limit drop test, 14 CFR 29.725(a): at least 8 in."""
PART27_LIMIT_DROP_M = 13.0 * INCH_M
"""Free drop height of the limit drop test, 14 CFR 27.725(a): 13 in."""
MAX_LIFT_RATIO = 2.0 / 3.0
"""Largest rotor lift, as a fraction of the weight, that 14 CFR 27.473(a) and 29.473(a)
let act through the landing impact."""


def drop_sink_rate_mps(drop_height_m: float, gravity_mps2: float = GRAVITY_MPS2) -> float:
    """The sink rate at contact after a free drop of ``drop_height_m``: ``√(2·g·h)`` (m/s)."""
    h = check_number("drop_height_m", drop_height_m, 0.0, 100.0)
    g = check_number("gravity_mps2", gravity_mps2, 0.0, 100.0, lo_open=True)
    return math.sqrt(2.0 * g * h)


@dataclass(frozen=True)
class DropResponse:
    """A drop onto a linear spring-damper (the closed form of :func:`spring_damper_drop`)."""

    peak_force_n: float
    """Largest gear force during the stroke (N)."""
    peak_force_time_s: float
    """When it occurs, from first contact (s)."""
    max_compression_m: float
    """Largest compression of the spring (m)."""
    max_compression_time_s: float
    """When it occurs, from first contact (s)."""
    absorbed_energy_j: float
    """Work done on the gear up to the largest compression: ``½·m·v² + m·g'·x_max`` (J)."""

    @property
    def efficiency(self) -> float:
        """The absorbed energy over ``peak force × largest compression`` (Currey 1988, ch. 5)."""
        return self.absorbed_energy_j / (self.peak_force_n * self.max_compression_m)


def _first_root(p: float, q: float, after: float = 0.0) -> float:
    """The smallest θ > ``after`` with ``p·cos θ + q·sin θ = 0`` (``R·cos(θ − φ)``, φ =
    atan2(q, p), vanishes at ``φ + π/2 + kπ``)."""
    theta = math.fmod(math.atan2(q, p) + 0.5 * math.pi, math.pi)
    if theta < 0.0:
        theta += math.pi
    while theta <= after + 1e-12:
        theta += math.pi
    return theta


def spring_damper_drop(
    sink_rate_mps: float,
    stiffness_npm: float,
    damping_nspm: float,
    mass_kg: float,
    gravity_mps2: float = GRAVITY_MPS2,
) -> DropResponse:
    """A mass landing at ``sink_rate_mps`` on a linear spring-damper (Kelvin–Voigt)
    gear, ``m·ẍ = m·g' − k·x − c·ẋ``, ``x(0) = 0``, ``ẋ(0) = v``, in closed form.

    ``gravity_mps2`` is the net downward acceleration ``g' = (1 − L)·g`` the gear
    carries besides the impact (no rotor lift: ``g``). Underdamped only (damping ratio
    ``c/(2√(k·m))`` in (0, 1)). With ``a = ζω``, ``b = ω√(1 − ζ²)`` and the static
    deflection ``δ = g'/ω²``, ``x = δ + e^{−at}(−δ·cos bt + (v − aδ)/b · sin bt)``; the
    force ``k·x + c·ẋ = m·(g' − ẍ)`` peaks at t = 0 (``c·v``) or where ``x⃛ = 0``, the
    compression where ``ẋ = 0``. Every derivative has the form ``e^{−at}(P cos bt + Q sin
    bt)``, so the times are closed-form roots (Meirovitch 1986, *Elements of Vibration
    Analysis*, 2nd ed., McGraw-Hill, ch. 2)."""
    v = check_number("sink_rate_mps", sink_rate_mps, 0.0, 50.0, lo_open=True)
    k = check_number("stiffness_npm", stiffness_npm, 0.0, 1e9, lo_open=True)
    c = check_number("damping_nspm", damping_nspm, 0.0, 1e9, lo_open=True)
    m = check_number("mass_kg", mass_kg, 0.0, 1e6, lo_open=True)
    g = check_number("gravity_mps2", gravity_mps2, 0.0, 100.0)
    w = math.sqrt(k / m)
    zeta = c / (2.0 * math.sqrt(k * m))
    if not zeta < 1.0:
        raise ValueError(
            f"damping_nspm: the damping ratio c/(2·sqrt(k·m)) must be < 1, got {zeta:.4g}"
        )
    a, b = zeta * w, w * math.sqrt(1.0 - zeta * zeta)
    delta = g / (w * w)
    p0, q0 = -delta, (v - a * delta) / b  # x − δ
    p1, q1 = -a * p0 + b * q0, -a * q0 - b * p0  # ẋ
    p2, q2 = -a * p1 + b * q1, -a * q1 - b * p1  # ẍ
    p3, q3 = -a * p2 + b * q2, -a * q2 - b * p2  # x⃛

    def at(p: float, q: float, t: float) -> float:
        return math.exp(-a * t) * (p * math.cos(b * t) + q * math.sin(b * t))

    t_x = _first_root(p1, q1) / b
    x_max = delta + at(p0, q0, t_x)
    t_f, f_max = 0.0, c * v
    theta = 0.0
    for _ in range(2):  # the local maxima of the force within the first period
        theta = _first_root(p3, q3, theta)
        t = theta / b
        f = m * (g - at(p2, q2, t))
        if f > f_max:
            t_f, f_max = t, f
    energy = 0.5 * m * v * v + m * g * x_max
    return DropResponse(f_max, t_f, x_max, t_x, energy)


@dataclass(frozen=True)
class GearDesign:
    """The landing gear's design figures (defaults and sources: the module docstring).

    Fields are numbers in the ranges below; ``efficiency · limit_load_factor`` must
    exceed ``1 − lift_ratio``, or the gear could not even take a landing at zero sink."""

    stroke_m: float = 0.11
    """Usable stroke of the gear at the centre of mass, m, in (0, 0.28] (the legs stand
    0.28 m below the fuselage)."""
    limit_load_factor: float = 3.5
    """Limit gear load over the weight, in (1, 20]."""
    efficiency: float = 0.80
    """Shock-absorber efficiency η, in (0, 1]."""
    legs: int = 4
    """Gear legs (contact points) sharing the load, an integer in [1, 16]."""
    lift_ratio: float = 0.0
    """Rotor lift through the impact over the weight, in [0, 2/3] (14 CFR 27.473(a))."""
    damping_ratio: float = 0.5
    """Damping ratio of the fitted contact model, in (0, 1)."""

    def __post_init__(self) -> None:
        checks = (
            ("stroke_m", 0.0, 0.28, True),
            ("limit_load_factor", 1.0, 20.0, True),
            ("efficiency", 0.0, 1.0, True),
            ("lift_ratio", 0.0, MAX_LIFT_RATIO, False),
        )
        for name, lo, hi, lo_open in checks:
            v = check_number(f"gear.{name}", getattr(self, name), lo, hi, lo_open=lo_open)
            object.__setattr__(self, name, v)
        z = check_number("gear.damping_ratio", self.damping_ratio, 0.0, 1.0, lo_open=True)
        if z == 1.0:
            raise ValueError("gear.damping_ratio: must be a number in (0, 1), got 1.0")
        object.__setattr__(self, "damping_ratio", z)
        object.__setattr__(self, "legs", check_integer("gear.legs", self.legs, 1, 16))
        margin = self.efficiency * self.limit_load_factor - (1.0 - self.lift_ratio)
        if not margin > 0.0:
            raise ValueError(
                "gear.efficiency: efficiency * limit_load_factor must exceed "
                f"1 - lift_ratio = {1.0 - self.lift_ratio:.4g}, got "
                f"{self.efficiency * self.limit_load_factor:.4g}"
            )

    def limit_sink_rate_mps(self, gravity_mps2: float = GRAVITY_MPS2) -> float:
        """The sink rate whose energy the gear takes at its limit load over its stroke:
        ``√(2·g·s·(η·n − (1 − L)))`` (m/s; derivation in the module docstring)."""
        g = check_number("gravity_mps2", gravity_mps2, 0.0, 100.0, lo_open=True)
        margin = self.efficiency * self.limit_load_factor - (1.0 - self.lift_ratio)
        return math.sqrt(2.0 * g * self.stroke_m * margin)

    def contact_points_body(self) -> tuple[Vec3, ...]:
        """The gear's contact points in the simulator's body frame: those of the shipped
        URDF (:func:`gear_points_body`). ``legs`` shares the contact load among them."""
        return gear_points_body()

    def contact_params(
        self, mass_kg: float | None = None, gravity_mps2: float = GRAVITY_MPS2
    ) -> GearParams:
        """PyBullet contact stiffness and damping (totals over the legs) for which a drop
        of ``mass_kg`` (default: the shipped vehicle's, 7 kg) at
        :meth:`limit_sink_rate_mps`, carrying ``(1 − L)·m·g``, peaks at the limit load
        ``n·m·g`` with damping ratio :attr:`damping_ratio` (:func:`spring_damper_drop`).

        Use it as ``world.set_gear_compliance(*params.per_leg())``."""
        if mass_kg is None:
            from ship_landing_env.sim.vehicle import load_vehicle_params

            mass_kg = load_vehicle_params().mass_kg
        m = check_number("mass_kg", mass_kg, 0.0, 1e6, lo_open=True)
        g = check_number("gravity_mps2", gravity_mps2, 0.0, 100.0, lo_open=True)
        v = self.limit_sink_rate_mps(g)
        target = self.limit_load_factor * m * g
        g_net = (1.0 - self.lift_ratio) * g
        zeta = self.damping_ratio
        # the peak force grows with the natural frequency ω: bisection on log ω
        lo, hi = math.log(1e-3), math.log(1e5)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            w = math.exp(mid)
            peak = spring_damper_drop(v, m * w * w, 2.0 * zeta * m * w, m, g_net).peak_force_n
            if peak > target:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-13:
                break
        w = math.exp(0.5 * (lo + hi))
        return GearParams(stiffness_npm=m * w * w, damping_nspm=2.0 * zeta * m * w, legs=self.legs)


@lru_cache(maxsize=4)
def _gear_points(urdf: str) -> tuple[Vec3, ...]:
    root = ET.parse(urdf).getroot()

    def xyz(elem: ET.Element | None) -> Vec3:
        origin = None if elem is None else elem.find("origin")
        if origin is None:
            return 0.0, 0.0, 0.0
        x, y, z = (float(s) for s in origin.get("xyz", "0 0 0").split())
        return x, y, z

    parent_joint = {}
    for j in root.iter("joint"):
        child = j.find("child")
        if child is not None:
            parent_joint[child.get("link", "")] = j
    offsets: dict[str, Vec3] = {}
    mass = 0.0
    com = [0.0, 0.0, 0.0]
    for link in root.iter("link"):
        name = link.get("name", "")
        # every joint is fixed and hangs off the base link: a link's offset is its joint's
        offsets[name] = xyz(parent_joint.get(name))
        inertial = link.find("inertial")
        mass_elem = None if inertial is None else inertial.find("mass")
        if inertial is not None and mass_elem is not None:
            mi = float(mass_elem.get("value", "0"))
            p, o = xyz(inertial), offsets[name]
            mass += mi
            for i in range(3):
                com[i] += mi * (o[i] + p[i])
    com = [ci / mass for ci in com] if mass > 0.0 else [0.0, 0.0, 0.0]
    gear = next(link for link in root.iter("link") if link.get("name") == "landing_gear")
    o = offsets["landing_gear"]
    points = []
    for col in gear.iter("collision"):
        sphere = col.find("geometry/sphere")
        if sphere is None:
            continue
        r = float(sphere.get("radius", "0"))
        p = xyz(col)
        points.append((o[0] + p[0] - com[0], o[1] + p[1] - com[1], o[2] + p[2] - r - com[2]))
    return tuple(points)


def gear_points_body(urdf: str | Path | None = None) -> tuple[Vec3, ...]:
    """The gear's contact points (the bottoms of the ``landing_gear`` link's collision
    spheres) in the simulator's body frame, m.

    The body frame of :class:`~ship_landing_env.sim.world.UavState` is PyBullet's base
    frame, the inertial frame of the URDF's links merged into one body
    (``URDF_MERGE_FIXED_LINKS``): its origin is the merged centre of mass of the URDF's
    (placeholder) link masses, 0.8 mm above the URDF's base-link origin for the shipped
    file. For the shipped file: (±0.35, ±0.30, −0.3908)."""
    path = asset_path("vehicles", "tiltrotor.urdf") if urdf is None else Path(urdf)
    return _gear_points(str(path))


def gear_sink_rate(
    uav: UavState,
    velocity_before: Sequence[float],
    deck: DeckPose,
    gear_points: Sequence[Sequence[float]] | None = None,
    angular_velocity_before: Sequence[float] | None = None,
) -> float:
    """The largest sink rate relative to the deck over the gear contact points (m/s,
    positive towards the deck).

    At each point ``p = x + R·r`` (``r`` in the body frame, default
    :func:`gear_points_body`): the UAV's velocity ``v + ω × R·r`` minus the deck's at
    that point, ``v_pad + ω_deck × (p − x_pad)``, projected on the deck normal and
    negated. ``v`` is ``velocity_before`` (the world velocity before the contact
    substep); ``ω`` is ``angular_velocity_before`` when given, else the state's
    angular velocity (after the contact substep, which its impulse has changed).
    Position and attitude are the state's. World axes throughout; PyBullet's angular
    velocity is in world axes."""
    pts = gear_points_body() if gear_points is None else gear_points
    r, x = uav.rotation, uav.position
    vx, vy, vz = (float(c) for c in velocity_before)
    w = uav.angular_velocity if angular_velocity_before is None else angular_velocity_before
    wx, wy, wz = (float(c) for c in w)
    d = deck.rotation
    nx, ny, nz = d[2], d[5], d[8]  # deck normal, world
    dwx, dwy, dwz = deck.angular_velocity
    dvx, dvy, dvz = deck.velocity
    px0, py0, pz0 = deck.position
    worst = -math.inf
    for pt in pts:
        bx, by, bz = float(pt[0]), float(pt[1]), float(pt[2])
        # lever arm R·r (world)
        ax = r[0] * bx + r[1] * by + r[2] * bz
        ay = r[3] * bx + r[4] * by + r[5] * bz
        az = r[6] * bx + r[7] * by + r[8] * bz
        ux = vx + wy * az - wz * ay
        uy = vy + wz * ax - wx * az
        uz = vz + wx * ay - wy * ax
        ex, ey, ez = x[0] + ax - px0, x[1] + ay - py0, x[2] + az - pz0
        gx = dvx + dwy * ez - dwz * ey
        gy = dvy + dwz * ex - dwx * ez
        gz = dvz + dwx * ey - dwy * ex
        sink = -((ux - gx) * nx + (uy - gy) * ny + (uz - gz) * nz)
        if sink > worst:
            worst = sink
    if worst == -math.inf:
        raise ValueError("gear_points: must hold at least one point, got none")
    return worst


def _criteria(sink_mps: float) -> LandingCriteria:
    return LandingCriteria(max_sink_rate_mps=sink_mps)


LANDING_CRITERIA_PRESETS: dict[str, LandingCriteria] = {
    "v1_default": LandingCriteria(),
    "gear_limit": _criteria(GearDesign().limit_sink_rate_mps()),
    "part27_limit_drop": _criteria(drop_sink_rate_mps(PART27_LIMIT_DROP_M)),
    "part29_limit_drop": _criteria(drop_sink_rate_mps(PART29_LIMIT_DROP_M)),
}
"""Touchdown limits named after the source of their sink-rate limit; the miss distance
(1.0 m) and tilt (10°) limits are those of :class:`LandingCriteria` in all of them.

* ``"v1_default"``: 1.5 m/s, the limit of the ``-v0``/``-v1`` ids (a chosen figure,
  not derived);
* ``"gear_limit"``: 1.97 m/s, :meth:`GearDesign.limit_sink_rate_mps` of the default
  gear (energy balance with Currey 1988, 14 CFR 27.337, 29.725 and 29.473 figures);
* ``"part27_limit_drop"``: 2.54 m/s, the contact speed of the 13-in free drop of
  14 CFR 27.725(a) (normal category rotorcraft);
* ``"part29_limit_drop"``: 2.00 m/s, that of the 8-in free drop of 14 CFR 29.725(a)
  (transport category rotorcraft).

The two drop-test speeds come with a rotor-lift credit of up to 2/3 of the weight
(27.473(a), 29.473(a)); with the motors cut at contact there is none, so the
rotorcraft rules' speeds are the looser references."""


def landing_criteria_preset(name: str, gear: GearDesign | None = None) -> LandingCriteria:
    """The :class:`LandingCriteria` preset ``name`` (one of
    :data:`LANDING_CRITERIA_PRESETS`); ``ValueError`` listing the names otherwise.

    With ``gear``, ``"gear_limit"`` is that gear's :meth:`GearDesign.limit_sink_rate_mps`
    instead of the default gear's; the other presets do not depend on the gear."""
    if not isinstance(name, str) or name not in LANDING_CRITERIA_PRESETS:
        raise ValueError(
            f"landing_criteria preset: must be one of {sorted(LANDING_CRITERIA_PRESETS)}, "
            f"got {name!r}"
        )
    if name == "gear_limit" and gear is not None:
        if not isinstance(gear, GearDesign):
            raise ValueError(f"gear: must be a GearDesign or None, got {type(gear).__name__}")
        return _criteria(gear.limit_sink_rate_mps())
    return LANDING_CRITERIA_PRESETS[name]
