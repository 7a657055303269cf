"""Bad input raises a clear error naming the field (and the range) at gym.make or
call time, instead of being accepted silently or failing late and obscurely."""

from __future__ import annotations

import math
import re
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from ship_landing_env.deck import deck_model
from ship_landing_env.deck.rest import RestCriteria
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.validation import (
    ArgumentTypeError,
    check_integer,
    check_number,
    check_vector,
)

LANDING, TIMING = "ShipLanding/Landing-v0", "ShipLanding/Timing-v0"


def make(env_id: str = LANDING, **kwargs: Any) -> gym.Env:
    return gym.make(env_id, forecaster=kwargs.pop("forecaster", None), **kwargs)


# --- the one number rule ---------------------------------------------------------


@pytest.mark.parametrize(
    "bad", [True, False, np.bool_(True), "1", b"1", None, [1.0], np.array([1.0]), 1 + 0j]
)
def test_a_number_is_no_bool_string_or_array(bad: Any) -> None:
    with pytest.raises(ArgumentTypeError, match=r"speed: must be a number in \[0, 5\]"):
        check_number("speed", bad, 0, 5)
    with pytest.raises(ArgumentTypeError, match=r"count: must be an integer >= 1"):
        check_integer("count", bad)


def test_wrong_types_are_type_errors_and_value_errors() -> None:
    with pytest.raises(TypeError):
        check_number("x", "1")
    with pytest.raises(ValueError):
        check_number("x", "1")


@pytest.mark.parametrize(
    "good", [1, 1.5, np.float32(1.5), np.int8(1), np.float64(2.0), np.array(3.0)]
)
def test_numpy_scalars_and_0d_arrays_are_numbers(good: Any) -> None:
    v = check_number("x", good, 0, 5)
    assert type(v) is float and v == float(good)


