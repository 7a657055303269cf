"""Episode semantics, outcomes, rewards, robustness and resources."""

from __future__ import annotations

import gc
import math
import resource

import gymnasium as gym
import numpy as np
import pybullet as pb
import pytest

from ship_landing_env.envs import OUTCOMES
from ship_landing_env.obs import unpack_observation

TOUCHDOWN_KEYS = {
    "deck_roll_deg",
    "deck_pitch_deg",
    "pad_vertical_speed_mps",
    "sink_rate_mps",
    "miss_distance_m",
    "tilt_rel_deck_deg",
    "time_s",
    "in_rest_period",
}


def run_episode(env: gym.Env, policy, max_steps: int = 20_000) -> tuple[list, dict]:
    rewards = []
    for i in range(max_steps):
        obs, r, term, trunc, info = env.step(policy(i))
        assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
        terms = sum(v for k, v in info.items() if k.startswith("reward_"))
        assert r == pytest.approx(terms, abs=1e-12)  # the reward terms sum to the reward
        rewards.append(r)
        if term or trunc:
            return rewards, info
    raise AssertionError("episode did not end")


@pytest.mark.parametrize(
    ("env_id", "kwargs", "field"),
    [
        ("ShipLanding/Landing-v0", {"control_hz": 25}, "control_hz"),
        ("ShipLanding/Landing-v0", {"episode_seconds": -1.0}, "episode_seconds"),
        ("ShipLanding/Landing-v0", {"sea": "hurricane"}, "sea"),
        ("ShipLanding/Landing-v0", {"sensor_noise": "loud"}, "sensor_noise"),
        ("ShipLanding/Landing-v0", {"lever_arm": (100.0, 0.0)}, "lever_arm"),
        ("ShipLanding/Landing-v0", {"forecaster": "crystal_ball"}, "forecaster"),
        ("ShipLanding/Landing-v0", {"distance_weight": -1.0}, "distance_weight"),
        ("ShipLanding/Landing-v0", {"rest_criteria": {"max_roll_rad": -1.0}}, "max_roll_rad"),
        ("ShipLanding/Landing-v0", {"landing_criteria": {"max_tilt_rad": 3.0}}, "max_tilt_rad"),
        ("ShipLanding/Landing-v0", {"sensor_noise": (0.1, -1.0, 0.0)}, "sensor_noise"),
        ("ShipLanding/Timing-v0", {"hold_height_m": 0.5}, "hold_height_m"),
        ("ShipLanding/Timing-v0", {"descent_duration_s": 100.0}, "descent_duration_s"),
    ],
)
def test_invalid_kwargs_name_the_field(env_id: str, kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        gym.make(env_id, **kwargs)


def test_bad_actions_never_produce_nan() -> None:
    env = gym.make("ShipLanding/Landing-v0")
    env.reset(seed=0)
    bad = [
        np.full(4, np.nan),
        np.array([np.inf, -np.inf, np.inf, np.nan]),
        np.full(4, 1e9, dtype=np.float32),
        np.array([-7.0, 3.0, -2.0, 0.0]),
    ]
    for a in bad * 10:
        obs, r, term, trunc, _ = env.step(a)
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if term or trunc:
            env.reset()
    env.close()
    env = gym.make("ShipLanding/Timing-v0")
    env.reset(seed=0)
    for a in [np.nan, 5, -1, None]:  # outside Discrete(2): a clear error, never a hold
        with pytest.raises(ValueError, match="Discrete"):
            env.step(a)
    obs, *_ = env.step(np.int64(0))
    assert np.all(np.isfinite(obs))
    assert not env.unwrapped.committed  # only 1 commits
    env.close()


def test_time_limit_truncates_with_timeout() -> None:
    env = gym.make("ShipLanding/Timing-v0", episode_seconds=2.0)
    env.reset(seed=0)
    rewards, info = run_episode(env, lambda i: 0, max_steps=61)
    assert len(rewards) == 60
    assert info["outcome"] == "timeout" and info["is_success"] is False
    assert info["touchdown"] is None
    env.close()


def test_commit_touches_down_after_the_profile_duration() -> None:
    env = gym.make("ShipLanding/Timing-v0", sea="sea_state_5_paper")
    env.reset(seed=2)
    _, info = run_episode(env, lambda i: 1 if i == 30 else 0)
    td = info["touchdown"]
    assert set(td) == TOUCHDOWN_KEYS
    assert td["time_s"] - 1.0 == pytest.approx(4.0, abs=0.3)
    assert td["miss_distance_m"] < 0.3 and td["sink_rate_mps"] < 1.5
    assert info["outcome"] in ("success", "outside_rest_period")
    assert info["is_success"] is (info["outcome"] == "success")
    assert info["is_success"] is (td["in_rest_period"] and info["outcome"] == "success")
    env.close()


def test_landing_descent_ends_in_a_judged_touchdown() -> None:
    env = gym.make("ShipLanding/Landing-v0", sea="knox")
    env.reset(seed=0)
    u = env.unwrapped

    def descend(i: int) -> np.ndarray:
        x, y, _ = u.scene.rel
        return np.array([-0.5 * x, -0.5 * y, -0.4, 0.0], dtype=np.float32)

    _, info = run_episode(env, descend)
    assert info["outcome"] in OUTCOMES and info["outcome"] != "crash"
    assert info["touchdown"]["miss_distance_m"] < 0.5
    env.close()


def test_hitting_the_hangar_is_a_crash() -> None:
    env = gym.make("ShipLanding/Landing-v0", sea="knox")
    env.reset(seed=0)
    u = env.unwrapped

    def low_and_forward(i: int) -> np.ndarray:  # down to 3 m, then into the hangar wall
        return np.array([0.0, 0.0, -0.5, 0.0] if u.scene.rel[2] > 3.0 else [0.7, 0.0, 0.0, 0.0])

    _, info = run_episode(env, low_and_forward)
    assert info["outcome"] == "crash" and info["is_success"] is False
    env.close()


def test_climbing_away_is_out_of_bounds() -> None:
    env = gym.make("ShipLanding/Landing-v0")
    env.reset(seed=0)
    rewards, info = run_episode(env, lambda i: np.array([0, 0, 1.0, 0], dtype=np.float32))
    assert info["outcome"] == "out_of_bounds"
    assert rewards[-1] < -40  # failure penalty
    env.close()


def test_unpack_observation_and_forecast_dt() -> None:
    env = gym.make("ShipLanding/Timing-v0", forecaster="oracle", sensor_noise="none")
    obs, _ = env.reset(seed=4)
    u = env.unwrapped
    for _ in range(20):
        obs, *_ = env.step(0)
    o = unpack_observation(obs, u.layout)
    assert o.forecast.shape == (u.forecast_horizon, 3) and u.forecast_dt == 0.5
    np.testing.assert_allclose(o.pos_rel_pad_m, u.scene.rel, atol=1e-5)
    t_rows = u.last_sample_t + u.forecast_dt * (1 + np.arange(u.forecast_horizon))
    np.testing.assert_allclose(o.forecast, u.model.motion(t_rows), atol=1e-5)
    assert o.forecast_age_s == pytest.approx(u.t0 + u.t - u.last_sample_t, abs=1e-4)
    assert o.committed is False
    env.close()


class CountingForecaster:
    dt, window, horizon = 0.5, 40, 20

    def __init__(self) -> None:
        self.calls = 0

    def predict(self, history: np.ndarray) -> np.ndarray:
        assert history.shape == (40, 3)
        self.calls += 1
        return np.repeat(history[-1:], 20, axis=0)


def test_forecast_recomputed_only_on_new_samples() -> None:
    fc = CountingForecaster()
    env = gym.make("ShipLanding/Timing-v0", forecaster=fc)
    env.reset(seed=0)
    assert fc.calls == 1  # prefilled history, one forecast
    for _ in range(150):  # 5 s at 30 Hz, sensor at 2 Hz
        env.step(0)
    assert fc.calls == 11
    env.close()


def test_no_forecaster_drops_the_block() -> None:
    env = gym.make("ShipLanding/Landing-v0", forecaster=None)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (19,)
    env.close()


def test_rgb_array_render() -> None:
    env = gym.make("ShipLanding/Timing-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    env.close()


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.mark.slow
def test_make_close_cycles_leak_neither_clients_nor_memory() -> None:
    for _ in range(20):  # warm-up
        gym.make("ShipLanding/Landing-v0").close()
    gc.collect()
    # the lowest free client slot now: other tests in this worker process may hold some
    # (the evaluation's per-process env cache), so compare against it, not a constant
    first = pb.connect(pb.DIRECT)
    pb.disconnect(first)
    before = rss_mb()
    for i in range(1000):
        env = gym.make("ShipLanding/Landing-v0")
        env.reset(seed=i)
        env.step(env.action_space.sample())
        env.close()
    gc.collect()
    assert rss_mb() - before < 50.0
    probe = pb.connect(pb.DIRECT)
    try:
        assert probe <= first + 2  # closed clients freed their slots (1000 were opened)
    finally:
        pb.disconnect(probe)


def test_invalid_render_mode_is_named() -> None:
    from ship_landing_env.envs import LandingEnv

    with pytest.raises(ValueError, match="render_mode"):
        LandingEnv(render_mode="ascii")


@pytest.mark.slow
def test_record_video_wrapper(tmp_path) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make("ShipLanding/Timing-v0", render_mode="rgb_array", episode_seconds=1.0)
    videos = tmp_path / "videos"  # a new folder: RecordVideo warns when it exists
    env = RecordVideo(env, str(videos), episode_trigger=lambda e: e == 0, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(0)
        done = term or trunc
    env.close()
    assert list(videos.glob("*.mp4"))


def test_zero_action_holds_station_relative_to_the_heaving_pad() -> None:
    env = gym.make("ShipLanding/Landing-v0")
    obs, _ = env.reset(seed=1)
    heights, pad_speed = [], []
    for _ in range(600):
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        heights.append(obs[2])
        pad_speed.append(abs(env.unwrapped.deck.velocity[2]))
    assert max(pad_speed) > 0.5  # the pad really heaves ...
    assert np.ptp(heights) < 0.4  # ... and the UAV follows it
    env.close()


def test_named_forecasters_and_bad_instances() -> None:
    from predictors import forecaster_names

    assert "lstm" in forecaster_names()
    for name in forecaster_names():
        # every named forecaster must load: a missing weight file fails here
        env = gym.make("ShipLanding/Landing-v0", forecaster=name)
        assert env.unwrapped.forecast_horizon > 0
        if name == "lstm":  # the shipped export: dt 0.5 s, window 40, horizon 20
            u = env.unwrapped
            assert (u.forecast_dt, u.forecast_window, u.forecast_horizon) == (0.5, 40, 20)
        obs, _ = env.reset(seed=0)
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        assert obs.shape == (19 + 3 * env.unwrapped.forecast_horizon,)
        assert np.all(np.isfinite(obs))
        env.close()
    with pytest.raises(ValueError, match="forecaster"):
        gym.make("ShipLanding/Landing-v0", forecaster=object())
