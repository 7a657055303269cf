"""The pad's geometry has one formula: the numpy and plain-float callers get the same
numbers from it, and the rigid-body pose of the pad frame agrees with it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import deck_model
from ship_landing_env.deck.kinematics import DeckKinematics, deck_pose
from ship_landing_env.deck.pad import (
    pad_height,
    pad_height_from_motion,
    pad_vertical_acceleration_small_angle,
    pad_vertical_velocity,
    pad_vertical_velocity_from_motion,
)
from ship_landing_env.sim.estimators import pad_height_m, pad_vertical_velocity_mps

ARMS = [(0.0, 0.0), (-55.0, 0.0), (-12.5, 3.25)]


def _states(n: int = 200) -> np.ndarray:
    rng = np.random.default_rng(7)
    scale = np.array([2.0, 0.1, 0.3, 1.5, 0.1, 0.3])
    return rng.uniform(-1.0, 1.0, size=(n, 6)) * scale


@pytest.mark.parametrize("arm", ARMS)
def test_the_estimators_and_the_arrays_use_the_same_formula(arm: tuple[float, float]) -> None:
    states = _states()
    heights = pad_height_from_motion(states[:, :3], arm)
    speeds = pad_vertical_velocity_from_motion(states[:, :3], states[:, 3:], arm)
    for s, z, vz in zip(states.tolist(), heights, speeds):
        h, th, ph, dh, dth, dph = s
        # the formula itself, written out once more only to pin it
        assert pad_height(h, th, ph, arm) == pytest.approx(
            h - arm[0] * math.sin(th) + arm[1] * math.cos(th) * math.sin(ph), abs=1e-15
        )
        assert pad_height_m(s, arm) == pad_height(h, th, ph, arm)
        assert pad_vertical_velocity_mps(s, arm) == pad_vertical_velocity(th, ph, dh, dth, dph, arm)
        assert pad_height(h, th, ph, arm) == pytest.approx(float(z), rel=1e-15, abs=1e-15)
        assert pad_vertical_velocity(th, ph, dh, dth, dph, arm) == pytest.approx(
            float(vz), rel=1e-15, abs=1e-15
        )


@pytest.mark.parametrize("arm", ARMS)
def test_the_pad_frame_pose_agrees_with_the_formula(arm: tuple[float, float]) -> None:
    for s in _states(50).tolist():
        pose = deck_pose(s, arm)
        h, th, ph, dh, dth, dph = s
        assert pose.position[2] == pytest.approx(pad_height(h, th, ph, arm), abs=1e-12)
        assert pose.velocity[2] == pytest.approx(
            pad_vertical_velocity(th, ph, dh, dth, dph, arm), abs=1e-12
        )


def test_the_velocity_is_the_heights_derivative() -> None:
    model = deck_model("sea_state_5_paper")
    arm = (-55.0, 2.0)
    t, dt = np.linspace(0.0, 60.0, 61), 1e-5
    numeric = (model.pad_height(t + dt, arm) - model.pad_height(t - dt, arm)) / (2 * dt)
    assert model.pad_vertical_velocity(t, arm) == pytest.approx(numeric, abs=1e-6)


@pytest.mark.parametrize("name", ["sea_state_5_paper", "irregular"])
def test_the_small_angle_acceleration_of_both_kinematics_paths(name: str) -> None:
    model = deck_model(name, rng=3)
    kin = DeckKinematics(model)
    arm = (-55.0, 0.0)
    for k in range(5):
        t = 100.0 + k / 240.0
        acc = model.accelerations(t)
        expected = pad_vertical_acceleration_small_angle(*acc, arm)
        assert kin.pad_vertical_acceleration(t, arm) == pytest.approx(expected, rel=1e-9, abs=1e-9)
