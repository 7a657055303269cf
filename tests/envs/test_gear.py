"""The ``-v2`` landing gear: the energy limit against hand calculation, the closed-form
spring-damper drop against a numerical integration, the fitted contact in a PyBullet drop
test (peak load at the limit sink rate, no rebound), the presets, and the sink rate at
the gear points against hand-computed cases.

Figures of the default gear: limit sink 1.971 m/s; contact 1931 N/m, 116.3 N·s/m (ζ =
0.5, static deflection 3.56 cm); closed-form peak 3.500 g after 0.021 s, compression
8.41 cm; PyBullet peak 3.55–3.72 g over five arrival phases, compression 8.3–8.6 cm, no
contact lost.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet as pb
import pytest
from pybullet_utils import bullet_client

from assets import asset_path
from ship_landing_env.deck.kinematics import DeckPose, deck_pose
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.envs.gear import (
    LANDING_CRITERIA_PRESETS,
    PART29_LIMIT_DROP_M,
    GearDesign,
    drop_sink_rate_mps,
    gear_points_body,
    gear_sink_rate,
    landing_criteria_preset,
    spring_damper_drop,
)
from ship_landing_env.envs.securing import GearParams
from ship_landing_env.sim.quiet import silenced_fds
from ship_landing_env.sim.vehicle import load_vehicle_params
from ship_landing_env.sim.world import UavState, quaternion_to_matrix

G = 9.81
MASS = 7.0


# --- the energy limit ------------------------------------------------------------
def test_default_limit_by_hand() -> None:
    # s = 0.11 m, n = 3.5, η = 0.8, L = 0: 2·9.81·0.11 = 2.1582; × (2.8 − 1) = 3.88476
    d = GearDesign()
    assert (d.stroke_m, d.limit_load_factor, d.efficiency, d.lift_ratio) == (0.11, 3.5, 0.8, 0.0)
    assert d.limit_sink_rate_mps() == pytest.approx(math.sqrt(3.88476), rel=1e-12)
    assert d.limit_sink_rate_mps() == pytest.approx(1.97098, abs=1e-5)


def test_limit_with_lift_credit_by_hand() -> None:
    # s = 0.1, n = 3, η = 0.5, L = 2/3: 2·9.81·0.1·(1.5 − 1/3) = 1.962·7/6 = 2.289
    d = GearDesign(stroke_m=0.1, limit_load_factor=3.0, efficiency=0.5, lift_ratio=2 / 3)
    assert d.limit_sink_rate_mps() == pytest.approx(math.sqrt(2.289), rel=1e-12)


@pytest.mark.parametrize("design", [GearDesign(), GearDesign(0.05, 6.0, 0.6, 4, 0.3)])
def test_limit_is_the_energy_balance(design: GearDesign) -> None:
    """½v² + (1 − L)·g·s = η·n·g·s (per unit mass) at the limit."""
    v, s = design.limit_sink_rate_mps(), design.stroke_m
    lhs = 0.5 * v * v + (1.0 - design.lift_ratio) * G * s
    assert lhs == pytest.approx(design.efficiency * design.limit_load_factor * G * s, rel=1e-12)


def test_stroke_sized_by_part29_with_the_rules_lift() -> None:
    """With the 2/3 lift credit of 29.473(a), at an inertia load factor of 3.5 (gear
    reaction 3.5 − 2/3), 0.11 m passes the 8-in drop and 0.10 m does not."""
    v29 = drop_sink_rate_mps(PART29_LIMIT_DROP_M)

    def rated(stroke: float) -> float:
        gear = GearDesign(stroke_m=stroke, limit_load_factor=3.5 - 2 / 3, lift_ratio=2 / 3)
        return gear.limit_sink_rate_mps()

    assert rated(0.11) > v29 > rated(0.10)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"stroke_m": 0.0}, "gear.stroke_m"),
        ({"stroke_m": 0.5}, "gear.stroke_m"),
        ({"limit_load_factor": 1.0}, "gear.limit_load_factor"),
        ({"efficiency": 1.2}, "gear.efficiency"),
        ({"efficiency": float("nan")}, "gear.efficiency"),
        ({"legs": 0}, "gear.legs"),
        ({"legs": 2.5}, "gear.legs"),
        ({"lift_ratio": 0.7}, "gear.lift_ratio"),
        ({"damping_ratio": 1.0}, "gear.damping_ratio"),
        ({"stroke_m": True}, "gear.stroke_m"),
        ({"efficiency": 0.25, "limit_load_factor": 4.0}, "efficiency * limit_load_factor"),
    ],
)
def test_design_validation(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ValueError, match=field.replace("*", r"\*")):
        GearDesign(**kwargs)  # type: ignore[arg-type]


# --- the spring-damper drop -------------------------------------------------------
def _integrate(v0: float, k: float, c: float, m: float, g: float) -> tuple[float, float]:
    """Peak force and largest compression by RK4 at 20 µs (compression phase only)."""
    dt, x, v, f_max, x_max = 2e-5, 0.0, v0, c * v0, 0.0

    def acc(x: float, v: float) -> float:
        return g - (k * x + c * v) / m

    while v > 0.0:
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * dt * k1v, acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v)
        k3x, k3v = v + 0.5 * dt * k2v, acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v)
        k4x, k4v = v + dt * k3v, acc(x + dt * k3x, v + dt * k3v)
        x += dt * (k1x + 2 * k2x + 2 * k3x + k4x) / 6
        v += dt * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
        f_max, x_max = max(f_max, k * x + c * v), max(x_max, x)
    return f_max, x_max


@pytest.mark.parametrize(
    ("v0", "k", "zeta", "g"),
    [
        (1.97, 1931.0, 0.5, G),
        (1.0, 4600.0, 0.3, G),
        (2.5, 3000.0, 0.8, G),  # the force peaks at contact, c·v
        (0.05, 3000.0, 0.6, G),  # a force minimum first, the peak from the weight's overshoot
        (1.5, 2000.0, 0.5, 0.0),
    ],
)
def test_closed_form_drop_matches_integration(v0: float, k: float, zeta: float, g: float) -> None:
    c = 2.0 * zeta * math.sqrt(k * MASS)
    r = spring_damper_drop(v0, k, c, MASS, g)
    f_num, x_num = _integrate(v0, k, c, MASS, g)
    assert r.peak_force_n == pytest.approx(f_num, rel=2e-4)
    assert r.max_compression_m == pytest.approx(x_num, rel=2e-4)
    assert r.absorbed_energy_j == pytest.approx(0.5 * MASS * v0 * v0 + MASS * g * x_num, rel=1e-3)


def test_undamped_drop_by_hand() -> None:
    """ζ → 0 without gravity: x_max = v/ω, F_max = m·v·ω, efficiency ½ (a bare spring)."""
    k, v = 2800.0, 2.0
    r = spring_damper_drop(v, k, 1e-6, MASS, 0.0)
    w = math.sqrt(k / MASS)  # 20 rad/s
    assert r.max_compression_m == pytest.approx(v / w, rel=1e-6)
    assert r.peak_force_n == pytest.approx(MASS * v * w, rel=1e-6)
    assert r.efficiency == pytest.approx(0.5, rel=1e-6)
    assert r.max_compression_time_s == pytest.approx(math.pi / 2 / w, rel=1e-6)


def test_drop_rejects_overdamping() -> None:
    with pytest.raises(ValueError, match="damping ratio"):
        spring_damper_drop(1.0, 1000.0, 2.0 * math.sqrt(1000.0 * MASS), MASS)


# --- the fitted contact -------------------------------------------------------------
def test_contact_params_fit() -> None:
    d = GearDesign()
    p = d.contact_params()
    assert isinstance(p, GearParams) and p.legs == 4
    assert p.damping_nspm / (2.0 * math.sqrt(p.stiffness_npm * MASS)) == pytest.approx(0.5)
    assert p.stiffness_npm == pytest.approx(1931.2, abs=0.5)
    r = spring_damper_drop(d.limit_sink_rate_mps(), p.stiffness_npm, p.damping_nspm, MASS)
    assert r.peak_force_n == pytest.approx(3.5 * MASS * G, rel=1e-9)
    assert 0.5 * d.stroke_m < r.max_compression_m < d.stroke_m
    assert d.contact_params(MASS) == p  # the default mass is the shipped vehicle's
    assert load_vehicle_params().mass_kg == MASS
    heavy = d.contact_params(14.0)  # the fit scales with the mass (ω is mass-free)
    assert heavy.stiffness_npm == pytest.approx(2.0 * p.stiffness_npm, rel=1e-9)


@pytest.fixture(scope="module")
def drop_rig() -> Iterator[tuple[bullet_client.BulletClient, int, int]]:
    """The UAV loaded as :class:`~ship_landing_env.sim.world.World` loads it, over a
    static box whose top is z = 0, with the default gear's fitted contact."""
    p = load_vehicle_params()
    with silenced_fds():
        c = bullet_client.BulletClient(connection_mode=pb.DIRECT)
    c.setTimeStep(1.0 / 240.0)
    c.setGravity(0.0, 0.0, -G)
    c.setPhysicsEngineParameter(numSolverIterations=10, deterministicOverlappingPairs=1)
    with silenced_fds((1,)):
        uav = c.loadURDF(
            str(asset_path("vehicles", "tiltrotor.urdf")), flags=pb.URDF_MERGE_FIXED_LINKS
        )
    c.changeDynamics(
        uav, -1, mass=p.mass_kg, localInertiaDiagonal=list(p.inertia_kgm2),
        linearDamping=0.0, angularDamping=0.0, lateralFriction=0.8, restitution=0.0,
    )  # fmt: skip
    k, d = GearDesign().contact_params().per_leg()
    c.changeDynamics(uav, -1, contactStiffness=k, contactDamping=d)
    box = c.createCollisionShape(pb.GEOM_BOX, halfExtents=[5.0, 5.0, 0.5])
    ground = c.createMultiBody(0.0, box, -1, [0.0, 0.0, -0.5])
    c.changeDynamics(ground, -1, lateralFriction=0.8, restitution=0.0)
    yield c, uav, ground
    c.disconnect()


