"""ship-landing-env: land a tilt-rotor UAV on a moving ship deck inside its rest period.

Importing this package registers the Gymnasium environments (:data:`ENV_IDS`):

* ``ShipLanding/Landing-v0``, ``ShipLanding/Timing-v0``: the first release, kept
  exactly (the paper's sine seas, ideal sensing, pad at the centre of rotation,
  episode ends at first contact);
* ``ShipLanding/Landing-v1``, ``ShipLanding/Timing-v1``: the sine seas with
  realistic sensing, the priority mixer, the pad at the flight deck and the
  touchdown flown through the securing time (:data:`V1_KWARGS`);
* ``ShipLanding/LandingIrregular-v1``, ``ShipLanding/TimingIrregular-v1``: the
  same on irregular sea-state-5 seas (JONSWAP spectrum × the frigate's RAOs,
  heading and speed drawn per episode);
* ``ShipLanding/Landing-v2``, ``Timing-v2``, ``LandingIrregular-v2``,
  ``TimingIrregular-v2``: an autopilot-class vehicle, a capped descent with
  wave-off, a derived gear limit, and on the Irregular ids a wind-aligned sea
  with swell, sway and yaw in marine turbulence (:mod:`ship_landing_env.envs.v2`).
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

__version__ = "0.2.0.dev0"  # the single source: pyproject.toml reads it (dynamic version)

FLIGHT_DECK_LEVER_ARM: tuple[float, float] = (-55.0, 0.0)
"""Landing pad relative to the frigate's centre of gravity, (x forward, y port) in m.

The deck models' heave, pitch and roll are those of the centre of gravity
(midships for the shipped hull). The ship model of ``ship_landing_env.sim``
puts the hull from −10 to +120 m around the pad, so midships is 55 m forward of
the pad: the pad sits 55 m aft of G, on the centreline, where the flight deck
of a frigate is. Pass it as ``lever_arm``: pitch then moves the pad by ≈ 55 m · θ."""

V1_KWARGS: dict[str, Any] = {
    "sensing": "realistic",
    "mixer": "priority",
    "lever_arm": FLIGHT_DECK_LEVER_ARM,
    "touchdown": "flown",
}
"""What the ``-v1`` ids change against ``-v0`` (see CHANGELOG.md)."""

V1_LANDING_KWARGS: dict[str, Any] = {**V1_KWARGS, "reward": "shaped"}
"""The Landing ``-v1`` ids also get the potential-shaped reward (``reward="shaped"``,
documented in :class:`ship_landing_env.envs.landing.LandingEnv`) instead of v0's."""

LANDING_V1_REWARD_THRESHOLD = 85.0
"""``reward_threshold`` of the Landing ``-v1`` specs: the mean episode return (shaped
reward, 300-s episodes) of a solved agent. An episode returns +100 on success and
−5 to −50 otherwise (−50 for a timeout, crash or bounce; a touchdown that misses a
limit by less costs less), plus the shaping's Φ(end) − Φ(start) (about +8 to +20
for a touchdown on the pad), so a mean of 85 needs about 80 % success (at +14 of
shaping and −50 per failure: (85 + 50 − 14) / 150 = 81 %). The ``forecast``
scripted rule scores a mean return of 92.0 at 85 % success on the 20 learning-curve
seas of ``docs/rl/`` (``results/rl/reference_forecast_landing_v1.json``)."""

