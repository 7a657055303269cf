"""A sea model that is not shipped: one long swell, as a test adds a sea to the registry
(``tests/deck/test_sea_registry.py`` registers it with one line and removes it after)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ship_landing_env.deck.models import CompositeSineDeck


def swell_deck(rng: Any = None, period_s: float = 12.0, height_m: float = 0.8) -> CompositeSineDeck:
    """One sine per channel at ``period_s``, phases drawn from ``rng``."""
    if not (isinstance(period_s, (int, float)) and 4.0 <= period_s <= 30.0):
        raise ValueError(f"period_s: must be a number in [4, 30] s, got {period_s!r}")
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    w = 2.0 * math.pi / period_s
    phase = gen.uniform(0.0, 2.0 * math.pi, size=3)
    return CompositeSineDeck(
        heave=[(height_m, w, phase[0])],
        pitch=[(0.01, w, phase[1])],
        roll=[(0.02, w, phase[2])],
        name=f"swell {period_s:g} s",
    )