@pytest.mark.parametrize("phase", [0.0, 0.5, 0.99])
def test_pybullet_drop_at_the_limit(
    drop_rig: tuple[bullet_client.BulletClient, int, int], phase: float
) -> None:
    """A level drop at the limit sink rate, the gear ``phase`` of a physics step's travel
    above the deck: the gear load peaks at n·g within 8 % (measured 1–6 % above),
    compresses less than the stroke, never leaves the deck, and settles at m·g/k."""
    c, uav, ground = drop_rig
    d = GearDesign()
    v0, k = d.limit_sink_rate_mps(), d.contact_params().stiffness_npm
    z_gear = -gear_points_body()[0][2]  # body origin above the gear points
    c.resetBasePositionAndOrientation(uav, [0.0, 0.0, z_gear + phase * v0 / 240.0], [0, 0, 0, 1])
    c.resetBaseVelocity(uav, [0.0, 0.0, -v0], [0.0, 0.0, 0.0])
    vz_prev, n_peak, z_min, touched, lost = -v0, 0.0, math.inf, False, 0
    for _ in range(240):
        c.stepSimulation()
        pos, _ = c.getBasePositionAndOrientation(uav)
        vz = c.getBaseVelocity(uav)[0][2]
        n_peak = max(n_peak, ((vz - vz_prev) * 240.0 + G) / G)  # gear load / weight
        vz_prev, z_min = vz, min(z_min, pos[2])
        contact = bool(c.getContactPoints(uav, ground))
        touched |= contact
        lost += touched and not contact
    assert touched and lost == 0
    assert n_peak == pytest.approx(d.limit_load_factor, rel=0.08)
    assert z_gear - z_min < d.stroke_m
    assert z_gear - pos[2] == pytest.approx(MASS * G / k, rel=0.03)


