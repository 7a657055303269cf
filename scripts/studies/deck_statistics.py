"""Deck statistics by sea state at the flight-deck pad, beside the sine presets.

Writes ``docs/deck_statistics.md``: for irregular sea states 3–7 (medians over
``n_seas`` random seas of one 300-s episode each: Hs, Tp, heading 0–180° and
speed 0–20 kn drawn per sea; pad at ``FLIGHT_DECK_LEVER_ARM``) and the paper's
sine presets (lever arm (0, 0), their documented meaning), the significant
single amplitudes (2σ), mean zero-up-crossing periods, time at rest, rest
periods of 3 s or more per minute, and the share of 300-s episodes with no
usable rest period (:mod:`ship_landing_env.seas.stats`).

Run: ``python -m scripts.studies.deck_statistics`` (a few minutes on 2 cores);
``--help`` lists the options.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ship_landing_env.seas.stats import (  # noqa: E402
    DeckStats,
    format_stats_table,
    preset_stats,
    sea_state_stats,
)


@dataclass
class Args:
    """Deck statistics by sea state."""

    n_seas: int = 60
    """Random seas per sea state (and for the random sine preset)."""
    seed: int = 0
    """Seed of the sea draws (sea i of state s uses default_rng([seed, s, i]))."""
    sea_states: tuple[int, ...] = (3, 4, 5, 6, 7)
    """Irregular sea states to summarise."""
    duration_s: float = 300.0
    """Episode length (s)."""
    out: Path = field(default_factory=lambda: ROOT / "docs" / "deck_statistics.md")
    """Markdown table to write."""


def main(args: Args) -> list[DeckStats]:
    start = time.perf_counter()
    rows = []
    for s in args.sea_states:
        rows.append(sea_state_stats(s, args.n_seas, args.seed, duration_s=args.duration_s))
        print(f"sea state {s}: {time.perf_counter() - start:.0f} s", flush=True)
    rows += preset_stats(n_seas=args.n_seas, seed=args.seed)
    table = format_stats_table(rows)
    flags = f"--n-seas {args.n_seas} --seed {args.seed}"
    text = "\n".join(
        [
            "# Deck statistics by sea state",
            "",
            "Irregular rows: the frigate of `assets/ship/frigate_raos.json` in JONSWAP seas "
            "(γ = 3.3, cos-2s spreading s = 10), Hs and Tp drawn from the NATO North Atlantic "
            "table, heading 0–180° and speed 0–20 kn drawn per sea; statistics at the pad "
            "(`FLIGHT_DECK_LEVER_ARM`, 55 m aft of the centre of gravity), medians over "
            f"{args.n_seas} seas of one {args.duration_s:.0f}-s episode each; the last column "
            "is the share of those episodes with no usable rest period. Sine presets: lever "
            "arm (0, 0), `knox` and `sea_state_5_paper` over one 3600-s record (usable rest "
            "judged on its first 300 s). 2σ is the significant single amplitude (for a "
            "Gaussian sea 4σ is the significant height); T_z = 2π σ_x/σ_ẋ is the mean "
            "zero-up-crossing period; rest criteria are `RestCriteria()` (roll 3°, pitch 2°, "
            "pad vertical speed 1 m/s, securing time 2 s).",
            "",
            table,
            "",
            f"Command: `python -m scripts.studies.deck_statistics {flags}` "
            f"({time.perf_counter() - start:.0f} s on this machine).",
            "",
        ]
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(table)
    return rows


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
