"""Ship classes of the ``-v2`` sea: a hull's hydrodynamic table and where its flight deck is.

Each class is a Wigley hull (the analytic seakeeping form of Journée 1992, TU Delft
report 909, block coefficient 0.44) whose zero-speed hydrodynamics
``scripts/studies/compute_raos.py`` computed offline with capytaine; the table and its
metadata (hull, mass properties, natural periods, damping) ship as
``assets/ship/<name>_raos.{npz,json}``. Choose one with ``sea_options={"ship": name}``
on the ``-v2`` ids (default the frigate, so every published id is unchanged):

=========== ====== ====== ====== ======== ====== ======== ====== ============ ===========
class       L (m)  B (m)  T (m)  Δ (t)    GM (m) T_roll   pad x  deck above   like
                                                  (s)     (m)    G (m)
=========== ====== ====== ====== ======== ====== ======== ====== ============ ===========
``opv``     88     13.5   3.8    2,030    1.2    9.0      −35    2.52         River B2
``frigate`` 134    14.0   4.6    3,880    1.1    10.5     −55    4.17         Knox
``destroyer`` 154  18.0   5.8    7,240    1.5    11.5     −62    4.88         Type 45
=========== ====== ====== ====== ======== ====== ======== ====== ============ ===========

The pad sits on the centreline at about 40 % of the length aft of G (the frigate's
55 m of 134 m; an OPV's and a destroyer's flight decks are aft too), and the deck's
height above G is its freeboard there less G's height above the waterline in the
table's metadata. Roll periods lie in the published ranges (patrol vessels 8–10 s,
frigates and destroyers 10–13 s; Lloyd, *Seakeeping*, 1989, ch. 3), with 7 % of
critical roll damping for bilge keels and no active fins.

What follows the class: the wave response (every component through that hull's
table), the pad's lever arm and height (the pad's motion, the rest rules, the
sensors' pad state). What does not: the PyBullet deck body and the near-ship gate
keep the frigate's box, and the wind and airwake keep the frigate's deck height and
hangar (``docs/ship/classes.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DEFAULT_SHIP", "SHIP_CLASSES", "ShipClass", "ship_class"]


@dataclass(frozen=True)
class ShipClass:
    """One hull: its table's file stem and its flight deck."""

    name: str
    description: str
    flight_deck_lever_arm_m: tuple[float, float]
    """Pad centre from G, (x forward, y port), m."""
    deck_height_above_g_m: float
    """Flight deck surface above G, m (its freeboard less G's height above the waterline)."""
    freeboard_m: float
    """Flight deck above the waterline, m."""


DEFAULT_SHIP = "frigate"
"""The ship of every published ``-v2`` id."""

SHIP_CLASSES: dict[str, ShipClass] = {
    "opv": ShipClass(
        "opv",
        "offshore patrol vessel, 88 m, about 2,000 t (a River Batch 2 class size)",
        (-35.0, 0.0),
        2.52,
        4.0,
    ),
    "frigate": ShipClass(
        "frigate",
        "frigate, 134 m, about 3,900 t (a Knox class size)",
        (-55.0, 0.0),
        4.17,
        5.0,
    ),
    "destroyer": ShipClass(
        "destroyer",
        "destroyer, 154 m, about 7,200 t (a Type 45 class size)",
        (-62.0, 0.0),
        4.88,
        6.0,
    ),
}
"""The shipped classes by name (tables in ``assets/ship/``)."""


def ship_class(name: object) -> ShipClass:
    """The class named ``name``; ``ValueError`` naming the ``ship`` field and the choices."""
    if not isinstance(name, str) or name not in SHIP_CLASSES:
        raise ValueError(f"ship: one of {', '.join(SHIP_CLASSES)}, got {name!r}")
    return SHIP_CLASSES[name]
