"""The -v2 ship sea (ship_landing_env.seas.ship_sea) and its kinematics
(ship_landing_env.sim.ship_kinematics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.deck import CompositeSineDeck, deck_model, preset_names, random_seas
from ship_landing_env.envs.sea import SeaSource
from ship_landing_env.seas.raos import load_rao_table
from ship_landing_env.seas.ship_sea import (
    ShipSeaDeck,
    autopilot_gains,
    heave_autocorrelation,
    ship_sea_deck,
    torsethaugen_partitions,
)
from ship_landing_env.sim.ship_kinematics import DECK_HEIGHT_ABOVE_G_M, ShipKinematics

LAGS = np.arange(60.0, 300.0 + 1e-9, 0.5)


def _circular_mean_deg(direction: np.ndarray, weight: np.ndarray) -> float:
    z = np.sum(weight * np.exp(1j * direction))
    return math.degrees(math.atan2(z.imag, z.real))


def _angle_diff_deg(a: float, b: float) -> float:
    return (a - b + 180.0) % 360.0 - 180.0


def test_no_resolvable_lines_20_seeds() -> None:
    gen = np.random.default_rng(2024)
    worst = []
    for seed in range(20):
        deck = ship_sea_deck(seed, wind_from_deg=float(gen.uniform(0.0, 30.0)))
        worst.append(float(np.abs(heave_autocorrelation(deck, LAGS)).max()))
    assert max(worst) <= 0.15, worst
    # the v1 sea of 200 components does not pass: the check can fail
    v1 = max(np.abs(heave_autocorrelation(deck_model("irregular", rng=s), LAGS)).max()
             for s in range(20))  # fmt: skip
    assert v1 > 0.2


def test_autocorrelation_formula_against_hand_values() -> None:
    heave = np.array([(1.0, 0.5, 0.0), (2.0, 0.75, 1.0)])
    small = np.array([(0.01, 0.5, 0.0)])
    deck = CompositeSineDeck(heave=heave, pitch=small, roll=small)
    tau = 10.0
    expected = (1.0 * math.cos(5.0) + 4.0 * math.cos(7.5)) / 5.0
    assert heave_autocorrelation(deck, [tau])[0] == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("wind_from", [0.0, 25.0, 90.0, -60.0, 180.0])
def test_wind_sea_comes_from_the_wind(wind_from: float) -> None:
    deck = ship_sea_deck(7, wind_from_deg=wind_from, swell=False)
    sea = deck.ship
    assert sea is not None
    mean = _circular_mean_deg(sea.direction_rad, np.abs(sea.coefficient) ** 2)
    # travel direction is where it comes from + 180° (RAO heading, 180 = head seas)
    assert abs(_angle_diff_deg(mean, wind_from + 180.0)) < 3.0
    if wind_from == 0.0:
        assert sea.heading_deg == pytest.approx(180.0)


def test_swell_comes_from_its_own_direction() -> None:
    deck = ship_sea_deck(3, wind_from_deg=10.0, swell={"from_deg": 120.0}, hs_m=3.0, tp_s=8.0)
    sea = deck.ship
    assert sea is not None and sea.swell_from_deg == 120.0
    kinds = np.array([sea.partitions[i].kind for i in sea.partition])
    w = np.abs(sea.coefficient) ** 2
    sw = kinds == "swell"
    assert abs(_angle_diff_deg(_circular_mean_deg(sea.direction_rad[sw], w[sw]), 300.0)) < 3
    wind = ~sw
    assert abs(_angle_diff_deg(_circular_mean_deg(sea.direction_rad[wind], w[wind]), 190.0)) < 3


def test_swell_direction_is_drawn_uniformly() -> None:
    got = np.array([ship_sea_deck(s, n_components=200).ship.swell_from_deg  # type: ignore[union-attr]
                    for s in range(40)], dtype=np.float64)  # fmt: skip
    assert got.min() >= -180.0 and got.max() <= 180.0
    assert np.std(got) > 70.0  # uniform over 360°: σ = 104°


@pytest.mark.parametrize("swell", [False, True])
def test_realised_hs_matches_the_draw(swell: bool) -> None:
    for seed in range(8):
        sea = ship_sea_deck(seed, swell=swell).ship
        assert sea is not None
        assert sea.realised_hs_m == pytest.approx(sea.hs_m, rel=0.08)


@pytest.mark.parametrize("tp", [7.0, 8.5, 9.77, 11.0, 14.0, 20.0])
def test_torsethaugen_partitions_hold_the_total_variance(tp: float) -> None:
    parts = torsethaugen_partitions(3.25, tp, 0.0, 90.0)
    assert sum(p.hs_m**2 for p in parts) == pytest.approx(3.25**2, rel=1e-9)
    w = np.linspace(0.02, 12.0, 60001)
    m0 = sum(float(np.trapezoid(p.spectrum(w), w)) for p in parts)
    assert m0 == pytest.approx(3.25**2 / 16.0, rel=0.04)  # A_γ is an approximation


def test_fully_developed_sea_is_all_wind() -> None:
    tf = 6.6 * 3.25 ** (1.0 / 3.0)
    for tp in (tf - 1e-9, tf + 1e-9):
        parts = torsethaugen_partitions(3.25, tp, 0.0, 90.0)
        wind = sum(p.hs_m**2 for p in parts if p.kind == "wind")
        assert wind == pytest.approx(3.25**2, rel=1e-6)


def test_swell_adds_a_second_spectral_peak() -> None:
    # wind-dominated: wind sea at Tp = 7 s, swell (Hs 1.8 m) at T_f + 2 = 11.8 s
    w = np.linspace(0.3, 1.5, 4001)
    two = ship_sea_deck(1, hs_m=3.25, tp_s=7.0, swell=True).ship
    one = ship_sea_deck(1, hs_m=3.25, tp_s=7.0, swell=False).ship
    assert two is not None and one is not None

    def peaks(s: np.ndarray) -> np.ndarray:
        return w[1:-1][(s[1:-1] > s[:-2]) & (s[1:-1] > s[2:])]

    p2 = peaks(two.spectrum(w))
    assert len(p2) == 2 and len(peaks(one.spectrum(w))) == 1
    tf = 6.6 * 3.25 ** (1.0 / 3.0)
    assert sorted(p2) == pytest.approx(
        [2 * math.pi / (tf + 2.0), 2 * math.pi / 7.0], rel=0.04
    )  # the flank shifts the swell peak 3 %


def _two_sigma(deck: ShipSeaDeck, channel: str) -> float:
    a = getattr(deck, channel)[:, 0]
    return float(2.0 * np.sqrt(np.sum(a * a) / 2.0))


def test_sway_and_yaw_are_present_and_plausible() -> None:
    head = [ship_sea_deck(s, wind_from_deg=0.0, swell=False, hs_m=3.25, tp_s=9.7)
            for s in range(4)]  # fmt: skip
    beam = [ship_sea_deck(s, wind_from_deg=90.0, swell=False, hs_m=3.25, tp_s=9.7)
            for s in range(4)]  # fmt: skip
    sway_h = np.mean([_two_sigma(d, "sway") for d in head])
    sway_b = np.mean([_two_sigma(d, "sway") for d in beam])
    yaw_b = np.degrees(np.mean([_two_sigma(d, "yaw") for d in beam]))
    assert 0.005 < sway_h < 0.5 and 0.3 < sway_b < 4.0
    assert sway_b > 3 * sway_h
    assert 0.05 < yaw_b < 3.0
    for d in head + beam:
        assert len(d.sway) == len(d.heave) == len(d.yaw) == len(d.surge)


def test_roll_is_smaller_in_head_seas_than_in_beam_seas() -> None:
    def roll(wind_from: float) -> float:
        return float(np.mean([_two_sigma(ship_sea_deck(s, wind_from_deg=wind_from, swell=False),
                                         "roll") for s in range(6)]))  # fmt: skip

    assert roll(0.0) < 0.6 * roll(90.0)


def test_autopilot_gains_by_pole_placement() -> None:
    tab = load_rao_table()
    kp, kd = autopilot_gains(30.0, 0.7)
    wn = 2 * math.pi / 30.0
    i = int(np.searchsorted(tab.omega, wn))
    inertia = tab.mass_matrix[5, 5] + tab.added_mass[i, 5, 5]
    assert kp == pytest.approx(inertia * wn**2)
    assert kd == pytest.approx(2 * 0.7 * wn * inertia - tab.radiation_damping[i, 5, 5])
    assert 3.5e8 < kp < 5.0e8  # (4.36e9 + 5.5e9) kg·m² × (0.209 rad/s)²


def test_state_equals_the_model_to_round_off() -> None:
    deck = ship_sea_deck(5, wind_from_deg=15.0)
    kin = ShipKinematics(deck)
    t0 = 431.0
    times = t0 + np.arange(40) / 240.0
    exact = np.concatenate([deck.motion(times), deck.rates(times)], axis=1)
    scale = np.abs(exact).max(axis=0)
    one = np.array([kin.state(float(t)) for t in times])
    assert np.all(np.abs(one - exact) <= 1e-11 * scale + 1e-15)
    many = np.array(ShipKinematics(deck).states(times))  # quintic Hermite between nodes
    assert np.all(np.abs(many - exact) <= 1e-9 * scale)
    off = np.array(kin.states(np.array([12.3456, 700.001])))  # off the grid: exact
    ref = np.concatenate([deck.motion([12.3456, 700.001]), deck.rates([12.3456, 700.001])], 1)
    assert np.abs(off - ref).max() < 1e-12
    ex = ShipKinematics(deck).extra_state(t0)
    assert ex[:3] == pytest.approx(tuple(deck.extra_motion(t0)), abs=1e-12)
    assert ex[3:] == pytest.approx(tuple(deck.extra_rates(t0)), abs=1e-12)


def test_pose_velocity_is_the_derivative_of_position() -> None:
    deck = ship_sea_deck(9, wind_from_deg=60.0)
    kin = ShipKinematics(deck)
    for t in (300.0, 512.5, 901.25):
        h = 1e-4
        p, a, b = kin.pose(t), kin.pose(t - h), kin.pose(t + h)
        num = (np.array(b.position) - np.array(a.position)) / (2 * h)
        assert np.allclose(p.velocity, num, atol=1e-6)
        r, ra, rb = (np.array(x.rotation).reshape(3, 3) for x in (p, a, b))
        w = (rb - ra) / (2 * h) @ r.T
        assert np.allclose(p.angular_velocity, (w[2, 1], w[0, 2], w[1, 0]), atol=1e-8)
        x, y, z, q = p.quaternion
        rq = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * q), 2 * (x * z + y * q)],
            [2 * (x * y + z * q), 1 - 2 * (x * x + z * z), 2 * (y * z - x * q)],
            [2 * (x * z - y * q), 2 * (y * z + x * q), 1 - 2 * (x * x + y * y)],
        ])  # fmt: skip
        assert np.allclose(rq, r, atol=1e-14)


def test_substep_poses_match_exact_poses() -> None:
    deck = ship_sea_deck(11, wind_from_deg=20.0)
    kin = ShipKinematics(deck)
    offsets = np.arange(8) / 240.0
    for step in range(3):
        ts = 600.0 + step * 8 / 240.0 + offsets
        fast = kin.poses(ts)
        for t, f in zip(ts, fast):
            e = ShipKinematics(deck).pose(float(t))
            fv = f.position + f.velocity + f.angular_velocity
            ev = e.position + e.velocity + e.angular_velocity
            assert np.allclose(fv, ev, atol=1e-10)
            assert np.allclose(f.rotation, e.rotation, atol=1e-12)


def test_pad_moves_sideways_by_sway_yaw_and_roll() -> None:
    deck = ship_sea_deck(4, wind_from_deg=90.0, swell=False)
    kin = ShipKinematics(deck)
    t = 250.0
    h, th, ph, *_ = kin.state(t)
    ys, ps, xs, *_ = kin.extra_state(t)
    pose = kin.pose(t)
    d = DECK_HEIGHT_ABOVE_G_M
    # small-angle: y = y_s + x_p ψ − d φ (pad 55 m aft, on the centreline)
    assert pose.position[1] == pytest.approx(ys - 55.0 * ps - d * ph, abs=0.03)
    # exact R = Rz Ry Rx: z = h − d + (−x_p sin θ + d cos θ cos φ)
    z = h - d + 55.0 * math.sin(th) + d * math.cos(th) * math.cos(ph)
    assert pose.position[2] == pytest.approx(z, abs=1e-12)
    x = (
        xs
        + math.cos(ps) * (-55.0 * math.cos(th) + d * math.sin(th) * math.cos(ph))
        + d * (math.sin(ps) * math.sin(ph))
    )
    assert pose.position[0] == pytest.approx(x, abs=1e-12)
    still = np.array([(0.0, 1.0, 0.0)])
    rest = ShipKinematics(CompositeSineDeck(heave=still, pitch=still, roll=still)).pose(3.0)
    assert rest.position == pytest.approx((-55.0, 0.0, 0.0), abs=1e-15)
    assert rest.quaternion == pytest.approx((0.0, 0.0, 0.0, 1.0))


def test_preset_registration_and_options() -> None:
    assert "ship_sea" in preset_names() and "ship_sea" in random_seas()
    deck = deck_model("ship_sea", rng=1, wind_from_deg=10.0, swell=False)
    assert isinstance(deck, ShipSeaDeck) and deck.sea is deck.ship
    half = deck_model("ship_sea", rng=1, wind_from_deg=10.0, swell=False, amplitude_scale=0.5)
    assert isinstance(half, ShipSeaDeck)
    assert half.significant_amplitudes() == pytest.approx(0.5 * deck.significant_amplitudes())
    assert _two_sigma(half, "sway") == pytest.approx(0.5 * _two_sigma(deck, "sway"))
    src = SeaSource("ship_sea", {"wind_from_deg": 20.0})
    assert src.random
    a, b = src.draw(np.random.default_rng(3)), src.draw(np.random.default_rng(3))
    assert np.array_equal(a.heave, b.heave)
    with pytest.raises(
        ValueError, match="overrides: unknown key 'heading_deg' for sea 'ship_sea'.*option of sea="
    ):
        deck_model("ship_sea", rng=1, heading_deg=10.0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"wind_from_deg": 1000.0}, "wind_from_deg"),
        ({"n_components": 10}, "n_components"),
        ({"swell": {"bad": 1}}, "swell"),
        ({"swell": "yes"}, "swell"),
        ({"speed_kn": 40.0}, "speed_kn"),
        ({"autopilot_damping_ratio": 0.0}, "autopilot_damping_ratio"),
        ({"autopilot_period_s": 1.0}, "autopilot_period_s"),
        ({"spreading_s": 0.0}, "spreading_s"),
        ({"sea_state": 9}, "sea_state"),
    ],
)
def test_bad_options_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        ship_sea_deck(0, **kwargs)


def test_kinematics_validation() -> None:
    deck = ship_sea_deck(0, n_components=200)
    with pytest.raises(ValueError, match="deck_height_m"):
        ShipKinematics(deck, deck_height_m=-1.0)
    with pytest.raises(ValueError, match="lever_arm"):
        ShipKinematics(deck, lever_arm=(1.0,))