# --- presets ------------------------------------------------------------------------
def test_presets_by_hand() -> None:
    assert set(LANDING_CRITERIA_PRESETS) == {
        "v1_default",
        "gear_limit",
        "part27_limit_drop",
        "part29_limit_drop",
    }
    sink = {k: v.max_sink_rate_mps for k, v in LANDING_CRITERIA_PRESETS.items()}
    assert sink["v1_default"] == 1.5 == LandingCriteria().max_sink_rate_mps
    assert sink["gear_limit"] == pytest.approx(1.97098, abs=1e-5)
    assert sink["part29_limit_drop"] == pytest.approx(math.sqrt(2 * G * 8 * 0.0254), rel=1e-12)
    assert sink["part29_limit_drop"] == pytest.approx(1.99669, abs=1e-5)
    assert sink["part27_limit_drop"] == pytest.approx(2.54529, abs=1e-5)
    for crit in LANDING_CRITERIA_PRESETS.values():
        assert crit.max_miss_distance_m == 1.0
        assert crit.max_tilt_rad == pytest.approx(math.radians(10.0))
    assert landing_criteria_preset("gear_limit") is LANDING_CRITERIA_PRESETS["gear_limit"]


def test_gear_limit_preset_of_a_given_gear() -> None:
    soft = GearDesign(stroke_m=0.05)  # 2·9.81·0.05·1.8 = 1.7658
    crit = landing_criteria_preset("gear_limit", soft)
    assert crit.max_sink_rate_mps == pytest.approx(math.sqrt(1.7658), rel=1e-12)
    assert landing_criteria_preset("part29_limit_drop", soft).max_sink_rate_mps == (
        pytest.approx(1.99669, abs=1e-5)
    )
    with pytest.raises(ValueError, match="gear: must be a GearDesign"):
        landing_criteria_preset("gear_limit", {"stroke_m": 0.05})  # type: ignore[arg-type]
    assert GearDesign().contact_points_body() == gear_points_body()


