"""The touchdown flown through the securing time (``touchdown="flown"``, the
``-v1`` ids): the securing judge on constructed reports, the report from a
constructed contact log and poses, and the physics on Landing-v1 (success,
bounced, slid_off, tipped, crash), the episode clock and the last observation.

What the compliant gear produces (steady deck, Landing-v1; gear 4.6 kN/m and
180 N·s/m in all, shared by the four legs, about 1.4 cm of static deflection):

* vertical impacts up to 4 m/s stay on the deck (no gear-free substep at all);
  the gear leaves the deck for 0.14 s at 5 m/s, 0.18 s at 6 m/s, 0.25 s at
  7 m/s; ``bounced`` (> 0.25 s) from 8 m/s (0.32 s; 0.45 s at 10 m/s). No
  physically sensible touchdown bounces: anything faster than 1.5 m/s is
  ``hard_landing`` with the default limits, and the securing time is then not
  flown;
* ``slid_off``: 4 m/s sideways at touchdown (0.5 m from the pad centre) slides
  about 1 m on the deck (friction 0.8);
* falling over: 5 m/s forward and 5 m/s down noses the UAV over its front gear
  until the fuselage's nose hits the deck, which is a ``crash`` (something
  besides the gear touched). ``tipped`` after securing is the same touchdown
  caught mid-fall, with a securing time of 0.3 s (42°, the nose still clear);
  with the 2-s default a falling UAV ends ``crash``, not ``tipped``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as pb
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import DeckKinematics, DeckPose, deck_pose
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.envs.securing import (
    BOUNCE_AIRBORNE_S,
    SecuringReport,
    judge_securing,
    report,
)
from ship_landing_env.sim.world import PHYSICS_HZ, UavState

LIMITS = LandingCriteria()
UP = math.inf

# --- judge_securing on constructed reports ------------------------------------------------


def rep(**values: Any) -> SecuringReport:
    """A securing time that passes every check, with ``values`` set on it."""
    ok = SecuringReport(
        longest_airborne_s=0.0, other_contact=False, final_miss_m=0.2, final_tilt_rel_deck_deg=2.0
    )
    return replace(ok, **values)


# each securing check, in its order, with values that fail it (default limits)
FAILS: dict[str, dict[str, Any]] = {
    "crash": {"other_contact": True},
    "bounced": {"longest_airborne_s": 0.5},
    "slid_off": {"final_miss_m": 1.3},
    "tipped": {"final_tilt_rel_deck_deg": 35.0},
}


def test_bounce_limit_is_a_quarter_second() -> None:
    assert BOUNCE_AIRBORNE_S == 0.25


@pytest.mark.parametrize("outcome", [None, *FAILS])
def test_each_securing_outcome_from_a_constructed_report(outcome: str | None) -> None:
    values = FAILS[outcome] if outcome is not None else {}
    assert judge_securing(rep(**values), LIMITS) == outcome


@pytest.mark.parametrize(
    ("first", "second"), list(itertools.combinations(list(FAILS), 2)), ids="-then-".join
)
def test_the_first_failing_securing_check_wins(first: str, second: str) -> None:
    assert judge_securing(rep(**FAILS[first], **FAILS[second]), LIMITS) == first


def test_every_securing_check_failing_is_a_crash() -> None:
    worst = {k: v for values in FAILS.values() for k, v in values.items()}
    assert judge_securing(rep(**worst), LIMITS) == "crash"
    assert judge_securing(rep(**{**worst, "other_contact": False}), LIMITS) == "bounced"


def test_securing_limits_are_inclusive() -> None:
    tilt_limit_deg = math.degrees(LIMITS.max_tilt_rad)
    at = {
        "longest_airborne_s": BOUNCE_AIRBORNE_S,
        "final_miss_m": LIMITS.max_miss_distance_m,
        "final_tilt_rel_deck_deg": tilt_limit_deg - 1e-9,
    }
    assert judge_securing(rep(**at), LIMITS) is None
    beyond = {
        "longest_airborne_s": ("bounced", math.nextafter(BOUNCE_AIRBORNE_S, UP)),
        "final_miss_m": ("slid_off", math.nextafter(LIMITS.max_miss_distance_m, UP)),
        "final_tilt_rel_deck_deg": ("tipped", tilt_limit_deg + 1e-9),
    }
    for key, (outcome, value) in beyond.items():
        assert judge_securing(rep(**{**at, key: value}), LIMITS) == outcome
    # sliding the other way, or tilting back, is the same distance and angle
    assert judge_securing(rep(final_miss_m=0.0, final_tilt_rel_deck_deg=0.0), LIMITS) is None
    # the tilt limit itself, exactly: 10° in the report is math.radians(10.0), the limit
    assert LIMITS.max_tilt_rad == math.radians(10.0)
    assert judge_securing(rep(**{**at, "final_tilt_rel_deck_deg": 10.0}), LIMITS) is None
    tipped = {**at, "final_tilt_rel_deck_deg": math.nextafter(10.0, UP)}
    assert judge_securing(rep(**tipped), LIMITS) == "tipped"


def test_securing_limits_are_read_from_the_criteria() -> None:
    tight = LandingCriteria(max_miss_distance_m=0.3, max_tilt_rad=math.radians(3.0))
    assert judge_securing(rep(), tight) is None  # 0.2 m, 2°
    assert judge_securing(rep(final_miss_m=0.35), tight) == "slid_off"
    assert judge_securing(rep(final_tilt_rel_deck_deg=3.5), tight) == "tipped"
    loose = LandingCriteria(max_miss_distance_m=2.0, max_tilt_rad=math.radians(40.0))
    assert judge_securing(rep(final_miss_m=1.9, final_tilt_rel_deck_deg=35.0), loose) is None
    # the bounce limit is not a landing criterion
    assert judge_securing(rep(longest_airborne_s=0.3), loose) == "bounced"


# --- report() on a constructed contact log and poses ----------------------------------------


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _uav(position: np.ndarray, rotation: np.ndarray) -> UavState:
    zero = (0.0, 0.0, 0.0)
    return UavState(tuple(position), (0.0, 0.0, 0.0, 1.0), zero, zero, tuple(rotation.ravel()))


def _tilted_pad() -> tuple[Any, np.ndarray, np.ndarray]:
    """The pad pose of a pitched, rolled, heaving deck with the pad 55 m aft."""
    h, th, ph = -0.4, math.radians(2.5), math.radians(-4.0)
    pose = deck_pose((h, th, ph, 0.3, 0.02, -0.03), (-55.0, 0.0))
    rot = _ry(th) @ _rx(ph)
    np.testing.assert_allclose(np.reshape(pose.rotation, (3, 3)), rot, atol=1e-12)
    return pose, rot, np.asarray(pose.position)


@pytest.mark.parametrize(
    ("log", "airborne_substeps", "other"),
    [
        ([], 0, False),
        ([1] * 480, 0, False),
        ([0] * 7, 7, False),
        ([1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1, 0], 5, False),  # the longest run, not the sum
        ([0, 0, 0, 1, 1, 1, 1, 1], 3, False),  # a run at the start
        ([1, 1, 0, 0, 0, 0], 4, False),  # a run at the end
        ([1, 2, 1, 0, 0, 1], 2, True),  # anything else touched: counts as contact
        ([1] * 60 + [0] * 60 + [1], 60, False),  # exactly the bounce limit
        ([1] * 60 + [0] * 61 + [1], 61, False),
    ],
)
def test_report_airborne_run_and_other_contact(
    log: list[int], airborne_substeps: int, other: bool
) -> None:
    pose, rot, pad = _tilted_pad()
    r = report(log, _uav(pad + rot @ np.array([0.0, 0.0, 0.39]), rot), pose)
    assert r.longest_airborne_s == airborne_substeps / PHYSICS_HZ
    assert r.other_contact is other
    bounced = judge_securing(r, LIMITS) == "bounced"
    assert bounced is (not other and airborne_substeps > 60)


def test_report_final_miss_and_tilt_by_hand() -> None:
    pose, rot, pad = _tilted_pad()
    # 0.36 m forward and 0.48 m to starboard in the deck plane (miss 0.6 m), 0.38 m
    # above it, rolled 7° and pitched 4° against the deck: tilt = acos(cos 7° cos 4°)
    d = rot @ np.array([0.36, -0.48, 0.38])
    u_rot = rot @ _rx(math.radians(7.0)) @ _ry(math.radians(4.0))
    r = report([1, 1], _uav(pad + d, u_rot), pose)
    assert r.final_miss_m == pytest.approx(0.6, abs=1e-9)
    tilt = math.degrees(math.acos(math.cos(math.radians(7.0)) * math.cos(math.radians(4.0))))
    assert r.final_tilt_rel_deck_deg == pytest.approx(tilt, abs=1e-6)
    assert judge_securing(r, LIMITS) is None  # 0.6 m is on the pad, 8.06° < 10°
    # the height above the deck does not count in the miss; a yaw does not tilt
    yawed = rot @ np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    r = report([1], _uav(pad + rot @ np.array([0.3, 0.4, 2.0]), yawed), pose)
    assert r.final_miss_m == pytest.approx(0.5, abs=1e-9)
    assert r.final_tilt_rel_deck_deg == pytest.approx(0.0, abs=1e-6)
    # level in the world on the tilted deck: tilted by the deck's own angle
    r = report([1], _uav(pad, np.eye(3)), pose)
    deck_tilt = math.degrees(math.acos(math.cos(math.radians(2.5)) * math.cos(math.radians(4.0))))
    assert r.final_tilt_rel_deck_deg == pytest.approx(deck_tilt, abs=1e-6)
    assert r.final_miss_m == pytest.approx(0.0, abs=1e-12)
    # upside down on the deck: 180°
    r = report([1], _uav(pad + d, rot @ _rx(math.pi)), pose)
    assert r.final_tilt_rel_deck_deg == pytest.approx(180.0, abs=1e-6)
    assert judge_securing(r, LIMITS) == "tipped"


def test_report_in_any_deck_frame_matches_the_frame_change() -> None:
    """A deck pose with yaw (every entry of its rotation non-zero): the miss is the
    in-plane part of ``Rᵀ·d`` and the tilt the angle between the two z axes."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(5)
    for _ in range(20):
        rot = Rotation.from_rotvec(rng.normal(scale=0.5, size=3)).as_matrix()
        pad = rng.normal(size=3) * 3.0
        pose = DeckPose(
            tuple(pad), (0.0, 0.0, 0.0, 1.0), tuple(rot.ravel()), (0.0,) * 3, (0.0,) * 3
        )
        u_rot = Rotation.from_rotvec(rng.normal(scale=0.3, size=3)).as_matrix()
        d = rng.normal(size=3)
        r = report([1], _uav(pad + d, u_rot), pose)
        local = rot.T @ d
        assert r.final_miss_m == pytest.approx(math.hypot(local[0], local[1]), abs=1e-12)
        cos_tilt = float(u_rot[:, 2] @ rot[:, 2])
        assert r.final_tilt_rel_deck_deg == pytest.approx(
            math.degrees(math.acos(cos_tilt)), abs=1e-9
        )