@pytest.mark.parametrize(
    ("value", "kwargs", "match"),
    [
        (math.nan, {}, "finite"),
        (math.inf, {}, "finite"),
        (10**400, {"lo": 0}, ">= 0"),
        (0.0, {"lo": 0, "hi": 1, "lo_open": True}, r"\(0, 1\]"),
        (1.0, {"lo": 0, "hi": 1, "hi_open": True}, r"\[0, 1\)"),
        (-0.1, {"lo": 0}, "finite number >= 0"),
        (2.0, {"hi": 1}, "finite number <= 1"),
    ],
)
def test_number_ranges_are_quoted(value: Any, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        check_number("x", value, **kwargs)


def test_integers() -> None:
    assert check_integer("n", np.int64(3)) == 3 and type(check_integer("n", np.int64(3))) is int
    assert check_integer("n", 20.0) == 20  # integral floats are integers
    assert check_integer("n", np.array(4)) == 4
    for bad in (2.5, 0, 11):
        with pytest.raises(ValueError, match=r"n: must be an integer in 1..10"):
            check_integer("n", bad, 1, 10)


def test_vectors() -> None:
    entries = (("a", 0.0, 1.0), ("b", 0.0, 1.0))
    assert check_vector("v", np.array([0.5, 1.0]), entries) == (0.5, 1.0)
    assert check_vector("v", [np.float32(0.5), 0], entries) == (0.5, 0.0)
    with pytest.raises(ArgumentTypeError, match=r"v: expected 2 numbers \(a, b\), got '01'"):
        check_vector("v", "01", entries)
    with pytest.raises(ValueError, match=r"shape \(1, 2\)"):
        check_vector("v", np.zeros((1, 2)), entries)
    with pytest.raises(ValueError, match="3 entries"):
        check_vector("v", (0, 0, 0), entries)
    with pytest.raises(ArgumentTypeError, match=r"v\[1\] \(b\)"):
        check_vector("v", (0, True), entries)
    with pytest.raises(ArgumentTypeError, match="set"):
        check_vector("v", {0.0, 1.0}, entries)


# --- rest and landing criteria ---------------------------------------------------


@pytest.mark.parametrize(
    ("field", "bad", "match"),
    [
        ("securing_time_s", 1e6, r"securing_time_s: must be a number in \[0.0, 60.0\]"),
        ("securing_time_s", -1.0, r"\[0.0, 60.0\]"),
        ("max_pad_vertical_speed_mps", 1e9, r"\(0.0, 20.0\]"),
        ("max_pad_vertical_speed_mps", math.inf, r"\(0.0, 20.0\]"),
        ("max_roll_rad", True, r"max_roll_rad: must be a number in \(0.0, 1.57"),
        ("max_pitch_rad", "0.03", "max_pitch_rad"),
        ("max_roll_rad", np.array([0.05]), r"max_roll_rad.*shape \(1,\)"),
    ],
)
def test_rest_criteria_fields_are_bounded(field: str, bad: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make(rest_criteria={field: bad})


@pytest.mark.parametrize(
    ("field", "bad"),
    [
        ("max_sink_rate_mps", True),
        ("max_sink_rate_mps", 21.0),
        ("max_miss_distance_m", "1"),
        ("max_miss_distance_m", 0.0),
        ("max_tilt_rad", np.array([0.1])),
        ("max_tilt_rad", 2.0),
    ],
)
def test_landing_criteria_fields_are_bounded(field: str, bad: Any) -> None:
    with pytest.raises(ValueError, match=f"landing_criteria.{field}: must be a number in"):
        make(landing_criteria={field: bad})


def test_criteria_accept_numpy_floats_and_store_floats() -> None:
    env = make(
        rest_criteria={"max_roll_rad": np.float32(0.05), "securing_time_s": np.int64(3)},
        landing_criteria={"max_tilt_rad": np.float32(0.1)},
    )
    rest, limits = env.unwrapped.rest, env.unwrapped.limits
    assert type(rest.max_roll_rad) is float and rest.max_roll_rad == float(np.float32(0.05))
    assert type(rest.securing_time_s) is float and rest.securing_time_s == 3.0
    assert type(limits.max_tilt_rad) is float
    env.close()
    assert RestCriteria(securing_time_s=60.0).securing_time_s == 60.0  # the bound itself
    assert RestCriteria.from_degrees(max_roll_deg=np.float32(3.0)).max_roll_rad > 0


def test_criteria_unknown_fields_and_wrong_types_are_named() -> None:
    with pytest.raises(ValueError, match=r"rest_criteria: unknown field\(s\) \['max_yaw'\]"):
        cfg.check_rest_criteria({"max_yaw": 1.0})
    with pytest.raises(ValueError, match="landing_criteria: expected a LandingCriteria"):
        cfg.check_landing_criteria([1.5, 1.0, 0.1])
    assert cfg.check_landing_criteria(None) == LandingCriteria()


# --- sensor noise, lever arm, scalars, choices ---------------------------------------


@pytest.mark.parametrize(
    ("noise", "match"),
    [
        ([1e19, 0, 0], r"sensor_noise\[0\] \(heave m\): must be a number in \[0.0, 10.0\]"),
        ([0, 0.6, 0], r"sensor_noise\[1\] \(pitch rad\): must be a number in \[0.0, 0.5\]"),
        ([0, 0, math.nan], r"sensor_noise\[2\] \(roll rad\)"),
        ([0, math.inf, 0], r"sensor_noise\[1\]"),
        ([0, 0, True], r"sensor_noise\[2\].*bool"),
        (0.05, "sensor_noise: expected a level name"),
        (np.zeros((3, 1)), r"sensor_noise.*shape \(3, 1\)"),
        (["mru"], "sensor_noise: expected 3 numbers"),
    ],
)
def test_sensor_noise_is_bounded_and_finite(noise: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make(sensor_noise=noise)


def test_sensor_noise_accepts_levels_and_arrays() -> None:
    np.testing.assert_array_equal(
        cfg.check_sensor_noise(np.array([10.0, 0.5, 0.5])), [10, 0.5, 0.5]
    )
    np.testing.assert_array_equal(cfg.check_sensor_noise("none"), [0, 0, 0])
    assert cfg.check_sensor_noise(None).shape == (3,)


@pytest.mark.parametrize(
    ("arm", "match"),
    [
        ("12", r"lever_arm: expected 2 numbers \(x fwd, y port\), got '12' \(str\)"),
        ((True, False), r"lever_arm\[0\] \(x fwd\): must be a number in \[-70.0, 70.0\], got True"),
        (np.array([[1.0, 2.0]]), r"lever_arm.*shape \(1, 2\)"),
        (np.array([1.0]), "lever_arm: expected 2 numbers"),
        (5.0, "lever_arm: expected 2 numbers"),
        ((0.0, 8.0), r"lever_arm\[1\] \(y port\): must be a number in \[-7.0, 7.0\]"),
    ],
)
def test_lever_arm_needs_two_numbers(arm: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make(lever_arm=arm)


def test_lever_arm_as_array_is_fine() -> None:
    env = make(lever_arm=np.array([1.0, 2.0]))
    assert env.unwrapped.lever_arm == (1.0, 2.0)
    assert all(type(v) is float for v in env.unwrapped.lever_arm)
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"episode_seconds": True}, r"episode_seconds: must be a number in \(0.0, 86400.0\]"),
        ({"episode_seconds": np.array([10.0])}, r"episode_seconds.*shape \(1,\)"),
        ({"episode_seconds": "60"}, "episode_seconds.*str"),
        ({"success_bonus": True}, "success_bonus"),
        ({"control_hz": True}, "control_hz: must be a divisor of 240 Hz"),
        ({"control_hz": np.array([30, 60])}, r"control_hz.*shape \(2,\)"),
        ({"control_hz": 30.5}, "control_hz: must be a divisor"),
        ({"control_hz": "30"}, "control_hz.*str"),
        ({"sea": np.array(["knox", "knox"])}, "sea"),
        ({"sea": 5}, "sea"),
        ({"forecaster": np.array(["ar", "lstm"])}, "forecaster"),
        ({"distance_weight": np.bool_(False)}, "distance_weight"),
    ],
)
def test_scalars_and_names_are_checked_by_type(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


def test_timing_kwargs_reject_bools() -> None:
    with pytest.raises(ValueError, match=r"hold_height_m: must be a number in \[1.5, 15.0\]"):
        make(TIMING, hold_height_m=True)


def test_0d_arrays_and_numpy_scalars_are_fine_as_scalars() -> None:
    env = make(episode_seconds=np.array(10.0), control_hz=np.int64(30))
    assert env.unwrapped.episode_seconds == 10.0 and env.unwrapped.control_hz == 30
    env.close()


def test_n_components_is_an_integer() -> None:
    for bad in (True, "4", 2.5, 0, np.array([4]), 2001, 10**6):
        with pytest.raises(ValueError, match=r"n_components: must be an integer in 1\.\.2000"):
            deck_model("sea_state_5", rng=0, n_components=bad)
    assert deck_model("sea_state_5", rng=0, n_components=np.int64(3)).n_components == (3, 3, 3)


def test_sine_seas_are_bounded_at_make() -> None:
    # before: n_components=10**6 took 30 s and 5.2 GB at reset; a 1e9-m sine ended
    # every episode at its first step
    with pytest.raises(ValueError, match=r"n_components: must be an integer in 1\.\.2000"):
        make(TIMING, sea_options={"n_components": 10**6})
    for ch, amp, unit, top in (("heave", 1e9, "m", 20.0), ("roll", 2.0, "rad", 0.8)):
        with pytest.raises(ValueError, match=rf"{ch}: amplitude .* {unit} out of range; "):
            make(TIMING, sea_options={ch: [[amp, 0.5, 0.0]]})
        make(TIMING, sea_options={ch: [[top, 0.5, 0.0]]}).close()  # the bound itself
    too_many = np.tile([[0.001, 0.5, 0.0]], (6001, 1))
    with pytest.raises(ValueError, match=r"pitch: 6001 components; allowed: 1 to 6000"):
        make(TIMING, sea_options={"pitch": too_many})


@pytest.mark.parametrize(
    "env_id", [LANDING, TIMING, "ShipLanding/Timing-v1", "ShipLanding/Landing-v2"]
)
def test_one_reset_contract_on_every_id(env_id: str) -> None:
    env = make(env_id)
    keys = ["start_scale"] if env_id.split("/")[1].startswith("Landing") else []
    with pytest.raises(
        TypeError, match=re.escape(f"options: must be None or a dict with keys {keys}")
    ):
        env.reset(seed=0, options="str")  # before: AttributeError on Landing, ignored on Timing
    with pytest.raises(ValueError, match="options: unknown key 'bogus'; allowed: "):
        env.reset(seed=0, options={"bogus": 1})
    if not keys:  # before: every Timing id ignored every option
        with pytest.raises(ValueError, match="'start_scale'; allowed: none on this id"):
            env.reset(seed=0, options={"start_scale": 0.5})
    for bad in (True, np.bool_(False)):  # before: seed=True was seed 1
        with pytest.raises(TypeError, match=r"seed: must be None or an integer >= 0, got"):
            env.reset(seed=bad)
    a, _ = env.reset(seed=1, options={})
    b, _ = env.reset(seed=1, options=None)
    np.testing.assert_array_equal(a, b)
    env.close()


@pytest.mark.parametrize(
    "bad", [np.ones(4, dtype=bool), [True, False, True, False], np.zeros(4, np.int64), [0, 1, 0, 0]]
)
def test_landing_actions_must_be_floating_point(bad: Any) -> None:
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be 4 floating-point numbers"):
        env.step(bad)  # before: True was read as full authority
    env.step([0.0, 0.5, 0.0, 0.0])  # Python floats are fine
    env.close()


# --- render_mode -------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [1, True, np.array(["human", "rgb_array"]), np.array("human")])
def test_render_mode_must_be_a_name(bad: Any) -> None:
    from ship_landing_env.envs import LandingEnv

    with pytest.raises(ValueError, match=r"render_mode: must be (one of \[)?None"):
        LandingEnv(render_mode=bad, forecaster=None)
    with pytest.raises(ArgumentTypeError, match="render_mode"):
        bad in cfg.RENDER_MODES  # noqa: B015  (gym.make's test of the mode)


def test_render_modes_list_behaves_as_a_list() -> None:
    assert "human" in cfg.RENDER_MODES and "rgb_array_list" not in cfg.RENDER_MODES
    assert None not in cfg.RENDER_MODES and list(cfg.RENDER_MODES) == ["human", "rgb_array"]
    assert cfg.check_render_mode(None) is None and cfg.check_render_mode("rgb_array")


@pytest.mark.parametrize("bad", [1, np.array(["human", "rgb_array"])])
def test_gym_make_names_a_bad_render_mode(bad: Any) -> None:
    from ship_landing_env.envs.base import ShipLandingBase

    if ShipLandingBase.metadata["render_modes"] is not cfg.RENDER_MODES:
        pytest.xfail("needs ShipLandingBase.metadata['render_modes'] = cfg.RENDER_MODES")
    with pytest.raises(ValueError, match="render_mode: must be None, 'human' or 'rgb_array'"):
        make(render_mode=bad)


# --- actions --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def timing_env() -> Any:
    env = make(TIMING, sensor_noise="none")
    env.reset(seed=0)
    yield env
    env.close()


@pytest.mark.parametrize(
    "bad", [2, -1, math.nan, "1", 1.0, np.float64(1.0), np.array([1]), None, np.bool_(True)]
)
def test_timing_actions_outside_discrete_2_raise(timing_env: Any, bad: Any) -> None:
    assert not timing_env.action_space.contains(bad)
    with pytest.raises(ValueError, match=r"action: must be in Discrete\(2\) \(0 hold, 1 commit\)"):
        timing_env.step(bad)
    assert not timing_env.unwrapped.committed  # nothing happened


@pytest.mark.parametrize("good", [0, np.int64(0), np.int32(0), np.array(0), np.array(0, np.uint8)])
def test_timing_accepts_integers_and_0d_arrays(timing_env: Any, good: Any) -> None:
    timing_env.step(good)
    assert not timing_env.unwrapped.committed


def test_timing_commit_as_numpy_0d_array_commits() -> None:
    for one in (1, np.int64(1), np.array(1)):
        assert cfg.check_commit_action(one) is True
        assert gym.spaces.Discrete(2).contains(one)
    env = make(TIMING)
    env.reset(seed=0)
    obs, *_ = env.step(np.array(1))
    assert env.unwrapped.committed and obs[env.unwrapped.layout.committed] == 1.0
    env.close()


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.zeros((2, 2)), r"shape \(2, 2\)"),
        (np.zeros((1, 4)), r"shape \(1, 4\)"),
        (np.zeros((4, 1)), r"shape \(4, 1\)"),
        (np.zeros(3), r"shape \(3,\)"),
        (0.0, r"got 0.0 \(float\)"),
        (["0", "0", "0", "0"], "str|list"),
        ([0.0, 0.0, 0.0, None], "list"),
        ("0000", "str"),
        ([[0.0, 0.0], [0.0]], "list"),
    ],
)
def test_landing_actions_must_have_shape_4(bad: Any, match: str) -> None:
    env = make()
    env.reset(seed=0)
    with pytest.raises(
        ValueError, match=r"action: must be 4 floating-point numbers, Box\(-1, 1, \(4,\)\)"
    ):
        env.step(bad)
    with pytest.raises(ValueError, match=match):
        env.step(bad)
    env.close()


