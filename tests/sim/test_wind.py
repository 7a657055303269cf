"""Wind component: spec, wind over the deck, Dryden gusts, frozen field, forces, anemometer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.sim.airwake import DrydenGust, dryden_scales
from ship_landing_env.sim.vehicle import body_drag, load_vehicle_params
from ship_landing_env.sim.wind import (
    KNOT_MPS,
    ROTOR_BLADE_K,
    Anemometer,
    AnemometerParams,
    Wind,
    WindOverDeck,
    WindSpec,
    air_force,
    body_air_velocity,
    inflow_thrust_ratio,
    relative_air_velocity,
)

FT = 0.3048


# --- spec -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"speed_kn": 61.0}, r"wind\.speed_kn: must be a number in \[0.0, 60.0\]"),
        ({"speed_kn": -1}, r"wind\.speed_kn"),
        ({"speed_kn": (20, 10)}, r"wind\.speed_kn: a range needs lo <= hi"),
        ({"speed_kn": (1, 2, 3)}, r"wind\.speed_kn: a range must be \(lo, hi\)"),
        ({"speed_kn": (10, 70)}, r"wind\.speed_kn\[1\]: must be a number in \[0.0, 60.0\]"),
        ({"speed_kn": "20"}, r"wind\.speed_kn"),
        ({"speed_kn": True}, r"wind\.speed_kn"),
        ({"speed_kn": 20, "direction_deg": 400}, r"wind\.direction_deg: must be a number in"),
        ({"speed_kn": 20, "turbulence": "stormy"}, r"wind\.turbulence: must be 'none', 'light'"),
        (
            {"speed_kn": 20, "turbulence": -0.1},
            r"wind\.turbulence: must be a number in \[0.0, 5.0\]",
        ),
        ({"speed_kn": 20, "turbulence": True}, r"wind\.turbulence"),
        ({"speed_kn": 20, "airwake": 1}, r"wind\.airwake: must be True or False"),
        ({"speed_kn": 20, "gusts": 1}, r"wind: unknown key 'gusts'; allowed: speed_kn, direction"),
        ({"direction_deg": 10}, r"wind\.speed_kn: required"),
        (20.0, r"wind: must be None, 'calm', a dict or a WindSpec"),
        ("windy", r"wind: must be None, 'calm'"),
    ],
)
def test_bad_spec_names_the_field_and_range(spec: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Wind(spec)


def test_from_spec_forms() -> None:
    assert WindSpec.from_spec(None) is None and WindSpec.from_spec("calm") is None
    spec = WindSpec.from_spec({"speed_kn": [15, 25], "direction_deg": -30, "airwake": False})
    assert spec == WindSpec((15.0, 25.0), -30.0, 1.0, False)
    assert WindSpec.from_spec(spec) is spec
    assert WindSpec(np.float32(12.5)).speed_kn == 12.5 and isinstance(WindSpec(12).speed_kn, float)
    assert WindSpec(10, turbulence="severe").sigma_w_mps(3.0) == pytest.approx(4.5 * KNOT_MPS)
    assert WindSpec(10, turbulence=2.0).sigma_w_mps(3.0) == pytest.approx(0.6)
    assert WindSpec(10, turbulence="none").sigma_w_mps(30.0) == 0.0


def test_ranges_are_drawn_per_episode_inside_them() -> None:
    spec = WindSpec((10.0, 30.0), (170.0, 190.0))
    rng = np.random.default_rng(1)
    draws = [spec.draw(rng) for _ in range(200)]
    speeds = np.array([s for s, _ in draws]) / KNOT_MPS
    dirs = np.degrees([d for _, d in draws])
    assert speeds.min() >= 10 and speeds.max() <= 30 and speeds.std() > 4
    assert np.all(np.abs(dirs) >= 170 - 1e-9)  # 170..190 deg wraps to ±(170..180)
    assert WindSpec(12.0, 90.0).draw(rng) == pytest.approx((12 * KNOT_MPS, math.pi / 2))


# --- wind over the deck -------------------------------------------------------------------------
def test_head_wind_plus_ship_speed() -> None:
    wod = WindOverDeck(20 * KNOT_MPS, 0.0, 10 * KNOT_MPS)
    assert wod.speed_mps == pytest.approx(30 * KNOT_MPS)
    assert wod.direction_rad == pytest.approx(0.0)
    assert wod.velocity == pytest.approx((-30 * KNOT_MPS, 0.0))  # the air moves aft


def test_crosswind_from_port_plus_ship_speed() -> None:
    wod = WindOverDeck(10.0, math.pi / 2, 10.0)
    assert wod.velocity == pytest.approx((-10.0, -10.0))  # aft and to starboard
    assert wod.speed_mps == pytest.approx(10 * math.sqrt(2))
    assert wod.direction_rad == pytest.approx(math.pi / 4)  # from 45° on the port bow
    tail = WindOverDeck(5.0, math.pi, 5.0)  # a following wind at the ship's speed: still air
    assert tail.speed_mps == pytest.approx(0.0, abs=1e-12)


def test_mean_wind_in_world_axes_follows_the_heading() -> None:
    spec = {"speed_kn": 20, "direction_deg": 90, "turbulence": "none", "airwake": False}
    wind = Wind(spec)
    wind.reset(np.random.default_rng(0), 5.0, 0.0)
    vx, vy = wind.wind_over_deck.velocity  # type: ignore[union-attr]
    assert wind.velocity_at(0.0, (0.0, 0.0, 3.0)) == pytest.approx((vx, vy, 0.0))
    wind.reset(np.random.default_rng(0), 5.0, math.pi / 2)  # ship heading along world +y
    assert wind.velocity_at(0.0, (0.0, 0.0, 3.0)) == pytest.approx((-vy, vx, 0.0))


# --- Dryden -------------------------------------------------------------------------------------
@pytest.mark.parametrize("h_ft", [10.0, 50.0, 300.0, 999.0])
def test_dryden_scales_are_the_mil_formulas(h_ft: float) -> None:
    su, sw, lu, lw = dryden_scales(h_ft * FT, 2.0)
    c = 0.177 + 0.000823 * h_ft
    assert sw == 2.0 and su == pytest.approx(2.0 / c**0.4)
    assert lw == pytest.approx(h_ft * FT) and lu == pytest.approx(h_ft / c**1.2 * FT)


def test_dryden_scales_clamp_to_the_low_altitude_band() -> None:
    assert dryden_scales(0.5, 1.0) == dryden_scales(10 * FT, 1.0)
    assert dryden_scales(2000.0, 1.0) == dryden_scales(1000 * FT, 1.0)


def _welch(x: np.ndarray, fs: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD (per Hz), Hann window, 50 % overlap."""
    w = np.hanning(n)
    segs = np.lib.stride_tricks.sliding_window_view(x, n)[:: n // 2]
    spec = np.abs(np.fft.rfft((segs - segs.mean(axis=1, keepdims=True)) * w, axis=1)) ** 2
    psd = 2.0 * spec.mean(axis=0) / (fs * (w * w).sum())
    return np.fft.rfftfreq(n, 1.0 / fs), psd


@pytest.fixture(scope="module")
def gust_series() -> tuple[np.ndarray, float, float, float, float]:
    v, dt, l_uv, l_w = 10.0, 0.05, 30.0, 6.0
    gust = DrydenGust(np.random.default_rng(7))
    out = np.array([gust.step(v * dt, l_uv, l_w) for _ in range(2**17)])
    return out, v, dt, l_uv, l_w


def test_dryden_variances_are_one(gust_series) -> None:
    out = gust_series[0]
    assert np.var(out, axis=0) == pytest.approx([1.0, 1.0, 1.0], rel=0.1)
    assert np.corrcoef(out.T)[np.triu_indices(3, 1)] == pytest.approx([0, 0, 0], abs=0.05)


def test_dryden_spectra_match_the_shaping_filters(gust_series) -> None:
    """Welch PSD of u, v, w against |H(jω)|² of MIL-F-8785C's Dryden forms (per Hz):
    S_u = 4(L/V)/(1 + x²), S_v,w = 2(L/V)(1 + 3x²)/(1 + x²)², x = 2πfL/V."""
    out, v, dt, l_uv, l_w = gust_series
    edges = np.geomspace(0.03, 3.0, 6)  # five bands, 0.03–3 Hz (Nyquist 10 Hz)
    for k, length in ((0, l_uv), (1, l_uv), (2, l_w)):
        f, psd = _welch(out[:, k], 1.0 / dt, 2048)
        x = 2 * np.pi * f * length / v
        if k == 0:
            model = 4 * (length / v) / (1 + x * x)
        else:
            model = 2 * (length / v) * (1 + 3 * x * x) / (1 + x * x) ** 2
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = (f >= lo) & (f < hi)
            ratio = psd[band].mean() / model[band].mean()
            assert 0.85 < ratio < 1.15, (k, lo, hi, ratio)


def test_wind_gust_sigmas_are_the_mil_intensities() -> None:
    """A UAV hovering 5 m above the deck (h = 10 m) in moderate turbulence (W20 = 30 kn)."""
    spec = {"speed_kn": 20, "turbulence": "moderate", "airwake": False}
    wind = Wind(spec, deck_height_m=5.0)
    wind.reset(np.random.default_rng(3), 0.0, 0.0)
    out = np.array([wind.velocity_at(0.5 * k, (0.0, 0.0, 5.0)) for k in range(20000)])
    sigma_u, sigma_w, _, _ = dryden_scales(10.0, 0.1 * 30 * KNOT_MPS)
    assert np.mean(out[:, 0]) == pytest.approx(-20 * KNOT_MPS, abs=0.45)
    assert np.std(out, axis=0) == pytest.approx([sigma_u, sigma_u, sigma_w], rel=0.12)


# --- frozen field -------------------------------------------------------------------------------
def _unit_gusts(speed_kn: float, dt: float, path, n: int = 300, seed: int = 5) -> np.ndarray:
    """Gusts (minus the mean wind) of a named-intensity field, which is the same at any wind."""
    wind = Wind({"speed_kn": speed_kn, "turbulence": "light", "airwake": False})
    wind.reset(np.random.default_rng(seed), 0.0, 0.0)
    mean = np.array([*wind.wind_over_deck.velocity, 0.0])  # type: ignore[union-attr]
    return np.array([np.array(wind.velocity_at(k * dt, path(k * dt))) - mean for k in range(n)])


def test_frozen_field_is_convected_at_the_wind_speed() -> None:
    """Hovering in twice the wind, the same gusts pass in half the time."""
    hover = lambda t: (0.0, 0.0, 3.0)  # noqa: E731
    slow, fast = _unit_gusts(20.0, 1 / 30, hover), _unit_gusts(40.0, 1 / 60, hover)
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)
    assert not np.allclose(slow[:-1], slow[1:])  # and the gusts do change