IRREGULAR_KWARGS: dict[str, Any] = {
    "sea": "irregular",
    "sea_options": {"sea_state": 5},
    "forecaster": "linear_irregular",
    "wind": {"speed_kn": (22.0, 27.0), "direction_deg": (-30.0, 30.0), "turbulence": 1.0,
             "airwake": True},
}  # fmt: skip
"""The irregular ids' sea and air: sea state 5, heading and speed drawn per episode
from the default ranges of :func:`ship_landing_env.seas.irregular_deck`; a true
wind of 22–27 kn (the wind of a fully developed sea state 5 in the NATO North
Atlantic table, Bales 1981) from within 30° of the bow (ships steam into the wind
to recover aircraft), MIL-F-8785C turbulence and the hangar's airwake. The ship's
speed adds to it: the wind over the deck is 22–47 kn. The forecaster is the
linear direct predictor fitted on irregular sea-state-5 seas (``linear_irregular``,
60 s of history, 9 µs per forecast), second only to AR on 300 s of history
(``ar_long``, about 100 times slower) in ``docs/forecast_benchmark_irregular.md``;
the shipped LSTM, trained on sine seas, is worse than persistence there."""

V2_KWARGS: dict[str, Any] = {**V1_KWARGS}
"""What every ``-v2`` id is built from (its components are those of
:mod:`ship_landing_env.envs.v2`): realistic sensing through the IMU-aided filter,
the priority mixer, the pad on the flight deck, the touchdown flown through the
securing time."""

IRREGULAR_V2_KWARGS: dict[str, Any] = {
    "sea": "ship_sea",
    "sea_options": {"sea_state": 5},
    "forecaster": "linear_irregular",
    "wind": {"speed_kn": (22.0, 27.0), "direction_deg": (-30.0, 30.0), "turbulence": 1.0,
             "airwake": True},
}  # fmt: skip
"""The ``-v2`` Irregular ids' sea and air: sea state 5 with its table wind, 22–27 kn
sustained at 19.5 m (the NATO North Atlantic table, Bales 1983), from within 30° of
the bow (the ship steams on a recovery course into the wind); the wind sea comes
from the wind's direction, with swell; marine surface-layer turbulence and the
hangar's airwake."""

_LANDING = "ship_landing_env.envs.landing:LandingEnv"
_TIMING = "ship_landing_env.envs.timing:TimingEnv"
_LANDING_V2 = "ship_landing_env.envs.v2:LandingEnvV2"
_TIMING_V2 = "ship_landing_env.envs.v2:TimingEnvV2"
_SPECS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("ShipLanding/Landing-v0", _LANDING, {}),
    ("ShipLanding/Timing-v0", _TIMING, {}),
    ("ShipLanding/Landing-v1", _LANDING, V1_LANDING_KWARGS),
    ("ShipLanding/Timing-v1", _TIMING, V1_KWARGS),
    ("ShipLanding/LandingIrregular-v1", _LANDING, {**V1_LANDING_KWARGS, **IRREGULAR_KWARGS}),
    ("ShipLanding/TimingIrregular-v1", _TIMING, {**V1_KWARGS, **IRREGULAR_KWARGS}),
    ("ShipLanding/Landing-v2", _LANDING_V2, {**V2_KWARGS, "reward": "shaped"}),
    ("ShipLanding/Timing-v2", _TIMING_V2, V2_KWARGS),
    ("ShipLanding/LandingIrregular-v2", _LANDING_V2,
     {**V2_KWARGS, "reward": "shaped", **IRREGULAR_V2_KWARGS}),
    ("ShipLanding/TimingIrregular-v2", _TIMING_V2, {**V2_KWARGS, **IRREGULAR_V2_KWARGS}),
)  # fmt: skip

ENV_IDS: tuple[str, ...] = tuple(s[0] for s in _SPECS)

# The environments count their own time limit (``episode_seconds``) so that the
# final step carries outcome "timeout"; no TimeLimit wrapper is registered.
# The Landing -v1 ids carry a reward_threshold (LANDING_V1_REWARD_THRESHOLD).
for _id, _entry, _kwargs in _SPECS:
    if _id not in registry:
        solved = _kwargs.get("reward") == "shaped" and _id.endswith("-v1")
        threshold = LANDING_V1_REWARD_THRESHOLD if solved else None
        register(id=_id, entry_point=_entry, kwargs=dict(_kwargs), reward_threshold=threshold)
