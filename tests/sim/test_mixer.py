"""Rotor mixers: ``"clip"`` is the first release's law bit for bit; ``"priority"``
keeps total thrust and roll/pitch and gives up yaw when rotors saturate."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import pytest

import ship_landing_env  # noqa: F401  (registers the environments)
from ship_landing_env.sim.controller import MIXERS, ControllerGains, InnerController
from ship_landing_env.sim.vehicle import load_vehicle_params, rotor_wrench

PARAMS = load_vehicle_params()
T_MAX = PARAMS.max_thrust_n
HOVER_N = PARAMS.mass_kg * 9.81

# --- "clip": reference outputs recorded with the code before the mixer option -------
# InnerController.command(vel_cmd, yaw_rate_cmd, vel, deck_vel, deck_accel_z, attitude,
# rates, tilt) -> (rotor speeds, tilt command)
CLIP_COMMAND_PINS = [
    (
        ((0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0),
         (0.0, 0.0, 0.0), 0.0),
        ([524.0992272461391, 524.099227246139, 524.0992272461388, 524.099227246139], 0.0),
    ),
    (
        ((1.0, -0.5, 0.3), 0.5, (0.2, 0.1, -0.4), (1.5, 0.2, 0.3), 0.8, (0.05, -0.03, 1.2),
         (0.1, -0.2, 0.05), 0.2),
        ([0.0, 800.0, 800.0, 0.0], 0.05699113259593855),
    ),
    (
        ((0.0, 0.0, 0.0), -0.5, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0),
         (0.0, 0.0, 0.4), 0.1),
        ([800.0, 0.0, 0.0, 800.0], 0.0),
    ),
    (
        ((3.0, 3.0, 2.0), 0.5, (-1.0, 0.5, -2.0), (0.0, 0.0, 1.3), 3.0, (-0.3, 0.3, -2.0),
         (1.0, -1.0, -0.5), 0.5),
        ([0.0, 800.0, 800.0, 0.0], -0.17453292519943295),
    ),
    (
        ((0.5, -0.2, 0.3), 0.1, (0.2, 0.1, -0.1), (0.4, 0.2, 0.3), 0.8, (0.05, -0.03, 1.2),
         (0.1, -0.2, 0.05), 0.2),
        ([502.02097635534403, 637.3987326296207, 640.1607765953244, 508.4982367198145],
         0.02063770240692259),
    ),
    (
        ((0.0, 0.0, 1.0), 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2.0, (0.1, -0.1, 0.0),
         (0.0, 0.0, 0.0), 0.3),
        ([747.988999756756, 474.1590388529089, 412.4454105418433, 757.7934967385119], 0.0),
    ),
]  # fmt: skip

# (force, τx, τy, τz, tilt) -> rotor speeds of the clipping mixer
CLIP_MIX_PINS = [
    ((68.67, 0.5, -0.3, 4.0, 0.3), [0.0, 800.0, 800.0, 0.0]),
    ((150.0, -2.0, 1.0, -3.0, 0.0), [800.0, 0.0, 0.0, 800.0]),
    (
        (60.0, 0.0, 0.0, 0.0, -0.17),
        [480.4632863021473, 480.4632863021472, 499.15431533318514, 499.1543153331853],
    ),
    (
        (68.67, 0.5, -0.3, 0.8, 0.3),
        [264.7649130808873, 722.9149226304686, 694.8155596658446, 152.46276098015937],
    ),
    ((140.0, 2.0, -1.0, 0.3, 0.1), [686.3909677265507, 800.0, 800.0, 632.2842699173194]),
    ((20.0, 0.0, 0.0, 0.6, 0.0), [0.0, 479.58315233127195, 479.58315233127195, 0.0]),
]


def _same(got: list[float], pinned: list[float]) -> bool:
    """Equal to 1e-12 relative: the pins' last bits come from the allocation matrix's
    pseudo-inverse (LAPACK), whose last bits depend on the CPU's BLAS kernel (on an
    AVX2-only AMD EPYC they differ from the recorded ones by ≤ 5e-13 rad/s). The
    bit-for-bit check of the whole v0 stream is tests/envs/test_v0_frozen.py."""
    return got == pytest.approx(pinned, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("ctl", [InnerController(PARAMS), InnerController(PARAMS, mixer="clip")])
def test_clip_mixer_reproduces_the_first_release_exactly(ctl: InnerController) -> None:
    assert ctl.mixer == "clip"  # the default
    for args, (speeds_pin, tilt_pin) in CLIP_COMMAND_PINS:
        speeds, tilt = ctl.command(*args)
        assert _same(speeds, speeds_pin) and tilt == tilt_pin
    for demand, expected_speeds in CLIP_MIX_PINS:
        assert _same(ctl._mix_rotors(*demand), expected_speeds)


def test_mixer_is_checked() -> None:
    assert MIXERS == ("clip", "priority")
    for bad in ("Priority", "", None, 1, ["clip"]):
        with pytest.raises(ValueError, match="mixer: must be one of"):
            InnerController(PARAMS, mixer=bad)  # type: ignore[arg-type]


# --- "priority": what the rotors deliver ------------------------------------------------
def delivered(speeds: list[float], tilt: float) -> tuple[float, float, float, float]:
    """Σ thrust and body torques (τx, τy, τz) of the rotor speeds."""
    _, _, _, tx, ty, tz = rotor_wrench(speeds, tilt, PARAMS)
    return sum(PARAMS.thrust_coefficient * w * w for w in speeds), tx, ty, tz


def thrusts(speeds: list[float]) -> list[float]:
    return [PARAMS.thrust_coefficient * w * w for w in speeds]


@pytest.mark.parametrize("tilt", [0.0, 0.3, math.radians(-10.0)])
@pytest.mark.parametrize("yaw", [50.0, -50.0])
@pytest.mark.parametrize("roll_pitch", [(0.0, 0.0), (0.8, -0.5), (-1.5, 1.2)])
def test_priority_mixer_gives_up_yaw_and_keeps_thrust_and_roll_pitch(
    tilt: float, yaw: float, roll_pitch: tuple[float, float]
) -> None:
    ctl = InnerController(PARAMS, mixer="priority")
    force, (tx, ty) = 1.1 * HOVER_N, roll_pitch
    speeds = ctl._mix_priority(force, tx, ty, yaw, tilt)
    assert all(0.0 <= t <= T_MAX * (1 + 1e-12) for t in thrusts(speeds))
    total, ox, oy, oz = delivered(speeds, tilt)
    assert total == pytest.approx(force, rel=1e-9)
    assert ox == pytest.approx(tx, abs=1e-9) and oy == pytest.approx(ty, abs=1e-9)
    assert 0.0 < oz / yaw < 0.05  # same sign, far less
    # ... and as much yaw as the yaw share of each rotor's collective allows
    col = force / 4
    assert abs(oz) > 0.5 * ControllerGains().yaw_thrust_share * col * 4 * PARAMS.torque_to_thrust_m
    # the clipping mixer misses total thrust or roll/pitch on the same demand
    clip = delivered(ctl._mix_rotors(force, tx, ty, yaw, tilt), tilt)
    assert abs(clip[0] - force) > 0.05 * force or abs(clip[1] - tx) > 0.1 or abs(clip[2] - ty) > 0.1


def test_priority_mixer_scales_roll_pitch_after_yaw_and_collective_last() -> None:
    ctl = InnerController(PARAMS, mixer="priority")
    # roll/pitch alone do not fit: total thrust kept, roll/pitch scaled (direction kept), no yaw
    force, tx, ty = 1.5 * HOVER_N, 40.0, -25.0
    speeds = ctl._mix_priority(force, tx, ty, 5.0, 0.2)
    ts = thrusts(speeds)
    assert all(0.0 <= t <= T_MAX * (1 + 1e-12) for t in ts)
    assert min(ts) < 1e-9 or max(ts) > T_MAX * (1 - 1e-9)  # at a limit
    total, ox, oy, oz = delivered(speeds, 0.2)
    assert total == pytest.approx(force, rel=1e-9)
    assert 0.0 < ox / tx < 1.0 and ox / tx == pytest.approx(oy / ty, rel=1e-9)
    assert oz == pytest.approx(0.0, abs=1e-9)
    # the collective alone does not fit: shifted down to full thrust, nothing else
    speeds = ctl._mix_priority(5.0 * T_MAX, 1.0, 1.0, 1.0, 0.0)
    assert speeds == pytest.approx([PARAMS.max_rotor_speed_radps] * 4, rel=1e-12)
    assert all(t <= T_MAX for t in thrusts(speeds))


def test_without_the_yaw_share_cap_yaw_takes_all_the_headroom() -> None:
    capped = InnerController(PARAMS, mixer="priority")
    full = InnerController(PARAMS, ControllerGains(yaw_thrust_share=math.inf), mixer="priority")
    speeds = full._mix_priority(HOVER_N, 0.3, -0.2, 50.0, 0.1)
    ts = thrusts(speeds)
    assert min(ts) == pytest.approx(0.0, abs=1e-9)  # one rotor at idle: headroom used up
    total, ox, oy, oz = delivered(speeds, 0.1)
    assert total == pytest.approx(HOVER_N, rel=1e-9)
    assert ox == pytest.approx(0.3, abs=1e-9) and oy == pytest.approx(-0.2, abs=1e-9)
    assert oz > 2.5 * delivered(capped._mix_priority(HOVER_N, 0.3, -0.2, 50.0, 0.1), 0.1)[3]


@pytest.mark.parametrize(
    "demand",
    [(HOVER_N, 0.0, 0.0, 0.0, 0.0), (HOVER_N, 0.4, -0.3, 0.2, 0.3), (60.0, -0.2, 0.1, -0.1, -0.1)],
)
def test_priority_mixer_equals_the_clip_mixer_when_nothing_saturates(demand: tuple) -> None:
    ctl = InnerController(PARAMS, mixer="priority")
    assert ctl._mix_priority(*demand) == pytest.approx(ctl._mix_rotors(*demand), rel=1e-12)


# --- the physics: alternating full yaw-rate commands from hover ----------------------------
def height_loss_under_alternating_yaw(mixer: str, seed: int, period: int = 1) -> float:
    """Worst loss of true height over the pad (m) during 64 steps of action
    ``[0, 0, 0, ±1]`` (sign switched every ``period`` steps), after 1 s of hover."""
    env = gym.make("ShipLanding/Landing-v0", forecaster=None, sea="sea_state_5_paper")
    try:
        env.reset(seed=seed)
        u: Any = env.unwrapped
        u.controller = InnerController(u.params, mixer=mixer)

        def height() -> float:
            return u.world.uav_state().position[2] - u.deck.position[2]

        for _ in range(30):
            env.step([0.0, 0.0, 0.0, 0.0])
        h0 = lowest = height()
        for i in range(64):
            sign = 1.0 if (i // period) % 2 == 0 else -1.0
            _, _, terminated, truncated, _ = env.step([0.0, 0.0, 0.0, sign])
            lowest = min(lowest, height())
            if terminated or truncated:
                break
        return h0 - lowest
    finally:
        env.close()


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_alternating_yaw_costs_little_height_with_the_priority_mixer(seed: int) -> None:
    # sign switched every step: the harshest (measured over periods 1, 2, 3, 5, 10, 32, 64)
    priority = height_loss_under_alternating_yaw("priority", seed)
    clip = height_loss_under_alternating_yaw("clip", seed)
    assert priority < 0.5
    assert clip > 3.0 and clip > 10 * priority  # the first release's mixer: 6-9 m
