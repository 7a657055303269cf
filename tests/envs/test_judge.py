"""The touchdown judge: every outcome (constructed and flown), the order of the
checks, the record's geometry on a tilted moving deck with a lever arm, the
near-ship gate, and a lever-arm episode checked against the deck model."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as pb
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from ship_landing_env.deck import CompositeSineDeck, deck_model
from ship_landing_env.deck.kinematics import DeckKinematics, deck_pose
from ship_landing_env.deck.rest import RestCriteria, model_rest_periods, rest_window_ok
from ship_landing_env.envs.base import ShipLandingBase
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.envs.judge import (
    OUTCOMES,
    TouchdownRecord,
    judge_touchdown,
    touchdown_record,
)
from ship_landing_env.sim.world import UavState

LIMITS = LandingCriteria()


# --- constructed touchdowns ------------------------------------------------------


def record(**values: Any) -> TouchdownRecord:
    """A touchdown that passes every check, with ``values`` set on it."""
    rec = TouchdownRecord(
        deck_roll_deg=1.0,
        deck_pitch_deg=0.5,
        pad_vertical_speed_mps=0.2,
        sink_rate_mps=0.8,
        miss_distance_m=0.2,
        tilt_rel_deck_deg=2.0,
        time_s=12.0,
        in_rest_period=True,
    )
    rec.update(values)  # type: ignore[typeddict-item]
    return rec


# each check of the judge, in its order, with values that fail it (default limits)
FAILS: dict[str, tuple[dict[str, Any], bool]] = {
    "crash": ({}, False),  # something besides the gear touched
    "hard_landing": ({"sink_rate_mps": 1.6}, True),
    "tipped": ({"tilt_rel_deck_deg": 10.5}, True),
    "off_pad": ({"miss_distance_m": 1.2}, True),
    "outside_rest_period": ({"in_rest_period": False}, True),
}


def test_outcomes_are_the_documented_ones() -> None:
    assert OUTCOMES == (
        "success",
        "outside_rest_period",
        "hard_landing",
        "off_pad",
        "tipped",
        "crash",
        "out_of_bounds",
        "timeout",
        "bounced",
        "slid_off",
    )
    assert set(TouchdownRecord.__annotations__) == set(record())


@pytest.mark.parametrize("outcome", ["success", *FAILS])
def test_each_outcome_from_a_constructed_touchdown(outcome: str) -> None:
    values, gear_only = FAILS.get(outcome, ({}, True))
    got = judge_touchdown(record(**values), gear_only, LIMITS)
    assert got == outcome and got in OUTCOMES


@pytest.mark.parametrize(
    ("first", "second"), list(itertools.combinations(list(FAILS), 2)), ids="-then-".join
)
def test_the_first_failing_check_wins(first: str, second: str) -> None:
    values = {**FAILS[first][0], **FAILS[second][0]}
    gear_only = FAILS[first][1] and FAILS[second][1]
    assert judge_touchdown(record(**values), gear_only, LIMITS) == first


def test_every_check_failing_is_a_crash_and_gear_only_alone_is_not() -> None:
    worst = {k: v for values, _ in FAILS.values() for k, v in values.items()}
    assert judge_touchdown(record(**worst), False, LIMITS) == "crash"
    assert judge_touchdown(record(**worst), True, LIMITS) == "hard_landing"
    assert judge_touchdown(record(), True, LIMITS) == "success"


def test_limits_are_inclusive_and_read_from_the_criteria() -> None:
    up = math.inf
    at = {"sink_rate_mps": 1.5, "tilt_rel_deck_deg": 10.0, "miss_distance_m": 1.0}
    assert judge_touchdown(record(**at), True, LIMITS) == "success"  # equal is within
    beyond = {
        "sink_rate_mps": ("hard_landing", math.nextafter(1.5, up)),
        "tilt_rel_deck_deg": ("tipped", math.nextafter(10.0, up)),
        "miss_distance_m": ("off_pad", math.nextafter(1.0, up)),
    }
    for key, (outcome, value) in beyond.items():
        assert judge_touchdown(record(**{**at, key: value}), True, LIMITS) == outcome
    # a sink toward the deck of any size below the limit, and a climb away, are fine
    assert judge_touchdown(record(sink_rate_mps=-3.0), True, LIMITS) == "success"
    tight = LandingCriteria(max_sink_rate_mps=0.5, max_miss_distance_m=0.1, max_tilt_rad=0.02)
    rec = record(sink_rate_mps=0.45, miss_distance_m=0.09, tilt_rel_deck_deg=1.1)
    assert judge_touchdown(rec, True, tight) == "success"
    assert judge_touchdown(record(sink_rate_mps=0.55), True, tight) == "hard_landing"
    assert judge_touchdown(record(sink_rate_mps=0.45), True, tight) == "tipped"  # 2° > 1.15°
    rec = record(sink_rate_mps=0.45, tilt_rel_deck_deg=1.1)
    assert judge_touchdown(rec, True, tight) == "off_pad"
    loose = LandingCriteria(max_sink_rate_mps=2.0, max_miss_distance_m=1.5, max_tilt_rad=0.2)
    rec = record(sink_rate_mps=1.9, miss_distance_m=1.4, tilt_rel_deck_deg=11.0)
    assert judge_touchdown(rec, True, loose) == "success"


# --- flown touchdowns (Landing-v0, a few simulated seconds each) --------------------


def steady_sea(heave: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> CompositeSineDeck:
    """A deck that holds [heave, pitch, roll] (one sine each, period ≈ 7 days,
    at its crest: it moves by < 0.01 % over an episode)."""
    w, crest = 1e-5, math.pi / 2
    return sines((heave, w, crest), (pitch, w, crest), (roll, w, crest))


def sines(*channels: tuple[float, float, float]) -> CompositeSineDeck:
    """A deck with one (amplitude, angular frequency, phase) sine per channel."""
    heave, pitch, roll = (np.array([c]) for c in channels)
    return CompositeSineDeck(heave, pitch, roll)


def fly(
    sea: CompositeSineDeck | str,
    offset: tuple[float, float, float],
    action: tuple[float, float, float, float],
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
    bank_deg: float = 0.0,
    lever_arm: tuple[float, float] = (0.0, 0.0),
    track: bool = False,
    seed: int = 0,
    max_steps: int = 150,
) -> tuple[str, TouchdownRecord | None, Any]:
    """Place the UAV at ``offset`` (pad frame) with ``velocity`` (world) and a bank
    of ``bank_deg`` about its x axis, then hold ``action`` (with ``track``: steer
    the x/y entries towards the pad) until the episode ends.

    The env learns of the new state at the end of the first step (its controller
    and near-ship gate run that step on the reset state: hovering level 8–12 m
    up), so every start leaves the gear clear of the deck for that step."""
    env = gym.make(
        "ShipLanding/Landing-v0",
        sea=sea,
        forecaster=None,
        sensor_noise="none",
        lever_arm=lever_arm,
        episode_seconds=max_steps / 30.0,
    )
    env.reset(seed=seed)
    u: Any = env.unwrapped
    r, p = u.deck.rotation, u.deck.position
    pos = tuple(p[i] + sum(r[3 * i + j] * offset[j] for j in range(3)) for i in range(3))
    u.world.reset_uav(pos, 0.0, velocity)
    if bank_deg:
        quat = pb.getQuaternionFromEuler((math.radians(bank_deg), 0.0, 0.0))
        pb.resetBasePositionAndOrientation(u.world.uav, pos, quat, physicsClientId=u.world.cid)
        pb.resetBaseVelocity(u.world.uav, velocity, (0.0, 0.0, 0.0), physicsClientId=u.world.cid)
    info: dict[str, Any] = {}
    for _ in range(max_steps):
        a = np.array(action, dtype=np.float32)
        if track:
            rel, _ = u.true_relative_state()
            a[:2] = np.clip(-0.5 * np.asarray(rel[:2]), -1.0, 1.0)
        _, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    u.final_uav = u.world.uav_state()  # the state the touchdown was judged on
    env.close()
    return info["outcome"], info["touchdown"], u


GENTLE = (0.0, 0.0, -0.25, 0.0)  # 0.5 m/s down relative to the pad


def test_flown_success() -> None:
    outcome, td, _ = fly(steady_sea(), (0.0, 0.0, 1.0), GENTLE)
    assert outcome == "success" and td is not None
    assert 0.3 < td["sink_rate_mps"] < 0.6 and td["miss_distance_m"] < 0.05
    assert td["tilt_rel_deck_deg"] < 1.0 and td["in_rest_period"] is True


def test_flown_hard_landing() -> None:
    # full down command (2 m/s relative to the pad) from 3 m: about 1.8 m/s at contact
    outcome, td, _ = fly(steady_sea(), (0.0, 0.0, 3.0), (0.0, 0.0, -1.0, 0.0))
    assert outcome == "hard_landing" and td is not None
    assert td["sink_rate_mps"] > LIMITS.max_sink_rate_mps + 0.2
    assert td["miss_distance_m"] < 0.05 and td["tilt_rel_deck_deg"] < 1.0


def test_flown_off_pad() -> None:
    outcome, td, _ = fly(steady_sea(), (1.2, -0.9, 1.0), GENTLE)  # 1.5 m from the centre
    assert outcome == "off_pad" and td is not None
    assert td["miss_distance_m"] == pytest.approx(1.5, abs=0.02)
    assert td["sink_rate_mps"] < 1.0 and td["tilt_rel_deck_deg"] < 1.0


def test_flown_tipped() -> None:
    # banked 20° with the low gear 7 cm over the deck, sinking 1 m/s
    outcome, td, _ = fly(steady_sea(), (0.0, 0.0, 0.55), (0.0, 0.0, -0.5, 0.0), (0, 0, -1.0), 20)
    assert outcome == "tipped" and td is not None
    assert 15.0 < td["tilt_rel_deck_deg"] < 20.5
    assert td["sink_rate_mps"] < LIMITS.max_sink_rate_mps and td["miss_distance_m"] < 0.1


def test_flown_outside_rest_period() -> None:
    # the deck holds 4° of roll (limit 3°): a level UAV lands 4° tilted, inside 10°
    outcome, td, _ = fly(steady_sea(roll=math.radians(4.0)), (0.0, 0.0, 1.0), GENTLE)
    assert outcome == "outside_rest_period" and td is not None
    assert td["deck_roll_deg"] == pytest.approx(4.0, abs=1e-3)
    assert td["tilt_rel_deck_deg"] == pytest.approx(4.0, abs=0.5)
    assert td["in_rest_period"] is False and td["miss_distance_m"] < 0.1


def test_flown_crash_into_the_hangar() -> None:
    # 2.5 m over the deck, 4 m short of the hangar's front wall, flying at it at 3 m/s
    outcome, td, _ = fly(steady_sea(), (8.0, 0.0, 2.5), (1.0, 0.0, 0.0, 0.0))
    assert outcome == "crash" and td is not None  # a contact, not a tilt crash
    assert td["miss_distance_m"] > 10.0


# --- the record's geometry ----------------------------------------------------------


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _tilted_moving_deck() -> tuple[CompositeSineDeck, float, tuple[float, float]]:
    """A fast deck (one sine per channel) at a moment when it is pitched, rolled,
    heaving and turning, with the pad far from the centre of rotation."""
    model = sines((0.8, 0.9, 0.3), (0.06, 5.0, 1.0), (0.09, 4.0, -0.5))
    ts = 3.7  # h -0.38 m, θ 2.1°, φ 5.1°; ḣ -0.64 m/s, θ̇ 0.24 rad/s, φ̇ -0.06 rad/s
    m, r = model.motion(ts), model.rates(ts)
    assert abs(m[1]) > 0.03 and abs(m[2]) > 0.08 and np.all(np.abs(r) > 0.05)
    return model, ts, (-18.0, 3.5)


def test_touchdown_geometry_on_a_tilted_moving_deck_with_a_lever_arm() -> None:
    model, ts, arm = _tilted_moving_deck()
    h, th, ph, dh, dth, dph = DeckKinematics(model).state(ts)
    pose = deck_pose((h, th, ph, dh, dth, dph), arm)
    # by hand: R = Ry(θ)·Rx(φ), pad = (0, 0, h) + R·(x, y, 0), ω = θ̇·ŷ + Ry(θ)·φ̇·x̂
    rot = _ry(th) @ _rx(ph)
    pad = np.array([0.0, 0.0, h]) + rot @ np.array([arm[0], arm[1], 0.0])
    omega = np.array([0.0, dth, 0.0]) + _ry(th) @ np.array([dph, 0.0, 0.0])
    v_pad = np.array([0.0, 0.0, dh]) + np.cross(omega, pad - np.array([0.0, 0.0, h]))
    np.testing.assert_allclose(np.reshape(pose.rotation, (3, 3)), rot, atol=1e-12)
    np.testing.assert_allclose(pose.position, pad, atol=1e-12)
    np.testing.assert_allclose(pose.velocity, v_pad, atol=1e-12)
    # the UAV in the deck frame: 0.3 m forward, 0.4 m to starboard, 0.45 m up
    # (miss 0.5 m), rolled 7° against the deck, sinking 1.2 m/s towards it relative
    # to the deck point under it while sliding 0.2 / 0.1 m/s along it
    d = rot @ np.array([0.3, -0.4, 0.45])
    v_point = v_pad + np.cross(omega, d)
    v_before = v_point + rot @ np.array([0.2, 0.1, -1.2])
    u_rot = rot @ _rx(math.radians(7.0))
    uav = UavState(
        tuple(pad + d), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), tuple(u_rot.ravel())
    )
    rest = RestCriteria()
    td = touchdown_record(uav, tuple(v_before), pose, model, ts, 4.25, arm, rest)
    assert set(td) == set(TouchdownRecord.__annotations__)
    assert td["sink_rate_mps"] == pytest.approx(1.2, abs=1e-9)
    assert td["miss_distance_m"] == pytest.approx(0.5, abs=1e-9)
    assert td["tilt_rel_deck_deg"] == pytest.approx(7.0, abs=1e-6)
    assert td["time_s"] == 4.25
    assert td["deck_roll_deg"] == math.degrees(float(model.motion(ts)[2]))
    assert td["deck_pitch_deg"] == math.degrees(float(model.motion(ts)[1]))
    assert td["pad_vertical_speed_mps"] == float(model.pad_vertical_velocity(ts, arm))
    assert td["pad_vertical_speed_mps"] == pytest.approx(v_pad[2], abs=1e-9)
    assert td["in_rest_period"] is rest_window_ok(model, ts, rest, arm)
    assert all(type(v) is float for k, v in td.items() if k != "in_rest_period")
    # relative to the deck point, not to the pad centre: the deck's rotation counts
    td_pad = touchdown_record(uav, tuple(v_pad), pose, model, ts, 4.25, arm, rest)
    expected = -float(np.dot(v_pad - v_point, rot[:, 2]))
    assert td_pad["sink_rate_mps"] == pytest.approx(expected, abs=1e-9)
    assert abs(expected) > 0.03
    # an upside-down UAV on the deck: tilt 180°
    flip = rot @ _rx(math.pi)
    uav_flip = UavState(uav.position, uav.quaternion, (0.0,) * 3, (0.0,) * 3, tuple(flip.ravel()))
    td_flip = touchdown_record(uav_flip, tuple(v_before), pose, model, ts, 4.25, arm, rest)
    assert td_flip["tilt_rel_deck_deg"] == pytest.approx(180.0, abs=1e-6)


def test_touchdown_geometry_holds_for_any_deck_attitude() -> None:
    """The record works in the deck frame whatever its rotation (here with a yaw,
    which the ship model never has: every entry of R is used)."""
    from ship_landing_env.deck.kinematics import DeckPose

    model, ts, arm = _tilted_moving_deck()
    c, s_ = math.cos(0.5), math.sin(0.5)
    rz = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
    rot = rz @ _ry(0.3) @ _rx(-0.4)
    assert np.all(np.abs(rot) > 0.05)
    pad, v_pad, omega = (
        np.array([3.0, -1.0, 0.7]),
        np.array([0.1, -0.2, 0.6]),
        np.array([0.2, -0.3, 0.4]),
    )
    pose = DeckPose(
        tuple(pad), (0.0, 0.0, 0.0, 1.0), tuple(rot.ravel()), tuple(v_pad), tuple(omega)
    )
    d = rot @ np.array([-0.6, 0.8, 0.5])  # miss 1.0 m
    v_before = v_pad + np.cross(omega, d) + rot @ np.array([-0.3, 0.2, -0.9])  # sink 0.9 m/s
    u_rot = rot @ _ry(math.radians(-12.0))
    uav = UavState(
        tuple(pad + d), (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3, tuple(u_rot.ravel())
    )
    td = touchdown_record(uav, tuple(v_before), pose, model, ts, 2.0, arm, RestCriteria())
    assert td["miss_distance_m"] == pytest.approx(1.0, abs=1e-9)
    assert td["sink_rate_mps"] == pytest.approx(0.9, abs=1e-9)
    assert td["tilt_rel_deck_deg"] == pytest.approx(12.0, abs=1e-6)
    for axis in range(3):  # the sink is along the normal: sliding along the deck is not sink
        slide = np.zeros(3)
        slide[axis] = 1.0
        v = v_before + (rot @ slide if axis < 2 else np.zeros(3))
        rec = touchdown_record(uav, tuple(v), pose, model, ts, 2.0, arm, RestCriteria())
        assert rec["sink_rate_mps"] == pytest.approx(0.9, abs=1e-9)
    for axis in range(3):  # a displacement along the normal is no miss; along the deck it is
        along = np.zeros(3)
        along[axis] = 0.25
        pos = pad + d + rot @ along
        moved = UavState(tuple(pos), uav.quaternion, (0.0,) * 3, (0.0,) * 3, uav.rotation)
        rec = touchdown_record(moved, tuple(v_before), pose, model, ts, 2.0, arm, RestCriteria())
        local = np.array([-0.6, 0.8]) + along[:2]
        assert rec["miss_distance_m"] == pytest.approx(float(np.hypot(*local)), abs=1e-9)


def test_tilt_survives_rounding_past_plus_and_minus_one() -> None:
    """UAV axes parallel to the deck normal give a cosine one rounding step past ±1,
    which the record clamps (``acos`` would raise)."""
    model, ts, arm = _tilted_moving_deck()
    rest = RestCriteria()
    for ang in np.linspace(0.01, 1.5, 400):
        pose = deck_pose((0.0, float(ang), float(ang) / 3, 0.0, 0.0, 0.0), arm)
        r = pose.rotation
        cos = r[2] * r[2] + r[5] * r[5] + r[8] * r[8]
        if cos > 1.0:
            break
    else:  # pragma: no cover - the search always finds one
        pytest.fail("no rotation with |n|² > 1 in floating point")
    for sign, tilt in ((1.0, 0.0), (-1.0, 180.0)):
        rot = tuple(sign * v if i % 3 == 2 else v for i, v in enumerate(r))
        uav = UavState(pose.position, (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3, rot)
        td = touchdown_record(uav, (0.0, 0.0, 0.0), pose, model, ts, 1.0, arm, rest)
        assert td["tilt_rel_deck_deg"] == tilt


def test_in_rest_period_is_the_rest_window_at_the_pad() -> None:
    """At rest at touchdown but not through the securing time is outside; the
    lever arm's pad speed decides."""
    model = deck_model("sea_state_5_paper")
    rest = RestCriteria()
    _, _, periods = model_rest_periods(model, 300.0, rest, dt=0.02)
    s, e = next(p for p in periods if p[1] - p[0] > 3.0)
    pose = deck_pose(DeckKinematics(model).state(s + 0.5))
    uav = UavState(pose.position, (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3, pose.rotation)

    def in_rest(t: float, arm: tuple[float, float] = (0.0, 0.0)) -> bool:
        td = touchdown_record(uav, (0.0, 0.0, 0.0), pose, model, t, 1.0, arm, rest)
        return td["in_rest_period"]

    assert in_rest(s + 0.5) is True
    assert in_rest(e - 1.0) is False  # at rest now, not for 2 s
    assert in_rest(s - 0.1) is False  # not at rest now
    # the pad speed is the lever arm's: find a touchdown in a rest period at the
    # centre of rotation but not at a pad 40 m aft of it (the pitch rate heaves it)
    arm = (-40.0, 0.0)
    t = next(
        float(t)
        for t in np.arange(0.0, 300.0, 0.1)
        if rest_window_ok(model, t, rest) and not rest_window_ok(model, t, rest, arm)
    )
    assert in_rest(t) is True and in_rest(t, arm) is False
    strict = RestCriteria(securing_time_s=0.5)
    td = touchdown_record(uav, (0.0, 0.0, 0.0), pose, model, e - 1.0, 1.0, (0.0, 0.0), strict)
    assert td["in_rest_period"] is True  # the securing time comes from the criteria


# --- the near-ship gate -------------------------------------------------------------


def near_ship(
    rel_pad_frame: tuple[float, float, float],
    vel_rel: tuple[float, float, float] = (0.0, 0.0, 0.0),
    state: tuple[float, ...] = (0.0,) * 6,
    control_dt: float = 1.0 / 30.0,
) -> bool:
    """``ShipLandingBase._near_ship`` for a UAV at ``rel_pad_frame`` from the pad
    (deck axes), on a deck in ``state`` (h, θ, φ and rates)."""
    pose = deck_pose(state, (-5.0, 1.0))
    r = np.reshape(pose.rotation, (3, 3))
    scene = SimpleNamespace(rel=tuple(r @ np.asarray(rel_pad_frame)), vel_rel=vel_rel)
    env = SimpleNamespace(deck=pose, scene=scene, control_dt=control_dt)
    return bool(ShipLandingBase._near_ship(env))  # type: ignore[arg-type]


def test_near_ship_gate_close_far_and_its_margins() -> None:
    m = 2.5 + 2.0 * 3.0 / 30.0  # 2.7 m at rest: 2.5 m + two steps at the deck speed bound
    assert near_ship((0.0, 0.0, 1.0)) and near_ship((0.0, 0.0, 0.4))
    assert not near_ship((0.0, 0.0, 20.0)) and not near_ship((300.0, 0.0, 0.0))
    # (point on the margin's edge, axis, outward sign): 1 cm inside is near, 1 cm out is not
    edges = {
        "over the hull": ((0.0, 0.0, m), 2, 1.0),  # hull top z = 0
        "over the hangar": ((18.0, 0.0, 6.0 + m), 2, 1.0),  # hangar roof z = 6
        "beside the hull, port": ((0.0, 7.0 + m, -1.0), 1, 1.0),
        "beside the hull, starboard": ((0.0, -7.0 - m, -1.0), 1, -1.0),
        "behind the stern": ((-10.0 - m, 0.0, -1.0), 0, -1.0),
        "ahead of the bow": ((120.0 + m, 0.0, -1.0), 0, 1.0),
        "beside the hangar": ((18.0, 6.0 + m, 5.0), 1, 1.0),  # above the hull's margin
        "before the hangar": ((12.0 - m, 0.0, 5.0), 0, -1.0),
        "behind the hangar": ((24.0 + m, 0.0, 5.0), 0, 1.0),
    }
    for where, (edge, axis, sign) in edges.items():
        for step, near in ((-0.01, True), (0.01, False)):
            p = list(edge)
            p[axis] += sign * step
            assert near_ship((p[0], p[1], p[2])) is near, (where, step)


def test_near_ship_margin_grows_with_speed_and_the_control_period() -> None:
    z = 3.0  # above the 2.7 m margin at rest
    assert not near_ship((0.0, 0.0, z))
    assert near_ship((0.0, 0.0, z), vel_rel=(0.0, 0.0, -10.0))  # 2.5 + 2·13/30 = 3.37 m
    assert near_ship((0.0, 0.0, z), vel_rel=(3.0, -4.0, 0.0))  # |v| = 5: 3.03 m
    assert not near_ship((0.0, 0.0, z), vel_rel=(0.0, 2.0, 0.0))  # 2.83 m
    assert near_ship((0.0, 0.0, z), control_dt=0.1)  # 2.5 + 2·3·0.1 = 3.1 m
    assert not near_ship((0.0, 0.0, 3.1 + 0.01), control_dt=0.1)


def test_near_ship_gate_works_in_the_deck_frame() -> None:
    tilted = (0.5, 0.12, -0.2, 0.0, 0.0, 0.0)  # heave 0.5 m, pitch 6.9°, roll -11.5°
    assert near_ship((0.0, 0.0, 2.69), state=tilted)
    assert not near_ship((0.0, 0.0, 2.71), state=tilted)
    assert near_ship((0.0, 9.69, -1.0), state=tilted)
    assert not near_ship((0.0, 9.71, -1.0), state=tilted)
    # 2.71 m straight up in the world is only 2.64 m over the tilted deck: near
    pose = deck_pose(tilted, (-5.0, 1.0))
    r = np.reshape(pose.rotation, (3, 3))
    world_up = r.T @ np.array([0.0, 0.0, 2.71])  # that point in deck axes
    assert world_up[2] < 2.69 and near_ship((world_up[0], world_up[1], world_up[2]), state=tilted)


# --- one full episode with a lever arm ----------------------------------------------


def test_lever_arm_episode_touchdown_matches_the_deck_models_pad_point() -> None:
    arm = (-20.0, 2.5)
    outcome, td, u = fly(
        "sea_state_5_paper",
        (0.0, 0.0, 2.5),
        GENTLE,
        lever_arm=arm,
        track=True,
        seed=11,
        max_steps=300,
    )
    assert td is not None and outcome != "crash"
    model, ts = u.model, u.t0 + u.t
    assert td["time_s"] == u.t
    assert td["pad_vertical_speed_mps"] == float(model.pad_vertical_velocity(ts, arm))
    # the lever arm matters: the centre of rotation moves differently
    assert abs(td["pad_vertical_speed_mps"] - float(model.rates(ts)[0])) > 0.02
    assert td["deck_roll_deg"] == math.degrees(float(model.motion(ts)[2]))
    assert td["deck_pitch_deg"] == math.degrees(float(model.motion(ts)[1]))
    # the deck body's pad frame at touchdown is the model's pad point
    assert u.deck.position[2] == pytest.approx(float(model.pad_height(ts, arm)), abs=1e-9)
    assert u.deck.velocity[2] == pytest.approx(td["pad_vertical_speed_mps"], abs=1e-9)
    # miss distance and tilt from the UAV's final state against that pad frame
    s = u.final_uav
    r = np.reshape(u.deck.rotation, (3, 3))
    local = r.T @ (np.asarray(s.position) - np.asarray(u.deck.position))
    assert td["miss_distance_m"] == pytest.approx(math.hypot(local[0], local[1]), abs=1e-9)
    assert td["miss_distance_m"] < 0.3
    assert local[2] == pytest.approx(u.params.gear_height_m, abs=0.05)  # gear on the deck
    cos_tilt = float(np.reshape(s.rotation, (3, 3))[:, 2] @ r[:, 2])
    assert td["tilt_rel_deck_deg"] == pytest.approx(math.degrees(math.acos(cos_tilt)), abs=1e-6)
    assert 0.2 < td["sink_rate_mps"] < 1.0
    assert td["in_rest_period"] is rest_window_ok(model, ts, u.rest, arm)
    assert outcome == judge_touchdown(td, True, u.limits)
