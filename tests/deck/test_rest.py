"""Rest periods: marking, listing, fractions, and the touchdown-in-rest-period rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import deck_model
from ship_landing_env.rest import (
    RestCriteria,
    at_rest,
    first_usable_rest,
    landing_in_rest_period,
    model_at_rest,
    model_rest_periods,
    rest_fraction,
    rest_periods,
    rest_window_ok,
)


def test_defaults_follow_design():
    c = RestCriteria()
    assert math.isclose(math.degrees(c.max_roll_rad), 3.0)
    assert math.isclose(math.degrees(c.max_pitch_rad), 2.0)
    assert c.max_pad_vertical_speed_mps == 1.0
    assert c.securing_time_s == 2.0
    assert RestCriteria.from_degrees(2.5, 1.5, 0.8, 3.0).securing_time_s == 3.0


def test_at_rest_marks_each_limit():
    d = math.radians
    motion = np.array(
        [
            [0.0, 0.0, 0.0],
            [5.0, d(1.9), d(2.9)],
            [0.0, d(2.1), 0.0],
            [0.0, 0.0, d(-3.1)],
            [0.0, 0.0, 0.0],
        ]
    )
    vz = np.array([0.0, -0.99, 0.0, 0.0, 1.01])
    np.testing.assert_array_equal(at_rest(motion, vz), [True, True, False, False, False])


def test_rest_periods_runs_and_open_end():
    t = np.arange(10) * 0.5
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert rest_periods(t, mask) == [(0.5, 1.0), (2.5, 2.5), (3.5, 4.5)]
    assert rest_periods(t, np.ones(10, bool)) == [(0.0, 4.5)]
    assert rest_periods(t, np.zeros(10, bool)) == []
    assert rest_periods([], []) == []
    assert rest_fraction(mask) == 0.6
    with pytest.raises(ValueError, match="mask"):
        rest_fraction([])
    with pytest.raises(ValueError, match="times/mask"):
        rest_periods(t, mask[:3])


def test_landing_in_rest_period_edges():
    periods = [(1.0, 2.5), (10.0, 12.0), (20.0, 30.0)]
    # window shorter than the securing time never qualifies
    assert not landing_in_rest_period(1.0, periods, 2.0)
    # exactly at both edges of a window exactly as long as the securing time
    assert landing_in_rest_period(10.0, periods, 2.0)
    assert not landing_in_rest_period(10.0 + 1e-6, periods, 2.0)
    assert not landing_in_rest_period(10.0 - 1e-6, periods, 2.0)
    assert landing_in_rest_period(28.0, periods, 2.0)
    assert not landing_in_rest_period(28.01, periods, 2.0)
    # a window still open at the end of the series: securing time past the end is not confirmed
    t = np.arange(0.0, 5.01, 0.5)
    open_end = rest_periods(t, t >= 3.0)
    assert open_end == [(3.0, 5.0)]
    assert landing_in_rest_period(3.0, open_end, 2.0)
    assert not landing_in_rest_period(3.5, open_end, 2.0)
    assert landing_in_rest_period(4.0, open_end, 0.0)
    with pytest.raises(ValueError, match="securing_time_s"):
        landing_in_rest_period(1.0, periods, -1.0)
    with pytest.raises(ValueError, match="t: touchdown time"):
        landing_in_rest_period(float("nan"), periods)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"securing_time_s": -1.0}, "securing_time_s"),
        ({"securing_time_s": float("inf")}, "securing_time_s"),
        ({"max_roll_rad": 0.0}, "max_roll_rad"),
        ({"max_pitch_rad": float("nan")}, "max_pitch_rad"),
        ({"max_pad_vertical_speed_mps": -0.5}, "max_pad_vertical_speed_mps"),
    ],
)
def test_bad_criteria_raise(kwargs, field):
    with pytest.raises(ValueError, match=field):
        RestCriteria(**kwargs)


def test_model_helpers_agree():
    m = deck_model("sea_state_5_paper")
    c = RestCriteria()
    t, mask, periods = model_rest_periods(m, 600.0, c, dt=0.05)
    np.testing.assert_array_equal(mask, model_at_rest(m, t, c))
    # paper's sea-state-5 deck: at rest about half the time, ~2 rests of >= 3 s per minute
    assert 0.4 < rest_fraction(mask) < 0.6
    long = [p for p in periods if p[1] - p[0] >= 3.0]
    assert 1.0 < len(long) / 10.0 < 3.0
    first = first_usable_rest(m, 300.0, c)
    assert first is not None and rest_window_ok(m, first, c)
    # sampled rule and continuous check agree at the middle of a long window
    s, e = long[0]
    assert rest_window_ok(m, s + 0.2, c) and landing_in_rest_period(s + 0.2, periods, 2.0)
    # a rest window is not ok just before the deck goes out of limits
    assert not rest_window_ok(m, e - 0.5, c)
