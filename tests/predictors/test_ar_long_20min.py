"""``ar_long_20min``: ar_long's AR(96) on 20 minutes of history, with its own spread
calibration; registered, refuses another window by name, and flies in an env (which
fills the 2,400-row history at reset)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401
from assets import asset_path
from predictors import load_forecaster
from predictors.ar_long import load_ar_long, load_ar_long_20min


def test_it_is_ar_long_on_a_longer_record_with_its_own_spread() -> None:
    long, short = load_ar_long_20min(), load_ar_long()
    assert (long.window, short.window) == (2400, 600)
    assert (long.order, long.ridge, long.dt, long.horizon) == (
        short.order, short.ridge, short.dt, short.horizon,
    )  # fmt: skip
    data = json.loads(asset_path("forecaster", "ar_long_20min.json").read_text())
    np.testing.assert_array_equal(long.std_scale, np.asarray(data["std_scale"]))
    assert 0.8 < long.std_scale.min() and long.std_scale.max() < 1.25  # near the textbook
    assert not np.array_equal(long.std_scale, short.std_scale)
    refit: Any = load_forecaster("ar_long_20min", refit_every=4)
    assert refit.refit_every == 4


def test_another_window_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"load_forecaster\('ar_long_20min'\): unknown keyword"):
        load_forecaster("ar_long_20min", window=600)
    other = tmp_path / "mine.json"
    data = json.loads(asset_path("forecaster", "ar_long_20min.json").read_text())
    data["config"]["window"] = 1200
    other.write_text(json.dumps(data))
    assert load_ar_long_20min(path=other).window == 1200  # another file is its own choice


def test_its_forecast_is_the_fit_of_the_whole_record() -> None:
    """On a 20-minute record of three sines the fit forecasts the next 10 s closely."""
    t = 0.5 * np.arange(2400)
    rec = np.stack([np.sin(0.6 * t), 0.02 * np.sin(0.5 * t + 1), 0.03 * np.cos(0.45 * t)], 1)
    mean, std = load_ar_long_20min().predict_distribution(rec)
    future = 0.5 * np.arange(2400, 2420)
    truth = np.stack(
        [np.sin(0.6 * future), 0.02 * np.sin(0.5 * future + 1), 0.03 * np.cos(0.45 * future)], 1
    )
    assert np.abs(mean - truth).max() < 1e-3 and (std > 0).all()


def test_an_env_flies_with_it() -> None:
    env: Any = gym.make("ShipLanding/Timing-v2", forecaster="ar_long_20min", forecast_spread=True,
                   wind=None, sea="ship_sea")  # fmt: skip
    try:
        obs, _ = env.reset(seed=3)
        assert env.unwrapped.observer.history.shape == (2400, 3)
        for _ in range(20):
            obs, *_ = env.step(0)
        assert np.isfinite(obs).all()
    finally:
        env.close()


def test_its_window_probability_is_fitted_and_reads_its_long_history() -> None:
    from predictors import load_window_predictor, window_predictor_names

    assert {"ar_long", "ar_long_20min"} <= set(window_predictor_names())
    wp = load_window_predictor("ar_long_20min")
    assert wp.spread_scale == 0.9 and wp.window == 2400 and wp.dt == 0.5
    calm = np.zeros((2400, 3))
    calm[:, 0] = 0.3 * np.sin(0.5 * 0.5 * np.arange(2400))  # heave only: never rolls
    assert wp.probability(calm, 3.0) > 0.9
    rolling = calm.copy()
    rolling[:, 2] = 0.3 * np.sin(0.6 * 0.5 * np.arange(2400))  # ±17° of roll
    assert wp.probability(rolling, 3.0) < 0.1


def test_window_20min_is_the_window_rule_on_its_env() -> None:
    from agents.policies.registry import make_policy, policy_env_kwargs

    kwargs = policy_env_kwargs("window_20min")
    assert kwargs == {"forecaster": "ar_long_20min", "forecast_spread": True}
    env: Any = gym.make("ShipLanding/Timing-v2", wind=None, sea="ship_sea", **kwargs)
    try:
        policy: Any = make_policy("window_20min", env)
        assert policy.rule == "window" and policy._window.forecaster.window == 2400
        obs, _ = env.reset(seed=5)
        assert int(policy.predict(obs)[0]) in (0, 1)
    finally:
        env.close()
    plain: Any = gym.make("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    try:
        assert make_policy("window", plain)._window.forecaster.window == 600  # type: ignore[attr-defined]
    finally:
        plain.close()
