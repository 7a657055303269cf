"""Ship classes of the -v2 sea: tables, flight decks, the option and the env's pad."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from assets import asset_path
from ship_landing_env import FLIGHT_DECK_LEVER_ARM
from ship_landing_env.deck import deck_model
from ship_landing_env.seas.raos import load_rao_table
from ship_landing_env.seas.ships import DEFAULT_SHIP, SHIP_CLASSES, ship_class
from ship_landing_env.sim.ship_kinematics import DECK_HEIGHT_ABOVE_G_M


@pytest.mark.parametrize("name", sorted(SHIP_CLASSES))
def test_class_matches_its_table(name: str) -> None:
    """Every class has a table whose metadata agrees with the class: its deck height
    above G is the freeboard less G's height above the waterline (to the 1 cm the class
    states), the pad lies on the hull, aft of G."""
    c = ship_class(name)
    meta = json.loads(asset_path("ship", f"{name}_raos.json").read_text())
    cog_z = meta["mass_properties"]["centre_of_gravity_m"][2]
    assert c.deck_height_above_g_m == pytest.approx(c.freeboard_m - cog_z, abs=0.006)
    half = 0.5 * meta["hull"]["length_m"]
    x, y = c.flight_deck_lever_arm_m
    assert -half < x < -0.2 * half and y == 0.0
    tab = load_rao_table(name)
    assert tab.omega.shape == (37,) and tab.excitation.shape == (37, 13, 6)


def test_frigate_is_the_published_pad() -> None:
    """The default class is the frigate of every published id: its pad and height are
    the constants the -v1/-v2 ids were built with."""
    c = ship_class(DEFAULT_SHIP)
    assert c.flight_deck_lever_arm_m == FLIGHT_DECK_LEVER_ARM
    assert c.deck_height_above_g_m == DECK_HEIGHT_ABOVE_G_M


def test_bad_ship_names_the_field() -> None:
    with pytest.raises(ValueError, match=r"ship: one of opv, frigate, destroyer, got 'tanker'"):
        deck_model("ship_sea", rng=0, ship="tanker")
    with pytest.raises(ValueError, match=r"sea_options: ship: one of"):
        gym.make("ShipLanding/Timing-v2", sea="ship_sea", sea_options={"ship": 3})


def test_smaller_ships_move_more() -> None:
    """The same waves, sea for sea: the patrol vessel pitches and rolls more than the
    frigate, the frigate more than the destroyer (a longer, heavier hull)."""
    sig = {}
    t = np.arange(0.0, 600.0, 0.1)
    for name in ("opv", "frigate", "destroyer"):
        rows = []
        for seed in range(3):
            m = deck_model("ship_sea", rng=seed, ship=name, sea_state=5, swell=False)
            x = m.motion(t)
            rows.append(np.std(x, axis=0))
        sig[name] = np.mean(rows, axis=0)
    for k in (1, 2):  # pitch, roll
        assert sig["opv"][k] > sig["frigate"][k] > sig["destroyer"][k]


def test_frigate_option_is_the_default_sea() -> None:
    """``ship="frigate"`` is the sea every published id draws, bit for bit."""
    a = deck_model("ship_sea", rng=7, sea_state=5)
    b = deck_model("ship_sea", rng=7, sea_state=5, ship="frigate")
    assert a.name == b.name
    t = np.linspace(0.0, 100.0, 333)
    assert np.array_equal(a.motion(t), b.motion(t))
    assert np.array_equal(a.extra_motion(t), b.extra_motion(t))


@pytest.mark.parametrize("name", ["opv", "destroyer"])
def test_env_flies_to_the_class_pad(name: str) -> None:
    """On a -v2 id with ``sea_options={"ship": ...}`` the registered pad (the frigate's
    flight deck) becomes the class's, with its height above G; the pad rests at
    (x_p, 0, 0) in the world as the frigate's does; an explicit other lever arm is kept."""
    c = ship_class(name)
    env = gym.make("ShipLanding/Timing-v2", wind=None, sea="ship_sea", sea_options={"ship": name})
    u = env.unwrapped
    env.reset(seed=3)
    assert u.lever_arm == c.flight_deck_lever_arm_m
    assert u.kin.deck_height_m == c.deck_height_above_g_m
    assert f"({name})" in u.model.name
    # a still sea: the pad's world pose is the lever arm on the water plane's reference
    still = u.kin.__class__(deck_model("ship_sea", rng=0, ship=name, hs_m=0.05, tp_s=9.0,
                                       sea_state=None), c.flight_deck_lever_arm_m,
                            c.deck_height_above_g_m)  # fmt: skip
    pos = still.pose(0.0).position
    assert math.isclose(pos[0], c.flight_deck_lever_arm_m[0], abs_tol=0.2)
    assert abs(pos[2]) < 0.2
    env.close()
    other = gym.make(
        "ShipLanding/Timing-v2", wind=None, sea="ship_sea", sea_options={"ship": name},
        lever_arm=(-20.0, 1.0),
    )  # fmt: skip
    assert other.unwrapped.lever_arm == (-20.0, 1.0)
    other.close()
