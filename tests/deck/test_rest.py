"""Rest periods: marking, listing, fractions, and the touchdown-in-rest-period rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import CompositeSineDeck, deck_model
from ship_landing_env.deck.rest import (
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


# --- the one definition of the pad point and of "at rest" --------------------------


def test_pad_height_and_vertical_velocity_by_hand() -> None:
    from ship_landing_env.deck.rest import pad_height_from_motion, pad_vertical_velocity_from_motion

    th, ph = math.asin(0.6), math.radians(30.0)  # sin θ 0.6, cos θ 0.8, sin φ 0.5
    motion = np.array([0.5, th, ph])
    arm = (2.0, -5.0)
    # z = h − x·sin θ + y·cos θ·sin φ = 0.5 − 1.2 − 2.0
    assert pad_height_from_motion(motion, arm) == pytest.approx(-2.7, abs=1e-12)
    assert pad_height_from_motion(motion) == 0.5
    rates = np.array([0.3, 0.1, -0.2])
    # ż = ḣ − x·cos θ·θ̇ + y·(−sin θ·sin φ·θ̇ + cos θ·cos φ·φ̇)
    by_hand = 0.3 - 2.0 * 0.8 * 0.1 - 5.0 * (-0.6 * 0.5 * 0.1 + 0.8 * math.cos(ph) * -0.2)
    assert pad_vertical_velocity_from_motion(motion, rates, arm) == pytest.approx(by_hand, 1e-12)
    assert pad_vertical_velocity_from_motion(motion, rates) == 0.3
    # the deck models use exactly these (bit for bit), on any shape of times
    m = deck_model("sea_state_5", rng=4)
    t = np.linspace(0.0, 60.0, 301).reshape(7, 43)
    arm = (-31.0, 4.5)
    np.testing.assert_array_equal(m.pad_height(t, arm), pad_height_from_motion(m.motion(t), arm))
    np.testing.assert_array_equal(
        m.pad_vertical_velocity(t, arm),
        pad_vertical_velocity_from_motion(m.motion(t), m.rates(t), arm),
    )
    # and the velocity is the height's derivative
    eps = 1e-6
    fd = (m.pad_height(t + eps, arm) - m.pad_height(t - eps, arm)) / (2 * eps)
    np.testing.assert_allclose(m.pad_vertical_velocity(t, arm), fd, atol=1e-7)


def test_pad_point_inputs_are_checked() -> None:
    from ship_landing_env.deck.rest import pad_height_from_motion, pad_vertical_velocity_from_motion

    with pytest.raises(ValueError, match=r"^motion: last axis must hold 3"):
        pad_height_from_motion(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"^rates: last axis must hold 3"):
        pad_vertical_velocity_from_motion(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match=r"^motion: last axis"):
        pad_vertical_velocity_from_motion(np.zeros(4), np.zeros(3))
    for arm in ((1.0,), (1.0, 2.0, 3.0)):
        with pytest.raises(ValueError, match=r"^lever_arm: expected \(x fwd, y port\)"):
            pad_height_from_motion(np.zeros(3), arm)
        with pytest.raises(ValueError, match=r"^lever_arm: expected"):
            pad_vertical_velocity_from_motion(np.zeros(3), np.zeros(3), arm)
    with pytest.raises(ValueError, match=r"^motion: last axis must hold 3 channels, got shape"):
        at_rest(np.zeros((5, 2)), np.zeros(5))


def test_rest_ratios_and_limits() -> None:
    from ship_landing_env.deck.rest import rest_ratios, within_rest_limits

    c = RestCriteria(max_roll_rad=0.04, max_pitch_rad=0.02, max_pad_vertical_speed_mps=0.5)
    r = rest_ratios(np.array([-0.02, 0.06]), np.array([0.01, -0.005]), np.array([-0.25, 1.0]), c)
    np.testing.assert_allclose(np.stack(r), [[0.5, 1.5], [0.5, 0.25], [0.5, 2.0]])
    d = RestCriteria()
    default = rest_ratios(d.max_roll_rad, -d.max_pitch_rad, 0.5)  # criteria default
    assert [float(v) for v in default] == [1.0, 1.0, 0.5]
    ratios = np.array([[1.0, 1.0, 1.0], [0.5, 0.5, 0.9], [0.5, 1.01, 0.5], [0.5, 0.5, 0.95]])
    np.testing.assert_array_equal(within_rest_limits(ratios), [True, True, False, True])
    np.testing.assert_array_equal(within_rest_limits(ratios, 0.9), [False, True, False, False])
    np.testing.assert_array_equal(
        within_rest_limits(ratios, (1.0, 1.0, 0.9)), [False, True, False, False]
    )
    np.testing.assert_array_equal(
        within_rest_limits(ratios, (0.5, 1.01, 1.0)), [False, True, True, True]
    )
    np.testing.assert_array_equal(within_rest_limits(ratios.T, axis=0), [True, True, False, True])
    with pytest.raises(ValueError, match=r"^ratios: axis -1 must hold 3 quantities"):
        within_rest_limits(np.ones((3, 4)))


def test_at_rest_is_the_limits_on_each_quantity() -> None:
    """``at_rest`` is |roll| ≤ max_roll, |pitch| ≤ max_pitch, |vz| ≤ max_vz exactly,
    including at the limits and one rounding step either side of them."""
    c = RestCriteria(max_roll_rad=0.0523, max_pitch_rad=0.0349, max_pad_vertical_speed_mps=0.8)
    rng = np.random.default_rng(5)
    lims = np.array([c.max_pitch_rad, c.max_roll_rad, c.max_pad_vertical_speed_mps])
    edge = np.stack([np.nextafter(lims, 0), lims, np.nextafter(lims, 9)])
    vals = np.concatenate([rng.uniform(-1.3, 1.3, (4000, 3)) * lims, edge, -edge])
    motion = np.column_stack([rng.normal(size=len(vals)), vals[:, 0], vals[:, 1]])
    vz = vals[:, 2]
    product_form = (
        (np.abs(motion[:, 2]) <= c.max_roll_rad)
        & (np.abs(motion[:, 1]) <= c.max_pitch_rad)
        & (np.abs(vz) <= c.max_pad_vertical_speed_mps)
    )
    got = at_rest(motion, vz, c)
    np.testing.assert_array_equal(got, product_form)
    assert 0.2 < got.mean() < 0.8
    # limits: 20 % headroom on every quantity, or on the pad speed only
    inner = at_rest(motion, vz, c, 0.8)
    np.testing.assert_array_equal(
        inner,
        (np.abs(motion[:, 2]) / c.max_roll_rad <= 0.8)
        & (np.abs(motion[:, 1]) / c.max_pitch_rad <= 0.8)
        & (np.abs(vz) / c.max_pad_vertical_speed_mps <= 0.8),
    )
    assert inner.sum() < got.sum()
    vz_only = at_rest(motion, vz, c, (1.0, 1.0, 0.8))
    np.testing.assert_array_equal(
        vz_only, product_form & (np.abs(vz) / c.max_pad_vertical_speed_mps <= 0.8)
    )
    # one motion row and one speed: a 0-d answer
    assert at_rest([0.0, 0.0, 0.0], 0.0).shape == ()


def test_rest_window_ok_is_landing_in_rest_period_on_the_sampled_model() -> None:
    m = deck_model("sea_state_5_paper")
    c = RestCriteria()
    t, mask, periods = model_rest_periods(m, 200.0, c, dt=0.02)
    s, e = next(p for p in periods if p[1] - p[0] > 3.0)
    assert rest_window_ok(m, s + 0.04, c) and landing_in_rest_period(s + 0.04, periods, 2.0)
    assert rest_window_ok(m, e - 2.04, c) and not rest_window_ok(m, e - 1.9, c)
    assert not rest_window_ok(m, s - 0.04, c)
    # securing time 0: at rest at t alone; a coarse resolution still checks both ends
    assert rest_window_ok(m, e - 0.02, RestCriteria(securing_time_s=0.0))
    assert not rest_window_ok(m, e + 0.04, RestCriteria(securing_time_s=0.0))
    assert not rest_window_ok(m, e - 1.0, c, resolution_s=5.0)
    assert rest_window_ok(m, s + 0.04, c, resolution_s=5.0)
    with pytest.raises(ValueError, match=r"^t: touchdown time must be finite"):
        rest_window_ok(m, float("inf"), c)
    # a short break between two rest periods inside the window is found
    (_, e1), (s2, e2) = next(
        (p, q) for p, q in zip(periods, periods[1:]) if q[0] - p[1] < 0.3 and q[1] - q[0] > 1.0
    )
    across = RestCriteria(securing_time_s=s2 - e1 + 0.6)
    assert not rest_window_ok(m, e1 - 0.3, across)
    assert rest_window_ok(m, s2 + 0.02, RestCriteria(securing_time_s=e2 - s2 - 0.04))


# --- edges and contracts (each pins down something a mutation of rest.py broke) -----


def test_criteria_bounds_are_inclusive_where_documented() -> None:
    up = math.inf
    half_pi = math.pi / 2
    for name in ("max_roll_rad", "max_pitch_rad"):
        assert getattr(RestCriteria(**{name: half_pi}), name) == half_pi
        for bad in (math.nextafter(half_pi, up), 0.0):
            with pytest.raises(ValueError, match=f"^{name}: must be"):
                RestCriteria(**{name: bad})
    assert RestCriteria(max_pad_vertical_speed_mps=20.0).max_pad_vertical_speed_mps == 20.0
    for bad in (math.nextafter(20.0, up), 0.0):
        with pytest.raises(ValueError, match="^max_pad_vertical_speed_mps: must be"):
            RestCriteria(max_pad_vertical_speed_mps=bad)
    assert RestCriteria(securing_time_s=0.0).securing_time_s == 0.0
    assert RestCriteria(securing_time_s=60.0).securing_time_s == 60.0
    with pytest.raises(ValueError, match="^securing_time_s: must be"):
        RestCriteria(securing_time_s=math.nextafter(60.0, up))
    assert RestCriteria.from_degrees() == RestCriteria()


def test_inputs_are_read_as_float64() -> None:
    """float32 inputs (observations are float32) are widened, not computed in float32."""
    from ship_landing_env.deck.rest import pad_height_from_motion, within_rest_limits

    f32 = np.array([0.3, 0.02, -0.04], dtype=np.float32)
    z = pad_height_from_motion(f32, (-20.0, 3.0))
    assert z.dtype == np.float64
    assert z == pad_height_from_motion(f32.astype(np.float64), (-20.0, 3.0))
    # float32(0.8) is 0.800000011920929 > 0.8: not within a 0.8 limit in float64
    c = RestCriteria(max_pad_vertical_speed_mps=0.8)
    assert not at_rest(np.zeros(3), np.float32(0.8), c)
    assert at_rest(np.zeros(3), 0.8, c)
    assert not at_rest(np.array([0.0, 0.0, np.float32(0.05)], np.float32), 0.0, RestCriteria(0.05))
    assert not within_rest_limits(np.full(3, 0.8, dtype=np.float32), 0.8)
    assert within_rest_limits(np.full(3, 0.8), 0.8)


def test_rest_periods_and_fraction_read_any_truthy_mask() -> None:
    t = np.arange(6) * 0.5
    assert rest_periods(t, [0, 2, 2, 0, 7, 0]) == [(0.5, 1.0), (2.0, 2.0)]
    assert rest_periods([1.5], [True]) == [(1.5, 1.5)]
    assert rest_periods([1.5], [False]) == []
    assert rest_fraction([0, 2, 2, 0]) == 0.5
    with pytest.raises(ValueError, match="^mask: must hold at least one sample"):
        rest_fraction([])
    with pytest.raises(ValueError, match=r"^times/mask: must be 1-D of equal length"):
        rest_periods(np.zeros((2, 2)), np.zeros((2, 2), bool))


def test_landing_in_rest_period_default_and_tolerance_edges() -> None:
    assert landing_in_rest_period(10.0, [(10.0, 12.0)])  # securing time 2 s by default
    assert not landing_in_rest_period(10.0, [(10.0, 11.9)])
    eps = 1e-9
    assert landing_in_rest_period(1.0 - eps, [(1.0, 5.0)], 2.0)  # on the tolerance edge
    assert landing_in_rest_period(5.0 + eps, [(1.0, 5.0)], 0.0)
    assert not landing_in_rest_period(1.0 - 3 * eps, [(1.0, 5.0)], 2.0)
    assert not landing_in_rest_period(5.0 + 3 * eps, [(1.0, 5.0)], 0.0)


class _SpyDeck:
    """A deck model that records the times it is asked about (calm deck)."""

    def __init__(self) -> None:
        self.times: list[np.ndarray] = []

    def motion(self, t: np.ndarray) -> np.ndarray:
        self.times.append(np.asarray(t))
        return np.zeros(np.shape(t) + (3,))

    def pad_vertical_velocity(self, t: np.ndarray, lever_arm: tuple[float, float]) -> np.ndarray:
        return np.zeros(np.shape(t))


@pytest.mark.parametrize(
    ("securing_s", "resolution_s", "n"),
    [(2.0, 0.02, 101), (2.0, 0.3, 8), (2.0, 5.0, 2), (0.0, 0.02, 2), (0.5, 0.25, 3)],
)
def test_rest_window_ok_samples_every_resolution_both_ends(
    securing_s: float, resolution_s: float, n: int
) -> None:
    spy = _SpyDeck()
    c = RestCriteria(securing_time_s=securing_s)
    assert rest_window_ok(spy, 7.0, c, resolution_s=resolution_s)  # type: ignore[arg-type]
    (ts,) = spy.times
    np.testing.assert_array_equal(ts, np.linspace(7.0, 7.0 + securing_s, n))
    assert np.all(np.diff(ts) <= resolution_s + 1e-12)


def _one_sine_roll(amplitude: float, omega: float, phase: float) -> CompositeSineDeck:
    still = np.array([[0.0, 1.0, 0.0]])
    return CompositeSineDeck(still, still, np.array([[amplitude, omega, phase]]))


# roll 0.2·sin(ω (t − 2)): at rest (|roll| ≤ 3°) for |t − 2| ≤ 1.2 s, so on a 0.5-s
# grid from exactly 1.0 to 3.0 s, the securing time
_W = math.asin(math.radians(3.0) / 0.2) / 1.2
_TWO_SECOND_REST = _one_sine_roll(0.2, _W, -2.0 * _W)


def test_criteria_and_lever_arm_reach_every_model_helper() -> None:
    from ship_landing_env.deck.rest import model_at_rest

    m = deck_model("sea_state_5_paper")
    strict = RestCriteria.from_degrees(1.5, 1.0, 0.5, 3.0)
    arm = (-40.0, 0.0)
    t = np.arange(0.0, 120.0, 0.05)
    loose = model_at_rest(m, t)
    tight = model_at_rest(m, t, strict)
    np.testing.assert_array_equal(tight, at_rest(m.motion(t), m.pad_vertical_velocity(t), strict))
    assert tight.sum() < loose.sum()
    times, mask, _ = model_rest_periods(m, 120.0, strict, arm)
    np.testing.assert_array_equal(mask, model_at_rest(m, times, strict, arm))
    assert not np.array_equal(mask, model_at_rest(m, times, strict))  # the arm's pad speed
    # rest_window_ok: inside a default rest window, outside a strict one
    _, _, periods = model_rest_periods(m, 120.0)
    s, _ = next(p for p in periods if p[1] - p[0] > 3.0)
    assert rest_window_ok(m, s + 0.2) and not rest_window_ok(
        m, s + 0.2, RestCriteria(max_roll_rad=0.01)
    )
    # ... and at the pad 40 m aft, where the strict window at 28.5 s holds, not at the origin
    assert rest_window_ok(m, 28.5, strict, arm) and not rest_window_ok(m, 28.5, strict)
    # first_usable_rest with strict criteria (and a 3-s securing time) waits longer
    first = first_usable_rest(m, 300.0)
    first_strict = first_usable_rest(m, 300.0, strict)
    assert first is not None and first_strict is not None and first_strict > first
    _, _, strict_periods = model_rest_periods(m, 303.0, strict)
    assert first_strict == next(a for a, b in strict_periods if b - a >= 3.0)
    first_arm = first_usable_rest(m, 300.0, strict, arm)  # the pad's own speed
    assert first_arm is not None and first_arm < first_strict


def test_model_rest_periods_grid() -> None:
    m = deck_model("sea_state_5_paper")
    times, mask, periods = model_rest_periods(m, 10.0)
    assert len(times) == 201 and times[0] == 0.0 and times[1] == 0.05 and times[-1] == 10.0
    times, _, _ = model_rest_periods(m, 10, dt=1, t0=5)
    assert times.dtype == np.float64 and times.tolist() == [5.0 + k for k in range(11)]
    times, _, _ = model_rest_periods(m, 0.5, dt=0.25)
    assert times.tolist() == [0.0, 0.25, 0.5]
    for kwargs, field in (
        ({"duration_s": 0.0}, "duration_s"),
        ({"duration_s": math.inf}, "duration_s"),
        ({"duration_s": math.nan}, "duration_s"),
        ({"duration_s": 1.0, "dt": 0.0}, "dt"),
        ({"duration_s": 1.0, "dt": math.inf}, "dt"),
    ):
        with pytest.raises(ValueError, match=f"^{field}: must be a finite number > 0"):
            model_rest_periods(m, **kwargs)


def test_first_usable_rest_edges() -> None:
    c = RestCriteria()
    calm = _one_sine_roll(0.0, 1.0, 0.0)
    assert first_usable_rest(calm, 1.0) == 0.0  # t0 = 0 by default
    assert first_usable_rest(calm, 1.0, t0=50.0) == 50.0
    # the rest period on the 0.5-s grid is exactly the securing time long: usable
    _, _, periods = model_rest_periods(_TWO_SECOND_REST, 10.0, c, dt=0.5)
    assert periods[0] == (1.0, 3.0)
    assert first_usable_rest(_TWO_SECOND_REST, 5.0, c, dt=0.5) == 1.0
    # ... also when it starts exactly at the end of the searched duration
    assert first_usable_rest(_TWO_SECOND_REST, 1.0, c, dt=0.5) == 1.0
    assert first_usable_rest(_TWO_SECOND_REST, 0.9, c, dt=0.5) is None
    # the default grid (0.05 s) finds the start within a sample
    got = first_usable_rest(_TWO_SECOND_REST, 5.0, c)
    assert got is not None and 0.8 <= got <= 0.85


def test_first_usable_rest_in_blocks_is_the_whole_records() -> None:
    """Sampled a block at a time with an early stop, the first usable rest is the one
    the whole record's rest periods give: on ship seas (often early), a rough sea (late
    or never, so runs cross the blocks' edges) and a sine sea."""
    from ship_landing_env.deck import deck_model
    from ship_landing_env.deck.rest import model_rest_periods

    c = RestCriteria()

    def whole(model, duration, arm, t0):
        _, _, periods = model_rest_periods(model, duration + c.securing_time_s, c, arm, 0.05, t0)
        return next(
            (s for s, e in periods if e - s >= c.securing_time_s and s <= t0 + duration), None
        )

    seas = [deck_model("ship_sea", rng=k) for k in range(3)]
    seas += [deck_model("ship_sea", rng=k, sea_state=7) for k in range(3)]
    seas.append(deck_model("sea_state_5_paper"))
    found = []
    for k, model in enumerate(seas):
        for arm in ((-55.0, 0.0), (0.0, 0.0)):
            t0 = 41.7 * k
            got = first_usable_rest(model, 120.0, c, arm, t0=t0)
            assert got == whole(model, 120.0, arm, t0)
            found.append(None if got is None else got - t0)
    # the cases reach past the first block (10 s): a run from 9.95 s across its edge,
    # starts after it, and seas with none (every block sampled)
    assert None in found and any(f is not None and f > 10.0 for f in found)
    assert any(f is not None and 9.0 < f < 10.0 for f in found)
