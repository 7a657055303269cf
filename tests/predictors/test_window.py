"""The landing-window probability: its spline, its paths, its file and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from predictors import load_window_predictor, window_predictor_names
from predictors.window import PathWindowPredictor, WindowLimits, spline_operators


class _Stub:
    """A forecaster of the right shape (only what the predictor reads)."""

    dt, window, horizon = 0.5, 40, 20

    def predict_distribution(self, history: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = np.asarray(history)
        lead = np.zeros(h.shape[:-2] + (self.horizon, 3))
        return lead + h[..., -1:, :], np.full_like(lead, 0.01)


def _identity(horizon: int = 20) -> np.ndarray:
    return np.eye(3 * horizon)


def test_spline_interpolates_its_knots_and_is_exact_on_lines() -> None:
    """The natural cubic spline (the one the scripted forecast rule reads a forecast
    with too) interpolates its knots, reproduces a straight line with its slope, and
    follows a smooth curve and its derivative between the knots."""
    from agents.policies.rest_forecast import _spline_operators

    for n, dt in ((20, 0.5), (7, 0.3)):
        tau, val, slope = spline_operators(n, dt, 0.05)
        assert _spline_operators(n, dt, 0.05)[1] is _spline_operators(n, dt, 0.05)[1]  # cached
        np.testing.assert_array_equal(_spline_operators(n, dt, 0.05)[1], val)
        np.testing.assert_allclose(tau, 0.05 * np.arange(len(tau)), atol=1e-12)
        assert tau[-1] == pytest.approx((n - 1) * dt)
        y = np.random.default_rng(n).normal(size=n)
        knots = np.round(np.arange(n) * dt / 0.05).astype(int)
        np.testing.assert_allclose(val[knots] @ y, y, atol=1e-12)
        line = 0.7 - 1.3 * dt * np.arange(n)
        np.testing.assert_allclose(val @ line, 0.7 - 1.3 * tau, atol=1e-12)
        np.testing.assert_allclose(slope @ line, -1.3, atol=1e-12)
        wave = np.sin(0.4 * dt * np.arange(n))  # slow against the knots: close inside
        inner = (tau > 2.0) & (tau < (n - 1) * dt - 2.0)
        np.testing.assert_allclose((val @ wave)[inner], np.sin(0.4 * tau[inner]), atol=1e-3)
        np.testing.assert_allclose((slope @ wave)[inner], 0.4 * np.cos(0.4 * tau[inner]), atol=2e-3)
    with pytest.raises(ValueError, match="at least 3 values"):
        spline_operators(2, 0.5, 0.05)


def test_a_certain_forecast_gives_the_deterministic_answer() -> None:
    """With (almost) no spread the probability is 1 where the mean is at rest through
    the window and 0 where it is not, as the deterministic rule reads it."""
    from agents.policies.rest_forecast import forecast_rest_ok
    from ship_landing_env.deck.rest import RestCriteria

    wp = PathWindowPredictor(_Stub(), _identity(), WindowLimits(lever_arm=(-55.0, 0.0)))
    t = 0.5 * np.arange(1, 21)
    mean = np.zeros((20, 3))
    mean[:, 2] = math.radians(4.0) * np.sin(2 * math.pi * t / 10.0)  # rolls past 3°
    tiny = np.full((20, 3), 1e-9)
    for lead in (1.0, 2.0, 4.0, 6.5, 7.0):
        p = wp.probability_from_distribution(mean, tiny, lead)
        ok = forecast_rest_ok(mean, 0.5, lead, RestCriteria(), (-55.0, 0.0))
        assert p == (1.0 if ok else 0.0)
    assert {wp.probability_from_distribution(mean, tiny, x) for x in (1.0, 4.0)} == {0.0, 1.0}


def test_spread_lowers_the_probability_and_the_window_must_lie_in_the_horizon() -> None:
    wp = PathWindowPredictor(_Stub(), _identity(), paths=512)
    mean = np.zeros((20, 3))
    probs = [
        wp.probability_from_distribution(mean, np.full((20, 3), s), 3.0)
        for s in (1e-4, 0.004, 0.01, 0.03)
    ]
    assert probs[0] == 1.0 and probs[-1] < 0.05
    assert all(a >= b for a, b in zip(probs, probs[1:])) and 0.0 < probs[2] < 1.0
    assert wp.probability_from_distribution(mean, np.full((20, 3), 1e-4), 0.2) == 0.0  # < dt
    assert wp.probability_from_distribution(mean, np.full((20, 3), 1e-4), 8.5) == 0.0  # > end


def test_correlated_leads_move_together() -> None:
    """Errors perfectly correlated across leads shift a whole path: a pad speed
    that needs differences between leads then never exceeds its limit, unlike
    independent errors of the same size."""
    h = 20
    lead_corr = np.ones((h, h))
    corr = np.kron(lead_corr, np.eye(3)) + 1e-6 * np.eye(3 * h)
    corr /= np.sqrt(np.outer(np.diag(corr), np.diag(corr)))
    mean, std = np.zeros((h, 3)), np.zeros((h, 3))
    std[:, 0] = 0.4  # heave only: a rigid shift moves no pad speed
    together = PathWindowPredictor(_Stub(), corr).probability_from_distribution(mean, std, 3.0)
    apart = PathWindowPredictor(_Stub(), _identity()).probability_from_distribution(mean, std, 3.0)
    assert together == 1.0 and apart < 0.5


def test_batches_are_rows_and_history_goes_through_the_forecaster() -> None:
    wp = PathWindowPredictor(_Stub(), _identity())
    rng = np.random.default_rng(3)
    means = rng.normal(scale=0.01, size=(4, 20, 3))
    stds = np.full((4, 20, 3), 0.01)
    batch = wp.probability_from_distribution(means, stds, 3.0)
    assert batch.shape == (4,)
    for k in range(4):
        assert batch[k] == wp.probability_from_distribution(means[k], stds[k], 3.0)
    hist = np.zeros((40, 3))
    assert wp.probability(hist, 3.0) == wp.probability_from_distribution(
        np.zeros((20, 3)), np.full((20, 3), 0.01), 3.0
    )


def test_bad_input_names_the_field() -> None:
    with pytest.raises(
        ValueError, match=r"correlation: expected finite numbers of shape \(60, 60\)"
    ):
        PathWindowPredictor(_Stub(), np.eye(3))
    with pytest.raises(ValueError, match="symmetric with a unit diagonal"):
        PathWindowPredictor(_Stub(), 2 * np.eye(60))
    bad = np.eye(60)
    bad[0, 1] = bad[1, 0] = 1.5
    with pytest.raises(ValueError, match="positive definite"):
        PathWindowPredictor(_Stub(), bad)
    with pytest.raises(ValueError, match="paths"):
        PathWindowPredictor(_Stub(), _identity(), paths=4)
    with pytest.raises(ValueError, match="spread_scale"):
        PathWindowPredictor(_Stub(), _identity(), spread_scale=0.0)
    with pytest.raises(ValueError, match="max_roll_rad"):
        WindowLimits(max_roll_rad=-1.0)
    wp = PathWindowPredictor(_Stub(), _identity())
    with pytest.raises(ValueError, match="mean/std"):
        wp.probability_from_distribution(np.zeros((19, 3)), np.zeros((19, 3)), 3.0)
    with pytest.raises(ValueError, match="lead_s"):
        wp.probability_from_distribution(np.zeros((20, 3)), np.zeros((20, 3)), float("nan"))


def test_the_shipped_predictor_loads_by_name() -> None:
    assert "ar_long" in window_predictor_names()
    wp = load_window_predictor()
    assert wp.forecaster.__class__.__name__ == "LongAutoRegressive"
    assert wp.horizon == 20 and wp.dt == 0.5 and wp.limits.lever_arm == (-55.0, 0.0)
    assert 0.2 <= wp.spread_scale <= 3.0
    opv = load_window_predictor("ar_long", lever_arm=(-35.0, 0.0), securing_time_s=3.0)
    assert opv.limits.lever_arm == (-35.0, 0.0) and opv.limits.securing_time_s == 3.0
    with pytest.raises(ValueError, match="no window predictor 'lstm'; allowed: ar_long"):
        load_window_predictor("lstm")
    with pytest.raises(ValueError, match="unknown keyword"):
        load_window_predictor(max_heave=2.0)


def test_the_tabulated_windows_are_the_direct_ones() -> None:
    """Calls with one forecast and a moving lead read a table of window starts; each
    answer is the one a fresh predictor computes for that lead alone."""
    rng = np.random.default_rng(5)
    mean = rng.normal(scale=0.01, size=(20, 3))
    std = np.full((20, 3), 0.012)
    cached = PathWindowPredictor(_Stub(), _identity())
    leads = [3.0 + k / 30.0 for k in range(16)] + [2.2, 6.9, 7.4, 0.8]
    for lead in leads:
        fresh = PathWindowPredictor(_Stub(), _identity())
        assert cached.probability_from_distribution(mean, std, lead) == (
            fresh.probability_from_distribution(mean, std, lead)
        )
    values = {cached.probability_from_distribution(mean, std, x) for x in leads}
    assert len(values) > 2  # the leads see different windows


def _sea_forecasts(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Forecasts shaped like ``ar_long``'s on the ship seas: swell-period means and a
    spread growing with the lead (heave m, pitch and roll rad)."""
    rng = np.random.default_rng(seed)
    t = 0.5 * np.arange(1, 21)[:, None]
    out = []
    for _ in range(count):
        amp = rng.uniform(0.3, 1.3, size=3) * np.array([0.3, 0.015, 0.02])
        period = rng.uniform(7.0, 11.0, size=3)
        mean = amp * np.sin(2 * np.pi * t / period + rng.uniform(0, 2 * np.pi, size=3))
        std = np.array([0.07, 0.0009, 0.0011]) * (1.0 + 0.8 * t) * rng.uniform(0.6, 1.6)
        out.append((mean, std))
    return out


