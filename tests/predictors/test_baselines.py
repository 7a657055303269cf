from __future__ import annotations

import numpy as np
import pytest

from predictors import (
    AutoRegressive,
    Forecaster,
    LinearExtrapolation,
    Persistence,
    forecaster_names,
    load_forecaster,
)

DT, WINDOW, HORIZON = 0.5, 40, 20
W = np.array([0.9, 1.1, 0.55])  # rad/s per channel


def sine_history(t_last: float, dt: float = DT, n: int = WINDOW) -> np.ndarray:
    t = t_last - dt * np.arange(n)[::-1]
    return np.sin(t[:, None] * W + np.array([0.1, 0.7, 1.3])) * np.array([1.2, 0.02, 0.05])


def sine_future(t_last: float, dt: float = DT, horizon: int = HORIZON) -> np.ndarray:
    t = t_last + dt * (np.arange(horizon) + 1.0)
    return np.sin(t[:, None] * W + np.array([0.1, 0.7, 1.3])) * np.array([1.2, 0.02, 0.05])


def test_exact_ar_forecasts_a_sine_with_row_timing() -> None:
    ar = AutoRegressive(dt=DT, window=WINDOW, horizon=HORIZON, order=2, ridge=0.0)
    pred = ar.predict(sine_history(7.3))
    np.testing.assert_allclose(pred, sine_future(7.3), atol=1e-6)
    # row k is (k+1)·dt after the last sample: shifting by one row is wrong
    assert np.abs(pred[:-1] - sine_future(7.3)[1:]).max() > 1e-2


def test_ar_default_ridge_on_sum_of_sines() -> None:
    t = 3.0 - DT * np.arange(WINDOW)[::-1]
    x = np.sin(0.8 * t) + 0.5 * np.sin(1.15 * t + 1.0)
    hist = np.stack([x, 0.01 * x, 0.03 * x], axis=1)
    tf = 3.0 + DT * (np.arange(HORIZON) + 1.0)
    xf = np.sin(0.8 * tf) + 0.5 * np.sin(1.15 * tf + 1.0)
    pred = AutoRegressive(order=6).predict(hist)  # default small ridge
    np.testing.assert_allclose(pred[:, 0], xf, atol=1e-3)
    np.testing.assert_allclose(pred[:, 2], 0.03 * xf, atol=3e-5)


@pytest.mark.parametrize("name", ["ar", "persistence", "linear"])
def test_shapes_batched_and_single(name: str) -> None:
    f = load_forecaster(name)
    assert isinstance(f, Forecaster)
    hist = np.stack([sine_history(t) for t in (1.0, 5.0, 9.0)])
    batch = f.predict(hist)
    assert batch.shape == (3, f.horizon, 3)
    np.testing.assert_allclose(f.predict(hist[1]), batch[1], rtol=1e-12, atol=1e-12)
    # longer histories keep their newest rows
    longer = np.concatenate([np.zeros((5, 3)), hist[1]])
    np.testing.assert_allclose(f.predict(longer), batch[1], rtol=1e-12, atol=1e-12)


def test_persistence_and_linear_values() -> None:
    hist = np.zeros((WINDOW, 3))
    hist[-2] = [1.0, 2.0, 3.0]
    hist[-1] = [2.0, 2.5, 3.0]
    np.testing.assert_allclose(Persistence().predict(hist), np.tile(hist[-1], (HORIZON, 1)))
    lin = LinearExtrapolation(horizon=3).predict(hist)
    np.testing.assert_allclose(lin, [[3.0, 3.0, 3.0], [4.0, 3.5, 3.0], [5.0, 4.0, 3.0]])


def test_linear_one_step_is_good_at_fine_sampling() -> None:
    dt = 0.1
    pred = LinearExtrapolation(dt=dt, horizon=1).predict(sine_history(4.0, dt=dt))
    np.testing.assert_allclose(pred, sine_future(4.0, dt=dt, horizon=1), atol=0.02)


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((WINDOW, 2)),
        np.zeros((WINDOW,)),
        np.zeros((2, 2, WINDOW, 3)),
        np.zeros((WINDOW - 1, 3)),
        np.full((WINDOW, 3), np.nan),
        np.full((2, WINDOW, 3), np.inf),
    ],
)
@pytest.mark.parametrize("name", ["ar", "persistence", "linear"])
def test_bad_histories_raise(name: str, bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="history"):
        load_forecaster(name).predict(bad)


def test_bad_parameters_raise() -> None:
    with pytest.raises(ValueError, match="order"):
        AutoRegressive(order=0)
    with pytest.raises(ValueError, match="order"):
        AutoRegressive(window=10, order=6)
    with pytest.raises(ValueError, match="ridge"):
        AutoRegressive(ridge=-1.0)
    with pytest.raises(ValueError, match="dt"):
        Persistence(dt=0.0)
    with pytest.raises(ValueError, match="window"):
        LinearExtrapolation(window=1)
    with pytest.raises(ValueError, match="unknown forecaster"):
        load_forecaster("nope")
    assert {"lstm", "ar", "persistence", "linear"} <= set(forecaster_names())


def test_ar_zero_history_gives_zero() -> None:
    np.testing.assert_array_equal(AutoRegressive().predict(np.zeros((WINDOW, 3))), 0.0)


def test_load_forecaster_ar_uses_the_benchmarks_best_order() -> None:
    from predictors import DEFAULT_AR_ORDER

    f = load_forecaster("ar", dt=0.5, window=40, horizon=20)
    assert f.order == DEFAULT_AR_ORDER == 12
    assert load_forecaster("ar", dt=0.5, window=40, horizon=20, order=8).order == 8
