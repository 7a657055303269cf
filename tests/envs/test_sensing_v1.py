"""Honest sensing on the ``-v1`` ids (issue 11): what the controller and the
observation know is measured, not the simulator's truth.

* holding station on Timing-v1, the true UAV-minus-pad vertical speed is far
  larger with realistic sensing than with ``sensing="ideal"``, and grows with
  the ship data link's latency;
* the controller's command depends on the sensor readings only;
* observation entries 0–11 are noisy, 12–17 are the ship link's last delivered
  packet, which is also the forecaster's history (one stream), and the
  forecast age includes the link latency;
* nothing in ``agents/`` or ``scripts/`` reads ``true_relative_state``;
* the four v1 ids are registered with :data:`ship_landing_env.V1_KWARGS`, so the
  parametrised conformance tests of ``test_api.py`` (``env_id`` fixture over
  ``ENV_IDS``: both env checkers, determinism, pickling, vector envs) run on them.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env
from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import DeckKinematics, deck_pose
from ship_landing_env.sim.sensors import Measurement

SEA = "sea_state_5_paper"
REPO = Path(__file__).resolve().parents[2]
V1_IDS = (
    "ShipLanding/Landing-v1",
    "ShipLanding/Timing-v1",
    "ShipLanding/LandingIrregular-v1",
    "ShipLanding/TimingIrregular-v1",
)


# --- 1. holding station: the true relative vertical speed -------------------------

SETTLE_S = 5.0
"""Discarded start of each run: Timing starts the UAV at rest in the world over
a pad that moves at up to 2 m/s, and that transient (≈ 2 s) would dominate the
RMS of the ideal runs (measured 0.01–0.16 m/s with it, 0.011–0.044 without)."""
HOLD_S = 60.0


def hold_station_rms(sensing: Any, seed: int) -> float:
    """RMS of the true UAV-minus-pad vertical speed while Timing-v1 holds station
    (action 0) for :data:`HOLD_S` after :data:`SETTLE_S` (``sensing=None``: the
    id's default, realistic sensing)."""
    kwargs = {} if sensing is None else {"sensing": sensing}
    env = gym.make(
        "ShipLanding/Timing-v1",
        sea=SEA,
        forecaster=None,
        episode_seconds=SETTLE_S + HOLD_S + 1.0,
        **kwargs,
    )
    u: Any = env.unwrapped
    env.reset(seed=seed)
    settle, hold = round(SETTLE_S * u.control_hz), round(HOLD_S * u.control_hz)
    vz = []
    for i in range(settle + hold):
        _, _, term, trunc, info = env.step(0)
        assert not (term or trunc), info
        if i >= settle:
            vz.append(u.true_relative_state()[1][2])
    env.close()
    return math.sqrt(float(np.mean(np.square(vz))))


# Measured (seeds 0–11, m/s): ideal 0.011–0.044; default (link latency 0.1 s)
# 0.200–0.260, 5.7–24× ideal; latency 0.2 s 1.25–1.30× default; latency 0.4 s
# 0.350–0.487, 1.75–1.89× default.
@pytest.mark.parametrize("seed", [0, 3])
def test_holding_station_moves_more_with_realistic_sensing_and_longer_latency(seed: int) -> None:
    ideal = hold_station_rms("ideal", seed)
    default = hold_station_rms(None, seed)
    slower = hold_station_rms({"ship_link": {"latency_s": 0.2}}, seed)
    slowest = hold_station_rms({"ship_link": {"latency_s": 0.4}}, seed)
    assert ideal < 0.06
    assert default > 3.0 * ideal
    assert 0.15 < default < 0.4
    assert slower > 1.1 * default
    assert slowest > 1.4 * default and slowest > 1.2 * slower


# --- 2. the controller reads the sensors only -----------------------------------


def _perturb_truth(u: Any) -> None:
    """Change every piece of the simulator's truth the controller could read:
    the UAV's pose and velocity in PyBullet, the env's copies of them, the deck
    pose and the deck model itself. The actuators' own states (rotor speeds and
    the servos' measured nacelle tilt, which the controller is meant to read)
    are kept."""
    w = u.world
    tilt, speeds = w.tilt, list(w.rotor_speeds)
    s = w.uav_state()
    w.reset_uav(
        (s.position[0] + 3.0, s.position[1] - 2.0, s.position[2] + 1.5), 0.7, (1.0, -2.0, 0.5)
    )
    w.tilt, w.rotor_speeds = tilt, speeds
    u.scene = dataclasses.replace(
        u.scene, rel=(3.0, -2.0, 9.0), vel=(1.0, -2.0, 0.5), vel_rel=(0.8, -2.1, -0.7),
        att=(0.2, -0.15, 0.7), rates=(0.3, -0.4, 0.2),
    )  # fmt: skip
    rough = CompositeSineDeck(
        np.array([[2.0, 0.9, 0.3]]), np.array([[0.05, 0.7, 1.0]]), np.array([[0.08, 0.6, 0.2]])
    )
    u.model, u.kin = rough, DeckKinematics(rough)
    u._deck_state = u.kin.state(u.t0 + u.t)
    u.deck = deck_pose(u._deck_state, u.lever_arm)
    w.set_deck(u.deck)


def _command_before_and_after_perturbing(sensing: str) -> tuple[Any, Any]:
    env = gym.make(
        "ShipLanding/Landing-v1", sea=SEA, forecaster=None, sensing=sensing, episode_seconds=10.0
    )
    u: Any = env.unwrapped
    env.reset(seed=4)
    action = np.array([0.3, -0.2, -0.1, 0.2], dtype=np.float32)
    for _ in range(40):
        env.step(action)
    readings = (u.sensing.rel, u.sensing.vel_rel, u.sensing.att, u.sensing.rates)
    vel_cmd, yaw_rate = (0.5, -0.3, -0.4), 0.1
    before = u._controller_command(vel_cmd, yaw_rate)
    _perturb_truth(u)
    after = u._controller_command(vel_cmd, yaw_rate)
    assert (u.sensing.rel, u.sensing.vel_rel, u.sensing.att, u.sensing.rates) == readings
    env.close()
    return before, after


def test_controller_command_does_not_change_when_only_the_truth_changes() -> None:
    (rotors, tilt), (rotors_after, tilt_after) = _command_before_and_after_perturbing("realistic")
    assert rotors_after == rotors and tilt_after == tilt
    assert len(rotors) == 4 and all(w > 0.0 for w in rotors)


def test_with_ideal_sensing_the_same_perturbation_changes_the_command() -> None:
    (rotors, tilt), (rotors_after, tilt_after) = _command_before_and_after_perturbing("ideal")
    assert max(abs(a - b) for a, b in zip(rotors, rotors_after)) > 10.0  # rad/s
    assert tilt_after != tilt


# --- 3. the observation: noisy UAV state, one deck stream, its age ---------------------


@pytest.mark.parametrize("latency_s", [0.1, 0.4])
def test_observation_is_measured_and_the_deck_is_one_stream(latency_s: float) -> None:
    sensing = {"ship_link": {"latency_s": latency_s}}
    env = gym.make("ShipLanding/Landing-v1", sea=SEA, sensing=sensing, episode_seconds=10.0)
    u: Any = env.unwrapped
    assert u.sensing.link_latency_s == latency_s and u.forecast_dt == 0.5
    env.reset(seed=2)
    delivered: list[Measurement] = []
    link_update = u.sensing.link.update

    def spy(t: float, truth: Any) -> Measurement:
        m = link_update(t, truth)
        delivered.append(m)
        return m

    u.sensing.link.update = spy
    last_row_t, new_rows = u.last_sample_t, 0
    worst = np.zeros(12)
    for _ in range(120):  # 4 s, hovering 8–12 m above the pad
        obs, _, term, trunc, _ = env.step(np.zeros(4, dtype=np.float32))
        assert not (term or trunc)
        rel, vel = u.true_relative_state()
        truth = np.array([*rel, *vel, *u.scene.att, *u.scene.rates], dtype=np.float32)
        assert np.all(obs[:12] != truth), "entries 0–11 must carry the sensors' noise"
        worst = np.maximum(worst, np.abs(obs[:12] - truth))
        packet = delivered[-1]
        assert np.array_equal(obs[12:18], np.asarray(packet.values, dtype=np.float32))
        assert packet.age_s(u.t0 + u.t) >= latency_s - 1e-9  # delivered, so at least this old
        true_deck = u.kin.state(packet.stamp_s)
        assert np.all(np.asarray(packet.values) != true_deck)  # the MRU's noise
        assert abs(packet.values[0] - true_deck[0]) < 0.4  # heave, 1σ ≥ 5 cm
        assert obs[18] >= latency_s - 1e-6
        if u.last_sample_t != last_row_t:  # a new history row arrived with this packet
            new_rows += 1
            last_row_t = u.last_sample_t
            assert u.last_sample_t == packet.stamp_s
            assert np.array_equal(np.float32(u.history[-1]), obs[12:15])
            assert obs[18] == pytest.approx(latency_s, abs=1e-6)
    env.close()
    assert new_rows == 8  # one row per forecast_dt (0.5 s)
    # noisy, not garbage (measured: 2.5 cm, 0.09 / 0.27 m/s horizontal / vertical,
    # 0.26° roll/pitch, 0.95° yaw, 0.3 °/s)
    assert np.all(worst[:3] < 0.15) and np.all(worst[3:6] < 0.6)
    assert np.all(worst[6:9] < math.radians(3.0)) and np.all(worst[9:12] < 0.03)


def test_with_ideal_sensing_entries_0_to_11_are_the_truth() -> None:
    env = gym.make("ShipLanding/Landing-v1", sea=SEA, forecaster=None, sensing="ideal")
    u: Any = env.unwrapped
    env.reset(seed=2)
    for _ in range(10):
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        rel, vel = u.true_relative_state()
        truth = np.array([*rel, *vel, *u.scene.att, *u.scene.rates], dtype=np.float32)
        assert np.array_equal(obs[:12], truth)
    env.close()


# --- 4. nobody flies on the truth --------------------------------------------------------

TRUTH_READERS = ("true_relative_state", "uav_state(")
"""The env's noise-free relative state, and the world's rigid-body truth."""
ALLOWED_TRUTH_USES: dict[str, tuple[str, ...]] = {
    "scripts/studies/wind_figures.py": ("uav_state(",),  # a figure of station keeping in wind
    # measures the hold's true vertical velocity error; the env flies on its sensors
    "scripts/studies/hold_station.py": ("true_relative_state",),
}
"""``path -> names``: documented plot/evaluation uses in ``scripts/``."""


def _truth_readers(folder: str) -> list[str]:
    hits = []
    for path in sorted((REPO / folder).rglob("*")):
        if not path.is_file() or path.suffix in (".pyc", ".png", ".gif", ".pt", ".npz"):
            continue
        text = path.read_text(encoding="utf-8", errors="ignore")
        rel = str(path.relative_to(REPO))
        for name in TRUTH_READERS:
            if name in text and name not in ALLOWED_TRUTH_USES.get(rel, ()):
                hits.append(f"{rel}: {name}")
    return hits


def test_no_policy_wrapper_or_evaluator_reads_the_truth() -> None:
    assert _truth_readers("agents") == []
    assert _truth_readers("scripts") == []
    # the search does find the name where it is defined
    assert any("true_relative_state" in h for h in _truth_readers("ship_landing_env"))


# --- 5. the v1 ids and the conformance tests -------------------------------------------


def test_v1_ids_are_registered_and_covered_by_the_conformance_tests() -> None:
    assert set(V1_IDS) <= set(ship_landing_env.ENV_IDS)  # test_api.py's env_id fixture
    for env_id in V1_IDS:
        kwargs = gym.spec(env_id).kwargs
        assert {k: kwargs[k] for k in ship_landing_env.V1_KWARGS} == ship_landing_env.V1_KWARGS
    api = (REPO / "tests" / "envs" / "test_api.py").read_text(encoding="utf-8")
    for test in ("test_gymnasium_check_env", "test_sb3_check_env", "test_pickle_roundtrip"):
        assert f"def {test}(env_id: str)" in api
