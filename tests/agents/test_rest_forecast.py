"""Reading a forecast for rest periods (spline through the rows)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.policies.rest_forecast import RestMargins, forecast_rest_ok, rest_margin_profile
from ship_landing_env.deck import deck_model
from ship_landing_env.deck.rest import RestCriteria, model_at_rest


def test_spline_margin_matches_the_true_deck_inside_the_forecast() -> None:
    model = deck_model("sea_state_5_paper")
    crit = RestCriteria()
    t_last, dt = 3.0, 0.5
    rows = model.motion(t_last + dt * (np.arange(20) + 1))
    t, margin = rest_margin_profile(rows, dt, crit)
    inner = (t > 1.5) & (t < 9.0)
    ts = t_last + t[inner]
    vz = np.abs(model.pad_vertical_velocity(ts))
    m = model.motion(ts)
    truth = np.maximum.reduce(
        [np.abs(m[:, 2]) / crit.max_roll_rad, np.abs(m[:, 1]) / crit.max_pitch_rad, vz]
    )
    assert np.max(np.abs(margin[inner] - truth)) < 0.08


def test_forecast_rest_ok_agrees_with_the_model_away_from_edges() -> None:
    model = deck_model("sea_state_5", rng=3)
    crit = RestCriteria()
    agree = total = 0
    for t_last in np.arange(0.0, 120.0, 0.5):
        rows = model.motion(t_last + 0.5 * (np.arange(20) + 1))
        ok = forecast_rest_ok(rows, 0.5, 4.0, crit)
        ts = t_last + 4.0 + np.linspace(0.0, crit.securing_time_s, 41)
        truth = bool(np.all(model_at_rest(model, ts, crit)))
        agree += ok == truth
        total += 1
    assert agree / total > 0.95


def test_batched_and_margins() -> None:
    rows = np.zeros((20, 3))
    rows[12:, 2] = math.radians(5.0)  # roll out of limits from row 12 (6.5 s)
    crit = RestCriteria()
    assert forecast_rest_ok(rows, 0.5, 2.0, crit) is True
    assert forecast_rest_ok(rows, 0.5, 6.0, crit) is False
    assert forecast_rest_ok(rows, 0.5, 9.0, crit) is False  # past the horizon
    batch = np.stack([rows, np.zeros((20, 3))])
    out = forecast_rest_ok(batch, 0.5, [6.0, 6.0], crit, margins=RestMargins(0.8))
    assert out.tolist() == [False, True]
    with pytest.raises(ValueError, match="forecast"):
        forecast_rest_ok(np.zeros((20, 2)), 0.5, 1.0, crit)


def test_vz_scale_tightens_only_the_vertical_speed_limit() -> None:
    crit = RestCriteria()
    t = 0.5 * (np.arange(20) + 1)
    rows = np.zeros((20, 3))
    rows[:, 0] = 0.8 * np.sin(t)  # pad vertical speed up to 0.8 m/s
    loose = forecast_rest_ok(rows, 0.5, 3.0, crit, margins=RestMargins(1.0, vz_scale=1.0))
    tight = forecast_rest_ok(rows, 0.5, 3.0, crit, margins=RestMargins(1.0, vz_scale=0.5))
    assert loose is True and tight is False
    with pytest.raises(ValueError, match="vz_scale"):
        RestMargins(vz_scale=0.0)


def test_window_maxima_per_channel_and_outside_the_samples() -> None:
    from agents.policies.rest_forecast import window_maxima

    t = np.arange(10) * 0.5 + 0.5
    prof = np.stack([t, 10 - t])  # (2, 10)
    got = window_maxima(t, prof, [1.0, 0.4, 2.0], [2.0, 2.0, 5.5])
    assert got.shape == (3, 2)
    assert np.allclose(got[0], [2.0, 9.0])  # samples 1.0, 1.5, 2.0
    assert np.all(np.isinf(got[1:]))  # starts before the first / ends past the last sample


def _roll_rows(roll_deg: float) -> np.ndarray:
    rows = np.zeros((20, 3))
    rows[:, 2] = math.radians(roll_deg)
    return rows


def test_spread_z_demands_rest_across_the_interval() -> None:
    crit = RestCriteria()  # roll limit 3°
    rows = _roll_rows(2.0)
    sd = np.zeros((20, 3))
    sd[:, 2] = math.radians(1.5)  # 2° ± 0.5·1.5° stays inside 3°, ± 1·1.5° does not
    plain = RestMargins(0.98, 0.3, 0.3)
    assert forecast_rest_ok(rows, 0.5, 2.0, crit, margins=plain, std=sd) is True
    half = RestMargins(0.98, 0.3, 0.3, spread_z=0.5)
    one = RestMargins(0.98, 0.3, 0.3, spread_z=1.0)
    assert forecast_rest_ok(rows, 0.5, 2.0, crit, margins=half, std=sd) is True
    assert forecast_rest_ok(rows, 0.5, 2.0, crit, margins=one, std=sd) is False
    # a zero spread changes nothing; a batch takes a batch of spreads
    assert forecast_rest_ok(rows, 0.5, 2.0, crit, margins=one, std=np.zeros((20, 3))) is True
    out = forecast_rest_ok(
        np.stack([rows, rows]), 0.5, 2.0, crit, margins=one, std=np.stack([sd, 0 * sd])
    )
    assert out.tolist() == [False, True]


def test_spread_z_needs_a_valid_spread() -> None:
    crit = RestCriteria()
    m = RestMargins(spread_z=0.5)
    with pytest.raises(ValueError, match="std: margins.spread_z = 0.5 needs"):
        forecast_rest_ok(_roll_rows(0.0), 0.5, 2.0, crit, margins=m)
    with pytest.raises(ValueError, match="std: expected finite values >= 0"):
        forecast_rest_ok(_roll_rows(0.0), 0.5, 2.0, crit, margins=m, std=-np.ones((20, 3)))
    with pytest.raises(ValueError, match=r"std: .*got shape \(19, 3\)"):
        forecast_rest_ok(_roll_rows(0.0), 0.5, 2.0, crit, margins=m, std=np.ones((19, 3)))
    with pytest.raises(ValueError, match=r"spread_z: must be in \[0, 3\]"):
        RestMargins(spread_z=-0.1)
    with pytest.raises(ValueError, match="spread_z"):
        RestMargins(spread_z=float("nan"))
