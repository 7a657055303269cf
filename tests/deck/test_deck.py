"""Deck motion models: the paper's presets, derivatives, the Table-1 generator, the sensor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import (
    SEA_STATE_5_TABLE1,
    CompositeSineDeck,
    DeckSensor,
    deck_model,
    significant_amplitude,
)

T = np.array([0.0, 0.37, 1.0, 12.5, 99.9, 1234.5])
D = math.pi / 180


def knox_formula(t: float) -> tuple[float, float, float]:
    s = math.sin
    h = 0.2172 * s(0.4 * t) + 0.4714 * s(0.5 * t) + 0.3592 * s(0.6 * t) + 0.2227 * s(0.7 * t)
    th = 0.005 * s(0.46 * t) + 0.00946 * s(0.58 * t) + 0.00725 * s(0.7 * t) + 0.00845 * s(0.82 * t)
    ph = 0.021 * s(0.46 * t) + 0.0431 * s(0.54 * t) + 0.029 * s(0.62 * t) + 0.022 * s(0.67 * t)
    return h, th, ph


def ss5_paper_formula(t: float) -> tuple[float, float, float]:
    s = math.sin
    h = 0.25 * s(0.785 * t) + 0.35 * s(0.9 * t) + 0.45 * s(1.1 * t) + 0.5 * s(1.256 * t)
    th = 0.35 * s(0.8 * t) + 0.45 * s(0.85 * t) + 0.55 * s(0.95 * t) + 0.625 * s(1.156 * t)
    ph = 2.6 * s(0.483 * t) + 1.8 * s(0.5 * t) + 2.5 * s(0.6 * t) + 3 * s(0.785 * t)
    return h, th * D, ph * D


@pytest.mark.parametrize(
    ("name", "formula"), [("knox", knox_formula), ("sea_state_5_paper", ss5_paper_formula)]
)
def test_presets_match_paper_formulas(name, formula):
    m = deck_model(name)
    got = m.motion(T)
    want = np.array([formula(t) for t in T])
    assert got.shape == (len(T), 3)
    np.testing.assert_allclose(got, want, atol=1e-9, rtol=0)
    # scalar time gives shape (3,)
    np.testing.assert_allclose(m.motion(12.5), formula(12.5), atol=1e-9)
    assert m.motion(12.5).shape == (3,)


@pytest.mark.parametrize("name", ["knox", "sea_state_5_paper", "sea_state_5"])
def test_rates_and_accelerations_match_finite_differences(name):
    m = deck_model(name, rng=3)
    eps = 1e-5
    fd = (m.motion(T + eps) - m.motion(T - eps)) / (2 * eps)
    np.testing.assert_allclose(m.rates(T), fd, atol=1e-8)
    fd2 = (m.rates(T + eps) - m.rates(T - eps)) / (2 * eps)
    np.testing.assert_allclose(m.accelerations(T), fd2, atol=1e-8)


def test_pad_point_motion_and_velocity():
    m = deck_model("sea_state_5_paper")
    arm = (-12.0, 3.0)
    z = m.pad_height(T, arm)
    mo = m.motion(T)
    small = mo[:, 0] + 12.0 * mo[:, 1] + 3.0 * mo[:, 2]
    np.testing.assert_allclose(z, small, atol=0.02)  # small-angle form
    eps = 1e-5
    fd = (m.pad_height(T + eps, arm) - m.pad_height(T - eps, arm)) / (2 * eps)
    np.testing.assert_allclose(m.pad_vertical_velocity(T, arm), fd, atol=1e-7)
    # default lever arm: pad heave is the heave
    np.testing.assert_allclose(m.pad_height(T), mo[:, 0])
    np.testing.assert_allclose(m.pad_vertical_velocity(T), m.rates(T)[:, 0])


def test_sea_state_5_generator_stays_inside_table_1():
    for seed in range(1000):
        m = deck_model("sea_state_5", rng=seed)
        for ch, comps in zip(("heave", "pitch", "roll"), (m.heave, m.pitch, m.roll)):
            lo_a, hi_a = SEA_STATE_5_TABLE1[ch]["amplitude"]
            lo_t, hi_t = SEA_STATE_5_TABLE1[ch]["period_s"]
            assert lo_a <= significant_amplitude(comps[:, 0]) <= hi_a, (seed, ch)
            periods = 2 * np.pi / comps[:, 1]
            assert np.all((periods >= lo_t) & (periods <= hi_t)), (seed, ch)
            assert comps.shape == (4, 3)


def test_paper_representative_set_satisfies_table_1():
    m = deck_model("sea_state_5_paper")
    sig = m.significant_amplitudes()
    np.testing.assert_allclose(sig, [1.129, 1.427 * D, 7.107 * D], rtol=1e-3)
    for i, ch in enumerate(("heave", "pitch", "roll")):
        lo, hi = SEA_STATE_5_TABLE1[ch]["amplitude"]
        assert lo <= sig[i] <= hi


def test_seeding():
    a, b = deck_model("sea_state_5", rng=7), deck_model("sea_state_5", rng=7)
    c = deck_model("sea_state_5", rng=8)
    np.testing.assert_array_equal(a.motion(T), b.motion(T))
    assert not np.allclose(a.motion(T), c.motion(T))
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    np.testing.assert_array_equal(
        deck_model("sea_state_5", rng=g1).heave, deck_model("sea_state_5", rng=g2).heave
    )
    assert deck_model("sea_state_5", rng=1, n_components=6).n_components == (6, 6, 6)


def test_overrides_replace_a_channel():
    m = deck_model("knox", heave=[(1.0, 0.5, 0.0)])
    np.testing.assert_allclose(m.motion(2.0)[0], math.sin(1.0))
    np.testing.assert_allclose(m.motion(2.0)[1:], knox_formula(2.0)[1:])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (
            {"heave": [(-1.0, 0.5, 0.0)], "pitch": [(0.1, 1, 0)], "roll": [(0.1, 1, 0)]},
            "heave: amplitude",
        ),
        (
            {"heave": [(1.0, -0.5, 0.0)], "pitch": [(0.1, 1, 0)], "roll": [(0.1, 1, 0)]},
            "heave: angular frequency",
        ),
        ({"heave": [(1.0, 0.5, 0.0)], "pitch": [], "roll": [(0.1, 1, 0)]}, "pitch"),
        ({"heave": [(1.0, 0.5, 0.0)], "pitch": [(0.1, 1, 0)], "roll": [(np.nan, 1, 0)]}, "roll"),
    ],
)
def test_bad_components_raise(kwargs, field):
    with pytest.raises(ValueError, match=field):
        CompositeSineDeck(**kwargs)


def test_bad_names_and_times_raise():
    with pytest.raises(ValueError, match="name: unknown deck model 'no_such_sea'.*knox"):
        deck_model("no_such_sea")
    with pytest.raises(ValueError, match="overrides"):
        deck_model("knox", colour="red")
    with pytest.raises(ValueError, match="n_components"):
        deck_model("sea_state_5", n_components=0)
    with pytest.raises(ValueError, match="n_components"):
        deck_model("knox", n_components=3)
    m = deck_model("knox")
    for bad in (np.nan, np.inf, [0.0, -np.inf]):
        with pytest.raises(ValueError, match="t: times must be finite"):
            m.motion(bad)
        with pytest.raises(ValueError, match="t: times must be finite"):
            m.rates(bad)
    with pytest.raises(ValueError, match="lever_arm"):
        m.pad_height(1.0, (1.0,))


def test_sensor_noise_levels_and_seeding():
    m = deck_model("sea_state_5_paper")
    t = np.arange(20000) * 0.1
    clean = DeckSensor(m, rate_hz=10.0)
    np.testing.assert_array_equal(clean.measure(t), m.motion(t))
    s = DeckSensor(m, rate_hz=10.0, noise="mru", rng=0)
    err = s.measure(t) - m.motion(t)
    np.testing.assert_allclose(err.std(axis=0), [0.05, 0.02 * D, 0.02 * D], rtol=0.05)
    times, vals = DeckSensor(m, rate_hz=2.0, noise="mru", rng=1).sample(5, t0=10.0)
    np.testing.assert_allclose(times, [10.0, 10.5, 11.0, 11.5, 12.0])
    _, vals2 = DeckSensor(m, rate_hz=2.0, noise="mru", rng=1).sample(5, t0=10.0)
    np.testing.assert_array_equal(vals, vals2)
    with pytest.raises(ValueError, match="sensor_noise"):
        DeckSensor(m, noise="loud")
    with pytest.raises(ValueError, match="sensor_noise"):
        DeckSensor(m, noise=(0.1, -1.0, 0.0))
    with pytest.raises(ValueError, match="rate_hz"):
        DeckSensor(m, rate_hz=0.0)
