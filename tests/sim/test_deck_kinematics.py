"""Deck kinematics agree with the deck model; the kinematic ship carries contacts."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from ship_landing_env.deck import deck_model
from ship_landing_env.deck.kinematics import DeckKinematics, deck_pose
from ship_landing_env.sim.vehicle import load_vehicle_params
from ship_landing_env.sim.world import World

LEVER = (-12.0, 3.0)


@pytest.fixture(scope="module")
def model():
    return deck_model("sea_state_5", rng=3)


@pytest.mark.parametrize("t", [0.0, 1.7, 12.3, 55.0])
def test_state_matches_model(model, t: float) -> None:
    s = DeckKinematics(model).state(t)
    np.testing.assert_allclose(s[:3], model.motion(t), atol=1e-12)
    np.testing.assert_allclose(s[3:], model.rates(t), atol=1e-12)


@pytest.mark.parametrize("t", [0.0, 4.2, 31.0])
def test_pad_pose_and_velocity(model, t: float) -> None:
    kin = DeckKinematics(model)
    pose = deck_pose(kin.state(t), LEVER)
    assert pose.position[2] == pytest.approx(float(model.pad_height(t, LEVER)), abs=1e-12)
    assert pose.velocity[2] == pytest.approx(float(model.pad_vertical_velocity(t, LEVER)), abs=1e-9)
    rot = pb.getMatrixFromQuaternion(pose.quaternion)
    np.testing.assert_allclose(rot, pose.rotation, atol=1e-12)
    # velocity and angular velocity by finite differences
    eps = 1e-5
    a, b = deck_pose(kin.state(t - eps), LEVER), deck_pose(kin.state(t + eps), LEVER)
    v_fd = (np.subtract(b.position, a.position)) / (2 * eps)
    np.testing.assert_allclose(pose.velocity, v_fd, atol=1e-6)
    r_dot = (np.reshape(b.rotation, (3, 3)) - np.reshape(a.rotation, (3, 3))) / (2 * eps)
    omega_hat = r_dot @ np.reshape(pose.rotation, (3, 3)).T
    w_fd = (omega_hat[2, 1], omega_hat[0, 2], omega_hat[1, 0])
    np.testing.assert_allclose(pose.angular_velocity, w_fd, atol=1e-6)
    assert pad_accel_close(kin, t)


def pad_accel_close(kin: DeckKinematics, t: float) -> bool:
    eps = 1e-4
    v = [deck_pose(kin.state(t + s), (0.0, 0.0)).velocity[2] for s in (-eps, eps)]
    return abs((v[1] - v[0]) / (2 * eps) - kin.pad_vertical_acceleration(t, (0.0, 0.0))) < 1e-5


def test_moving_deck_carries_a_resting_uav() -> None:
    """The kinematic deck's set velocity reaches the contact solver: a UAV with
    rotors off rides a heaving, swaying deck without sinking in or sliding off."""
    world = World(load_vehicle_params())
    try:
        model = deck_model("sea_state_5_paper")
        kin = DeckKinematics(model)
        lever = (0.0, 6.0)  # far out to port: roll moves the pad ±0.6 m
        start = deck_pose(kin.state(0.0), lever)
        world.set_deck(start)
        world.reset_uav((start.position[0], start.position[1], start.position[2] + 0.40), 0.0)
        world.rotor_speeds = [0.0] * 4
        dt = 1 / 240
        heights, offsets = [], []
        for k in range(240 * 8):
            pose = deck_pose(kin.state(k * dt), lever)
            world.step([0.0] * 4, 0.0, (0.0, 0.0, 0.0), 1, [pose])
            d = np.subtract(world.uav_state().position, pose.position)
            r = np.reshape(pose.rotation, (3, 3))
            local = r.T @ d  # UAV in the pad frame
            heights.append(local[2])
            offsets.append(np.hypot(local[0], local[1]))
        h = np.array(heights[240:])
        assert np.all(h > 0.37) and np.all(h < 0.41)  # rests on its gear (0.39 m)
        assert max(offsets) < 0.02  # friction carries it with the swaying deck
    finally:
        world.close()


# --- many-component models: the phasor fast path ---------------------------


@pytest.fixture(scope="module")
def irregular():
    return deck_model("irregular", sea_state=5, heading_deg=150.0, speed_kn=12.0, rng=11)


def test_small_models_keep_the_plain_float_path(model) -> None:
    assert DeckKinematics(model)._fast is None
    assert DeckKinematics(deck_model("sea_state_5", rng=1, n_components=32))._fast is None
    assert DeckKinematics(deck_model("sea_state_5", rng=1, n_components=33))._fast is not None


def test_plain_float_path_results_unchanged() -> None:
    """The paper's presets evaluate exactly as the plain-float loops always did."""
    m = deck_model("sea_state_5_paper")
    kin = DeckKinematics(m)
    for t in (0.0, 3.3, 517.25):
        want = []
        for comp in (m.heave, m.pitch, m.roll):
            want.append(sum(float(a) * math.sin(float(w) * t + float(p)) for a, w, p in comp))
        assert list(kin.state(t)[:3]) == want


def _env_like_times(t0: float, steps: int, substeps: int = 8) -> list[float]:
    """Times as the env forms them: t0 + t with t accumulated in float."""
    t, out = 0.0, []
    for _ in range(steps):
        out.append(t0 + t)
        t += substeps / 240
    return out


def test_fast_path_matches_the_model_on_env_times(irregular) -> None:
    kin = DeckKinematics(irregular)
    assert kin._fast is not None
    offsets = np.arange(8) / 240
    for ts in _env_like_times(731.4, 400):
        s = kin.state(ts)
        np.testing.assert_allclose(s[:3], irregular.motion(ts), rtol=0, atol=1e-11)
        np.testing.assert_allclose(s[3:], irregular.rates(ts), rtol=0, atol=1e-11)
    ts = 731.4 + 401 * 8 / 240
    got = np.array(kin.states(ts + offsets))
    np.testing.assert_allclose(got[:, :3], irregular.motion(ts + offsets), atol=1e-11)
    np.testing.assert_allclose(got[:, 3:], irregular.rates(ts + offsets), atol=1e-11)
    acc = irregular.accelerations(ts)
    want = acc[0] - LEVER[0] * acc[1] + LEVER[1] * acc[2]
    assert kin.pad_vertical_acceleration(ts, LEVER) == pytest.approx(want, abs=1e-10)


def test_fast_path_matches_the_model_off_grid_and_backwards(irregular) -> None:
    kin = DeckKinematics(irregular)
    rng = np.random.default_rng(0)
    times = np.concatenate([[10.0], rng.uniform(0.0, 2000.0, 30), [10.0 + 1 / 240, 9.5]])
    for t in times:
        s = kin.state(float(t))
        np.testing.assert_allclose(s[:3], irregular.motion(t), atol=1e-11)
        np.testing.assert_allclose(s[3:], irregular.rates(t), atol=1e-11)
    odd = np.array([5.0, 5.001, 5.01])  # not on the physics grid
    np.testing.assert_allclose(np.array(kin.states(odd))[:, :3], irregular.motion(odd), atol=1e-11)


def test_fast_path_stays_exact_over_a_long_episode(irregular) -> None:
    """Rotations are re-synchronised: no drift after 20 minutes of steps."""
    kin = DeckKinematics(irregular)
    times = _env_like_times(12.0, 36_000, substeps=8)
    for ts in times:
        kin.state(ts)
    last = times[-1]
    np.testing.assert_allclose(kin.state(last)[:3], irregular.motion(last), atol=1e-11)
