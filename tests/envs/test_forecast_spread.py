"""``forecast_spread=True``: the forecast's standard deviations in the observation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from ship_landing_env.obs import FORECAST_SCALE, ObservationLayout, unpack_observation


def test_layout_places_the_spread_after_the_forecast() -> None:
    plain = ObservationLayout(20, timing=True, wind=True)
    spread = ObservationLayout(20, timing=True, wind=True, spread=True)
    assert spread.size == plain.size + 60
    assert spread.forecast == plain.forecast
    assert spread.forecast_std == slice(79, 139)
    assert (spread.committed, spread.descent_elapsed) == (139, 140)
    assert spread.wind_over_deck == slice(141, 144)
    rows = spread.rows()
    assert len(rows) == spread.size and "row 0 heave std" in rows[79][1]
    with pytest.raises(AttributeError, match="forecast_spread=True"):
        _ = plain.forecast_std
    o = np.arange(spread.size, dtype=np.float32)
    ob = unpack_observation(o, spread)
    assert ob.forecast_std is not None
    np.testing.assert_allclose(ob.forecast_std[0], np.arange(79, 82) * np.asarray(FORECAST_SCALE))
    assert ob.committed and ob.descent_elapsed_s == 140.0
    assert unpack_observation(np.zeros(plain.size), plain).forecast_std is None


def test_env_passes_the_forecasters_spread() -> None:
    env = gym.make("ShipLanding/TimingIrregular-v1", forecaster="ar_long", forecast_spread=True)
    u = env.unwrapped
    obs, _ = env.reset(seed=3)
    for _ in range(40):  # past a new history sample
        obs, *_ = env.step(0)
    ob = unpack_observation(obs, u.layout)
    mean, sd = u.forecaster.predict_distribution(u.history)
    np.testing.assert_allclose(ob.forecast, mean, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(ob.forecast_std, sd, rtol=1e-5, atol=1e-7)
    assert np.all(ob.forecast_std > 0) and np.all(np.diff(ob.forecast_std[:, 0]) >= 0)
    env.close()


def test_oracle_spread_is_zero_and_plain_env_is_unchanged() -> None:
    env = gym.make("ShipLanding/Timing-v1", forecaster="oracle", forecast_spread=True)
    obs, _ = env.reset(seed=1)
    ob = unpack_observation(obs, env.unwrapped.layout)
    assert ob.forecast_std is not None and not np.any(ob.forecast_std)
    plain = gym.make("ShipLanding/Timing-v1", forecaster="oracle")
    obs0, _ = plain.reset(seed=1)
    np.testing.assert_array_equal(obs0, np.delete(obs, env.unwrapped.layout.forecast_std))
    env.close()
    plain.close()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"forecaster": "lstm"}, "no spread head"),
        ({"forecaster": "ar"}, "AutoRegressive has none"),
        ({"forecaster": None}, r"needs a forecaster \(forecaster is None\)"),
    ],
)
def test_spread_needs_a_forecaster_with_one(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=f"forecast_spread: True {match}|forecast_spread.*{match}"):
        gym.make("ShipLanding/Timing-v1", forecast_spread=True, **kwargs)


def test_spread_flag_must_be_a_bool() -> None:
    with pytest.raises(ValueError, match="forecast_spread: expected True or False, got 1"):
        gym.make("ShipLanding/Timing-v1", forecast_spread=1)