@pytest.mark.parametrize(("sign", "tilt_deg"), [(1.0, 0.0), (-1.0, 180.0)])
def test_report_clips_a_tilt_cosine_rounded_past_one(sign: float, tilt_deg: float) -> None:
    """Round-off in a rotation can put the two z axes' dot product just past ±1;
    the tilt is then 0° or 180°, not a math domain error."""
    pose = DeckPose(
        (0.0,) * 3, (0.0, 0.0, 0.0, 1.0), tuple(np.eye(3).ravel()), (0.0,) * 3, (0.0,) * 3
    )
    u_rot = np.diag([1.0, sign, sign * (1.0 + 4e-16)])  # z axis one ulp longer than 1
    assert abs(float(u_rot[2, 2])) > 1.0
    r = report([1], _uav(np.zeros(3), u_rot), pose)
    assert r.final_tilt_rel_deck_deg == tilt_deg


class _RecordingWorld:
    """Stands in for :class:`~ship_landing_env.sim.world.World` to record what
    :func:`securing.fly` asks of it (the physics is flown in the tests below)."""

    def __init__(self) -> None:
        self.rotor_speeds = [300.0, 310.0, 320.0, 330.0]
        self.tilt = 0.25
        self.contact_log: list[int] = [9]
        self.steps: list[tuple[Any, ...]] = []
        self.deck: Any = None

    def step(self, rotors: Any, tilt: float, force: Any, k: int, poses: Any, **kw: Any) -> None:
        self.steps.append((list(rotors), tilt, force, k, poses, kw))
        self.contact_log.extend([1] * k)

    def set_deck(self, pose: Any) -> None:
        self.deck = pose

    def uav_state(self) -> UavState:
        return _uav(np.array([0.0, 0.0, 0.39]), np.eye(3))