def _direct(wp: PathWindowPredictor, mean: np.ndarray, std: np.ndarray, lead: float) -> float:
    """The probability computed straight from its definition, with no cache and no
    table: every path's roll, pitch and pad speed at the window's spline times."""
    cols = wp._columns(lead)
    if cols is None:
        return 0.0
    lim = wp.limits
    x, y = lim.lever_arm
    path = mean + (wp.spread_scale * std) * wp._unit
    heave, pitch, roll = path[..., 0], path[..., 1], path[..., 2]
    z = heave - x * np.sin(pitch) + y * np.cos(pitch) * np.sin(roll)
    _, val, slope = spline_operators(wp.horizon, wp.dt, 0.05)
    val, slope = val.T[:, cols[0] : cols[1]], slope.T[:, cols[0] : cols[1]]
    worst = np.abs((roll * (1.0 / lim.max_roll_rad)) @ val)
    np.maximum(worst, np.abs((pitch * (1.0 / lim.max_pitch_rad)) @ val), out=worst)
    np.maximum(worst, np.abs((z * (1.0 / lim.max_pad_vertical_speed_mps)) @ slope), out=worst)
    return float(np.count_nonzero(worst.max(axis=1) <= 1.0) / wp.paths)


@pytest.mark.parametrize("lever_arm", [(-55.0, 0.0), (-35.0, 2.5)])
def test_a_stream_of_forecasts_gets_the_uncached_answers_exactly(
    lever_arm: tuple[float, float],
) -> None:
    """As the rule asks (each forecast for 15 env steps, its lead growing by 1/30 s,
    with wave-off leads and odd ones between; every other forecast with the spread of
    the one before, as the env's mostly are): every answer is exactly the one
    computed from the definition, with no cache, the one a predictor with its caches
    cleared gives, and the batched call's."""
    wp = load_window_predictor(lever_arm=lever_arm)
    fresh = load_window_predictor(lever_arm=lever_arm)
    rng = np.random.default_rng(9)
    forecasts = _sea_forecasts(14, seed=3)
    forecasts[1::2] = [(m, s) for (m, _), (_, s) in zip(forecasts[1::2], forecasts[::2])]
    asked = []
    for mean, std in forecasts:
        for step in range(15):
            asked.append((mean.copy(), std.copy(), 4.04 + step / 30.0))  # a new array each step
            asked.append((mean, std, float(rng.uniform(0.5, 6.0))))
        for lead in (0.5, 0.45, 7.975, 8.0, 8.02, 9.3, 10.0, 3.0, 3.025):
            asked.append((mean, std, lead))
    answers = []
    for mean, std, lead in asked:
        p = wp.probability_from_distribution(mean, std, lead)
        fresh._last = None
        assert p == fresh.probability_from_distribution(mean, std, lead)
        assert p == _direct(wp, mean, std, lead)
        answers.append(p)
    assert len(set(answers)) > 20 and 0.0 < float(np.mean(answers)) < 1.0  # they vary
    means = np.stack([m for m, _ in forecasts])
    stds = np.stack([s for _, s in forecasts])
    for lead in (4.1, 8.0, 9.9):
        batch = wp.probability_from_distribution(means, stds, lead)
        assert list(batch) == [_direct(wp, m, s, lead) for m, s in forecasts]


def test_a_changed_forecast_is_not_served_from_the_cache() -> None:
    """The last forecast is known by its contents: an equal copy is a look-up, and a
    forecast whose mean or spread differs in one entry (or the same array changed in
    place) gets its own answer."""
    wp = load_window_predictor()
    mean, std = _sea_forecasts(1, seed=12)[0]
    lead = 4.2
    p = wp.probability_from_distribution(mean, std, lead)
    kept = wp._last
    assert wp.probability_from_distribution(mean.copy(), std.copy(), lead) == p
    assert wp._last is kept  # served from the cache
    rolled = mean.copy()
    rolled[8:11, 2] += 0.06  # a roll past the 3° limit in the window
    spread = std.copy()
    spread[9, 0] *= 6.0  # the heave spread inside the window
    for m, s in ((rolled, std), (mean, spread)):
        q = wp.probability_from_distribution(m, s, lead)
        assert q == _direct(wp, m, s, lead) and q != p
    mutable = mean.copy()
    assert wp.probability_from_distribution(mutable, std, lead) == p
    mutable[8:11, 2] += 0.06
    assert wp.probability_from_distribution(mutable, std, lead) == _direct(wp, rolled, std, lead)
