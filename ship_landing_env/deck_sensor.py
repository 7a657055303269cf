"""The former path of :mod:`ship_landing_env.deck.sensor` (the ship's motion sensor),
kept so that ``from ship_landing_env.deck_sensor import ...`` goes on working."""

from __future__ import annotations

from ship_landing_env.deck.sensor import SENSOR_NOISE_LEVELS, DeckSensor, sensor_noise_std

__all__ = ["SENSOR_NOISE_LEVELS", "DeckSensor", "sensor_noise_std"]
