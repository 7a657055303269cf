"""The named sine seas of the source paper, and their builders.

Source: F. Yu, W. Cong, X. Chen, Y. Lin, J. Wang, "Harnessing LSTM for Nonlinear
Ship Deck Motion Prediction in UAV Autonomous Landing amidst High Sea States"
(the Knox-class fit after Huang, the sea-state-5 representative set and Table 1).

Each builder takes ``rng`` and the sea's ``sea_options`` keys and returns a
:class:`~ship_landing_env.deck.models.CompositeSineDeck`; the sea registry
(:mod:`ship_landing_env.deck.registry`) names them ``"knox"``,
``"sea_state_5_paper"`` and ``"sea_state_5"``. ``heave``/``pitch``/``roll`` replace
a channel's components (a list of (amplitude, angular frequency, phase), or of
(amplitude, angular frequency) with zero phase).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ship_landing_env.deck.models import CHANNELS, CompositeSineDeck, significant_amplitude
from ship_landing_env.validation import check_integer

__all__ = [
    "SEA_STATE_5_TABLE1",
    "knox_deck",
    "sea_state_5_deck",
    "sea_state_5_paper_deck",
]

_DEG = np.pi / 180.0

SEA_STATE_5_TABLE1: dict[str, dict[str, tuple[float, float]]] = {
    # significant single amplitude (m or rad) and period (s), paper Table 1
    "heave": {"amplitude": (1.0, 1.9), "period_s": (5.0, 8.0)},
    "pitch": {"amplitude": (1.3 * _DEG, 2.5 * _DEG), "period_s": (5.0, 8.0)},
    "roll": {"amplitude": (6.3 * _DEG, 12.0 * _DEG), "period_s": (8.0, 13.0)},
}
"""Table 1 of the paper (sea state 5), in SI units.

Significant single amplitude of a sum of sines is read as ``2σ`` with
``σ² = Σ aᵢ²/2``; the paper's representative set satisfies every range under
exactly this reading."""

_KNOX = {
    "heave": [(0.2172, 0.4), (0.4714, 0.5), (0.3592, 0.6), (0.2227, 0.7)],
    "pitch": [(0.005, 0.46), (0.00946, 0.58), (0.00725, 0.7), (0.00845, 0.82)],
    "roll": [(0.021, 0.46), (0.0431, 0.54), (0.029, 0.62), (0.022, 0.67)],
}
# The paper gives pitch and roll of this set in degrees.
_SS5_PAPER = {
    "heave": [(0.25, 0.785), (0.35, 0.9), (0.45, 1.1), (0.5, 1.256)],
    "pitch": [(0.35 * _DEG, 0.8), (0.45 * _DEG, 0.85), (0.55 * _DEG, 0.95), (0.625 * _DEG, 1.156)],
    "roll": [(2.6 * _DEG, 0.483), (1.8 * _DEG, 0.5), (2.5 * _DEG, 0.6), (3.0 * _DEG, 0.785)],
}


def knox_deck(rng: Any = None, **channels: Any) -> CompositeSineDeck:
    """Huang's Knox-class fit (radians); ``rng`` is not used."""
    return CompositeSineDeck(name="knox", **{**_KNOX, **channels})


def sea_state_5_paper_deck(rng: Any = None, **channels: Any) -> CompositeSineDeck:
    """The paper's representative sea-state-5 set (given in degrees, held in
    radians); ``rng`` is not used."""
    return CompositeSineDeck(name="sea_state_5_paper", **{**_SS5_PAPER, **channels})


def sea_state_5_deck(
    rng: np.random.Generator | int | None = None, n_components: Any = 4, **channels: Any
) -> CompositeSineDeck:
    """A random Table-1 sea drawn with ``rng`` (an int seeds a new generator, None
    draws fresh entropy): per channel ``n_components`` (an integer in 1..2000, default 4) sines,
    periods uniform in the Table-1 range, amplitudes scaled to a significant amplitude
    drawn uniformly inside the range, phases uniform. A channel given in ``channels``
    replaces the drawn one (after the draw: the other channels are the same)."""
    n = check_integer("n_components", n_components, 1, 2000)
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    chans: dict[str, Any] = _random_sea_state_5(gen, int(n))
    chans.update(channels)
    return CompositeSineDeck(name="sea_state_5", **chans)


def _random_sea_state_5(rng: np.random.Generator, n_components: int) -> dict[str, Any]:
    """Draw one Table-1 sea: periods uniform in range, amplitudes scaled to a
    significant amplitude drawn uniformly inside the range, phases uniform."""
    chans: dict[str, Any] = {}
    for ch in CHANNELS:
        lo_a, hi_a = SEA_STATE_5_TABLE1[ch]["amplitude"]
        lo_t, hi_t = SEA_STATE_5_TABLE1[ch]["period_s"]
        periods = rng.uniform(lo_t, hi_t, size=n_components)
        raw = rng.uniform(0.3, 1.0, size=n_components)
        target = rng.uniform(lo_a, hi_a)
        amps = raw * (target / significant_amplitude(raw))
        phases = rng.uniform(0.0, 2.0 * np.pi, size=n_components)
        chans[ch] = np.stack([amps, 2.0 * np.pi / periods, phases], axis=1)
    return chans
