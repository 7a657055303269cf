"""Irregular seas: statistics, encounter frequency, reproducibility, validation, RAO table."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import CompositeSineDeck, deck_model
from ship_landing_env.seas import (
    FLIGHT_DECK_LEVER_ARM,
    SEA_STATES,
    IrregularSeaDeck,
    encounter_frequency,
    jonswap,
    load_rao_table,
)
from ship_landing_env.seas.spectrum import KNOT, G

ARM = FLIGHT_DECK_LEVER_ARM


def _sea(**kw) -> IrregularSeaDeck:
    m = deck_model("irregular", **kw)
    assert isinstance(m, IrregularSeaDeck) and isinstance(m, CompositeSineDeck)
    return m


def _autocorrelation(m: CompositeSineDeck, lags: np.ndarray, channel: int = 0) -> np.ndarray:
    """Long-time autocorrelation of a sum of sines: Σ a² cos(ωτ) / Σ a²."""
    comp = m.components()
    a = np.array([c[0] for c in comp[("heave", "pitch", "roll")[channel]]])
    w = np.array([c[1] for c in comp[("heave", "pitch", "roll")[channel]]])
    return (np.cos(np.multiply.outer(lags, w)) @ a**2) / np.sum(a**2)


# --- the sea's statistics ----------------------------------------------------


def test_heave_is_gaussian_like() -> None:
    t = np.arange(0.0, 3600.0, 0.5)
    kurt = []
    for seed in range(3):
        z = _sea(sea_state=5, heading_deg=160.0, speed_kn=10.0, rng=seed).pad_height(t, ARM)
        z = z - z.mean()
        kurt.append(np.mean(z**4) / np.mean(z**2) ** 2)
    assert abs(np.mean(kurt) - 3.0) < 0.3, kurt
    assert all(abs(k - 3.0) < 0.6 for k in kurt), kurt


def test_motion_does_not_repeat_within_an_episode() -> None:
    lags = np.arange(60.0, 300.0, 0.25)
    peaks = [
        np.abs(_autocorrelation(_sea(sea_state=5, heading_deg=h, rng=s), lags)).max()
        for h in (0.0, 90.0, 180.0)
        for s in range(3)
    ]
    assert np.mean(peaks) < 0.35 and max(peaks) < 0.55, peaks
    # for contrast: four sines come back almost exactly
    assert np.abs(_autocorrelation(deck_model("sea_state_5_paper"), lags)).max() > 0.8


def test_significant_amplitudes_grow_with_sea_state() -> None:
    t = np.arange(0.0, 600.0, 0.5)
    rows = []
    for ss in (3, 4, 5, 6, 7):
        sig = []
        for seed in range(6):
            m = _sea(sea_state=ss, heading_deg=150.0, speed_kn=10.0, rng=seed)
            sig.append([2 * m.pad_height(t, ARM).std(), *m.significant_amplitudes()[1:]])
        rows.append(np.median(sig, axis=0))
    rows_arr = np.array(rows)
    assert np.all(np.diff(rows_arr, axis=0) > 0), rows_arr


def test_sea_state_5_matches_table_1_in_beam_seas() -> None:
    sig = np.median(
        [_sea(sea_state=5, heading_deg=90.0, rng=s).significant_amplitudes() for s in range(8)], 0
    )
    assert 1.0 <= sig[0] <= 1.9  # heave m (paper's Table 1)
    assert math.radians(6.3) <= sig[2] <= math.radians(12.0)  # roll


def test_realised_wave_height_matches_hs() -> None:
    m = _sea(sea_state=5, hs_m=3.0, tp_s=10.0, spreading_s=None, heading_deg=180.0, rng=4)
    hs = 4.0 * np.sqrt(np.sum(np.abs(m.sea.coefficient) ** 2) / 2.0)
    assert hs == pytest.approx(3.0, rel=0.2)
    w = np.linspace(0.05, 6.0, 20_000)
    assert 4.0 * math.sqrt(np.trapezoid(jonswap(w, 3.0, 10.0), w)) == pytest.approx(3.0, rel=1e-2)


# --- encounter frequency -------------------------------------------------------


@pytest.mark.parametrize("heading", [180.0, 0.0])
def test_encounter_mapping_head_and_following_seas(heading: float) -> None:
    speed = 15.0
    m = _sea(sea_state=4, heading_deg=heading, speed_kn=speed, spreading_s=None, rng=2)
    sea = m.sea
    u = speed * KNOT
    sign = -1.0 if heading == 180.0 else 1.0  # cos μ
    we = sea.omega - sea.omega**2 * u * sign / G
    np.testing.assert_allclose(sea.omega_e, we, rtol=1e-12)
    np.testing.assert_allclose(encounter_frequency(sea.omega, math.radians(heading), u), we)
    if heading == 180.0:
        assert np.all(sea.omega_e > sea.omega)  # head seas: met faster
    else:
        assert np.any(sea.omega_e < 0) and np.all(sea.omega_e < sea.omega)  # overtaken waves
    # the deck's sines run at |ω_e| of the kept components, one per wave component
    kept = np.abs(we) >= load_rao_table().omega[0]
    np.testing.assert_array_equal(sea.kept, kept)
    for ch in (m.heave, m.pitch, m.roll):
        np.testing.assert_allclose(ch[:, 1], np.abs(we[kept]), rtol=1e-12)


@pytest.mark.parametrize("heading", [180.0, 0.0, 60.0])
def test_wave_at_the_moving_ship(heading: float) -> None:
    """The sea as the ship sees it equals the earth-fixed sea at the moving CoG."""
    m = _sea(sea_state=5, heading_deg=heading, speed_kn=18.0, rng=5)
    sea = m.sea
    t = np.linspace(0.0, 120.0, 301)
    x = 18.0 * KNOT * t  # the ship sails along +x
    k = sea.omega**2 / G
    phase = np.multiply.outer(x, k * np.cos(sea.direction_rad)) - np.multiply.outer(t, sea.omega)
    earth = np.real(np.exp(1j * phase) @ sea.coefficient)
    np.testing.assert_allclose(sea.wave_elevation(t), earth, atol=1e-9)


def test_heave_follows_long_waves_in_phase() -> None:
    """Long waves (λ ≫ L): the ship rides them, heave ≈ wave at G."""
    m = _sea(
        sea_state=None,
        hs_m=2.0,
        tp_s=25.0,
        heading_deg=180.0,
        speed_kn=5.0,
        spreading_s=None,
        n_components=64,
        rng=1,
    )
    sea = m.sea
    long = sea.omega[sea.kept] < 0.26
    assert long.sum() >= 3
    a, w, p = m.heave[long].T
    t = np.linspace(0.0, 200.0, 401)
    heave = np.sin(np.multiply.outer(t, w) + p) @ a
    wave = np.real(
        np.exp(-1j * np.multiply.outer(t, sea.omega_e[sea.kept][long]))
        @ sea.coefficient[sea.kept][long]
    )
    assert np.max(np.abs(heave - wave)) < 0.06 * np.max(np.abs(wave))


def test_overtaken_waves_are_conjugated() -> None:
    """ω_e < 0: the component is the response to conj(F·c) at |ω_e|."""
    m = _sea(sea_state=4, heading_deg=0.0, speed_kn=25.0, spreading_s=None, rng=8)
    sea, table = m.sea, load_rao_table()
    neg = np.flatnonzero(sea.kept)[sea.omega_e[sea.kept] < 0]
    assert neg.size > 0
    i = neg[0]
    row = np.flatnonzero(sea.kept).tolist().index(i)
    f = table.excitation_at(sea.omega[i], sea.direction_rad[i])[0]
    we = abs(sea.omega_e[i])
    x = np.linalg.solve(table.impedance(we)[0], np.conj(f * sea.coefficient[i]))
    t = np.linspace(0.0, 60.0, 61)
    want = np.real(x[2] * np.exp(-1j * we * t))
    a, w, p = m.heave[row]
    np.testing.assert_allclose(a * np.sin(w * t + p), want, atol=1e-12)


# --- reproducibility and options ---------------------------------------------------


def test_same_seed_same_sea_and_ranges_drawn() -> None:
    a, b = _sea(sea_state=6, rng=7), _sea(sea_state=6, rng=7)
    np.testing.assert_array_equal(a.heave, b.heave)
    np.testing.assert_array_equal(a.roll, b.roll)
    assert a.sea.hs_m == b.sea.hs_m and a.sea.heading_deg == b.sea.heading_deg
    c = _sea(sea_state=6, rng=8)
    assert not np.array_equal(a.heave, c.heave)
    gen = np.random.default_rng(0)
    draws = [
        _sea(sea_state=5, heading_deg=(30.0, 60.0), speed_kn=(5.0, 6.0), rng=gen).sea
        for _ in range(5)
    ]
    assert all(30 <= s.heading_deg <= 60 and 5 <= s.speed_kn <= 6 for s in draws)
    assert len({s.hs_m for s in draws}) == 5
    lo, hi = SEA_STATES[5].hs_band_m
    assert all(lo <= s.hs_m <= hi for s in draws)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"sea_state": 9}, "sea_state"),
        ({"sea_state": 1}, "sea_state"),
        ({"sea_state": True}, "sea_state"),
        ({"sea_state": 5.5}, "sea_state"),  # 5.0 is 5: the package's one rule for integers
        ({"heading_deg": 190.0}, "heading_deg"),
        ({"heading_deg": -5.0}, "heading_deg"),
        ({"heading_deg": (90.0, 10.0)}, "heading_deg"),
        ({"heading_deg": (1.0, 2.0, 3.0)}, "heading_deg"),
        ({"heading_deg": True}, "heading_deg"),
        ({"heading_deg": "head"}, "heading_deg"),
        ({"speed_kn": -1.0}, "speed_kn"),
        ({"speed_kn": False}, "speed_kn"),
        ({"speed_kn": float("nan")}, "speed_kn"),
        ({"hs_m": 0.0}, "hs_m"),
        ({"tp_s": 40.0}, "tp_s"),
        ({"gamma": 0.5}, "gamma"),
        ({"spectrum": "pm2"}, "spectrum"),
        ({"spectrum": "ittc", "gamma": 2.0}, "gamma"),
        ({"spreading_s": 0.0}, "spreading_s"),
        ({"n_components": 8}, "n_components"),
        ({"n_components": True}, "n_components"),
        ({"sea_state": None}, "sea_state"),
    ],
)
def test_bad_options_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=rf"^{field}: must be") as err:
        deck_model("irregular", rng=0, **kwargs)
    assert "got" in str(err.value)


def test_unknown_option_is_rejected() -> None:
    with pytest.raises(ValueError, match="^overrides: unknown key 'wave_height' for sea 'irr"):
        deck_model("irregular", rng=0, wave_height=3.0)


# --- the RAO table -------------------------------------------------------------------


def test_rao_table_is_sensible() -> None:
    tab = load_rao_table()
    meta = tab.meta
    assert meta["capytaine_version"] == "3.0.0"
    head = int(np.argmin(np.abs(tab.heading_deg - 180.0)))
    beam = int(np.argmin(np.abs(tab.heading_deg - 90.0)))
    heave = np.abs(tab.rao[:, head, 2])
    assert heave[0] == pytest.approx(1.0, abs=0.05)  # long waves: the ship rides them
    assert heave[-1] < 0.05  # short waves average out over 134 m
    k0 = tab.omega[0] ** 2 / G
    assert np.abs(tab.rao[0, head, 4]) / k0 == pytest.approx(1.0, abs=0.05)  # pitch = slope
    assert np.abs(tab.rao[:, head, 3]).max() < 1e-3 * np.abs(tab.rao[:, beam, 3]).max()
    roll = np.abs(tab.rao[:, beam, 3])
    t_roll = meta["natural_periods_s"]["roll"]
    assert 9.0 <= t_roll <= 12.0
    w_peak = tab.omega[int(np.argmax(roll))]
    assert abs(w_peak - 2 * math.pi / t_roll) <= 1.5 * (tab.omega[1] - tab.omega[0])
    assert 0.05 <= meta["damping"]["roll_viscous_ratio_of_critical"] <= 0.10


def test_zero_speed_response_is_the_table_rao() -> None:
    tab = load_rao_table()
    w = np.repeat(tab.omega, len(tab.heading_deg))
    mu = np.radians(np.tile(tab.heading_deg, len(tab.omega)))
    got = tab.response(w, mu, w).reshape(tab.rao.shape)
    np.testing.assert_allclose(got, tab.rao, rtol=1e-8, atol=1e-12)
    # waves from port: roll, sway and yaw change sign, heave and pitch do not
    mirror = tab.response(w, 2 * np.pi - mu, w).reshape(tab.rao.shape)
    np.testing.assert_allclose(mirror[..., [2, 4]], tab.rao[..., [2, 4]], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(mirror[..., 3], -tab.rao[..., 3], rtol=1e-8, atol=1e-12)


def test_flight_deck_lever_arm() -> None:
    assert FLIGHT_DECK_LEVER_ARM == (-55.0, 0.0)
    m = _sea(sea_state=5, heading_deg=180.0, speed_kn=10.0, rng=3)
    t = np.arange(0.0, 600.0, 0.5)
    # in head seas pitch moves the aft pad far more than the centre of gravity moves
    assert m.pad_height(t, ARM).std() > 1.3 * m.motion(t)[:, 0].std()


# --- deck statistics ---------------------------------------------------------------


def test_deck_stats_reproduce_the_readme_preset_row() -> None:
    from ship_landing_env.seas.stats import deck_stats

    s = deck_stats(deck_model("sea_state_5_paper"), (0.0, 0.0), duration_s=3600.0)
    assert s.heave_sig_m == pytest.approx(1.13, abs=0.01)
    assert s.roll_sig_deg == pytest.approx(7.11, abs=0.05)
    assert s.rest_fraction == pytest.approx(0.51, abs=0.01)
    assert s.long_rests_per_min == pytest.approx(2.1, abs=0.1)
    assert s.no_usable_rest == 0.0


def test_sea_state_stats_grow_with_sea_state() -> None:
    from ship_landing_env.seas.stats import format_stats_table, sea_state_stats

    rows = [
        sea_state_stats(s, n_seas=3, seed=1, duration_s=120.0, heading_deg=150.0) for s in (3, 6)
    ]
    assert rows[1].heave_sig_m > 2 * rows[0].heave_sig_m
    assert rows[1].rest_fraction < rows[0].rest_fraction
    assert all(0 < r.heave_period_s < 30 and 0 < r.roll_period_s < 30 for r in rows)
    assert "irregular SS3 (median of 3)" in format_stats_table(rows)
