"""Ship deck motion: the deck models, the named seas, the pad's geometry, rest periods,
the ship's motion sensor and the deck's kinematics.

The package's modules, each importing only those above it in this list:

* :mod:`~ship_landing_env.deck.pad`: the pad point's height, vertical velocity and
  acceleration at a lever arm (the one formula of each);
* :mod:`~ship_landing_env.deck.models`: :class:`CompositeSineDeck`, the sum-of-sines model
  every deck model is (the seas of :mod:`ship_landing_env.seas` build subclasses);
* :mod:`~ship_landing_env.deck.presets`: the source paper's sine seas;
* :mod:`~ship_landing_env.deck.registry`: the sea registry, one table of every sea by
  name (:func:`deck_model`, :func:`preset_names`, :func:`register_sea`);
* :mod:`~ship_landing_env.deck.sensor`: the ship's motion sensor (:class:`DeckSensor`);
* :mod:`~ship_landing_env.deck.rest`: when the deck is quiet enough to land on;
* :mod:`~ship_landing_env.deck.kinematics`: the pad frame's pose and velocity in the
  world, fast enough for every physics step.

This package is their public face: the names below are importable from
``ship_landing_env.deck``.

Channels, units and sign conventions (stated once, used everywhere)
-------------------------------------------------------------------
Deck channels are always ordered **[heave, pitch, roll]** = [h, θ, φ], in
[m, rad, rad]. World z is up. The ship frame has x forward, y to port and z up,
with its origin at the ship's centre of rotation.

* heave ``h``: upward displacement of the centre of rotation, m.
* pitch ``θ``: right-handed rotation about the ship's y (port) axis, rad —
  positive pitch puts the **bow down**.
* roll ``φ``: right-handed rotation about the ship's x (forward) axis, rad —
  positive roll puts the **starboard side down** (port side up).

The deck attitude is ``R = Ry(θ) · Rx(φ)``. A pad at lever arm ``(x, y)`` in the
deck plane therefore sits at height ``z_pad = h − x·sin θ + y·cos θ·sin φ``
(``≈ h − x·θ + y·φ`` for small angles; :func:`~ship_landing_env.deck.pad.pad_height`).
With the default lever arm ``(0, 0)`` the paper's heave is the heave of the landing
spot itself.
"""

from __future__ import annotations

from ship_landing_env.deck.models import (
    CHANNELS,
    CompositeSineDeck,
    scaled_amplitudes,
    significant_amplitude,
)
from ship_landing_env.deck.pad import pad_height_from_motion, pad_vertical_velocity_from_motion
from ship_landing_env.deck.presets import SEA_STATE_5_TABLE1
from ship_landing_env.deck.registry import (
    DEFAULT_SEA,
    SeaEntry,
    check_preset_options,
    deck_model,
    default_env_ids,
    preset_names,
    preset_options,
    random_seas,
    register_sea,
    sea_entries,
    sea_entry,
    seas_taking,
    suited_env_ids,
    unknown_sea_error,
    unregister_sea,
)
from ship_landing_env.deck.sensor import SENSOR_NOISE_LEVELS, DeckSensor, sensor_noise_std

__all__ = [
    "CHANNELS",
    "DEFAULT_SEA",
    "SEA_STATE_5_TABLE1",
    "SENSOR_NOISE_LEVELS",
    "CompositeSineDeck",
    "DeckSensor",
    "SeaEntry",
    "check_preset_options",
    "deck_model",
    "default_env_ids",
    "pad_height_from_motion",
    "pad_vertical_velocity_from_motion",
    "preset_names",
    "preset_options",
    "random_seas",
    "register_sea",
    "scaled_amplitudes",
    "sea_entries",
    "sea_entry",
    "seas_taking",
    "sensor_noise_std",
    "significant_amplitude",
    "suited_env_ids",
    "unknown_sea_error",
    "unregister_sea",
]
