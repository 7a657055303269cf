"""The ship classes of the ``-v2`` sea: their hulls and their deck statistics by sea state.

Writes ``docs/ship/classes.md``: one row per class from its table's metadata
(``assets/ship/<name>_raos.json``: hull, displacement, GM, natural periods) and the
flight deck of :data:`ship_landing_env.seas.ships.SHIP_CLASSES`; then, per class and
sea state, the medians over ``n_seas`` ship seas of one 300-s episode each at that
class's pad (:func:`ship_landing_env.seas.stats.ship_sea_stats`: the same waves for
every class, sea for sea).

The tables come from ``python -m scripts.studies.compute_raos`` (capytaine, offline):

* ``--ship opv --description "Offshore patrol vessel of about 2,000 t (Wigley hull)"
  --length-m 88 --beam-m 13.5 --draft-m 3.8 --gm-m 1.2 --roll-period-s 9.0``
* the frigate with the defaults
* ``--ship destroyer --description "Destroyer of about 7,000 t (Wigley hull)"
  --length-m 154 --beam-m 18 --draft-m 5.8 --gm-m 1.5 --roll-period-s 11.5
  --panels-length 46``

Run: ``python -m scripts.studies.ship_classes`` (about 10 minutes); ``--help`` lists
the options.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import tyro

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from assets import asset_path  # noqa: E402
from ship_landing_env.seas.ships import SHIP_CLASSES  # noqa: E402
from ship_landing_env.seas.stats import DeckStats, format_stats_table, ship_sea_stats  # noqa: E402


@dataclass
class Args:
    """Hulls and deck statistics of the ship classes."""

    n_seas: int = 12
    """Ship seas per class and sea state."""
    seed: int = 0
    """Seed of the sea draws (sea i of state s uses default_rng([seed, s, i]))."""
    sea_states: tuple[int, ...] = (3, 4, 5, 6)
    """Sea states to summarise."""
    out: Path = field(default_factory=lambda: ROOT / "docs" / "ship" / "classes.md")
    """Markdown file to write."""


def hull_rows() -> list[str]:
    """The class table: hull, mass properties, periods and flight deck of every class."""
    lines = [
        "| class | L × B × T (m) | displacement (t) | GM (m) | heave / pitch / roll "
        "period (s) | pad from G (m) | deck above G (m) | freeboard (m) |",
        "|---|---|---:|---:|---|---|---:|---:|",
    ]
    for c in SHIP_CLASSES.values():
        meta = json.loads(asset_path("ship", f"{c.name}_raos.json").read_text())
        h, m, p = meta["hull"], meta["mass_properties"], meta["natural_periods_s"]
        x, y = c.flight_deck_lever_arm_m
        lines.append(
            f"| `{c.name}`: {c.description} | {h['length_m']:g} × {h['beam_m']:g} × "
            f"{h['draft_m']:g} | {m['displacement_t']:,.0f} | {m['gm_m']:g} | "
            f"{p['heave']:.1f} / {p['pitch']:.1f} / {p['roll']:.1f} | ({x:g}, {y:g}) | "
            f"{c.deck_height_above_g_m:.2f} | {c.freeboard_m:g} |"
        )
    return lines


def main(args: Args) -> list[DeckStats]:
    start = time.perf_counter()
    rows = []
    for ship in SHIP_CLASSES:
        for s in args.sea_states:
            rows.append(ship_sea_stats(ship, s, args.n_seas, args.seed))
            print(f"{ship} sea state {s}: {time.perf_counter() - start:.0f} s", flush=True)
    flags = f"--n-seas {args.n_seas} --seed {args.seed}"
    text = "\n".join(
        [
            "# Ship classes",
            "",
            'The `-v2` sea takes its ship from `sea_options={"ship": name}` (default '
            "`frigate`, the ship of every published id). Each class is a Wigley hull whose "
            "zero-speed hydrodynamics capytaine computed offline "
            "(`scripts/studies/compute_raos.py`; the commands are in "
            "`scripts/studies/ship_classes.py`); the pad sits on the centreline about 40 % "
            "of the length aft of G. Roll damping is 7 % of critical for every class.",
            "",
            *hull_rows(),
            "",
            "What follows the class: the wave response of every component, the pad's "
            "lever arm and height above G (its motion, the rest rules, the sensors' pad "
            "state). What does not: the PyBullet deck body and the near-ship gate keep the "
            "frigate's box, and the wind and airwake keep the frigate's deck height and "
            "hangar, so a class other than the frigate is meant for `wind=None` or for "
            "studies that accept the frigate's airflow.",
            "",
            "## Deck statistics by class and sea state",
            "",
            "Medians over the seas of one 300-s episode each, sampled every 0.1 s: Hs and "
            "Tp from the NATO "
            "table, the wind sea within 30° of the bow with the swell of the `-v2` sea, "
            "ship speed 5–15 kn; every class meets the same waves sea for sea. Statistics "
            "at each class's pad with `RestCriteria()` (roll 3°, pitch 2°, pad vertical "
            "speed 1 m/s, securing time 2 s); columns as in "
            "[deck_statistics.md](../deck_statistics.md).",
            "",
            format_stats_table(rows),
            "",
            f"Command: `python -m scripts.studies.ship_classes {flags}` "
            f"({time.perf_counter() - start:.0f} s on this machine).",
            "",
        ]
    )
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return rows


if __name__ == "__main__":
    main(tyro.cli(Args))
