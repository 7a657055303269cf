"""The flight outcome (crash, out of bounds, timeout) at the exact edges of its
limits and in its order, and the frame changes it and the judge use."""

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
    attitude_from_rotation,
    flight_outcome,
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
