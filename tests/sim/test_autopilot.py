"""The -v2 autopilot: PI velocity loops with anti-windup and feed-forward over the
InnerController's allocation."""

from __future__ import annotations

import math

import pytest

from ship_landing_env.deck.kinematics import deck_pose
from ship_landing_env.sim.autopilot import AutopilotController, AutopilotGains
from ship_landing_env.sim.controller import ControllerGains, InnerController
from ship_landing_env.sim.vehicle import body_drag, load_vehicle_params
from ship_landing_env.sim.world import World

PARAMS = load_vehicle_params()
DT = 1.0 / 30.0
LEVEL = (0.0, 0.0, 0.0)
ZERO = (0.0, 0.0, 0.0)


def point_mass(ctl, disturbance, vel_cmd, steps, v0=ZERO):
    """A double integrator ``v̇ = a_demand + d`` under the velocity law at 30 Hz (exact
    zero-order hold); returns the velocity after every step."""
    v, out = list(v0), []
    for k in range(steps):
        a = ctl.acceleration(vel_cmd(k), tuple(v), ZERO, 0.0, LEVEL, (0.0, 0.0, 0.0), DT)
        d = disturbance(k)
        v = [v[i] + (a[i] + d[i]) * DT for i in range(3)]
        out.append(tuple(v))
    return out


def test_pi_removes_the_steady_error_that_p_only_leaves() -> None:
    d = (0.6, -0.4, 2.0)  # m/s²: a wind-like constant force per unit mass
    pi = AutopilotController(PARAMS)
    p_only = AutopilotController(PARAMS, AutopilotGains(z_velocity_i=0.0, xy_velocity_i=0.0))
    for ctl, name in ((pi, "pi"), (p_only, "p")):
        v = point_mass(ctl, lambda k: d, lambda k: ZERO, 30 * 40)[-1]
        if name == "pi":
            assert max(abs(x) for x in v) < 1e-3
            # the integrals converge to −d: they carry the disturbance
            assert ctl.integral == pytest.approx([-x for x in d], abs=1e-3)
        else:  # e = d / K_p
            assert v[0] == pytest.approx(d[0] / 1.8, rel=1e-3)
            assert v[1] == pytest.approx(d[1] / 1.8, rel=1e-3)
            assert v[2] == pytest.approx(d[2] / 4.0, rel=1e-3)


def test_vertical_conditional_integration_bounds_the_overshoot() -> None:
    """A downdraft beyond the climb limit for 10 s, then gone: the integral must not
    have wound up, so the recovery barely overshoots."""
    ctl = AutopilotController(PARAMS)
    climb = ctl.inner.gains.max_climb_accel_mps2

    def d(k):
        return (0.0, 0.0, -(climb + 2.0) if k < 300 else 0.0)

    v = point_mass(ctl, d, lambda k: ZERO, 600)
    assert v[299][2] == pytest.approx(-2.0 * 10.0, abs=1.5)  # saturated: sinking at 2 m/s²
    assert abs(ctl.integral[2]) < 0.1  # frozen while saturated
    overshoot = max(x[2] for x in v[300:])
    assert 0.0 < overshoot < 0.3
    assert abs(v[-1][2]) < 0.01
    # the same PI with only the clamp winds up to it and overshoots 5x more
    assert naive_overshoot(4.0, 2.0, -5.0, climb, 5.0, -(climb + 2.0)) > 5.0 * overshoot


def naive_overshoot(kp, ki, lo, hi, i_max, d, steps=300):
    """Overshoot of a PI velocity loop whose integral is only clamped to ±i_max (no
    conditional integration, no tracking), disturbance ``d`` for ``steps`` then 0."""
    v, i, peak = 0.0, 0.0, -math.inf
    for k in range(2 * steps):
        e = -v
        a = min(max(kp * e + i, lo), hi)
        i = min(max(i + ki * e * DT, -i_max), i_max)
        v += (a + (d if k < steps else 0.0)) * DT
        if k >= steps:
            peak = max(peak, v if d < 0 else -v)
    return peak