def test_landing_nan_entries_still_mean_zero() -> None:
    assert cfg.check_landing_action([math.nan, 0.5, -2.0, 1])[1:] == [0.5, -2.0, 1.0]
    outs = []
    for action in (np.array([np.nan, 0.0, np.nan, 0.0], np.float32), np.zeros(4, np.float32)):
        env = make(sensor_noise="none")
        env.reset(seed=3)
        for _ in range(5):
            obs, *_ = env.step(action)
        outs.append(obs)
        env.close()
    np.testing.assert_array_equal(outs[0], outs[1])


# --- forecaster output ---------------------------------------------------------------------


def test_check_forecast_passes_good_forecasts_through() -> None:
    good = np.zeros((20, 3))
    assert cfg.check_forecast(good, 20, "Mine") is good  # no copy
    out = cfg.check_forecast(np.ones((2, 3), np.float32), 2, "Mine")
    assert out.dtype == np.float64 and out.shape == (2, 3)
    assert cfg.check_forecast([[0, 0, 0]], 1, "Mine").dtype == np.float64


@pytest.mark.parametrize(
    ("returned", "match"),
    [
        (np.full((20, 3), np.nan), r"60 NaN or infinite values \(rows \[0, 1, 2"),
        (
            np.r_[np.zeros((19, 3)), [[0.0, np.inf, 0.0]]],
            r"1 NaN or infinite values \(rows \[19\]\)",
        ),
        (np.zeros((20, 2)), r"an array of shape \(20, 2\)"),
        (np.zeros((19, 3)), r"an array of shape \(19, 3\)"),
        (np.zeros(60), r"an array of shape \(60,\)"),
        (np.zeros((1, 20, 3)), r"an array of shape \(1, 20, 3\)"),
        (None, r"returned None \(NoneType\)"),
        ("soon", r"returned 'soon' \(str\)"),
        ([[0, 0], [0, 0, 0]], r"returned \[\[0, 0\], \[0, 0, 0\]\] \(list\)"),
        (np.zeros((20, 3), complex), "dtype complex128"),
    ],
)
def test_check_forecast_names_the_forecaster_and_what_it_returned(
    returned: Any, match: str
) -> None:
    with pytest.raises(ValueError, match=r"^forecaster Mine: predict returned") as err:
        cfg.check_forecast(returned, 20, "Mine")
    assert err.match(match)
    assert err.match(r"expected finite \[heave m, pitch rad, roll rad\] rows of shape \(20, 3\)")


