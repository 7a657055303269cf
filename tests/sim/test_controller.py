"""The inner controller flies the tilt-rotor and uses nacelle tilt as an actuator."""

from __future__ import annotations

import math

import pytest

from ship_landing_env.deck.kinematics import deck_pose
from ship_landing_env.sim.controller import MIXERS, InnerController
from ship_landing_env.sim.vehicle import body_drag, load_vehicle_params
from ship_landing_env.sim.world import World


def fly(vel_cmds, yaw_rate: float = 0.0, steps: int = 240, mixer: str = "clip"):
    """Fly 30 Hz control steps far above a still deck; return per-step records."""
    params = load_vehicle_params()
    world, ctl = World(params), InnerController(params, mixer=mixer)
    try:
        world.set_deck(deck_pose((-50.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
        world.reset_uav((0.0, 0.0, 20.0), 0.0)
        out = []
        for i in range(steps):
            s = world.uav_state()
            r, w, v = s.rotation, s.angular_velocity, s.velocity
            att = (math.atan2(r[7], r[8]), -math.asin(r[6]), math.atan2(r[3], r[0]))
            rates = tuple(r[j] * w[0] + r[3 + j] * w[1] + r[6 + j] * w[2] for j in range(3))
            vb = tuple(r[j] * v[0] + r[3 + j] * v[1] + r[6 + j] * v[2] for j in range(3))
            speeds, tilt = ctl.command(
                vel_cmds(i), yaw_rate, v, (0.0, 0.0, 0.0), 0.0, att, rates, world.tilt
            )
            world.step(speeds, tilt, body_drag(vb, params), 8, None)
            out.append((s.position, v, att, world.tilt))
        return out
    finally:
        world.close()


@pytest.mark.parametrize("mixer", MIXERS)
def test_hover_holds_position(mixer: str) -> None:
    rec = fly(lambda i: (0.0, 0.0, 0.0), steps=120, mixer=mixer)
    pos = rec[-1][0]
    assert abs(pos[0]) < 0.01 and abs(pos[1]) < 0.01 and abs(pos[2] - 20.0) < 0.05


@pytest.mark.parametrize("mixer", MIXERS)
def test_forward_speed_change_by_nacelle_tilt_with_level_fuselage(mixer: str) -> None:
    rec = fly(lambda i: (2.0, 0.0, 0.0) if i >= 30 else (0.0, 0.0, 0.0), mixer=mixer)
    assert rec[-1][1][0] == pytest.approx(2.0, abs=0.1)  # reached the commanded speed
    max_pitch = max(abs(att[1]) for _, _, att, _ in rec)
    max_tilt = max(tilt for *_, tilt in rec)
    assert math.degrees(max_pitch) < 2.0  # fuselage stays level ...
    assert math.degrees(max_tilt) > 5.0  # ... because the nacelles tilted


@pytest.mark.parametrize("mixer", MIXERS)
def test_climb_lateral_and_yaw_tracking(mixer: str) -> None:
    # the priority mixer's yaw authority is smaller (yaw_thrust_share) but enough
    rec = fly(lambda i: (0.0, 1.0, 0.5), yaw_rate=0.3, steps=150, mixer=mixer)
    _, v, att, _ = rec[-1]
    assert v[2] == pytest.approx(0.5, abs=0.1)
    assert math.hypot(v[0], v[1]) == pytest.approx(1.0, abs=0.15)
    yaws = [a[2] for *_, a, _ in rec]
    assert (yaws[-1] - yaws[-31]) / 1.0 == pytest.approx(0.3, abs=0.05)
