"""Deck-model summary for the command line: amplitudes, periods and rest statistics."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from agents.figures import save_png
from ship_landing_env.deck import CHANNELS, CompositeSineDeck, deck_model
from ship_landing_env.deck.rest import RestCriteria, first_usable_rest, model_rest_periods

__all__ = [
    "DeckSummary",
    "format_table",
    "plot_models",
    "sea_state_table",
    "summarize_model",
    "summarize_random_seas",
]


@dataclass(frozen=True)
class DeckSummary:
    name: str
    heave_sig_m: float
    pitch_sig_deg: float
    roll_sig_deg: float
    rest_fraction: float
    long_rests_per_min: float
    no_usable_rest_120s: float
    no_usable_rest_300s: float


def _rest_stats(model: CompositeSineDeck, duration_s: float, criteria: RestCriteria) -> tuple:
    _, mask, periods = model_rest_periods(model, duration_s, criteria)
    long = sum(1 for s, e in periods if e - s >= 3.0)
    return float(mask.mean()), long / (duration_s / 60.0)


def summarize_model(
    model: CompositeSineDeck, criteria: RestCriteria | None = None, duration_s: float = 3600.0
) -> DeckSummary:
    """Rest statistics of one deck model over ``duration_s`` from t = 0."""
    c = criteria or RestCriteria()
    sig = model.significant_amplitudes()
    frac, per_min = _rest_stats(model, duration_s, c)
    none120 = float(first_usable_rest(model, 120.0, c) is None)
    none300 = float(first_usable_rest(model, 300.0, c) is None)
    return DeckSummary(
        model.name,
        sig[0],
        math.degrees(sig[1]),
        math.degrees(sig[2]),
        frac,
        per_min,
        none120,
        none300,
    )


def summarize_random_seas(
    n_seas: int = 200, seed: int = 0, criteria: RestCriteria | None = None, progress: bool = True
) -> DeckSummary:
    """Median statistics over ``n_seas`` random ``sea_state_5`` seas (300 s each)."""
    c = criteria or RestCriteria()
    rows = [
        summarize_model(deck_model("sea_state_5", rng=np.random.default_rng([seed, i])), c, 300.0)
        for i in tqdm(range(n_seas), desc="random seas", disable=not progress, leave=False)
    ]
    med = {
        k: float(np.median([getattr(r, k) for r in rows]))
        for k in DeckSummary.__dataclass_fields__
        if k != "name"
    }
    med["no_usable_rest_120s"] = float(np.mean([r.no_usable_rest_120s for r in rows]))
    med["no_usable_rest_300s"] = float(np.mean([r.no_usable_rest_300s for r in rows]))
    return DeckSummary(name=f"sea_state_5 (median of {n_seas})", **med)


def format_table(rows: list[DeckSummary]) -> str:
    """Markdown table of deck summaries."""
    head = (
        "| deck model | heave 2σ (m) | pitch 2σ (°) | roll 2σ (°) | time at rest | "
        "rests ≥ 3 s per min | seas with no usable rest in 120 s | in 300 s |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|"
    )
    lines = [head]
    for r in rows:
        lines.append(
            f"| {r.name} | {r.heave_sig_m:.2f} | {r.pitch_sig_deg:.2f} | {r.roll_sig_deg:.2f} | "
            f"{100 * r.rest_fraction:.0f} % | {r.long_rests_per_min:.1f} | "
            f"{100 * r.no_usable_rest_120s:.1f} % | {100 * r.no_usable_rest_300s:.1f} % |"
        )
    return "\n".join(lines)


def plot_models(
    path: Path, duration_s: float = 120.0, criteria: RestCriteria | None = None
) -> Path:
    """Plot the paper's two preset decks with their rest periods shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = criteria or RestCriteria()
    fig, axes = plt.subplots(3, 2, figsize=(11, 6.5), sharex=True)
    for col, name in enumerate(("knox", "sea_state_5_paper")):
        model = deck_model(name)
        t, mask, periods = model_rest_periods(model, duration_s, c, dt=0.05)
        m = model.motion(t)
        scale = (1.0, 180 / math.pi, 180 / math.pi)
        units = ("m", "°", "°")
        for row in range(3):
            ax = axes[row, col]
            ax.plot(t, m[:, row] * scale[row], lw=1.2)
            for s, e in periods:
                ax.axvspan(s, e, color="tab:green", alpha=0.15, lw=0)
            ax.set_ylabel(f"{CHANNELS[row]} ({units[row]})")
            ax.grid(alpha=0.3)
        axes[0, col].set_title(f"{name} — shaded: deck at rest ({100 * mask.mean():.0f} %)")
        axes[2, col].set_xlabel("time (s)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, path, dpi=110)
    plt.close(fig)
    return path


def _ticker(bar: tqdm) -> Callable[[int], None]:
    return lambda _i: bar.update()


def sea_state_table(
    sea_states: tuple[int, ...] = (3, 4, 5, 6, 7),
    n_seas: int = 60,
    seed: int = 0,
    criteria: RestCriteria | None = None,
    progress: bool = True,
) -> str:
    """Markdown table of irregular sea states at the flight-deck pad beside the
    sine presets (:mod:`ship_landing_env.seas.stats`; ``scripts/studies/deck_statistics.py``
    writes the same table to ``docs/deck_statistics.md``)."""
    from ship_landing_env.seas.stats import format_stats_table, preset_stats, sea_state_stats

    rows = []
    for state in sea_states:
        with tqdm(total=n_seas, desc=f"SS{state}", disable=not progress, leave=False) as bar:
            rows.append(sea_state_stats(state, n_seas, seed, criteria, progress=_ticker(bar)))
    rows += preset_stats(criteria, n_seas=n_seas, seed=seed)
    return format_stats_table(rows)
