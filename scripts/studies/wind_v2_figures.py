"""Figure of the v2 marine wind: σ_u and σ_w at the hover point (4 m over the pad) and
1 m over the pad against the wind over the deck (head winds, 0–50 kn), today's
:class:`ship_landing_env.sim.wind.Wind` against
:class:`ship_landing_env.sim.marine_wind.MarineWind`, with the published ranges as
bands: the open-sea surface layer (σ/u* of Panofsky & Dutton 1984 over the drag laws of
Large & Pond 1981, Smith 1980 and Garratt 1977) and the
MIL-F-8785C low-altitude σ_w levels.

Writes ``sigmas.png`` to ``--out`` and ``sigmas.json`` (the curves, the settings, the commit)
to ``--data-out`` (by default ``--out``'s twin under ``results/``);
a simulated 30-Hz record at 30 kn checks ``sigmas_at`` and is stored in the JSON too.

Run: ``python -m scripts.studies.wind_v2_figures --out docs/wind/v2``; ``--help`` lists the options.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.evaluation.provenance import commit_label  # noqa: E402
from agents.figures import save_png  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from scripts._records import results_twin, write_text  # noqa: E402
from ship_landing_env.sim.airwake import Airwake, dryden_scales  # noqa: E402
from ship_landing_env.sim.marine_wind import (  # noqa: E402
    HOVER_HEIGHT_M,
    SIGMA_PER_USTAR,
    MarineWind,
    SurfaceLayer,
)
from ship_landing_env.sim.wind import KNOT_MPS, TURBULENCE_W20_KN  # noqa: E402

DECK_M = 5.0  # the pad's height above the sea (both components' default)
POINTS = {"hover": (0.0, 0.0, HOVER_HEIGHT_M), "pad": (0.0, 0.0, 1.0)}
DRAG_LAWS = {  # neutral 10-m drag coefficient of the sea, ×1e3, of U10 (m/s)
    "Large & Pond 1981": lambda u: 1.2 if u < 11.0 else 0.49 + 0.065 * u,
    "Smith 1980": lambda u: 0.61 + 0.063 * u,
    "Garratt 1977": lambda u: 0.75 + 0.067 * u,
}


@dataclass
class Args:
    """Draw sigmas.png and write sigmas.json: the v2 marine wind's σ against today's."""

    out: Path = field(default_factory=lambda: ROOT / "docs" / "wind" / "v2")
    """Folder to write the figure to."""
    data_out: Path | None = None
    """Folder to write the JSON to (default: --out's twin under results/)."""
    ship_kn: float = 10.0
    """Ship speed (kn); below it the true wind is calm and the ship alone makes the wind."""
    step_kn: float = 1.0
    """Spacing of the wind-over-deck grid (kn)."""
    check_seconds: float = 600.0
    """Length of the 30-Hz record that checks sigmas_at at 30 kn over the deck (s; 0: none)."""
    seed: int = 1
    """Seed of the gusts of that record."""


def today_sigmas(wod_mps: float, true_mps: float, point: tuple[float, float, float]) -> Any:
    """σ_u, σ_w of today's ``Wind`` (turbulence 1, airwake on) in a head wind: the formulas
    of ``Wind.velocity_at``, σ = √(σ_atm² + (ti·V)²), σ_w,atm = 0.1·W20 (W20 = the true wind)."""
    sigma_u, sigma_w, _, _ = dryden_scales(point[2] + DECK_M, 0.1 * true_mps)
    wake = Airwake(wod_mps, 0.0).at(*point)[3] * wod_mps
    return math.hypot(sigma_u, wake), math.hypot(sigma_w, wake)


def marine(wod_kn: float, ship_kn: float) -> tuple[MarineWind, SurfaceLayer, float]:
    """A reset ``MarineWind`` whose head wind over the deck at the hover height is
    ``wod_kn``; its surface layer and its true wind at 19.5 m (m/s)."""
    ship = min(wod_kn, ship_kn) * KNOT_MPS
    layer = SurfaceLayer.from_wind(wod_kn * KNOT_MPS - ship, DECK_M + HOVER_HEIGHT_M)
    ref = layer.speed_at(19.5)
    wind = MarineWind({"speed_kn": ref / KNOT_MPS}, deck_height_m=DECK_M)
    wind.reset(np.random.default_rng(0), ship, (ref, 0.0))
    return wind, layer, ref


def curves(args: Args) -> dict[str, Any]:
    grid = np.arange(0.0, 50.0 + 1e-9, args.step_kn)
    out: dict[str, Any] = {"wod_kn": grid.tolist()}
    for name, point in POINTS.items():
        rows: dict[str, list[float]] = {}
        for wod_kn in grid:
            wind, layer, _ = marine(float(wod_kn), args.ship_kn)
            true_mps = wod_kn * KNOT_MPS - min(wod_kn, args.ship_kn) * KNOT_MPS
            su, _, sw = wind.sigmas_at(point)
            tu, tw = today_sigmas(wod_kn * KNOT_MPS, true_mps, point)
            au, _, aw = layer.sigmas()
            ustars = [
                math.sqrt(cd(layer.u10_mps) * 1e-3) * layer.u10_mps for cd in DRAG_LAWS.values()
            ]
            lo, hi = min(ustars), max(ustars)
            for key, value in (("today_sigma_u", tu), ("today_sigma_w", tw),
                               ("marine_sigma_u", su), ("marine_sigma_w", sw),
                               ("marine_atmospheric_sigma_u", au),
                               ("marine_atmospheric_sigma_w", aw),
                               ("open_sea_sigma_u_lo", SIGMA_PER_USTAR[0] * lo),
                               ("open_sea_sigma_u_hi", SIGMA_PER_USTAR[0] * hi),
                               ("open_sea_sigma_w_lo", SIGMA_PER_USTAR[2] * lo),
                               ("open_sea_sigma_w_hi", SIGMA_PER_USTAR[2] * hi)):  # fmt: skip
                rows.setdefault(key, []).append(round(float(value), 4))
        out[name] = rows
    return out


def check(args: Args) -> dict[str, Any]:
    """sigmas_at against the sample σ of a simulated record at 30 kn over the deck."""
    wind, _, ref = marine(30.0, args.ship_kn)
    res: dict[str, Any] = {"wod_kn": 30.0, "true_wind_19_5_m_kn": round(ref / KNOT_MPS, 3)}
    res["seconds"] = args.check_seconds
    for name, point in POINTS.items():
        wind.reset(np.random.default_rng(args.seed), min(30.0, args.ship_kn) * KNOT_MPS, (ref, 0.0))
        n = int(args.check_seconds * 30)
        rec = np.array([wind.velocity_at(k / 30.0, point) for k in range(n)])
        su, _, sw = wind.sigmas_at(point)
        sample = float(rec[:, 0].std()), float(rec[:, 2].std())
        res[name] = {
            "sigmas_at": [round(su, 4), round(sw, 4)],
            "sample": [round(sample[0], 4), round(sample[1], 4)],
        }
    return res


def figure(data: dict[str, Any], args: Args, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.array(data["wod_kn"])
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5), sharex=True, constrained_layout=True)
    for row, (name, label) in enumerate(
        (("hover", "4 m over the pad"), ("pad", "1 m over the pad"))
    ):
        d = data[name]
        for col, comp in enumerate(("u", "w")):
            ax = axes[row, col]
            lo, hi = d[f"open_sea_sigma_{comp}_lo"], d[f"open_sea_sigma_{comp}_hi"]
            ax.fill_between(
                x, lo, hi, color="0.8", label="open-sea surface layer (published range)"
            )
            ax.plot(
                x, d[f"today_sigma_{comp}"], "r-", lw=1.8, label="today's Wind (MIL law + airwake)"
            )
            ax.plot(
                x,
                d[f"marine_sigma_{comp}"],
                "b-",
                lw=1.8,
                label="MarineWind (surface layer + airwake)",
            )
            ax.plot(x, d[f"marine_atmospheric_sigma_{comp}"], "b--", lw=1.0,
                    label="MarineWind, surface layer only")  # fmt: skip
            if comp == "w":
                for level, w20 in TURBULENCE_W20_KN.items():
                    if w20 > 0.0:
                        ax.axhline(0.1 * w20 * KNOT_MPS, color="k", ls=":", lw=0.8)
                        ax.text(
                            1.0, 0.1 * w20 * KNOT_MPS + 0.03, f"MIL-F-8785C {level}", fontsize=7
                        )
            ax.set_title(f"σ_{comp} {label} (head wind, ship {args.ship_kn:g} kn)")
            ax.set_ylabel(f"σ_{comp} (m/s)")
            ax.set_xlim(0.0, 50.0)
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel("wind over the deck at the hover height, 9 m above the sea (kn)")
    axes[0, 0].legend(fontsize=8, loc="upper left")
    fig.suptitle(
        "v2 marine wind against today's. Grey band: open-sea surface layer, σ_u, σ_w ="
        " 2.39, 1.25 u* (Panofsky & Dutton 1984)\nwith u* over the sea drag laws of Large &"
        " Pond 1981, Smith 1980 and Garratt 1977; dotted: MIL-F-8785C low-altitude σ_w levels",
        fontsize=10,
    )
    save_png(fig, path, dpi=80)
    plt.close(fig)


def _label(path: Path) -> str:
    """A path relative to the repository when it is inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def main(args: Args) -> dict[str, Any]:
    args.out.mkdir(parents=True, exist_ok=True)
    data = curves(args)
    if args.check_seconds > 0.0:
        data["check"] = check(args)
    paths = ("ship_landing_env/sim", "scripts/studies/wind_v2_figures.py")
    settings = {k: _label(v) if isinstance(v, Path) else v for k, v in asdict(args).items()}
    data = {"commit": commit_label(paths), "command": "python -m scripts.studies.wind_v2_figures",
            "settings": settings, "deck_height_m": DECK_M, **data}  # fmt: skip
    figure(data, args, args.out / "sigmas.png")
    record = (results_twin(args.out) if args.data_out is None else args.data_out) / "sigmas.json"
    write_text(record, json_text(data, indent=1))
    print(args.out / "sigmas.png", record, sep="\n")
    return data


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