def test_fly_cuts_the_motors_drives_the_deck_every_substep_and_calls_back_per_period() -> None:
    from ship_landing_env.envs import securing

    world = _RecordingWorld()
    asked: list[np.ndarray] = []
    periods: list[float] = []
    finals: list[float] = []
    forces = iter([(float(i), 0.0, 0.0) for i in range(100)])
    level = DeckPose(
        (0.0,) * 3, (0.0, 0.0, 0.0, 1.0), tuple(np.eye(3).ravel()), (0.0,) * 3, (0.0,) * 3
    )

    def poses(times: np.ndarray) -> list[DeckPose]:
        asked.append(np.array(times))
        return [level] * len(times)

    def final_pose(t: float) -> DeckPose:
        finals.append(t)
        return level

    rep, flown = securing.fly(
        world,
        100.0,
        0.1,
        8,
        periods.append,
        lambda: next(forces),
        poses,
        final_pose,  # type: ignore[arg-type]
    )
    n = 24  # 0.1 s at 240 Hz: three periods of 8 substeps
    assert flown == n / PHYSICS_HZ and world.contact_log == [1] * n  # the log starts afresh
    assert [s[3] for s in world.steps] == [8, 8, 8]
    for rotors, tilt, _, _, _, kw in world.steps:
        assert rotors == [0.0] * 4 and tilt == 0.25 and kw == {"stop_on_contact": False}
    assert [s[2] for s in world.steps] == [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)]
    times = np.concatenate(asked)
    np.testing.assert_allclose(times, 100.0 + np.arange(n) / PHYSICS_HZ, rtol=0, atol=1e-12)
    assert periods == pytest.approx([8 / PHYSICS_HZ, 16 / PHYSICS_HZ], abs=1e-15)
    assert finals == pytest.approx([100.0 + n / PHYSICS_HZ], abs=1e-12) and world.deck is level
    assert rep.longest_airborne_s == 0.0 and rep.final_miss_m == 0.0
    # one substep past whole periods: a last period of 1 substep, called back before it
    world, periods[:] = _RecordingWorld(), []
    securing.fly(
        world, 0.0, 25 / PHYSICS_HZ, 8, periods.append, lambda: next(forces), poses, final_pose
    )  # type: ignore[arg-type]
    assert [s[3] for s in world.steps] == [8, 8, 8, 1]
    assert periods == pytest.approx([8 / PHYSICS_HZ, 16 / PHYSICS_HZ, 24 / PHYSICS_HZ], abs=1e-15)


