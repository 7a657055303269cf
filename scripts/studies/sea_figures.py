"""Figure of the irregular seas: wave spectra, the frigate's RAOs, deck motion.

Writes ``docs/seas.png``: JONSWAP spectra of sea states 3, 5 and 7 (most
probable Hs and Tp; the γ = 1 Bretschneider/ITTC form dashed), the zero-speed
heave, pitch and roll RAOs of ``assets/ship/frigate_raos.npz`` for five
headings, and two minutes of deck motion at the flight-deck pad for sea states
3, 5 and 7 (bow-quartering seas at 12 kn) with the rest periods shaded.

Run: ``python -m scripts.studies.sea_figures``; ``--help`` lists the options.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.figures import save_png  # noqa: E402
from ship_landing_env.deck.rest import RestCriteria, at_rest, rest_periods  # noqa: E402
from ship_landing_env.seas import (  # noqa: E402
    FLIGHT_DECK_LEVER_ARM,
    SEA_STATES,
    irregular_deck,
    jonswap,
    load_rao_table,
)


@dataclass
class Args:
    """Draw docs/seas.png."""

    seed: int = 3
    """Seed of the sample seas."""
    heading_deg: float = 135.0
    """Heading of the sample seas (180 = head seas)."""
    speed_kn: float = 12.0
    """Ship speed of the sample seas."""
    seconds: float = 120.0
    """Length of the motion samples (s)."""
    out: Path = field(default_factory=lambda: ROOT / "docs" / "seas.png")
    """Figure to write."""


def _spectra(ax, states: tuple[int, ...]) -> None:
    w = np.linspace(0.1, 2.0, 600)
    for s in states:
        row = SEA_STATES[s]
        line = ax.plot(
            w,
            jonswap(w, row.hs_most_probable_m, row.tp_most_probable_s),
            lw=1.5,
            label=f"SS{s}: Hs {row.hs_most_probable_m} m, Tp {row.tp_most_probable_s} s",
        )
        ax.plot(
            w,
            jonswap(w, row.hs_most_probable_m, row.tp_most_probable_s, 1.0),
            "--",
            lw=1,
            color=line[0].get_color(),
        )
    ax.set(xlabel="ω (rad/s)", ylabel="S(ω) (m²·s/rad)", title="JONSWAP γ 3.3 (dashed: γ 1)")
    ax.legend(fontsize=7)


def _raos(axes) -> None:
    tab = load_rao_table()
    k = tab.omega**2 / 9.81
    for h in (180.0, 135.0, 90.0, 45.0, 0.0):
        j = int(np.argmin(np.abs(tab.heading_deg - h)))
        lab = f"μ {h:.0f}°"
        axes[0].plot(tab.omega, np.abs(tab.rao[:, j, 2]), label=lab)
        axes[1].plot(tab.omega, np.abs(tab.rao[:, j, 4]) / k, label=lab)
        axes[2].plot(tab.omega, np.degrees(np.abs(tab.rao[:, j, 3])), label=lab)
    t_roll = tab.meta["natural_periods_s"]["roll"]
    axes[2].axvline(2 * math.pi / t_roll, color="0.5", lw=0.8, ls=":")
    axes[0].set(title="heave RAO (m/m)", xlabel="ω (rad/s)")
    axes[1].set(title="pitch RAO / wave slope k", xlabel="ω (rad/s)")
    axes[2].set(title=f"roll RAO (°/m), T_φ {t_roll:.1f} s, ζ 7 %", xlabel="ω (rad/s)")
    axes[0].legend(fontsize=7)


def _motion(axes, state: int, args: Args, crit: RestCriteria) -> None:
    m = irregular_deck(
        sea_state=state,
        heading_deg=args.heading_deg,
        speed_kn=args.speed_kn,
        rng=args.seed,
    )
    t = np.arange(0.0, args.seconds, 0.05)
    mo = m.motion(t)
    z = m.pad_height(t, FLIGHT_DECK_LEVER_ARM)
    vz = m.pad_vertical_velocity(t, FLIGHT_DECK_LEVER_ARM)
    mask = at_rest(mo, vz, crit)
    series = (z, np.degrees(mo[:, 1]), np.degrees(mo[:, 2]))
    names = ("pad heave (m)", "pitch (°)", "roll (°)")
    sea = m.sea
    assert sea is not None
    for ax, y, name in zip(axes, series, names):
        ax.plot(t, y, lw=1)
        for s, e in rest_periods(t, mask):
            ax.axvspan(s, e, color="tab:green", alpha=0.15, lw=0)
        ax.set_title(f"SS{state} (Hs {sea.hs_m:.1f} m, Tp {sea.tp_s:.1f} s): {name}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"at rest {100 * mask.mean():.0f} %")
    for ax in axes:
        ax.set_xlabel("time (s)")


def main(args: Args) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(15, 12))
    grid = fig.add_gridspec(4, 12, hspace=0.55, wspace=0.9)
    top = [fig.add_subplot(grid[0, 3 * i : 3 * i + 3]) for i in range(4)]
    _spectra(top[0], (3, 5, 7))
    _raos(top[1:])
    for ax in top:
        ax.grid(alpha=0.3)
    crit = RestCriteria()
    for row, state in enumerate((3, 5, 7), start=1):
        axes = [fig.add_subplot(grid[row, 4 * i : 4 * i + 4]) for i in range(3)]
        _motion(axes, state, args, crit)
    fig.suptitle(
        f"Irregular seas and the frigate's deck (pad 55 m aft of G; samples at μ "
        f"{args.heading_deg:.0f}°, {args.speed_kn:.0f} kn; shaded: deck at rest)\n"
        "RAOs at zero speed; the Wigley hull is fore-aft symmetric, so μ and 180° − μ coincide"
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, args.out, dpi=90)
    plt.close(fig)
    return args.out


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
