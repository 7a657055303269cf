"""Vehicle parameters and the one-function physical effects."""

from __future__ import annotations

import dataclasses
import math

import pybullet as pb
import pytest

from ship_landing_env.sim.vehicle import (
    body_drag,
    load_vehicle_params,
    motor_lag,
    rotor_wrench,
    tilt_servo,
)
from ship_landing_env.sim.world import World


@pytest.fixture(scope="module")
def params():
    return load_vehicle_params()


def test_yaml_is_read_by_key_into_a_frozen_dataclass(params) -> None:
    assert params.mass_kg == pytest.approx(7.0)
    assert len(params.rotor_positions_m) == len(params.rotor_spin) == 4
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.mass_kg = 1.0  # type: ignore[misc]
    assert 1.5 < 4 * params.max_thrust_n / (params.mass_kg * 9.81) < 3.0  # thrust/weight


def test_pybullet_body_carries_the_yaml_mass_and_inertia(params) -> None:
    world = World(params)
    try:
        info = pb.getDynamicsInfo(world.uav, -1, physicsClientId=world.cid)
        assert info[0] == pytest.approx(params.mass_kg)
        assert info[2] == pytest.approx(params.inertia_kgm2)
        assert pb.getNumJoints(world.uav, physicsClientId=world.cid) == 0  # one rigid body
    finally:
        world.close()


def test_invalid_parameter_is_named(params) -> None:
    with pytest.raises(ValueError, match="motor_time_constant_s"):
        dataclasses.replace(params, motor_time_constant_s=-1.0)


def test_motor_lag_is_first_order(params) -> None:
    dt, tau = 1 / 240, params.motor_time_constant_s
    alpha = 1 - math.exp(-dt / tau)
    w = [0.0]
    for _ in range(round(tau / dt)):
        w = motor_lag(w, [100.0], alpha)
    assert w[0] == pytest.approx(100 * (1 - math.exp(-1)), rel=1e-6)


def test_tilt_servo_rate_limit_and_range(params) -> None:
    lo, hi = params.tilt_range_rad
    a, dt = 0.0, 1 / 240
    a = tilt_servo(a, 1.5, dt, params.tilt_time_constant_s, params.tilt_rate_limit_radps, lo, hi)
    assert a == pytest.approx(params.tilt_rate_limit_radps * dt)  # rate-limited
    for _ in range(2000):
        a = tilt_servo(
            a, 10.0, dt, params.tilt_time_constant_s, params.tilt_rate_limit_radps, lo, hi
        )
    assert a == pytest.approx(hi)  # end stop


def test_rotor_wrench_hover_and_tilt(params) -> None:
    w = params.hover_rotor_speed_radps
    fx, fy, fz, tx, ty, tz = rotor_wrench([w] * 4, 0.0, params)
    assert fz == pytest.approx(params.mass_kg * 9.81)
    assert max(abs(fx), abs(fy), abs(tx), abs(ty), abs(tz)) < 1e-9
    fx, _, fz, _, _, _ = rotor_wrench([w] * 4, math.radians(20), params)
    assert math.degrees(math.atan2(fx, fz)) == pytest.approx(20.0)


def test_reaction_torque_sign(params) -> None:
    # speeding up the counter-clockwise rotors yaws the body clockwise (−z)
    w = params.hover_rotor_speed_radps
    speeds = [w * (1.1 if s > 0 else 1.0) for s in params.rotor_spin]
    assert rotor_wrench(speeds, 0.0, params)[5] < 0


def test_body_drag_opposes_velocity(params) -> None:
    f = body_drag((2.0, -1.0, 3.0), params)
    assert f[0] < 0 < f[1] and f[2] < 0
    assert body_drag((0.0, 0.0, 0.0), params) == (0.0, 0.0, 0.0)


def test_closed_form_held_command_matches_stepwise(params) -> None:
    from ship_landing_env.sim.vehicle import (
        motor_speeds_after,
        rotor_sums_held,
        wrench_from_sums,
    )

    alpha = 1 - math.exp(-(1 / 240) / params.motor_time_constant_s)
    w0, cmd, tilt = [400.0, 420.0, 380.0, 450.0], [430.0, 410.0, 440.0, 390.0], 0.2
    sums = rotor_sums_held(w0, cmd, alpha, 8, params)
    w = w0
    for k in range(8):
        w = motor_lag(w, cmd, alpha)
        assert wrench_from_sums(sums[k], tilt) == pytest.approx(rotor_wrench(w, tilt, params))
    assert motor_speeds_after(w0, cmd, alpha, 8) == pytest.approx(w)


@pytest.mark.parametrize("tilt_command", [0.05, 1.0, -3.0, 9.0])  # in range, slewing, at a stop
def test_world_step_applies_the_servo_and_wrench_of_the_vehicle_functions(
    params, monkeypatch: pytest.MonkeyPatch, tilt_command: float
) -> None:
    """``World.step`` inlines :func:`tilt_servo` and :func:`wrench_from_sums` per substep:
    every force and torque it hands PyBullet are the functions' floats, bit for bit."""
    from ship_landing_env.sim.vehicle import rotor_sums_held, wrench_from_sums

    world = World(params)
    world.reset_uav((0.0, 0.0, 30.0), 0.0)
    world.tilt, world.rotor_speeds = 0.1, [400.0, 420.0, 380.0, 450.0]
    cmd, drag = [430.0, 410.0, 440.0, 390.0], (0.3, -0.0, -0.7)
    sums = rotor_sums_held(world.rotor_speeds, cmd, world._motor_alpha, 8, params)
    forces: list[tuple[float, ...]] = []
    torques: list[tuple[float, ...]] = []
    force, torque = pb.applyExternalForce, pb.applyExternalTorque
    monkeypatch.setattr(pb, "applyExternalForce", lambda *a: (forces.append(a[2]), force(*a)))
    monkeypatch.setattr(pb, "applyExternalTorque", lambda *a: (torques.append(a[2]), torque(*a)))
    world.step(cmd, tilt_command, drag, 8, None)
    tilt, lo, hi = 0.1, *params.tilt_range_rad
    for k in range(8):
        tilt = tilt_servo(
            tilt, tilt_command, world.dt, params.tilt_time_constant_s,
            params.tilt_rate_limit_radps, lo, hi,
        )  # fmt: skip
        fx, fy, fz, tx, ty, tz = wrench_from_sums(sums[k], tilt)
        assert forces[k] == (fx + drag[0], fy + drag[1], fz + drag[2])
        assert math.copysign(1.0, forces[k][1]) == 1.0  # 0.0 + -0.0 is +0.0, as before
        assert torques[k] == (tx, ty, tz)
    assert world.tilt == tilt
    world.close()
