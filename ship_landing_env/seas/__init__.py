"""Irregular seas: wave spectra, the frigate's RAOs, and deck motion by sea state.

``deck_model("irregular", sea_state=5, heading_deg=..., speed_kn=..., rng=...)``
(in :mod:`ship_landing_env.deck`) builds an :class:`IrregularSeaDeck` through
:func:`irregular_deck`. Only numpy is needed at run time: the ship's
hydrodynamics come from a table computed offline by ``scripts/studies/compute_raos.py``.
"""

from __future__ import annotations

from ship_landing_env.seas.irregular import (
    DEFAULT_HEADING_RANGE_DEG,
    DEFAULT_N_COMPONENTS,
    DEFAULT_SPEED_RANGE_KN,
    DEFAULT_SPREADING_S,
    FLIGHT_DECK_LEVER_ARM,
    IRREGULAR_OPTIONS,
    IrregularSeaDeck,
    SeaInfo,
    irregular_deck,
    scaled_sea,
)
from ship_landing_env.seas.raos import RaoTable, load_rao_table
from ship_landing_env.seas.ship_sea import (
    SHIP_SEA_OPTIONS,
    ShipSeaDeck,
    ShipSeaInfo,
    scaled_ship_sea,
    ship_sea_deck,
    torsethaugen_partitions,
)
from ship_landing_env.seas.spectrum import (
    SEA_STATES,
    SeaStateRow,
    draw_hs_tp,
    encounter_frequency,
    jonswap,
)

__all__ = [
    "DEFAULT_HEADING_RANGE_DEG",
    "DEFAULT_N_COMPONENTS",
    "DEFAULT_SPEED_RANGE_KN",
    "DEFAULT_SPREADING_S",
    "FLIGHT_DECK_LEVER_ARM",
    "IRREGULAR_OPTIONS",
    "SEA_STATES",
    "SHIP_SEA_OPTIONS",
    "IrregularSeaDeck",
    "RaoTable",
    "SeaInfo",
    "SeaStateRow",
    "ShipSeaDeck",
    "ShipSeaInfo",
    "draw_hs_tp",
    "encounter_frequency",
    "irregular_deck",
    "jonswap",
    "load_rao_table",
    "scaled_sea",
    "scaled_ship_sea",
    "ship_sea_deck",
    "torsethaugen_partitions",
]