def test_drifting_with_the_air_sees_the_field_at_the_floor_speed() -> None:
    """Moving with the air mass the path through the field would stop: it goes on at
    1 m/s, as hovering in a 1 m/s wind does."""
    v = 20 * KNOT_MPS
    drift = _unit_gusts(20.0, 1 / 30, lambda t: (-v * t, 0.0, 3.0))
    slow_air = _unit_gusts(1 / KNOT_MPS, 1 / 30, lambda t: (0.0, 0.0, 3.0))
    np.testing.assert_allclose(drift, slow_air, rtol=1e-7, atol=1e-9)


def test_flying_through_the_field_speeds_the_gusts_up() -> None:
    hover = _unit_gusts(20.0, 1 / 30, lambda t: (0.0, 0.0, 3.0), n=3000)
    upwind = _unit_gusts(20.0, 1 / 30, lambda t: (10.0 * t, 0.0, 3.0), n=3000)  # into the wind
    rough = lambda g: np.mean(np.diff(g[:, 2]) ** 2)  # noqa: E731
    assert rough(upwind) > 1.5 * rough(hover)


# --- lifecycle ----------------------------------------------------------------------------------
def _trace(seed: int) -> np.ndarray:
    wind = Wind({"speed_kn": (15, 25), "direction_deg": (-30, 30)})
    wind.reset(np.random.default_rng(seed), 6.0, 0.0)
    return np.array(
        [
            [*wind.velocity_at(k / 30, (0.1 * k, 0.0, 3.0)), *wind.anemometer(k / 30)]
            for k in range(90)
        ]
    )


