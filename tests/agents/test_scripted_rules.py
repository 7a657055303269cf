"""The scripted rules decision by decision, on hand-built observations: the
touchdown-time model, the centring and decision-height gates, the Landing command
(gains, the lateral speed limit, deck following), the Timing-v2 station and
wave-off checks, and each rule's test. Whole episodes are in ``test_policies.py``."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from agents.envinfo import EnvFacts, env_facts
from agents.policies.margins import margins_for
from agents.policies.rest_forecast import RestMargins
from agents.policies.scripted import (
    RULES,
    STATION_HEIGHT_TOL_M,
    STATION_SPEED_TOL_MPS,
    LandingFlight,
    ScriptedPolicy,
    descent_touchdown_in_s,
    landing_centred,
    landing_command,
    landing_descends,
    landing_touchdown_in_s,
)
from ship_landing_env.deck.rest import RestCriteria, pad_vertical_velocity_from_motion
from ship_landing_env.obs import Observation

STILL = np.zeros((20, 3))
"""A forecast of a deck at rest over the whole horizon."""
pytestmark = pytest.mark.filterwarnings(
    "ignore::agents.policies.scripted.UntunedMarginsWarning"  # tested in test_margin_warnings.py
)
ROLLING = np.tile([0.0, 0.0, 0.2], (20, 1))
"""A forecast of a deck rolled 0.2 rad (11°) throughout: never at rest."""


def _facts(env_id: str, **kwargs: Any) -> EnvFacts:
    env = gym.make(env_id, **kwargs)
    try:
        return env_facts(env)
    finally:
        env.close()


@pytest.fixture(scope="module")
def landing() -> EnvFacts:
    return _facts("ShipLanding/Landing-v1")


@pytest.fixture(scope="module")
def timing2() -> EnvFacts:
    return _facts("ShipLanding/Timing-v2")


@pytest.fixture(scope="module")
def timing0() -> EnvFacts:
    return _facts("ShipLanding/Timing-v0")


def obs(
    pos: tuple[float, float, float] = (0.0, 0.0, 3.39),
    vel: tuple[float, float, float] = (0.0, 0.0, 0.0),
    yaw: float = 0.0,
    deck: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rates: tuple[float, float, float] = (0.0, 0.0, 0.0),
    forecast: np.ndarray = STILL,
    committed: bool | None = None,
    elapsed: float | None = None,
    age: float = 0.0,
    std: np.ndarray | None = None,
) -> Observation:
    return Observation(
        pos_rel_pad_m=np.array(pos, dtype=float),
        vel_rel_pad_mps=np.array(vel, dtype=float),
        attitude_rad=np.array([0.0, 0.0, yaw]),
        body_rates_radps=np.zeros(3),
        deck_measured=np.array(deck, dtype=float),
        deck_rates_measured=np.array(rates, dtype=float),
        forecast_age_s=age,
        forecast=np.asarray(forecast, dtype=float),
        committed=committed,
        descent_elapsed_s=elapsed,
        forecast_std=std,
    )


# --- construction ---------------------------------------------------------------


def test_an_unknown_rule_is_refused_with_the_allowed_ones(landing: EnvFacts) -> None:
    window_rules = ("window", "window_margin", "window_confirm")
    assert RULES == ("naive", "reactive", "forecast", "oracle", "lpd", *window_rules)
    allowed = "naive, reactive, forecast, oracle, lpd, window, window_margin, window_confirm"
    with pytest.raises(
        ValueError, match=rf"^rule: unknown scripted policy 'pilot'; allowed: {allowed}$"
    ):
        ScriptedPolicy("pilot", landing)


def test_spread_margins_need_the_spread_in_the_observation(landing: EnvFacts) -> None:
    for z in (0.5, 1.5):
        with pytest.raises(ValueError, match=rf"^margins.spread_z = {z:g} reads the forecast's"):
            ScriptedPolicy("forecast", landing, margins=RestMargins(spread_z=z))
    assert (
        ScriptedPolicy("forecast", landing, margins=RestMargins(spread_z=0.0)).margins.spread_z == 0
    )


def test_only_naive_on_v1_and_later_flies_relative_to_the_sea(
    landing: EnvFacts, timing0: EnvFacts
) -> None:
    assert ScriptedPolicy("naive", landing).flight == LandingFlight(follow_deck=False)
    for rule in ("reactive", "forecast", "oracle"):
        assert ScriptedPolicy(rule, landing).flight == LandingFlight()
    v0 = dataclasses.replace(landing, env_id="ShipLanding/Landing-v0")
    assert ScriptedPolicy("naive", v0).flight.follow_deck is True
    mine = LandingFlight(descent_speed_mps=0.5)
    assert ScriptedPolicy("naive", landing, flight=mine).flight is mine
    assert repr(ScriptedPolicy("reactive", timing0)) == (
        "ScriptedPolicy('reactive', env='ShipLanding/Timing-v0')"
    )


def test_given_margins_are_kept_and_the_defaults_are_the_rule_s(landing: EnvFacts) -> None:
    m = RestMargins(scale=0.5)
    assert ScriptedPolicy("forecast", landing, margins=m).margins is m
    for rule in RULES:
        if rule.startswith("window"):  # need the ar_long spread: tests below
            continue
        assert ScriptedPolicy(rule, landing).margins == margins_for(rule, landing)
    assert ScriptedPolicy("forecast", landing).margins != RestMargins()


# --- the touchdown-time model ----------------------------------------------------------


def test_touchdown_time_is_the_calibrated_lag_model(landing: EnvFacts) -> None:
    fl = LandingFlight()
    h = 2.0
    for sink in (0.0, 0.5, -0.4):
        o = obs(pos=(0.0, 0.0, landing.touchdown_height_m + h), vel=(0.0, 0.0, -sink))
        expected = h / (0.95 * 1.0) + 0.60 * (1.0 - sink / 1.0) - 0.06
        assert landing_touchdown_in_s(o, landing, fl) == pytest.approx(expected, abs=1e-12)
    slow = LandingFlight(descent_speed_mps=0.5, steady_sink_ratio=0.8, velocity_lag_s=0.3,
                         touchdown_offset_s=0.1)  # fmt: skip
    o = obs(pos=(0.0, 0.0, landing.touchdown_height_m + h), vel=(0.0, 0.0, -0.25))
    assert landing_touchdown_in_s(o, landing, slow) == pytest.approx(
        h / (0.8 * 0.5) + 0.3 * (1.0 - 0.25 / 0.5) + 0.1, abs=1e-12
    )


def test_touchdown_time_is_never_negative_and_height_not_below_the_gear(
    landing: EnvFacts,
) -> None:
    fl = LandingFlight()
    below = obs(pos=(0.0, 0.0, landing.touchdown_height_m - 0.5), vel=(0.0, 0.0, 0.0))
    assert landing_touchdown_in_s(below, landing, fl) == pytest.approx(0.60 - 0.06, abs=1e-12)
    fast = obs(pos=(0.0, 0.0, landing.touchdown_height_m + 0.01), vel=(0.0, 0.0, -3.0))
    assert landing_touchdown_in_s(fast, landing, fl) == 0.0


def test_descent_touchdown_is_the_fixed_profile_on_timing(
    timing2: EnvFacts, landing: EnvFacts
) -> None:
    o = obs(pos=(0.0, 0.0, 10.0))
    assert descent_touchdown_in_s(o, timing2) == timing2.descent_duration_s > 4.0
    assert descent_touchdown_in_s(o, landing) == landing_touchdown_in_s(o, landing, LandingFlight())
    fl = LandingFlight(descent_speed_mps=2.0)
    assert descent_touchdown_in_s(o, landing, fl) == landing_touchdown_in_s(o, landing, fl)
    assert descent_touchdown_in_s(o, landing, fl) != descent_touchdown_in_s(o, landing)


# --- gates and the Landing command ----------------------------------------------------


def test_centred_within_the_lateral_limit_inclusive() -> None:
    fl = LandingFlight()
    assert landing_centred(obs(pos=(0.35, 0.0, 3.0)), fl)
    assert landing_centred(obs(pos=(0.0, -0.35, 3.0)), fl)
    assert not landing_centred(obs(pos=(math.nextafter(0.35, 1.0), 0.0, 3.0)), fl)
    assert not landing_centred(obs(pos=(0.3, 0.2, 3.0)), fl)  # hypot 0.36
    assert landing_centred(obs(pos=(0.3, 0.2, 3.0)), LandingFlight(lateral_ok_m=0.4))


def test_descent_continues_below_the_decision_height_when_centred(landing: EnvFacts) -> None:
    fl = LandingFlight()
    td = landing.touchdown_height_m
    at = obs(pos=(0.0, 0.0, td + 1.0))
    assert landing_descends(at, landing, fl, False)  # exactly at the decision height
    above = obs(pos=(0.0, 0.0, math.nextafter(td + 1.0, 9.0)))
    assert not landing_descends(above, landing, fl, False)
    assert landing_descends(above, landing, fl, True)
    off_centre = obs(pos=(1.0, 0.0, td + 0.5))
    assert not landing_descends(off_centre, landing, fl, False)
    assert landing_descends(off_centre, landing, fl, True)
    assert landing_descends(above, landing, LandingFlight(decision_height_m=2.0), False)


def test_the_landing_command_in_si_and_scaled(landing: EnvFacts) -> None:
    assert landing.velocity_scale == (3.0, 3.0, 2.0, 0.5)
    fl = LandingFlight()
    td = landing.touchdown_height_m
    hold = obs(pos=(0.5, -0.25, td + 2.0), yaw=0.1)
    a = landing_command(hold, landing, fl, False)
    assert a.dtype == np.float32
    np.testing.assert_allclose(
        a, [-0.8 * 0.5 / 3.0, 0.8 * 0.25 / 3.0, 1.0 * (3.0 - 2.0) / 2.0, -0.1 / 0.5], rtol=1e-6
    )
    gains = LandingFlight(lateral_gain=0.4, height_gain=0.5, yaw_gain=2.0, station_height_m=4.0)
    np.testing.assert_allclose(
        landing_command(hold, landing, gains, False),
        [-0.4 * 0.5 / 3.0, 0.4 * 0.25 / 3.0, 0.5 * (4.0 - 2.0) / 2.0, -2.0 * 0.1 / 0.5],
        rtol=1e-6,
    )
    down = landing_command(obs(pos=(0.0, 0.0, td + 2.0)), landing, fl, True)
    np.testing.assert_allclose(down, [0.0, 0.0, -1.0 / 2.0, 0.0], atol=1e-7)
    slow = landing_command(
        obs(pos=(0.0, 0.0, td + 2.0)), landing, LandingFlight(descent_speed_mps=0.6), True
    )
    np.testing.assert_allclose(slow, [0.0, 0.0, -0.6 / 2.0, 0.0], atol=1e-7)


def test_the_lateral_speed_is_limited_along_the_offset(landing: EnvFacts) -> None:
    fl = LandingFlight()
    far = obs(pos=(-6.0, 8.0, landing.touchdown_height_m + 3.0))  # 8 m/s asked: 2 allowed
    a = landing_command(far, landing, fl, False)
    np.testing.assert_allclose(a[:2], [2.0 * 0.6 / 3.0, -2.0 * 0.8 / 3.0], rtol=1e-6)
    edge = obs(pos=(2.5, 0.0, landing.touchdown_height_m + 3.0))  # exactly 2 m/s asked
    np.testing.assert_allclose(landing_command(edge, landing, fl, False)[:2], [-2.0 / 3.0, 0.0])
    wide = LandingFlight(max_lateral_speed_mps=3.0)
    np.testing.assert_allclose(
        landing_command(far, landing, wide, False)[:2],
        [3.0 * 0.6 / 3.0, -3.0 * 0.8 / 3.0],
        rtol=1e-6,
    )


def test_a_plain_autoland_sinks_relative_to_the_sea(landing: EnvFacts) -> None:
    deck, rates = (0.3, 0.02, -0.01), (0.4, 0.01, 0.02)
    o = obs(pos=(0.0, 0.0, landing.touchdown_height_m + 2.0), deck=deck, rates=rates)
    vz_pad = float(
        pad_vertical_velocity_from_motion(np.array(deck), np.array(rates), landing.lever_arm)
    )
    assert abs(vz_pad) > 0.1
    plain = landing_command(o, landing, LandingFlight(follow_deck=False), True)
    assert plain[2] == pytest.approx((-1.0 - vz_pad) / 2.0, abs=1e-6)
    following = landing_command(o, landing, LandingFlight(), True)
    assert following[2] == pytest.approx(-0.5, abs=1e-7)
    holding = landing_command(o, landing, LandingFlight(follow_deck=False), False)
    assert holding[2] == pytest.approx((3.0 - 2.0) / 2.0, abs=1e-6)


# --- the rules' tests ----------------------------------------------------------------


def test_naive_always_allows_and_reactive_reads_the_deck_now(landing: EnvFacts) -> None:
    naive, reactive = ScriptedPolicy("naive", landing), ScriptedPolicy("reactive", landing)
    rolled = obs(deck=(0.0, 0.0, 0.2), forecast=ROLLING)
    assert naive.allows_landing(rolled, 5.0) is True
    assert reactive.allows_landing(obs(), 5.0) is True
    assert reactive.allows_landing(rolled, 5.0) is False
    limit = landing.criteria.max_roll_rad
    assert reactive.allows_landing(obs(deck=(0.0, 0.0, 0.9 * limit)), 5.0) is True
    strict = ScriptedPolicy("reactive", landing, margins=RestMargins(scale=0.8))
    assert strict.allows_landing(obs(deck=(0.0, 0.0, 0.9 * limit)), 5.0) is False


def test_forecast_rules_read_the_forecast_at_the_touchdown_time(landing: EnvFacts) -> None:
    for rule in ("forecast", "oracle"):
        p = ScriptedPolicy(rule, landing, margins=RestMargins())
        assert p.allows_landing(obs(), 3.0) is True
        assert p.allows_landing(obs(forecast=ROLLING), 3.0) is False
        late = STILL.copy()
        late[12:, 2] = 0.2  # rolled from 6.5 s on: a touchdown at 3 s + 2 s securing is fine
        assert p.allows_landing(obs(forecast=late), 3.0) is True
        assert p.allows_landing(obs(forecast=late), 5.0) is False
        assert p.allows_landing(obs(deck=(0.0, 0.0, 0.2)), 3.0) is True  # not the deck now


def test_a_forecast_rule_needs_a_forecast(landing: EnvFacts) -> None:
    none = dataclasses.replace(landing, layout=dataclasses.replace(landing.layout, horizon=0))
    p = ScriptedPolicy("oracle", none, margins=RestMargins())
    with pytest.raises(ValueError, match=r"^oracle: the env has no forecast in its observation$"):
        p.allows_landing(obs(forecast=np.zeros((0, 3))), 3.0)
    assert ScriptedPolicy("reactive", none).allows_landing(obs(forecast=np.zeros((0, 3))), 3.0)


def test_landing_decides_on_centring_and_the_rule(landing: EnvFacts) -> None:
    p = ScriptedPolicy("forecast", landing, margins=RestMargins())
    td = landing.touchdown_height_m
    assert p._decision(obs(pos=(0.0, 0.0, td + 3.0))) == 1
    assert p._decision(obs(pos=(1.0, 0.0, td + 3.0))) == 0
    assert p._decision(obs(pos=(0.0, 0.0, td + 3.0), forecast=ROLLING)) == 0
    action, decision, descends = p.act_decide_descend(_flat(landing, obs(pos=(0.0, 0.0, td + 3.0))))
    assert (decision, descends) == (1, True) and action[2] == pytest.approx(-0.5, abs=1e-6)
    action, decision, descends = p.act_decide_descend(
        _flat(landing, obs(pos=(0.0, 0.0, td + 3.0), forecast=ROLLING))
    )
    assert (decision, descends) == (0, False) and action[2] == pytest.approx(0.0, abs=1e-6)


def test_the_rules_margins_reach_the_forecast_test(landing: EnvFacts) -> None:
    limit = landing.criteria.max_roll_rad
    near = np.tile([0.0, 0.0, 0.7 * limit], (20, 1))  # rolled to 70 % of the limit throughout
    assert ScriptedPolicy("forecast", landing, margins=RestMargins()).allows_landing(
        obs(forecast=near), 3.0
    )
    half = ScriptedPolicy("forecast", landing, margins=RestMargins(scale=0.5))
    assert not half.allows_landing(obs(forecast=near), 3.0)


def test_the_spread_aware_rule_reads_the_forecast_spread() -> None:
    spread = _facts("ShipLanding/Landing-v1", forecaster="lstm_sea_long", forecast_spread=True)
    p = ScriptedPolicy("forecast", spread, margins=RestMargins(spread_z=1.0))
    assert p.allows_landing(obs(std=np.zeros((20, 3))), 3.0)
    wide = np.tile([0.0, 0.0, 0.2], (20, 1))  # a roll spread of 0.2 rad
    assert not p.allows_landing(obs(std=wide), 3.0)
    assert ScriptedPolicy("forecast", spread, margins=RestMargins()).allows_landing(
        obs(std=wide), 3.0
    )


def test_at_rest_now_is_judged_at_the_pad_with_the_env_s_criteria(landing: EnvFacts) -> None:
    assert landing.lever_arm == (-55.0, 0.0)
    reactive = ScriptedPolicy("reactive", landing)
    # pitching at 0.025 rad/s: still at the centre of gravity, 1.4 m/s at the pad 55 m aft
    pitching = obs(rates=(0.0, 0.025, 0.0))
    assert not reactive.allows_landing(pitching, 3.0)
    at_cg = ScriptedPolicy("reactive", dataclasses.replace(landing, lever_arm=(0.0, 0.0)))
    assert at_cg.allows_landing(pitching, 3.0)
    loose = dataclasses.replace(landing, criteria=RestCriteria(max_roll_rad=0.3))
    rolled = obs(deck=(0.0, 0.0, 0.2))
    assert ScriptedPolicy("reactive", loose).allows_landing(rolled, 3.0)
    assert not reactive.allows_landing(rolled, 3.0)


def test_landing_decides_with_the_policy_s_own_flight(landing: EnvFacts) -> None:
    td = landing.touchdown_height_m
    late = STILL.copy()
    late[13:, 2] = 0.2  # rolled from 7 s on
    o = obs(pos=(0.0, 0.0, td + 3.0), forecast=late)
    # the default flight touches down in about 3.7 s (secured by 5.7 s): allowed
    assert ScriptedPolicy("forecast", landing, margins=RestMargins())._decision(o) == 1
    slow = LandingFlight(descent_speed_mps=0.6)  # about 5.8 s (secured by 7.8 s): not
    assert ScriptedPolicy("forecast", landing, RestMargins(), flight=slow)._decision(o) == 0


# --- Timing-v2: station and wave-off ---------------------------------------------------


def test_timing_v2_commits_only_from_a_steady_station(timing2: EnvFacts) -> None:
    assert (STATION_HEIGHT_TOL_M, STATION_SPEED_TOL_MPS) == (0.2, 0.3)
    p = ScriptedPolicy("forecast", timing2, margins=RestMargins())
    hold = timing2.hold_height_m
    base = {"committed": False, "elapsed": 0.0}
    assert p._decision(obs(pos=(0.0, 0.0, hold), **base)) == 1
    assert p._decision(obs(pos=(0.0, 0.0, hold + 0.19), vel=(0.0, 0.0, -0.3), **base)) == 1
    assert p._decision(obs(pos=(0.0, 0.0, hold - 0.19), vel=(0.0, 0.0, 0.3), **base)) == 1
    assert p._decision(obs(pos=(0.0, 0.0, hold + 0.21), **base)) == 0
    assert p._decision(obs(pos=(0.0, 0.0, hold - 0.21), **base)) == 0
    assert p._decision(obs(pos=(0.0, 0.0, hold), vel=(0.0, 0.0, 0.31), **base)) == 0
    assert p._decision(obs(pos=(0.0, 0.0, hold), vel=(0.0, 0.0, -0.31), **base)) == 0
    assert p._decision(obs(pos=(0.0, 0.0, hold), forecast=ROLLING, **base)) == 0
    # the height tolerance inclusive (a hold height of 0 makes the error exact)
    low = ScriptedPolicy("forecast", dataclasses.replace(timing2, hold_height_m=0.0), RestMargins())
    assert low._decision(obs(pos=(0.0, 0.0, 0.2), **base)) == 1
    assert low._decision(obs(pos=(0.0, 0.0, -0.2), **base)) == 1
    assert low._decision(obs(pos=(0.0, 0.0, math.nextafter(0.2, 1.0)), **base)) == 0
    off = obs(pos=(0.0, 0.0, hold + 1.0), **base)
    assert ScriptedPolicy("naive", timing2)._decision(off) == 1  # naive does not wait
    assert p._decision(off) == 0


def test_on_timing_the_action_is_the_decision(timing2: EnvFacts) -> None:
    p = ScriptedPolicy("forecast", timing2, margins=RestMargins())
    hold, high = timing2.hold_height_m, timing2.touchdown_height_m + timing2.wave_off_height_m
    cases = [
        (obs(pos=(0.0, 0.0, hold), committed=False, elapsed=0.0), 1, True),
        (obs(pos=(0.0, 0.0, hold + 1.0), committed=False, elapsed=0.0), 0, False),
        (obs(pos=(0.0, 0.0, high + 0.5), forecast=ROLLING, committed=True, elapsed=1.0), 2, False),
    ]
    for o, decision, descends in cases:
        action, d, desc = p.act_decide_descend(_flat(timing2, o))
        assert (d, desc) == (decision, descends)
        assert action.dtype == np.int64 and action.shape == () and int(action) == decision


def test_timing_without_a_wave_off_has_no_station_check(timing0: EnvFacts) -> None:
    p = ScriptedPolicy("forecast", timing0, margins=RestMargins())
    o = obs(pos=(0.0, 0.0, 9.0), vel=(0.0, 0.0, -2.0), committed=False, elapsed=0.0)
    assert p._decision(o) == 1
    committed = obs(pos=(0.0, 0.0, 9.0), forecast=ROLLING, committed=True, elapsed=1.0)
    assert p._decision(committed) == 1  # no wave-off on v0


def test_timing_v2_waves_off_a_descent_the_forecast_no_longer_allows(timing2: EnvFacts) -> None:
    p = ScriptedPolicy("forecast", timing2, margins=RestMargins())
    high = timing2.touchdown_height_m + timing2.wave_off_height_m
    up = {"committed": True, "elapsed": 1.0}
    assert p._decision(obs(pos=(0.0, 0.0, high + 0.5), **up)) == 1
    assert p._decision(obs(pos=(0.0, 0.0, high + 0.5), forecast=ROLLING, **up)) == 2
    assert p._decision(obs(pos=(0.0, 0.0, math.nextafter(high, 9.0)), forecast=ROLLING, **up)) == 2
    assert p._decision(obs(pos=(0.0, 0.0, high), forecast=ROLLING, **up)) == 1  # final phase
    for rule in ("naive", "reactive"):
        other = ScriptedPolicy(rule, timing2, margins=RestMargins())
        assert (
            other._decision(
                obs(pos=(0.0, 0.0, high + 0.5), deck=(0, 0, 0.2), forecast=ROLLING, **up)
            )
            == 1
        )
    assert (
        ScriptedPolicy("oracle", timing2, margins=RestMargins())._decision(
            obs(pos=(0.0, 0.0, high + 0.5), forecast=ROLLING, **up)
        )
        == 2
    )


def test_the_wave_off_checks_the_remaining_descent_time(timing2: EnvFacts) -> None:
    p = ScriptedPolicy("forecast", timing2, margins=RestMargins())
    high = timing2.touchdown_height_m + timing2.wave_off_height_m + 0.5
    late = STILL.copy()
    late[10:, 2] = 0.2  # rolled from 5.5 s on
    d = timing2.descent_duration_s  # about 4 s
    # elapsed 2 s: touchdown in about 2 s, securing to about 4 s: still at rest then
    assert p._decision(obs(pos=(0.0, 0.0, high), forecast=late, committed=True, elapsed=2.0)) == 1
    # elapsed 0: touchdown in about 4 s, securing to about 6 s: rolled by then
    assert p._decision(obs(pos=(0.0, 0.0, high), forecast=late, committed=True, elapsed=0.0)) == 2
    # past the profile the remaining time is 0, not negative: with the first forecast row
    # at now (age = one forecast step) a window from now is checked, one before now never
    now = {"committed": True, "elapsed": d + 3.0, "age": timing2.forecast_dt_s}
    assert p._decision(obs(pos=(0.0, 0.0, high), **now)) == 1
    assert p._decision(obs(pos=(0.0, 0.0, high), committed=True, elapsed=d + 3.0)) == 2


# --- the SB3 interface ------------------------------------------------------------------


def _flat(facts: EnvFacts, o: Observation) -> np.ndarray:
    """The raw observation ``o`` comes from (inverse of ``unpack_observation``)."""
    from ship_landing_env.obs import FORECAST_SCALE

    lay = facts.layout
    row = np.zeros(lay.size)
    row[0:3], row[3:6], row[6:9], row[9:12] = (
        o.pos_rel_pad_m, o.vel_rel_pad_mps, o.attitude_rad, o.body_rates_radps
    )  # fmt: skip
    row[12:15], row[15:18] = o.deck_measured, o.deck_rates_measured
    row[lay.forecast] = (o.forecast / np.asarray(FORECAST_SCALE)).ravel()
    if lay.timing:
        row[lay.committed] = float(bool(o.committed))
        row[lay.descent_elapsed] = o.descent_elapsed_s or 0.0
    return row


def test_predict_takes_one_observation_or_a_batch(landing: EnvFacts) -> None:
    from ship_landing_env.obs import unpack_observation

    p = ScriptedPolicy("forecast", landing, margins=RestMargins())
    td = landing.touchdown_height_m
    rows = np.stack([
        _flat(landing, obs(pos=(0.0, 0.0, td + 3.0))),
        _flat(landing, obs(pos=(0.0, 0.0, td + 3.0), forecast=ROLLING)),
    ])  # fmt: skip
    back = unpack_observation(rows[1], landing.layout)
    np.testing.assert_allclose(back.forecast, ROLLING, atol=1e-12)
    rows = rows.astype(np.float32)  # as the env gives them
    acts, state = p.predict(rows, state=None)
    assert acts.shape == (2, 4) and state is None
    one, _ = p.predict(rows[1])
    assert one.shape == (4,)
    np.testing.assert_array_equal(one, acts[1])
    assert acts[0][2] < 0.0 < acts[1][2] + 1e-6
    assert p.decide(rows[0]) == 1 and p.decide(rows[1]) == 0
    a, d = p.act_and_decide(rows[0])
    np.testing.assert_array_equal(a, acts[0])
    assert d == 1
    assert p.reset() is None


# --- the lpd rule (Energy Index) -------------------------------------------------


def test_energy_index_is_the_envelope_against_the_limit() -> None:
    """On a sine at the index's own frequency each channel's energy is (A / L)² at every
    phase: the potential and kinetic parts trade, their sum does not."""
    from agents.policies.lpd import EnergyIndexParams, energy_index

    c, p = RestCriteria(), EnergyIndexParams(roll_period_s=10.0, period_s=8.0)
    w_roll = 2.0 * math.pi / 10.0
    for phase in np.linspace(0.0, 2.0 * math.pi, 7):
        a = 0.5 * c.max_roll_rad
        roll, rate = a * math.sin(phase), a * w_roll * math.cos(phase)
        e = energy_index((0.0, 0.0, roll), (0.0, 0.0, rate), (0.0, 0.0), c, p)
        assert e == pytest.approx(0.25, rel=1e-12)
    # the pad channel: heave z = A sin, v = A ω cos, lever arm 0 -> (A ω / L_v)²
    w = 2.0 * math.pi / 8.0
    a = 0.8 * c.max_pad_vertical_speed_mps / w
    for phase in (0.3, 1.9, 4.0):
        e = energy_index(
            (a * math.sin(phase), 0.0, 0.0), (a * w * math.cos(phase), 0.0, 0.0), (0.0, 0.0), c, p
        )
        assert e == pytest.approx(0.64, rel=1e-12)
    # the largest channel sets the index; pitch at its limit gives 1
    e = energy_index((0.0, c.max_pitch_rad, 0.1 * c.max_roll_rad), (0.0,) * 3, (0.0, 0.0), c, p)
    assert e == pytest.approx(1.0, rel=1e-12)


def test_energy_index_params_name_the_field() -> None:
    from agents.policies.lpd import EnergyIndexParams

    with pytest.raises(ValueError, match=r"period_s: a period in \[1, 60\] s, got 0.5"):
        EnergyIndexParams(period_s=0.5)
    with pytest.raises(ValueError, match=r"roll_period_s: a period"):
        EnergyIndexParams(roll_period_s=float("nan"))
    with pytest.raises(ValueError, match=r"threshold: a number in \(0, 4\], got 0"):
        EnergyIndexParams(threshold=0)


def test_lpd_commits_on_a_quiet_deck_only(timing2: EnvFacts) -> None:
    """The lpd rule reads the measured deck now, never the forecast, and neither waves
    off nor commits away from station."""
    from agents.policies.lpd import EnergyIndexParams

    p = ScriptedPolicy("lpd", timing2, lpd=EnergyIndexParams(threshold=0.5))
    station = (0.0, 0.0, timing2.hold_height_m)
    assert p._decision(obs(pos=station, forecast=ROLLING)) == 1  # a rolling forecast: ignored
    lim = timing2.criteria.max_roll_rad
    assert p._decision(obs(pos=station, deck=(0.0, 0.0, 0.6 * lim))) == 1  # 0.36 <= 0.5
    assert p._decision(obs(pos=station, deck=(0.0, 0.0, 0.8 * lim))) == 0  # 0.64 > 0.5
    w = 2.0 * math.pi / p.lpd.roll_period_s
    assert p._decision(obs(pos=station, rates=(0.0, 0.0, 0.8 * lim * w))) == 0  # kinetic part
    high = (0.0, 0.0, timing2.hold_height_m + 2.0 * STATION_HEIGHT_TOL_M)
    assert p._decision(obs(pos=high)) == 0  # not on station
    rolled = obs(pos=(0.0, 0.0, timing2.hold_height_m - 1.0), deck=(0.0, 0.0, 0.2),
                 committed=True, elapsed=1.0)  # fmt: skip
    assert p._decision(rolled) == 1  # no wave-off: it cannot see the touchdown's deck


# --- the window rule (landing-window probability) ------------------------------------


def test_window_rule_needs_the_ar_long_spread(timing2: EnvFacts) -> None:
    named = r"window: .* forecaster='ar_long' \(or another with a window predictor: ar_long, "
    with pytest.raises(ValueError, match=named + r"ar_long_20min\) and forecast_spread"):
        ScriptedPolicy("window", timing2)
    with pytest.raises(ValueError, match=r"window_threshold: a probability in \(0, 1\), got 1"):
        ScriptedPolicy("naive", timing2, window_threshold=1)


def test_window_rule_commits_on_a_probable_window() -> None:
    """The window rule commits when the share of joint paths at rest through the
    touchdown window clears its threshold: a still forecast with a small spread does, a
    forecast rolling past the limit or one with a wide spread does not; it reads the
    window at the descent time plus the forecast's age."""
    from agents.policies.scripted import WINDOW_THRESHOLD

    facts = _facts("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    p = ScriptedPolicy("window", facts)
    station = (0.0, 0.0, facts.hold_height_m)
    still = np.zeros((20, 3))
    small, wide = np.full((20, 3), 1e-4), np.full((20, 3), 0.05)
    assert p._decision(obs(pos=station, forecast=still, std=small)) == 1
    assert p._decision(obs(pos=station, forecast=ROLLING, std=small)) == 0
    assert p._decision(obs(pos=station, forecast=still, std=wide)) == 0
    lead = facts.descent_duration_s
    late = still.copy()
    late[int(lead / 0.5) + 1 :, 2] = 0.2  # rolled from just after the touchdown on
    assert p._decision(obs(pos=station, forecast=late, std=small)) == 0
    mid = np.full((20, 3), 0.02)
    prob = p._window.probability_from_distribution(still, mid, lead + 0.1)
    assert 0.0 < prob < 1.0 and WINDOW_THRESHOLD > 0.0
    for t, expected in ((0.5 * prob, 1), (min(1.5 * prob, 0.999), 0)):
        rule = ScriptedPolicy("window", facts, window_threshold=t)
        assert rule._decision(obs(pos=station, forecast=still, std=mid, age=0.1)) == expected


def test_window_margin_reads_the_window_widened_by_its_margin() -> None:
    """``window_margin`` asks the same paths for ``[t − m, t + securing + m]``: its
    decision is the window probability of that longer window, started ``m`` earlier,
    against the same threshold; ``window`` itself is unchanged (no margin)."""
    from agents.policies.scripted import WINDOW_THRESHOLD, WINDOW_TIMING_MARGIN_S

    m = WINDOW_TIMING_MARGIN_S
    facts = _facts("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    plain, wide = ScriptedPolicy("window", facts), ScriptedPolicy("window_margin", facts)
    securing = facts.criteria.securing_time_s
    assert plain._window.securing_time_s == securing
    assert wide._window.securing_time_s == securing + 2 * m
    station = (0.0, 0.0, facts.hold_height_m)
    lead, age = facts.descent_duration_s, 0.1
    small = np.full((20, 3), 1e-4)
    seen = set()
    for first in range(2, 20):  # the deck rolls past the limit from row `first` on
        fc = np.zeros((20, 3))
        fc[first:, 2] = 0.2
        o = obs(pos=station, forecast=fc, std=small, age=age)
        p_wide = wide._window.probability_from_distribution(fc, small, lead - m + age)
        p_plain = plain._window.probability_from_distribution(fc, small, lead + age)
        assert wide._decision(o) == int(p_wide >= WINDOW_THRESHOLD)
        assert plain._decision(o) == int(p_plain >= WINDOW_THRESHOLD)
        assert p_wide <= p_plain  # a longer window holds at most as often
        seen.add((wide._decision(o), plain._decision(o)))
    assert seen == {(0, 0), (0, 1), (1, 1)}  # the margin refuses a window that ends too soon


def test_the_window_rules_settings_are_checked_with_their_ranges() -> None:
    from agents.policies.scripted import (
        WINDOW_TIMING_MARGIN_S,
        check_timing_margin,
        check_window_threshold,
    )

    assert check_timing_margin("window_margin", None) == WINDOW_TIMING_MARGIN_S
    assert check_timing_margin("window", None) == 0.0
    for ok in (0, 1, 2, 0.25):
        got = check_timing_margin("window_margin", ok)
        assert got == ok and type(got) is float
    with pytest.raises(ValueError, match="^timing_margin_s: only the window_margin rule takes one"):
        check_timing_margin("window", 0.3)
    for bad in (True, "0.3", -0.01, 2.01, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"^timing_margin_s: seconds in \[0, 2\], got"):
            check_timing_margin("window_margin", bad)
    assert check_window_threshold(0.5) == 0.5
    for bad in (True, "0.8", 0, 0.0, 1, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"^window_threshold: a probability in \(0, 1\), got"):
            check_window_threshold(bad)
    facts = _facts("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    assert ScriptedPolicy("window_margin", facts, timing_margin_s=0.5)._timing_margin_s == 0.5


def test_the_window_predictor_is_the_env_s_and_its_misfits_are_named() -> None:
    from dataclasses import replace

    from agents.policies.scripted import window_predictor_for

    facts = _facts("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    crit = RestCriteria(
        max_roll_rad=0.06, max_pitch_rad=0.03, max_pad_vertical_speed_mps=0.8, securing_time_s=1.5
    )
    odd = replace(facts, criteria=crit, lever_arm=(-40.0, 1.0))
    lim = window_predictor_for(odd, "w", 0.25).limits
    assert (lim.max_roll_rad, lim.max_pitch_rad, lim.max_pad_vertical_speed_mps) == (
        0.06,
        0.03,
        0.8,
    )
    assert lim.securing_time_s == 1.75 and lim.lever_arm == (-40.0, 1.0)
    assert window_predictor_for(facts).limits.securing_time_s == facts.criteria.securing_time_s
    with pytest.raises(ValueError, match="^window: ShipLanding/Timing-v2 must be built with"):
        window_predictor_for(_facts("ShipLanding/Timing-v2"))  # the default name
    with pytest.raises(
        ValueError, match=r"^w: the env's forecast \(dt 0.25 s, horizon 20\) is not"
    ):
        window_predictor_for(replace(facts, forecast_dt_s=0.25), "w")
    for forecaster, spread in (("lstm_sea_long", True), ("ar_long", False)):
        other = _facts("ShipLanding/Timing-v2", forecaster=forecaster, forecast_spread=spread)
        with pytest.raises(ValueError, match=rf"^w: ShipLanding/Timing-v2 must be built with .*got "
                           rf"forecaster '{forecaster}', forecast_spread={spread}\)$"):  # fmt: skip
            window_predictor_for(other, "w")


def test_window_margin_starts_its_window_at_the_forecast_s_start_and_adds_the_age() -> None:
    """A touchdown closer than the margin reads the window from the last deck sample
    (not before it, not later); the forecast's age is added to the lead; a probability
    equal to the threshold commits; the lpd index equal to its threshold too."""
    facts = _facts("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    rule = ScriptedPolicy("window_margin", facts)
    station = (0.0, 0.0, facts.hold_height_m)
    small = np.full((20, 3), 1e-4)
    late = np.zeros((20, 3))
    late[7:, 2] = 0.2  # rolled from 4 s after the last sample on
    assert rule.allows_landing(obs(pos=station, forecast=late, std=small, age=0.6), 0.1)
    early = np.zeros((20, 3))
    early[0, 2] = 0.08  # rolled at the first row only
    assert rule.allows_landing(obs(pos=station, forecast=early, std=small, age=0.6), 1.0)
    assert not rule.allows_landing(obs(pos=station, forecast=early, std=small, age=0.6), 0.3)
    mid = np.full((20, 3), 0.02)
    calm_later = np.zeros((20, 3))
    calm_later[:3, 2] = 0.05
    lead, m, age = facts.descent_duration_s, rule._timing_margin_s, 0.3
    p = rule._window.probability_from_distribution(calm_later, mid, lead - m + age)
    assert p > rule._window.probability_from_distribution(calm_later, mid, lead - m - age)
    exact = ScriptedPolicy("window_margin", facts, window_threshold=p)
    assert exact.allows_landing(obs(pos=station, forecast=calm_later, std=mid, age=age), lead)


def test_the_lpd_rule_commits_at_an_index_equal_to_its_threshold(landing: EnvFacts) -> None:
    from agents.policies.lpd import EnergyIndexParams, energy_index

    deck, rates = (0.1, 0.01, 0.02), (0.05, 0.004, 0.01)
    base = EnergyIndexParams()
    index = energy_index(deck, rates, landing.lever_arm, landing.criteria, base)
    assert 0.0 < index < 1.0
    at = dataclasses.replace(base, threshold=index)
    o = obs(deck=deck, rates=rates)
    assert ScriptedPolicy("lpd", landing, lpd=at).allows_landing(o, 3.0)
    below = dataclasses.replace(base, threshold=index * (1 - 1e-9))
    assert not ScriptedPolicy("lpd", landing, lpd=below).allows_landing(o, 3.0)
