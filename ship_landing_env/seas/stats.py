"""Deck statistics by sea state: amplitudes, periods and rest periods at the pad.

For each deck model we sample the motion (every ``dt``) and report, at the
landing pad:

* significant single amplitudes as ``2σ`` (the README's reading of the paper's
  Table 1: for a Gaussian sea 4σ is the significant *height*, so 2σ is the
  significant single amplitude) of the pad height, pitch and roll;
* mean zero-up-crossing periods ``T_z = 2π σ_x / σ_ẋ`` (Rice; for a sum of sines
  this is the period of the spectrum's second moment);
* time at rest, rest periods of 3 s or more per minute, and whether the episode
  holds a usable rest (at rest for the whole securing time), with the criteria
  of :mod:`ship_landing_env.deck.rest`.

Irregular seas are summarised over many random seas of one episode each
(medians; the no-usable-rest share is a mean); the sine presets over one long
record. numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from ship_landing_env.deck import CompositeSineDeck, deck_model
from ship_landing_env.deck.rest import RestCriteria, at_rest, rest_periods
from ship_landing_env.seas.irregular import FLIGHT_DECK_LEVER_ARM

__all__ = [
    "DeckStats",
    "deck_stats",
    "format_stats_table",
    "median_stats",
    "preset_stats",
    "sea_state_stats",
    "ship_sea_stats",
]

LONG_REST_S = 3.0
"""Rest periods at least this long are counted per minute."""


@dataclass(frozen=True)
class DeckStats:
    """Deck statistics at the pad (SI and degrees as named)."""

    name: str
    heave_sig_m: float
    pitch_sig_deg: float
    roll_sig_deg: float
    heave_period_s: float
    pitch_period_s: float
    roll_period_s: float
    rest_fraction: float
    long_rests_per_min: float
    no_usable_rest: float


def _tz(x: np.ndarray, dx: np.ndarray) -> float:
    s, ds = float(np.std(x)), float(np.std(dx))
    return 2.0 * math.pi * s / ds if ds > 0 else math.inf


def deck_stats(
    model: CompositeSineDeck,
    lever_arm: Sequence[float] = FLIGHT_DECK_LEVER_ARM,
    criteria: RestCriteria | None = None,
    duration_s: float = 300.0,
    dt: float = 0.05,
    t0: float = 0.0,
    name: str | None = None,
) -> DeckStats:
    """Statistics of one deck model over ``[t0, t0 + duration_s]`` at ``lever_arm``.

    ``no_usable_rest`` is 1.0 when no touchdown in the window lies inside a rest
    period (the record runs on for the securing time to judge the last ones)."""
    c = criteria or RestCriteria()
    n = int(round((duration_s + c.securing_time_s) / dt)) + 1
    t = t0 + np.arange(n) * dt
    m, r = model.motion(t), model.rates(t)
    z = model.pad_height(t, lever_arm)
    vz = model.pad_vertical_velocity(t, lever_arm)
    mask = at_rest(m, vz, c)
    inside = t <= t0 + duration_s
    periods = rest_periods(t, mask)
    window = rest_periods(t[inside], mask[inside])
    usable = any(e - s >= c.securing_time_s - 1e-9 and s <= t0 + duration_s for s, e in periods)
    long = sum(1 for s, e in window if e - s >= LONG_REST_S)
    deg = 180.0 / math.pi
    return DeckStats(
        name=name or model.name,
        heave_sig_m=2.0 * float(np.std(z[inside])),
        pitch_sig_deg=2.0 * deg * float(np.std(m[inside, 1])),
        roll_sig_deg=2.0 * deg * float(np.std(m[inside, 2])),
        heave_period_s=_tz(z[inside], vz[inside]),
        pitch_period_s=_tz(m[inside, 1], r[inside, 1]),
        roll_period_s=_tz(m[inside, 2], r[inside, 2]),
        rest_fraction=float(mask[inside].mean()),
        long_rests_per_min=long / (duration_s / 60.0),
        no_usable_rest=0.0 if usable else 1.0,
    )


def median_stats(name: str, rows: Iterable[DeckStats]) -> DeckStats:
    """Medians of every statistic, and the mean of ``no_usable_rest`` (a share)."""
    rows = list(rows)
    vals = {
        f.name: float(np.median([getattr(r, f.name) for r in rows]))
        for f in fields(DeckStats)
        if f.name != "name"
    }
    vals["no_usable_rest"] = float(np.mean([r.no_usable_rest for r in rows]))
    return DeckStats(name=name, **vals)


def sea_state_stats(
    sea_state: int,
    n_seas: int = 100,
    seed: int = 0,
    criteria: RestCriteria | None = None,
    duration_s: float = 300.0,
    progress: Callable[[int], None] | None = None,
    **sea_options: object,
) -> DeckStats:
    """Median statistics of ``n_seas`` irregular seas of one sea state at the pad.

    Sea ``i`` is ``deck_model("irregular", sea_state=…, rng=default_rng([seed,
    sea_state, i]), **sea_options)``: by default heading 0–180° and speed
    0–20 kn drawn per sea."""
    rows = []
    for i in range(n_seas):
        rng = np.random.default_rng([seed, sea_state, i])
        model = deck_model("irregular", rng=rng, sea_state=sea_state, **sea_options)
        rows.append(deck_stats(model, FLIGHT_DECK_LEVER_ARM, criteria, duration_s))
        if progress is not None:
            progress(i)
    return median_stats(f"irregular SS{sea_state} (median of {n_seas})", rows)


def ship_sea_stats(
    ship: str,
    sea_state: int,
    n_seas: int = 60,
    seed: int = 0,
    criteria: RestCriteria | None = None,
    duration_s: float = 300.0,
    progress: Callable[[int], None] | None = None,
    dt: float = 0.1,
    **sea_options: object,
) -> DeckStats:
    """Median statistics of ``n_seas`` ``-v2`` ship seas of one ship class and sea state,
    at that class's flight-deck pad.

    Sea ``i`` is ``deck_model("ship_sea", ship=ship, sea_state=…, wind_from_deg=w,
    rng=g)`` with ``g = default_rng([seed, sea_state, i])`` and the wind ``w`` drawn from
    ``g`` first, uniform within 30° of the bow (the recovery course of the ``-v2`` ids):
    every class meets the same waves, sea for sea. Sampled every ``dt`` (0.1 s: the
    2,000 components make a 0.05-s record four times as long to evaluate)."""
    from ship_landing_env.seas.ships import ship_class

    hull = ship_class(ship)
    rows = []
    for i in range(n_seas):
        rng = np.random.default_rng([seed, sea_state, i])
        wind = float(rng.uniform(-30.0, 30.0))
        model = deck_model(
            "ship_sea", rng=rng, ship=ship, sea_state=sea_state, wind_from_deg=wind, **sea_options
        )
        rows.append(deck_stats(model, hull.flight_deck_lever_arm_m, criteria, duration_s, dt))
        if progress is not None:
            progress(i)
    return median_stats(f"{ship} SS{sea_state} (median of {n_seas})", rows)


def preset_stats(
    criteria: RestCriteria | None = None,
    n_seas: int = 100,
    seed: int = 0,
    record_s: float = 3600.0,
) -> list[DeckStats]:
    """The sine presets with their documented lever arm (0, 0): ``knox`` and
    ``sea_state_5_paper`` over one ``record_s`` record (their first 300 s judge
    the usable rest), and the median of ``n_seas`` random ``sea_state_5`` seas."""
    out = []
    for name in ("knox", "sea_state_5_paper"):
        model = deck_model(name)
        full = deck_stats(model, (0.0, 0.0), criteria, record_s)
        first = deck_stats(model, (0.0, 0.0), criteria, 300.0)
        out.append(DeckStats(**{**full.__dict__, "no_usable_rest": first.no_usable_rest}))
    rows = [
        deck_stats(
            deck_model("sea_state_5", rng=np.random.default_rng([seed, i])),
            (0.0, 0.0),
            criteria,
            300.0,
        )
        for i in range(n_seas)
    ]
    out.append(median_stats(f"sea_state_5 (median of {n_seas})", rows))
    return out


def format_stats_table(rows: Sequence[DeckStats]) -> str:
    """Markdown table of deck statistics."""
    lines = [
        "| deck model | heave 2σ (m) | pitch 2σ (°) | roll 2σ (°) | heave T_z (s) | "
        "pitch T_z (s) | roll T_z (s) | time at rest | rests ≥ 3 s per min | "
        "no usable rest in 300 s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r.name} | {r.heave_sig_m:.2f} | {r.pitch_sig_deg:.2f} | {r.roll_sig_deg:.2f} | "
            f"{r.heave_period_s:.1f} | {r.pitch_period_s:.1f} | {r.roll_period_s:.1f} | "
            f"{100 * r.rest_fraction:.0f} % | {r.long_rests_per_min:.1f} | "
            f"{100 * r.no_usable_rest:.1f} % |"
        )
    return "\n".join(lines)
