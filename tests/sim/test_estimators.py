"""Estimators: pad heave Kalman filter and relative-state filter, from delayed, noisy samples."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

from ship_landing_env.deck.rest import pad_height_from_motion, pad_vertical_velocity_from_motion
from ship_landing_env.sim import estimators as est
from ship_landing_env.sim.estimators import (
    PadKalmanParams,
    PadVerticalKalman,
    RelativeEstimatorParams,
    RelativeStateEstimator,
    pad_height_m,
    pad_vertical_velocity_mps,
)
from ship_landing_env.sim.sensors import (
    Measurement,
    RelativeNavParams,
    RelativeNavSensor,
    ShipLinkParams,
    ShipMotionLink,
)

HZ = 30
LEVER = (-20.0, 3.0)


def rms(x: list[float]) -> float:
    return math.sqrt(float(np.mean(np.square(x))))


def heave(omega: float, amplitude: float = 1.0):
    """A pad that heaves as a sine (no pitch or roll): the true deck state at t."""
    return lambda t: (
        amplitude * math.sin(omega * t),
        0.0,
        0.0,
        amplitude * omega * math.cos(omega * t),
        0.0,
        0.0,
    )


def track_pad(link: ShipLinkParams, kf_params: PadKalmanParams, deck, seconds: float = 60.0):
    """Vertical-velocity errors (after 10 s) of the filter and of a finite difference of the
    delivered heights, the naive estimate."""
    sensor, kf = ShipMotionLink(link), PadVerticalKalman(kf_params)
    kf.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, deck(-link.latency_s)))
    e_kf, e_naive, prev, fd = [], [], None, 0.0
    for k in range(1, int(seconds * HZ)):
        t = k / HZ
        m = sensor.update(t, deck(t))
        kf.update(t, m)
        if prev is not None and m.stamp_s != prev.stamp_s:
            z, z_prev = (pad_height_m(x.values, kf_params.lever_arm_m) for x in (m, prev))
            fd = (z - z_prev) / (m.stamp_s - prev.stamp_s)
        prev = m
        if t > 10.0:
            truth = pad_vertical_velocity_mps(deck(t), kf_params.lever_arm_m)
            e_kf.append(kf.estimate(t).velocity_mps - truth)
            e_naive.append(fd - truth)
    return rms(e_kf), rms(e_naive)


# --- pad geometry ----------------------------------------------------------------------------


def test_pad_height_and_velocity_match_the_rest_module() -> None:
    rng = np.random.default_rng(3)
    for deck in rng.normal(scale=[1.0, 0.05, 0.1, 1.0, 0.05, 0.1], size=(50, 6)):
        m, r = deck[:3], deck[3:]
        assert pad_height_m(deck, LEVER) == pytest.approx(pad_height_from_motion(m, LEVER))
        v = pad_vertical_velocity_from_motion(m, r, LEVER)
        assert pad_vertical_velocity_mps(deck, LEVER) == pytest.approx(v)
        small = deck[0] - LEVER[0] * deck[1] + LEVER[1] * deck[2]  # the small-angle form
        assert pad_height_m(deck, LEVER) == pytest.approx(small, abs=0.1)


# --- the model -----------------------------------------------------------------------------


@pytest.mark.parametrize(("omega", "dt"), [(0.0, 0.1), (0.8, 0.1), (1.1, 0.35), (0.9, 3.0)])
def test_discretisation_is_exact(omega: float, dt: float) -> None:
    linalg = pytest.importorskip("scipy.linalg")
    q = 0.7
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -(omega**2), 0.0]])
    van_loan = np.zeros((6, 6))  # Van Loan (1978): expm([[-A, GqGᵀ], [0, Aᵀ]]·Δt)
    van_loan[:3, :3], van_loan[3:, 3:], van_loan[2, 5] = -a, a.T, q
    e = linalg.expm(van_loan * dt)
    phi, cov = e[3:, 3:].T, e[3:, 3:].T @ e[:3, 3:]
    s1, s2, c, w2 = est._transition(dt, omega)
    np.testing.assert_allclose([[1, s1, s2], [0, c, s1], [0, -w2 * s1, c]], phi, atol=1e-12)
    upper = [cov[i, j] for i, j in est._UPPER]
    np.testing.assert_allclose(est._process_noise(dt, omega, q), upper, rtol=1e-9, atol=1e-15)


def test_noise_free_constant_acceleration_is_predicted_over_the_latency() -> None:
    link = dataclasses.replace(ShipLinkParams.ideal(), rate_hz=10.0, latency_s=0.3)

    def deck(t: float) -> tuple[float, ...]:
        return (0.5 + 0.2 * t + 0.15 * t * t, 0.0, 0.0, 0.2 + 0.3 * t, 0.0, 0.0)

    sensor = ShipMotionLink(link)
    kf = PadVerticalKalman(PadKalmanParams.for_link(link, velocity_noise_mps=None))
    kf.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, deck(-0.3)))
    for k in range(1, 20 * HZ):
        m = sensor.update(k / HZ, deck(k / HZ))
        kf.update(k / HZ, m)
    t = (20 * HZ - 1) / HZ
    z, v, a = kf.estimate(t)
    assert (z, v, a) == pytest.approx((deck(t)[0], deck(t)[3], 0.3), abs=1e-5)
    assert m.age_s(t) >= 0.3


def test_ideal_link_gives_the_true_height_and_velocity() -> None:
    link, deck = ShipLinkParams.ideal(), heave(0.9)
    sensor, kf = ShipMotionLink(link), PadVerticalKalman(PadKalmanParams.for_link(link))
    kf.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, deck(0.0)))
    for k in range(1, 300):
        t = k / HZ
        kf.update(t, sensor.update(t, deck(t)))
        z, v, _ = kf.estimate(t)
        assert (z, v) == pytest.approx((deck(t)[0], deck(t)[3]), abs=1e-6)


# --- the sinusoid test of the issue ----------------------------------------------------------


@pytest.mark.parametrize("omega", [0.6, 1.0])
def test_filter_beats_a_finite_difference_and_its_error_grows_with_latency(omega: float) -> None:
    errors = []
    for latency in (0.05, 0.2, 0.4):
        link = ShipLinkParams(latency_s=latency)
        kf_err, naive_err = track_pad(
            link, PadKalmanParams.for_link(link, velocity_noise_mps=None), heave(omega)
        )
        assert kf_err < 0.6 * naive_err
        errors.append(kf_err)
    assert errors[0] < errors[1] < errors[2]


def test_rates_and_the_lever_arm() -> None:
    link = ShipLinkParams(latency_s=0.2)

    def deck(t: float) -> tuple[float, ...]:  # heave, pitch and roll, with a lever arm
        h, th, ph = math.sin(0.8 * t), 0.01 * math.sin(0.7 * t), 0.03 * math.sin(0.5 * t)
        return (
            h,
            th,
            ph,
            0.8 * math.cos(0.8 * t),
            0.007 * math.cos(0.7 * t),
            0.015 * math.cos(0.5 * t),
        )

    heights = PadKalmanParams.for_link(link, LEVER, velocity_noise_mps=None)
    with_rates = PadKalmanParams.for_link(link, LEVER)
    assert with_rates.height_noise_m > link.heave_noise_m  # the angle error moves the pad too
    err_heights, naive = track_pad(link, heights, deck)
    err_rates, _ = track_pad(link, with_rates, deck)
    assert err_rates < 0.6 * err_heights < 0.3 * naive


def test_oscillator_model_at_the_encounter_frequency_helps_at_long_latency() -> None:
    link = ShipLinkParams(latency_s=0.5)
    base = PadKalmanParams.for_link(link, velocity_noise_mps=None)
    walk, _ = track_pad(link, base, heave(1.0))
    oscillator, _ = track_pad(link, dataclasses.replace(base, omega_radps=1.0), heave(1.0))
    assert oscillator < 0.7 * walk


# --- lifecycle and parameters ----------------------------------------------------------------


def test_update_ignores_held_measurements_and_rejects_future_ones() -> None:
    kf = PadVerticalKalman()
    m = Measurement(0.5, (0.1, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert kf.update(0.6, m) and not kf.update(0.7, m) and not kf.update(0.7, None)
    with pytest.raises(ValueError, match="measurement: taken at 2.0 s, after t = 1.0 s"):
        kf.update(1.0, Measurement(2.0, m.values))
    before = kf.std()
    kf.reset(0.0)
    assert kf.std() == pytest.approx((1.0, 1.0, 1.0)) and kf.std() != before
    assert kf.estimate(3.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("cls", "kwargs", "pattern"),
    [
        (PadKalmanParams, {"jerk_psd": 0.0}, r"pad_kalman\.jerk_psd: must be"),
        (PadKalmanParams, {"omega_radps": -1.0}, r"pad_kalman\.omega_radps"),
        (PadKalmanParams, {"velocity_noise_mps": 2.0}, r"pad_kalman\.velocity_noise_mps"),
        (PadKalmanParams, {"lever_arm_m": (1.0,)}, r"pad_kalman\.lever_arm_m: expected 2"),
        (PadKalmanParams, {"initial_std": (1.0, 0.0, 1.0)}, r"initial_std\[1\] \(velocity\)"),
        (RelativeEstimatorParams, {"accel_psd": -1.0}, r"relative\.accel_psd"),
        (
            RelativeEstimatorParams,
            {"position_noise_m": (-0.1, 0.0)},
            r"relative\.position_noise_m\[0\] \(horizontal\)",
        ),
    ],
)
def test_bad_parameters_raise_naming_the_field(cls, kwargs, pattern) -> None:
    with pytest.raises(ValueError, match=pattern):
        cls(**kwargs)


# --- relative state ----------------------------------------------------------------------------


def relative_motion(t: float) -> tuple[float, ...]:
    """UAV − pad: a slow horizontal drift over a pad heaving 1 m at 1 rad/s."""
    return (
        0.5 * math.sin(0.3 * t),
        -0.2 * t,
        2.0 - math.sin(t),
        0.15 * math.cos(0.3 * t),
        -0.2,
        -math.cos(t),
    )


def track_relative(nav: RelativeNavParams, seconds: float = 40.0):
    sensor = RelativeNavSensor(nav)
    f = RelativeStateEstimator(RelativeEstimatorParams.for_nav(nav))
    x0 = relative_motion(-nav.latency_s)
    f.reset(0.0, sensor.reset(np.random.default_rng(2), 0.0, x0))
    e_est, e_raw = [], []
    for k in range(1, int(seconds * HZ)):
        t, x = k / HZ, relative_motion(k / HZ)
        m = sensor.update(t, x)
        f.update(t, m)
        if t > 5.0:
            e_est.append(np.subtract(f.estimate(t).position_m, x[:3]))
            e_raw.append(np.subtract(m.values[:3], x[:3]))
    return np.sqrt(np.mean(np.square(e_est), axis=0)), np.sqrt(np.mean(np.square(e_raw), axis=0))


def test_relative_estimate_compensates_latency_and_hold() -> None:
    est_err, raw_err = track_relative(RelativeNavParams(latency_s=0.1))
    assert np.all(est_err < raw_err)  # horizontally both keep the sensor's 1 cm slow bias
    assert est_err[2] < 0.3 * raw_err[2]  # vertically the held, delayed value lags 1 m/s motion
    assert est_err[2] < 0.03  # the RTK noise, not the 1 m/s × 0.1–0.2 s lag


def test_relative_estimate_with_ideal_nav_is_the_truth() -> None:
    nav = RelativeNavParams.ideal()
    sensor, f = RelativeNavSensor(nav), RelativeStateEstimator(RelativeEstimatorParams.for_nav(nav))
    f.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, relative_motion(0.0)))
    for k in range(1, 100):
        t = k / HZ
        f.update(t, sensor.update(t, relative_motion(t)))
        e = f.estimate(t)
        np.testing.assert_allclose((*e.position_m, *e.velocity_mps), relative_motion(t), atol=1e-6)


def test_relative_estimate_predicts_constant_velocity_over_the_latency() -> None:
    nav = dataclasses.replace(RelativeNavParams.ideal(), rate_hz=10.0, latency_s=0.1)
    sensor, f = RelativeNavSensor(nav), RelativeStateEstimator()

    def line(t: float) -> tuple[float, ...]:
        return (1.0 + 0.5 * t, -0.3 * t, 4.0 - 0.8 * t, 0.5, -0.3, -0.8)

    f.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, line(-0.1)))
    for k in range(1, 10 * HZ):
        m = sensor.update(k / HZ, line(k / HZ))
        f.update(k / HZ, m)
    t = (10 * HZ - 1) / HZ
    e = f.estimate(t)
    np.testing.assert_allclose((*e.position_m, *e.velocity_mps), line(t), atol=1e-4)
    assert m.age_s(t) >= 0.1


# --- cost --------------------------------------------------------------------------------------


def test_per_step_cost_is_a_few_microseconds() -> None:
    link, nav = ShipLinkParams(), RelativeNavParams()
    filters = [
        (PadVerticalKalman(PadKalmanParams.for_link(link, LEVER)), ShipMotionLink(link)),
        (RelativeStateEstimator(RelativeEstimatorParams.for_nav(nav)), RelativeNavSensor(nav)),
    ]
    for f, sensor in filters:
        truth = (0.1, 0.01, 0.02, 0.3, 0.01, 0.01)
        f.reset(0.0, sensor.reset(np.random.default_rng(0), 0.0, truth))
        times = [k / HZ for k in range(1, 20000)]
        stream = [sensor.update(t, truth) for t in times]
        start = time.process_time()
        for t, m in zip(times, stream):
            f.update(t, m)
            f.estimate(t)
        assert (time.process_time() - start) / len(times) * 1e6 < 30.0  # ≈ 2 µs measured