@pytest.mark.parametrize("bad", ["nope", "", None, 3])
def test_unknown_preset_lists_names(bad: object) -> None:
    with pytest.raises(ValueError, match="gear_limit.*part27_limit_drop.*part29_limit_drop"):
        landing_criteria_preset(bad)  # type: ignore[arg-type]


# --- sink at the gear -------------------------------------------------------------
def test_gear_points_from_the_urdf() -> None:
    pts = gear_points_body()
    assert len(pts) == 4
    dz = 4 * 0.01 * 0.10 / 5.05  # merged COM of the URDF's placeholder masses, 0.79 mm up
    assert {(x, y) for x, y, _ in pts} == {(0.35, 0.3), (0.35, -0.3), (-0.35, 0.3), (-0.35, -0.3)}
    for _, _, z in pts:
        assert z == pytest.approx(-0.39 - dz, abs=1e-12)


def _uav(
    pos: tuple[float, float, float],
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> UavState:
    return UavState(pos, quat, (0.0, 0.0, 0.0), omega, quaternion_to_matrix(quat))


STILL_DECK = deck_pose((0.0, 0.0, 0.0, 0.0, 0.0, 0.0))


def test_pure_translation_is_the_com_sink() -> None:
    uav = _uav((0.2, -0.1, 0.40))
    assert gear_sink_rate(uav, (0.3, -0.2, -1.2), STILL_DECK) == pytest.approx(1.2, abs=1e-12)
    heaving = deck_pose((0.0, 0.0, 0.0, 0.5, 0.0, 0.0))  # deck rising at 0.5 m/s
    assert gear_sink_rate(uav, (0.0, 0.0, -1.2), heaving) == pytest.approx(1.7, abs=1e-12)


def test_rolling_uav_sinks_faster_at_the_down_going_leg() -> None:
    """Level UAV rolling at p = 1 rad/s (world x): the starboard legs (y = −0.3) move
    down at 0.3 m/s on top of the 1 m/s sink, the port legs up."""
    uav = _uav((0.0, 0.0, 0.40), omega=(1.0, 0.0, 0.0))
    assert gear_sink_rate(uav, (0.0, 0.0, -1.0), STILL_DECK) == pytest.approx(1.3, abs=1e-12)
    port = [p for p in gear_points_body() if p[1] > 0]
    assert gear_sink_rate(uav, (0.0, 0.0, -1.0), STILL_DECK, port) == pytest.approx(0.7)
    # the rate before the contact substep, when given, replaces the state's
    still = gear_sink_rate(uav, (0.0, 0.0, -1.0), STILL_DECK, angular_velocity_before=(0, 0, 0))
    assert still == pytest.approx(1.0, abs=1e-12)


def test_banked_uav_lever_arm() -> None:
    """Banked 10° about x and rolling at p: the lever arm R·r of a starboard leg has
    y = −0.3·cos 10° + z·sin 10°…; its vertical velocity is p·(R·r)_y."""
    phi, p = math.radians(10.0), 0.8
    quat = (math.sin(phi / 2), 0.0, 0.0, math.cos(phi / 2))
    uav = _uav((0.0, 0.0, 0.5), quat, (p, 0.0, 0.0))
    z = -0.39 - 4 * 0.01 * 0.10 / 5.05
    worst = max(
        -p * (math.cos(phi) * y - math.sin(phi) * z) for y in (0.3, -0.3)
    )  # (R·r)_y = cos φ·y − sin φ·z
    assert gear_sink_rate(uav, (0.0, 0.0, 0.0), STILL_DECK) == pytest.approx(worst, abs=1e-12)


def test_deck_rotation_counted() -> None:
    """UAV hovering over a level deck pitching at q = 0.5 rad/s about the pad: the deck
    under the rear legs (x = −0.35) rises at 0.175 m/s, under the front legs falls."""
    deck = deck_pose((0.0, 0.0, 0.0, 0.0, 0.5, 0.0))  # the pad is the centre of rotation
    assert deck.velocity == pytest.approx((0.0, 0.0, 0.0))
    uav = _uav((0.0, 0.0, 0.40))
    assert gear_sink_rate(uav, (0.0, 0.0, 0.0), deck) == pytest.approx(0.175, abs=1e-12)
    front = [p for p in gear_points_body() if p[0] > 0]
    assert gear_sink_rate(uav, (0.0, 0.0, 0.0), deck, front) == pytest.approx(-0.175, abs=1e-12)


def test_tilted_deck_normal() -> None:
    """A deck rolled 5°: a purely vertical sink v projects to v·cos 5° on its normal."""
    deck = deck_pose((0.0, 0.0, math.radians(5.0), 0.0, 0.0, 0.0))
    assert isinstance(deck, DeckPose)
    sink = gear_sink_rate(_uav((0.0, 0.0, 0.4)), (0.0, 0.0, -1.0), deck)
    assert sink == pytest.approx(math.cos(math.radians(5.0)), abs=1e-12)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.cross(a, b)


def test_against_a_vector_implementation() -> None:
    """Random attitudes, rates and deck states against numpy: max over the points of
    −(v + ω × R·r − v_pad − ω_d × (x + R·r − x_pad))·n."""
    rng = np.random.default_rng(7)
    pts = np.array(gear_points_body())
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        quat = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
        omega = tuple(float(w) for w in rng.normal(size=3))
        pos = tuple(float(c) for c in rng.normal(size=3))
        vel = tuple(float(c) for c in rng.normal(size=3))
        state = tuple(float(c) for c in rng.normal(scale=0.2, size=6))
        deck = deck_pose(state, (float(rng.uniform(-20, 20)), float(rng.uniform(-5, 5))))
        uav = _uav(pos, quat, omega)  # type: ignore[arg-type]
        rot = np.array(uav.rotation).reshape(3, 3)
        n = np.array(deck.rotation).reshape(3, 3)[:, 2]
        lever = pts @ rot.T
        u = np.array(vel) + _cross(np.array(omega), lever)
        e = np.array(pos) + lever - np.array(deck.position)
        d = np.array(deck.velocity) + _cross(np.array(deck.angular_velocity), e)
        want = float(np.max(-((u - d) @ n)))
        assert gear_sink_rate(uav, vel, deck) == pytest.approx(want, abs=1e-12)


def test_empty_points_rejected() -> None:
    with pytest.raises(ValueError, match="gear_points"):
        gear_sink_rate(_uav((0.0, 0.0, 0.4)), (0.0, 0.0, -1.0), STILL_DECK, [])