def test_same_seed_same_gusts() -> None:
    np.testing.assert_array_equal(_trace(11), _trace(11))
    assert not np.allclose(_trace(11), _trace(12))


def test_calm_is_exactly_zero_and_draws_nothing() -> None:
    for spec in (None, "calm"):
        wind, rng = Wind(spec), np.random.default_rng(4)
        wind.reset(rng, 10.0, 0.3)
        assert rng.bit_generator.state == np.random.default_rng(4).bit_generator.state
        assert wind.velocity_at(1.0, (3.0, 1.0, 2.0)) == (0.0, 0.0, 0.0)
        assert wind.anemometer(1.0) == (0.0, 0.0) and wind.wind_over_deck is None


def test_time_must_not_go_back() -> None:
    wind = Wind({"speed_kn": 20})
    wind.reset(np.random.default_rng(0), 0.0, 0.0)
    first = wind.velocity_at(1.0, (0.0, 0.0, 3.0))
    assert wind.velocity_at(1.0, (0.0, 0.0, 3.0)) == first  # same time: same sample
    with pytest.raises(ValueError, match="velocity_at: t must not decrease"):
        wind.velocity_at(0.5, (0.0, 0.0, 3.0))


# --- forces -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def params():
    return load_vehicle_params()


def test_drag_uses_the_air_relative_velocity(params) -> None:
    assert relative_air_velocity((1.0, 2.0, 3.0), (4.0, -1.0, 0.5)) == (-3.0, 3.0, 2.5)
    yaw90 = (0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # body x along world y
    vb = body_air_velocity(yaw90, (0.0, 0.0, 0.0), (0.0, 10.0, 0.0))  # air moving along world +y
    assert vb == pytest.approx((-10.0, 0.0, 0.0))  # the air overtakes the UAV from behind
    drag = air_force(vb, [0.0] * 4, 0.0, params)  # rotors stopped: the drag only
    assert drag == pytest.approx(body_drag(vb, params)) and drag[0] > 0  # pushed forward
    assert air_force((0.0, 0.0, 0.0), [500.0] * 4, 0.3, params) == pytest.approx((0.0, 0.0, 0.0))


def test_thrust_changes_with_inflow_as_momentum_theory_says() -> None:
    assert inflow_thrust_ratio(0.0, 0.0, 8.0) == pytest.approx(1.0)
    assert inflow_thrust_ratio(2.0, 0.0, 8.0) < 1.0 < inflow_thrust_ratio(-2.0, 0.0, 8.0)
    assert inflow_thrust_ratio(0.0, 10.0, 8.0) > 1.1  # translational lift
    k, h = ROTOR_BLADE_K, 1e-4  # hover slope dT/T per v_h of climb: −k/(4 + k)
    slope = (inflow_thrust_ratio(h, 0.0, 1.0) - inflow_thrust_ratio(-h, 0.0, 1.0)) / (2 * h)
    assert slope == pytest.approx(-k / (4 + k), rel=1e-4)
    for x, m in ((0.5, 0.0), (-0.4, 1.0), (1.0, 3.0), (0.2, 6.0)):  # both theories hold
        f = inflow_thrust_ratio(x, m, 1.0)
        y = 1 - x - 2 * (f - 1) / k  # the inflow the blade-element relation implies
        assert f == pytest.approx(y * math.hypot(m, x + y), rel=1e-6)
    assert inflow_thrust_ratio(3.0, 0.0, 1.0) == 0.0  # beyond the blades' pitch speed


def test_stopping_rotors_in_moving_air_give_the_limit_not_an_overflow(params) -> None:
    # v_h of rotors decaying after the motors are cut: 1e-160 m/s about 18 s later;
    # before the fix (edgewise / v_h) ** 2 raised OverflowError
    k = ROTOR_BLADE_K
    for v_h in (1e-120, 1e-160, 1e-300, 5e-324):
        assert inflow_thrust_ratio(0.0, 5.0, v_h) == 1.0 + 0.5 * k  # f -> 1 + (k/2)(1 - x)
        assert inflow_thrust_ratio(-5.0, 5.0, v_h) == 1.0 + 0.5 * k * 1.5  # x clamped at -0.5
        assert inflow_thrust_ratio(5.0, 5.0, v_h) == 0.0  # climbing: no thrust
    # the limit joins the formula: just below the switch the same value to round-off
    near = inflow_thrust_ratio(0.0, 5.0, 5.0 / 1e99)
    assert near == pytest.approx(1.0 + 0.5 * k, rel=1e-12)
    tiny = [1e-60] * 4  # rotor speeds 1e-60 rad/s in a 10 m/s crosswind
    assert all(math.isfinite(v) for v in air_force((0.0, 10.0, 0.0), tiny, 0.0, params))


def test_thrust_change_acts_along_the_nacelle_axis(params) -> None:
    w, tilt = params.hover_rotor_speed_radps, 0.4
    axis = (math.sin(tilt), 0.0, math.cos(tilt))
    downdraft = (2.0 * axis[0], 0.0, 2.0 * axis[2])  # air 2 m/s down through the rotors
    f = air_force(downdraft, [w] * 4, tilt, params)
    d = body_drag(downdraft, params)
    extra = tuple(a - b for a, b in zip(f, d))
    assert extra[1] == 0.0 and extra[0] / extra[2] == pytest.approx(math.tan(tilt))
    assert extra[2] < 0.0  # climbing through the air: less thrust


# --- anemometer ---------------------------------------------------------------------------------
def test_anemometer_reads_the_mean_wind_over_the_deck_noisily_at_1_hz() -> None:
    sensor = Anemometer()
    wod = WindOverDeck(10.0, math.radians(-30), 5.0)
    sensor.reset(np.random.default_rng(2), wod, 0.0, 100.0)  # no turbulence: noise only
    readings = [sensor.read(100.0 + k / 30) for k in range(30 * 600 + 1)]
    changes = sum(a != b for a, b in zip(readings, readings[1:]))
    assert changes == 600  # one new reading per second
    speed, direction = np.array(readings[::30]).T
    assert np.mean(speed) == pytest.approx(wod.speed_mps, abs=0.1)
    assert np.std(speed) == pytest.approx(0.5, rel=0.15)
    assert np.mean(direction) == pytest.approx(wod.direction_rad, abs=0.01)
    assert np.std(direction) == pytest.approx(math.radians(3), rel=0.15)


def test_anemometer_gusts_are_no_preview_of_the_uavs() -> None:
    wind = Wind({"speed_kn": 25, "turbulence": "severe", "airwake": False})
    wind.reset(np.random.default_rng(9), 0.0, 0.0)
    t = np.arange(0, 20000, 1.0)
    uav = np.array([wind.velocity_at(s, (0.0, 0.0, 3.0))[0] for s in t])
    mast = np.array([wind.anemometer(s)[0] for s in t])
    for lag in (0, 3, 10):  # at no lead does the masthead tell the UAV's gust
        assert abs(np.corrcoef(mast[: len(t) - lag], uav[lag:])[0, 1]) < 0.1
    assert np.std(mast) > 1.0  # it does feel its own gusts


def test_anemometer_params_are_checked() -> None:
    with pytest.raises(ValueError, match=r"anemometer\.rate_hz: must be a number in"):
        AnemometerParams(rate_hz=0.0)
    with pytest.raises(ValueError, match=r"deck_height_m"):
        Wind({"speed_kn": 1}, deck_height_m=-1.0)
