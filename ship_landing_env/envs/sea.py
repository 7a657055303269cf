"""Which sea an environment flies over: a fixed deck model, a fixed preset, or a
random sea drawn from the env's RNG at every reset.

``sea`` names a sea of the registry (:mod:`ship_landing_env.deck.registry`, whose
entries say which seas are drawn anew at every reset) or is a deck model instance;
``sea_options`` are forwarded to ``deck_model`` for every draw (for example
``{"sea_state": 5, "heading_deg": (150, 180)}`` for ``"irregular"``).
The options are checked once at construction by a trial build, so a bad key or
value raises ``ValueError`` at ``gym.make`` time, naming the field; an unknown key
names the sea, its allowed keys and the seas that take that key.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ship_landing_env.deck.models import CompositeSineDeck
from ship_landing_env.deck.registry import (
    check_preset_options,
    deck_model,
    sea_entry,
    unknown_sea_error,
)

__all__ = ["SeaSource"]


class SeaSource:
    """Deck model per episode for one environment."""

    def __init__(self, sea: Any, sea_options: Mapping[str, Any] | None = None) -> None:
        if sea_options is None:
            sea_options = {}
        if not isinstance(sea_options, Mapping):
            raise ValueError(f"sea_options: expected a dict or None, got {sea_options!r}")
        self.options = dict(sea_options)
        self._fixed: CompositeSineDeck | None = None
        self.preset: str | None = None
        """The sea's registered name, or None for a deck model given as it is."""
        if isinstance(sea, CompositeSineDeck):
            if self.options:
                raise ValueError("sea_options: only a preset name takes options, not a model")
            self.name, self._fixed = sea.name, sea
            return
        try:
            entry = sea_entry(sea)
        except ValueError:
            raise unknown_sea_error("sea", sea, noun="", also=" or a CompositeSineDeck") from None
        self.name = self.preset = sea
        check_preset_options(sea, self.options, "sea_options")
        # a trial build checks the options now (errors name the field)
        trial = deck_model(sea, rng=np.random.default_rng(0), **self.options)
        if not entry.random:
            self._fixed = trial

    @property
    def random(self) -> bool:
        """Whether every reset draws a new sea."""
        return self._fixed is None

    def draw(self, rng: np.random.Generator) -> CompositeSineDeck:
        """The deck model of the next episode (drawn from ``rng`` for a random sea)."""
        if self._fixed is not None:
            return self._fixed
        return deck_model(self.name, rng=rng, **self.options)