def test_integrals_stay_clamped_and_horizontal_tracking_unwinds() -> None:
    g = AutopilotGains()
    ctl = AutopilotController(PARAMS, g)
    a_max = ctl.inner.gains.max_horizontal_accel_mps2

    def d(k):
        return (-(a_max + 1.0) if k < 300 else 0.0, 0.0, 0.0)

    v = point_mass(ctl, d, lambda k: ZERO, 900)
    assert ctl.saturated is False
    overshoot = max(x[0] for x in v[300:])
    assert overshoot < 0.1  # the tracking back-calculation left nothing to unwind
    assert naive_overshoot(1.8, 0.4, -a_max, a_max, 3.0, -(a_max + 1.0)) > 1.0
    assert abs(v[-1][0]) < 0.05
    # a plain integrator would sit at the 3 m/s² clamp after the saturation: check the clamp
    free = AutopilotController(PARAMS, AutopilotGains(xy_integral_limit_mps2=0.5))
    point_mass(free, lambda k: (-10.0, 0.0, 0.0), lambda k: ZERO, 600)
    assert math.hypot(free.integral[0], free.integral[1]) <= 0.5 + 1e-12


def test_tracking_antiwindup_reduces_the_overshoot_of_an_unclamped_integral() -> None:
    """With the integral clamp out of the way, back-calculation alone keeps the integral
    near the value that just unsaturates the output."""
    big = AutopilotGains(xy_integral_limit_mps2=20.0)
    ctl = AutopilotController(PARAMS, big)
    a_max = ctl.inner.gains.max_horizontal_accel_mps2
    point_mass(ctl, lambda k: (-(a_max + 1.0), 0.0, 0.0), lambda k: ZERO, 300)
    # tracking drives e − k_t·(a − a_max) towards 0 (I → a_max − K_p·e/2 with k_t = 2/K_p,
    # time constant 1/(K_i·k_t) = 2.25 s): the integral turns to unwind the output, where a
    # plain one would have reached K_i·∫e dt = 0.4·½·10 m/s·10 s = +20 m/s²
    assert -6.0 < ctl.integral[0] < 0.0
    assert ctl.saturated
    v = point_mass(ctl, lambda k: ZERO, lambda k: ZERO, 300, v0=(-10.0, 0.0, 0.0))
    assert max(x[0] for x in v) < 0.5


def test_pad_acceleration_is_feed_forward_and_velocity_error_is_relative() -> None:
    ctl = AutopilotController(PARAMS, AutopilotGains(drag_feedforward=False))
    a = ctl.acceleration((0.0, 0.0, -0.5), (0.0, 0.0, 0.0), (0.0, 0.0, 1.3), 0.7, LEVEL, None, DT)
    # the pad's velocity cancels out of the relative error: K_p·(−0.5) + a_pad
    assert a == pytest.approx((0.0, 0.0, 4.0 * -0.5 + 0.7))


def test_drag_feedforward_against_hand_computed_values() -> None:
    ctl = AutopilotController(PARAMS, AutopilotGains(xy_velocity_i=0.0, z_velocity_i=0.0))
    # air moving +x at 10 m/s over a level UAV pushes it +x: F = ½ρ(CdA)_x·10²
    f = 0.5 * PARAMS.air_density_kgpm3 * PARAMS.drag_area_m2[0] * 100.0
    a = ctl.acceleration(ZERO, ZERO, ZERO, 0.0, LEVEL, (10.0, 0.0, 0.0), DT)
    assert a == pytest.approx((-f / PARAMS.mass_kg, 0.0, 0.0))
    # yawed 90°: the world x air is along body −y, the lateral drag area applies
    yawed = (0.0, 0.0, math.pi / 2)
    f_y = 0.5 * PARAMS.air_density_kgpm3 * PARAMS.drag_area_m2[1] * 100.0
    a = ctl.acceleration(ZERO, ZERO, ZERO, 0.0, yawed, (10.0, 0.0, 0.0), DT)
    assert a == pytest.approx((-f_y / PARAMS.mass_kg, 0.0, 0.0), abs=1e-12)
    # None: still air, the UAV's world velocity vel_rel + pad_vel makes the drag
    a = ctl.acceleration(ZERO, (0.0, 0.0, 1.0), ZERO, 0.0, LEVEL, None, DT)
    a_ref = ctl.acceleration(ZERO, (0.0, 0.0, 1.0), ZERO, 0.0, LEVEL, (0.0, 0.0, -1.0), DT)
    fz = 0.5 * PARAMS.air_density_kgpm3 * PARAMS.drag_area_m2[2]
    assert a == pytest.approx(a_ref)
    assert a[2] == pytest.approx(-4.0 + fz / PARAMS.mass_kg)
    a = ctl.acceleration(ZERO, (0.0, 0.0, 0.4), ZERO, 0.0, LEVEL, None, DT)
    b = ctl.acceleration(ZERO, (0.0, 0.0, -0.6), (0.0, 0.0, 1.0), 0.0, LEVEL, None, DT)
    assert a[2] - 4.0 * -0.4 == pytest.approx(b[2] - 4.0 * 0.6)  # same drag: v_world 0.4