# --- closed environments -----------------------------------------------------------------


@pytest.mark.parametrize("env_id", [LANDING, TIMING])
def test_step_and_reset_after_close_raise_clearly(env_id: str) -> None:
    env = make(env_id)
    env.reset(seed=0)
    env.close()
    env.close()  # twice is fine
    assert env.unwrapped.world.closed
    with pytest.raises(RuntimeError, match="the environment is closed"):
        env.step(env.action_space.sample())
    with pytest.raises(RuntimeError, match="the environment is closed"):
        env.reset(seed=1)
    with pytest.raises(RuntimeError, match="the environment is closed"):
        env.unwrapped.world.uav_state()


def test_close_before_reset_and_render_after_close() -> None:
    env = make(render_mode="rgb_array")
    env.close()
    env.close()
    with pytest.raises(RuntimeError, match="the environment is closed"):
        env.reset(seed=0)
    with pytest.raises(RuntimeError, match="World.update_pods: the environment is closed"):
        env.render()


class _NaNForecaster:
    """A forecaster whose predict returns NaN: the env must refuse it loudly."""

    dt, window, horizon = 0.5, 8, 4

    def predict(self, history: object) -> np.ndarray:
        return np.full((self.horizon, 3), np.nan)


def test_env_rejects_a_forecast_with_nan() -> None:
    env = gym.make("ShipLanding/Landing-v0", forecaster=_NaNForecaster())
    with pytest.raises(ValueError, match="_NaNForecaster"):
        env.reset(seed=0)
    env.close()


def test_ezpickle_round_trip_keeps_the_arguments() -> None:
    import pickle

    env = gym.make("ShipLanding/Timing-v0", hold_height_m=5.0, sea="knox").unwrapped
    clone = pickle.loads(pickle.dumps(env))
    assert clone.hold_height_m == 5.0 and clone.sea == "knox"
    a, _ = env.reset(seed=3)
    b, _ = clone.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    env.close()
    clone.close()