# --- flown on Landing-v1 ----------------------------------------------------------------


def steady_sea() -> CompositeSineDeck:
    """A deck that holds still (zero-amplitude sines): always at rest."""
    zero = np.array([[0.0, 1e-5, math.pi / 2]])
    return CompositeSineDeck(zero, zero.copy(), zero.copy())


def fly(
    offset: tuple[float, float, float],
    velocity: tuple[float, float, float],
    action: tuple[float, float, float, float],
    *,
    env_id: str = "ShipLanding/Landing-v1",
    attitude_deg: tuple[float, float] = (0.0, 0.0),
    landing_criteria: dict[str, float] | None = None,
    rest_criteria: dict[str, float] | None = None,
    seed: int = 0,
    max_steps: int = 90,
    wind: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Place the UAV at ``offset`` from the pad (pad frame) with world ``velocity``
    and (roll, pitch) ``attitude_deg``, hold ``action`` until the episode ends.

    As in ``test_judge.fly``, the env learns of the new state at the end of the
    first step (its controller, sensors and near-ship gate run that step on the
    reset state, 8–12 m up), so every start leaves the gear clear of the deck for
    that step. Returns the final ``info`` plus ``obs``, ``true_rel``/``true_vel``
    (the env's truth at the end), ``uav`` (the final UAV state), ``contact_log``
    and ``gear_height``."""
    env = gym.make(
        env_id,
        sea=steady_sea(),
        forecaster=None,
        landing_criteria=landing_criteria,
        rest_criteria=rest_criteria,
        episode_seconds=max_steps / 30.0,
        **({} if wind is None else {"wind": wind}),
    )
    env.reset(seed=seed)
    u: Any = env.unwrapped
    r, p = u.deck.rotation, u.deck.position
    pos = tuple(p[i] + sum(r[3 * i + j] * offset[j] for j in range(3)) for i in range(3))
    u.world.reset_uav(pos, 0.0, velocity)
    if attitude_deg != (0.0, 0.0):
        quat = pb.getQuaternionFromEuler(tuple(math.radians(a) for a in (*attitude_deg, 0.0)))
        pb.resetBasePositionAndOrientation(u.world.uav, pos, quat, physicsClientId=u.world.cid)
        pb.resetBaseVelocity(u.world.uav, velocity, (0.0, 0.0, 0.0), physicsClientId=u.world.cid)
    info: dict[str, Any] = {}
    obs = None
    for _ in range(max_steps):
        obs, _, term, trunc, info = env.step(np.array(action, dtype=np.float32))
        if term or trunc:
            break
    rel, vel = u.true_relative_state()
    out = {
        **info,
        "obs": obs,
        "true_rel": rel,
        "true_vel": vel,
        "uav": u.world.uav_state(),
        "contact_log": list(u.world.contact_log),
        "gear_height": u.params.gear_height_m,
        "rotor_speeds": list(u.world.rotor_speeds),
    }
    env.close()
    return out


GENTLE = (0.0, 0.0, -0.25, 0.0)  # 0.5 m/s down relative to the pad


def drop(speed: float, limit: float | None = None, seed: int = 0) -> dict[str, Any]:
    """A vertical touchdown at about ``speed`` (m/s) over the pad centre, with the
    sink-rate limit ``limit`` (default 1.5 m/s)."""
    z0 = 0.39 + 1.5 * speed / 30.0 + 0.05  # clear of the deck for the first step
    crit = None if limit is None else {"max_sink_rate_mps": limit}
    return fly(
        (0.0, 0.0, z0), (0.0, 0.0, -speed), (0.0, 0.0, -1.0, 0.0), landing_criteria=crit, seed=seed
    )


def test_gentle_touchdown_is_secured_and_stays_on_the_pad() -> None:
    out = fly((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), GENTLE)
    assert out["outcome"] == "success" and out["is_success"] is True
    td, sec = out["touchdown"], out["securing"]
    assert 0.3 < td["sink_rate_mps"] < 0.9 and td["miss_distance_m"] < 0.2
    assert set(sec) == set(SecuringReport.__dataclass_fields__)
    assert sec["longest_airborne_s"] == 0.0 and sec["other_contact"] is False
    assert sec["final_miss_m"] < 0.2 and sec["final_tilt_rel_deck_deg"] < 1.0
    # after the 2 s: every substep had the gear on the deck, at rest on the pad,
    # the compliant gear compressed (measured 3 mm) but not bottomed out
    assert out["contact_log"] == [1] * 2 * PHYSICS_HZ
    x, y, z = out["true_rel"]
    assert math.hypot(x, y) < 0.2
    assert out["gear_height"] - 0.03 < z < out["gear_height"] - 0.001
    assert max(abs(v) for v in out["true_vel"]) < 0.02
    assert math.hypot(*out["uav"].angular_velocity) < 0.02
    # the motors were cut at touchdown: after 2 s the rotors have all but stopped
    assert max(out["rotor_speeds"]) < 1e-3


def test_securing_time_advances_the_clock_and_the_last_observation_is_after_it() -> None:
    out = fly((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), GENTLE)
    assert out["t"] == pytest.approx(out["touchdown"]["time_s"] + 2.0, abs=1e-9)
    obs = out["obs"]
    # the sensed state of a UAV at rest on the deck (before the fix it was the
    # pre-touchdown estimate extrapolated for 2 s: 0.5 m below the deck, sinking)
    np.testing.assert_allclose(obs[0:3], out["true_rel"], atol=0.06)
    assert np.all(np.abs(obs[3:6]) < 0.15)
    assert 0.0 <= obs[18] < 0.5 + 0.1 + 1e-6  # forecast age: history dt + link latency
    # a shorter securing time is flown for its own length
    out = fly((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), GENTLE, rest_criteria={"securing_time_s": 0.5})
    assert out["outcome"] == "success"
    assert out["t"] == pytest.approx(out["touchdown"]["time_s"] + 0.5, abs=1e-9)
    assert len(out["contact_log"]) == PHYSICS_HZ // 2
    # one substep more than whole control periods: the last, short period is flown too
    odd = {"securing_time_s": 121 / PHYSICS_HZ}
    out = fly((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), GENTLE, rest_criteria=odd)
    assert len(out["contact_log"]) == 121
    assert out["t"] == pytest.approx(out["touchdown"]["time_s"] + 121 / PHYSICS_HZ, abs=1e-9)


@pytest.mark.parametrize("env_id", ["ShipLanding/Landing-v1", "ShipLanding/Landing-v2"])
def test_the_longest_securing_time_in_wind_is_flown_without_overflow(env_id: str) -> None:
    # before the fix: OverflowError about 17.8 s after the motors were cut, whenever
    # `wind` was set, since the stopping rotors' induced velocity tends to 0
    for wind in ({"speed_kn": 0.0}, {"speed_kn": 15.0}):
        out = fly(
            (0.0, 0.0, 1.0),
            (0.0, 0.0, 0.0),
            GENTLE,
            env_id=env_id,
            rest_criteria={"securing_time_s": 60.0},
            wind=wind,
        )
        assert out["outcome"] == "success" and out["t"] > 60.0
        assert np.all(np.isfinite(out["obs"]))


def test_v0_still_ends_at_first_contact() -> None:
    out = fly((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), GENTLE, env_id="ShipLanding/Landing-v0")
    assert out["outcome"] == "success" and "securing" not in out
    assert out["t"] == out["touchdown"]["time_s"]
    assert out["contact_log"] == []  # the securing physics never ran


def test_fast_touchdown_is_a_hard_landing_without_securing() -> None:
    out = drop(3.0)
    assert out["outcome"] == "hard_landing" and "securing" not in out
    assert out["touchdown"]["sink_rate_mps"] > 2.5
    assert out["t"] == out["touchdown"]["time_s"]


def test_compliant_gear_absorbs_sensible_impacts_and_bounces_only_far_beyond() -> None:
    # 4 m/s (sink limit relaxed so the securing time is flown): no rebound at all
    out = drop(4.0, limit=10.0)
    assert out["outcome"] == "success" and out["touchdown"]["sink_rate_mps"] > 3.8
    assert out["securing"]["longest_airborne_s"] == 0.0
    # 6 m/s: a short rebound (measured 0.18 s), inside the bounce limit
    out = drop(6.0, limit=10.0)
    assert out["outcome"] == "success"
    assert 0.05 < out["securing"]["longest_airborne_s"] < BOUNCE_AIRBORNE_S
    # 10 m/s (a fall from 5 m): airborne 0.45 s, bounced
    out = drop(10.0, limit=20.0)
    assert out["outcome"] == "bounced" and out["is_success"] is False
    sec = out["securing"]
    assert sec["longest_airborne_s"] > BOUNCE_AIRBORNE_S + 0.05 and sec["other_contact"] is False
    assert sec["final_miss_m"] < 0.2 and sec["final_tilt_rel_deck_deg"] < 2.0


def test_sideways_touchdown_slides_off_the_pad() -> None:
    # 4 m/s to port at touchdown, 0.5 m from the centre (on the pad, off_pad not hit)
    out = fly((0.0, 0.0, 0.47), (0.0, 4.0, -0.6), (0.0, 4.0 / 3.0, -0.3, 0.0))
    assert out["outcome"] == "slid_off"
    td, sec = out["touchdown"], out["securing"]
    assert 0.3 < td["miss_distance_m"] < 0.7 and td["sink_rate_mps"] < 1.0
    assert 1.2 < sec["final_miss_m"] < 1.8  # measured 1.45 m
    assert sec["longest_airborne_s"] == 0.0 and sec["other_contact"] is False
    assert sec["final_tilt_rel_deck_deg"] < 2.0
    # the last observation shows where it slid to (not 8 m away, as before the fix)
    assert out["obs"][1] == pytest.approx(out["true_rel"][1], abs=0.06)
    assert out["true_rel"][1] > 1.2


def _nose_over(securing_time_s: float, seed: int = 0) -> dict[str, Any]:
    """5 m/s forward and 5 m/s down, level: the gear's friction pitches the UAV
    over its front legs."""
    return fly(
        (-0.4, 0.0, 0.69),
        (5.0, 0.0, -5.0),
        (5.0 / 3.0, 0.0, -0.3, 0.0),
        landing_criteria={"max_sink_rate_mps": 8.0},
        rest_criteria={"securing_time_s": securing_time_s},
        seed=seed,
    )


def test_falling_over_is_tipped_mid_fall_and_a_crash_once_the_nose_touches() -> None:
    # caught mid-fall by a 0.3-s securing time: gear only, tilted 42°
    out = _nose_over(0.3)
    assert out["outcome"] == "tipped"
    td, sec = out["touchdown"], out["securing"]
    assert td["tilt_rel_deck_deg"] < 2.0 and td["miss_distance_m"] < 0.5  # passed at touchdown
    assert 25.0 < sec["final_tilt_rel_deck_deg"] < 50.0
    assert sec["other_contact"] is False and sec["final_miss_m"] < LIMITS.max_miss_distance_m
    # the default 2 s: the nose comes down on the deck (about 62° at 0.5 s), a crash
    out = _nose_over(2.0)
    assert out["outcome"] == "crash" and out["securing"]["other_contact"] is True
    assert 2 in out["contact_log"]


MOVED_M = 0.5
"""The pad moves by more than this during the securing time of the moving-deck
test (measured 1.04 m; seeds 0–2: 0.21–0.39 m)."""


def test_securing_physics_on_a_moving_deck() -> None:
    """On the paper's sea with the pad 55 m aft, a gentle touchdown rides the
    deck for the 2 s: the deck keeps moving under the UAV and it stays on it."""
    env = gym.make("ShipLanding/Landing-v1", sea="sea_state_5_paper", forecaster=None)
    env.reset(seed=3)
    u: Any = env.unwrapped
    p = u.deck.position
    u.world.reset_uav((p[0], p[1], p[2] + 1.0), 0.0, tuple(u.deck.velocity))
    info: dict[str, Any] = {}
    for _ in range(150):
        _, _, term, trunc, info = env.step(np.array(GENTLE, dtype=np.float32))
        if term or trunc:
            break
    assert "securing" in info
    assert info["outcome"] in ("success", "outside_rest_period")
    sec = info["securing"]
    assert sec["longest_airborne_s"] == 0.0 and sec["other_contact"] is False
    assert sec["final_miss_m"] < 0.3 and sec["final_tilt_rel_deck_deg"] < 1.0
    kin = DeckKinematics(u.model)
    pad_then, pad_now = (
        np.asarray(deck_pose(kin.state(u.t0 + t), u.lever_arm).position)
        for t in (info["touchdown"]["time_s"], u.t)
    )
    rel, vel = u.true_relative_state()
    env.close()
    assert rel[2] == pytest.approx(0.39, abs=0.03) and max(abs(v) for v in vel) < 0.1
    assert np.linalg.norm(pad_now - pad_then) > MOVED_M