def test_the_allocation_is_the_inner_controllers() -> None:
    """Integral off, K_p = k_v = 1.5 everywhere, no drag: exactly InnerController."""
    same = AutopilotGains(
        z_velocity_p=1.5, xy_velocity_p=1.5, z_velocity_i=0.0, xy_velocity_i=0.0,
        drag_feedforward=False,
    )  # fmt: skip
    ap = AutopilotController(PARAMS, same, mixer="priority")
    inner = InnerController(PARAMS, mixer="priority")
    cases = [
        ((1.0, -0.5, 0.3), 0.2, (0.1, 0.2, -0.1), 0.4, (0.02, -0.05, 0.3), (0.1, 0.0, -0.2), 0.1),
        ((5.0, 3.0, -4.0), -1.0, (0.0, 0.0, 0.0), -0.8, (0.0, 0.1, -2.0), (0.0, 0.3, 0.0), 0.3),
    ]
    for vel_cmd, yaw_rate, vel, acc_z, att, rates, tilt in cases:
        got = ap.command(vel_cmd, yaw_rate, vel, ZERO, acc_z, att, rates, tilt, None, DT)
        want = inner.command(vel_cmd, yaw_rate, vel, ZERO, acc_z, att, rates, tilt)
        assert got[1] == want[1]
        assert got[0] == pytest.approx(want[0], rel=1e-12)


def test_reset_zeroes_the_integrals() -> None:
    ctl = AutopilotController(PARAMS)
    point_mass(ctl, lambda k: (1.0, 1.0, 1.0), lambda k: ZERO, 60)
    assert all(abs(i) > 0.1 for i in ctl.integral)
    ctl.reset()
    assert ctl.integral == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("field", "value"),
    [("z_velocity_p", -1.0), ("xy_velocity_i", 50.0), ("z_integral_limit_mps2", math.nan),
     ("drag_feedforward", 1)],
)  # fmt: skip
def test_gains_are_validated(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=f"autopilot.{field}"):
        AutopilotGains(**{field: value})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="gains"):
        AutopilotController(PARAMS, ControllerGains())  # type: ignore[arg-type]


def _hover(ctl, extra_up_n: float, steps: int = 300) -> list[float]:
    """Fly the PyBullet vehicle far above a still deck with an extra constant upward body
    force (translational lift's kind); returns the vertical velocity per step."""
    world = World(PARAMS)
    try:
        world.set_deck(deck_pose((-50.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
        world.reset_uav((0.0, 0.0, 20.0), 0.0)
        out = []
        for _ in range(steps):
            s = world.uav_state()
            r, w, v = s.rotation, s.angular_velocity, s.velocity
            att = (math.atan2(r[7], r[8]), -math.asin(r[6]), math.atan2(r[3], r[0]))
            rates = tuple(r[j] * w[0] + r[3 + j] * w[1] + r[6 + j] * w[2] for j in range(3))
            vb = tuple(r[j] * v[0] + r[3 + j] * v[1] + r[6 + j] * v[2] for j in range(3))
            rates = (rates[0], rates[1], rates[2])
            vb = (vb[0], vb[1], vb[2])
            if isinstance(ctl, AutopilotController):
                speeds, tilt = ctl.command(ZERO, 0.0, v, ZERO, 0.0, att, rates, world.tilt,
                                           (0.0, 0.0, 0.0), DT)  # fmt: skip
            else:
                speeds, tilt = ctl.command(ZERO, 0.0, v, ZERO, 0.0, att, rates, world.tilt)
            fx, fy, fz = body_drag(vb, PARAMS)
            world.step(speeds, tilt, (fx, fy, fz + extra_up_n), 8, None)
            out.append(v[2])
        return out
    finally:
        world.close()


def test_full_vehicle_holds_zero_vertical_velocity_against_a_steady_force() -> None:
    extra = 10.0  # N, about 15 % of the weight
    vz_p = _hover(InnerController(PARAMS, mixer="priority"), extra)
    vz_pi = _hover(AutopilotController(PARAMS), extra)
    # P-only settles where the drag and k_v·e balance it: a clear climb
    assert sum(vz_p[-30:]) / 30 > 0.5
    assert abs(sum(vz_pi[-30:]) / 30) < 0.02
