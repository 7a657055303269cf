"""The flight outcome (crash, out of bounds, timeout) at the exact edges of its
limits and in its order, the near-ship gate's boxes, and the frame changes they
and the judge use."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ship_landing_env.envs.geometry import (
    ARENA_CEILING_M,
    ARENA_FLOOR_M,
    ARENA_HALF_WIDTH_M,
    MAX_TILT_RAD,
    SHIP_BOXES,
    attitude_from_rotation,
    flight_outcome,
    near_ship,
    transpose_times,
)

COS_LIMIT = math.cos(MAX_TILT_RAD)
INSIDE = (0.0, 0.0, 5.0)


def test_the_limits_are_the_documented_ones() -> None:
    assert MAX_TILT_RAD == math.radians(60.0)
    assert (ARENA_HALF_WIDTH_M, ARENA_CEILING_M, ARENA_FLOOR_M) == (40.0, 40.0, -3.0)


def test_a_tilt_of_exactly_60_degrees_still_flies_and_one_ulp_more_crashes() -> None:
    assert flight_outcome(COS_LIMIT, INSIDE, False) is None
    assert flight_outcome(math.nextafter(COS_LIMIT, 0.0), INSIDE, False) == "crash"
    assert flight_outcome(1.0, INSIDE, False) is None
    assert flight_outcome(-1.0, INSIDE, False) == "crash"


@pytest.mark.parametrize("axis", [0, 1])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_arena_edge_is_inside_and_one_ulp_beyond_is_out(axis: int, sign: float) -> None:
    at_edge = [0.0, 0.0, 5.0]
    at_edge[axis] = sign * ARENA_HALF_WIDTH_M
    assert flight_outcome(1.0, at_edge, False) is None
    beyond = list(at_edge)
    beyond[axis] = sign * math.nextafter(ARENA_HALF_WIDTH_M, math.inf)
    assert flight_outcome(1.0, beyond, False) == "out_of_bounds"


def test_floor_and_ceiling_are_open() -> None:
    for z in (ARENA_FLOOR_M, ARENA_CEILING_M, -10.0, 100.0):
        assert flight_outcome(1.0, (0.0, 0.0, z), False) == "out_of_bounds", z
    for z in (math.nextafter(ARENA_FLOOR_M, 0.0), math.nextafter(ARENA_CEILING_M, 0.0), 0.0):
        assert flight_outcome(1.0, (0.0, 0.0, z), False) is None, z


def test_crash_comes_before_out_of_bounds_before_timeout() -> None:
    far = (100.0, 0.0, 5.0)
    assert flight_outcome(0.0, far, True) == "crash"
    assert flight_outcome(1.0, far, True) == "out_of_bounds"
    assert flight_outcome(1.0, INSIDE, True) == "timeout"
    assert flight_outcome(1.0, INSIDE, False) is None


def test_attitude_from_rotation_inverts_zyx_euler_angles() -> None:
    for roll, pitch, yaw in [(0.1, -0.2, 0.3), (-0.5, 0.4, -2.5), (0.0, 0.0, 0.0), (3.0, 1.2, 1.0)]:
        r = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix().ravel().tolist()
        got = attitude_from_rotation(r)
        assert got == pytest.approx((roll, pitch, yaw), abs=1e-12)


def test_attitude_from_rotation_clips_the_pitch_sine() -> None:
    r = [0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0 + 1e-12, 0.0, 0.0]  # pitch -90° with round-off
    assert attitude_from_rotation(r)[1] == -math.pi / 2
    r[6] = -1.0 - 1e-12
    assert attitude_from_rotation(r)[1] == math.pi / 2


def test_transpose_times_is_the_transpose_product() -> None:
    rng = np.random.default_rng(3)
    for _ in range(5):
        r = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        v = rng.normal(size=3)
        got = transpose_times(r.ravel().tolist(), v.tolist())
        assert got == pytest.approx(tuple(r.T @ v), abs=1e-14)
    m = np.arange(1.0, 10.0).reshape(3, 3)  # not a rotation: every entry in its place
    v3 = [1.0, 10.0, 100.0]
    assert transpose_times(m.ravel().tolist(), v3) == tuple(m.T @ v3)


IDENTITY = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
STILL = (0.0, 0.0, 0.0)


def test_the_near_ship_boxes_are_open_at_their_grown_edges() -> None:
    """With the UAV still and a 0.25-s control period the margin is exactly 4 m
    (2.5 + 2 · 3 m/s · 0.25 s): hull x in (-14, 124), |y| < 11, z < 4; hangar
    x in (8, 28), |y| < 10, z < 10."""
    assert SHIP_BOXES == ((-10.0, 120.0, 7.0, 0.0), (12.0, 24.0, 6.0, 6.0))

    def near(x: float, y: float, z: float) -> bool:
        return near_ship(IDENTITY, (x, y, z), STILL, 0.25)

    for edge, inside in [((-14.0, 0.0, 0.0), (-13.99, 0.0, 0.0)),
                         ((124.0, 0.0, 0.0), (123.99, 0.0, 0.0)),
                         ((50.0, 11.0, 0.0), (50.0, 10.99, 0.0)),
                         ((50.0, -11.0, 0.0), (50.0, -10.99, 0.0)),
                         ((50.0, 0.0, 4.0), (50.0, 0.0, 3.99)),
                         ((18.0, 0.0, 10.0), (18.0, 0.0, 9.99)),
                         ((18.0, 10.0, 5.0), (18.0, 9.99, 5.0))]:  # fmt: skip
        assert not near(*edge), edge
        assert near(*inside), inside
    assert near(0.0, 0.0, -100.0)  # below the deck is near (z has no lower bound)


def _near_reference(r: np.ndarray, d: np.ndarray, speed: float, dt: float) -> bool:
    lx, ly, lz = r.T @ d
    m = 2.5 + 2.0 * (speed + 3.0) * dt
    return any(
        x_lo - m < lx < x_hi + m and abs(ly) < y_half + m and lz < z_top + m
        for x_lo, x_hi, y_half, z_top in SHIP_BOXES
    )


def test_the_near_ship_gate_in_any_deck_frame_matches_the_box_test() -> None:
    rng = np.random.default_rng(11)
    agree = near = 0
    for _ in range(3000):
        r = Rotation.from_rotvec(rng.normal(scale=0.6, size=3)).as_matrix()
        d = rng.uniform([-30.0, -25.0, -10.0], [140.0, 25.0, 25.0])
        v = rng.normal(size=3) * 3.0
        dt = float(rng.choice([1 / 30, 0.1, 0.25]))
        want = _near_reference(r, d, float(np.linalg.norm(v)), dt)
        got = near_ship(r.ravel().tolist(), d.tolist(), v.tolist(), dt)
        agree += got == want
        near += want
    assert agree == 3000 and 200 < near < 2800  # both answers well represented
