"""The operating envelope of ``ship-landing envelope`` read as a SHOL: success against wind
and sea, and the cells placed at their wind over the deck beside a published limit.

A Ship Helicopter Operating Limits (SHOL) chart is drawn in the relative wind (the wind
over the deck that the ship's anemometer reads: the true wind plus the ship's own speed),
while the envelope's axes are the true wind at 19.5 m and its direction from the bow. This
script recomputes each cell's wind over the deck from its episodes' own resets (the ship's
speed is drawn per episode; the same seeds as the run) and draws

* ``falloff.png``: success of each policy against the true wind speed, one line per sea
  state (every direction pooled, a Wilson 95 % band), the chart's fall-off with wind and sea;
* ``shol.png``: for one sea state, every cell at its mean relative wind (speed, direction),
  coloured by success, the 90 % cells ringed, with the published limit beside it.

The published limit drawn is the one stated in numbers that we could find: piloted
simulation of helicopter deck landings in Green 60 winds (60° to starboard) of 10–40 kt,
with operational wind-speed limits of 30 kt or 35 kt across landing spots (N. A. Watson,
I. Owen, M. D. White and R. Lynn, "The influence of aircraft lifts on the air flow and
helicopter operations over the flight deck of a Queen Elizabeth class aircraft carrier",
The Aeronautical Journal, 2025). Full polar SHOLs of frigates (e.g. J. S. Forrest,
I. Owen, G. D. Padfield and S. J. Hodge, "Ship–helicopter operating limits prediction
using piloted flight simulation and time-accurate airwakes", J. Aircraft 49(4), 2012,
doi:10.2514/1.C031525) are published as figures, not numbers, and are not redrawn here.

Run (after the envelope)::

    python -m scripts.studies.envelope_shol --envelope results/envelope/v2/envelope.json \\
        --out docs/envelope/v2

which draws the figures into ``docs/envelope/v2`` and writes ``shol.json`` (every number
drawn) to ``results/envelope/v2``.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.evaluation.provenance import commit_label  # noqa: E402
from agents.figures import save_png  # noqa: E402
from scripts._records import results_twin  # noqa: E402

PUBLISHED_LABEL = "published limit, Green 60: 30–35 kt (Watson et al. 2025)"
PUBLISHED_DIRECTION_DEG = -60.0  # + to port here; Green 60 = 60° to starboard
PUBLISHED_SPEEDS_KN = (30.0, 35.0)
KNOT = 0.514444


@dataclass
class Args:
    """Draw falloff.png and shol.png from an envelope JSON."""

    envelope: Path = field(
        default_factory=lambda: ROOT / "results" / "envelope" / "v2" / "envelope.json"
    )
    """The envelope JSON (``ship-landing envelope --json``)."""
    out: Path = field(default_factory=lambda: ROOT / "docs" / "envelope" / "v2")
    """Folder for the figures."""
    data_out: Path | None = None
    """Folder for shol.json, the cells' wind over the deck (default: --out's results/ twin)."""
    sea_state: int = 5
    """Sea state of the SHOL polar."""
    threshold: float = 0.9
    """Success rate of an accepted cell."""


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of k successes in n trials."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1.0 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def relative_wind(
    env_id: str, cell: dict[str, Any], seed: int, episodes: int
) -> tuple[float, float]:
    """Mean wind over the deck (kn) and its mean direction (deg, + to port) of a cell's
    episodes: the true wind at the reference height plus each episode's ship speed."""
    import gymnasium as gym

    from agents.evaluation.envelope import Cell, cell_env_kwargs, envelope_episode_seed

    c = Cell(0, int(cell["sea_state"]), cell["wind_speed_kn"], cell["wind_direction_deg"])
    env = gym.make(env_id, **cell_env_kwargs(env_id, c))
    vx = vy = 0.0
    try:
        for i in range(episodes):
            env.reset(seed=envelope_episode_seed(seed, c, i))
            sea = env.unwrapped.model.sea  # type: ignore[attr-defined]
            u = float(sea.speed_kn)
            w, d = float(cell["wind_speed_kn"]), math.radians(float(cell["wind_direction_deg"]))
            vx += -w * math.cos(d) - u  # air velocity over the deck, ship frame (kn)
            vy += -w * math.sin(d)
    finally:
        env.close()
    vx, vy = vx / episodes, vy / episodes
    return math.hypot(vx, vy), math.degrees(math.atan2(-vy, -vx))


def main(args: Args) -> dict[str, Any]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import ship_landing_env  # noqa: F401

    data = json.loads(Path(args.envelope).read_text(encoding="utf-8"))
    env_id, seed, n_ep = data["env"], int(data["seed"]), int(data["episodes"])
    policies = list(data["policies"])
    cells = [c for c in data["cells"] if all(p in c.get("results", {}) for p in policies)]
    if not data.get("complete", False):
        print(f"note: the envelope is incomplete; {len(cells)} finished cells are drawn")
    states = sorted({int(c["sea_state"]) for c in cells})
    speeds = sorted({float(c["wind_speed_kn"]) for c in cells})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    data_out = Path(args.data_out) if args.data_out is not None else results_twin(out)
    data_out.mkdir(parents=True, exist_ok=True)

    # --- fall-off with wind and sea --------------------------------------------------------
    falloff: dict[str, dict[str, list[dict[str, float]]]] = {}
    fig, axes = plt.subplots(1, len(policies), figsize=(5.2 * len(policies), 4.0), sharey=True)
    for ax, pol in zip(np.atleast_1d(axes), policies):
        falloff[pol] = {}
        for s in states:
            pts = []
            for v in speeds:
                sel = [
                    c for c in cells if int(c["sea_state"]) == s and float(c["wind_speed_kn"]) == v
                ]
                k = sum(c["results"][pol]["outcomes"]["success"] for c in sel)
                n = sum(c["results"][pol]["episodes"] for c in sel)
                if n == 0:
                    continue
                lo, hi = wilson(k, n)
                pts.append({"speed_kn": v, "success": k / n, "lo": lo, "hi": hi, "episodes": n})
            falloff[pol][str(s)] = pts
            x = [p["speed_kn"] for p in pts]
            ax.plot(x, [100 * p["success"] for p in pts], marker="o", label=f"sea state {s}")
            ax.fill_between(
                x, [100 * p["lo"] for p in pts], [100 * p["hi"] for p in pts], alpha=0.15
            )
        ax.set_title(f"{pol} on {env_id.split('/')[-1]}")
        ax.set_xlabel("true wind at 19.5 m (kn), every direction pooled")
        ax.axhline(100 * args.threshold, color="0.5", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("landing success (%)")
    np.atleast_1d(axes)[0].legend(loc="lower left")
    fig.tight_layout()
    save_png(fig, out / "falloff.png", dpi=100)
    plt.close(fig)

    # --- the SHOL polar at one sea state ---------------------------------------------------
    sel = [c for c in cells if int(c["sea_state"]) == args.sea_state]
    rel = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for c in sel:
            spd, drn = relative_wind(env_id, c, seed, n_ep)
            rel.append({
                "wind_speed_kn": c["wind_speed_kn"], "wind_direction_deg": c["wind_direction_deg"],
                "relative_speed_kn": spd, "relative_direction_deg": drn,
                **{p: c["results"][p]["success_rate"] for p in policies},
            })  # fmt: skip
    fig, axes = plt.subplots(
        1, len(policies), figsize=(5.4 * len(policies), 5.2), subplot_kw={"projection": "polar"}
    )
    for ax, pol in zip(np.atleast_1d(axes), policies):
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(1)  # counter-clockwise: + to port on the left, as a SHOL card
        ticks = list(range(0, 360, 30))
        names = ["bow"] + [f"R{a}" for a in range(30, 180, 30)] + ["stern"]
        names += [f"G{360 - a}" for a in range(210, 360, 30)]
        ax.set_thetagrids(ticks, names)
        th = [math.radians(r["relative_direction_deg"]) for r in rel]
        rr = [r["relative_speed_kn"] for r in rel]
        sc = ax.scatter(
            th, rr, c=[100 * r[pol] for r in rel], cmap="RdYlGn", vmin=0, vmax=100, s=60
        )
        ok = [r for r in rel if r[pol] >= args.threshold]
        ax.scatter(
            [math.radians(r["relative_direction_deg"]) for r in ok],
            [r["relative_speed_kn"] for r in ok], s=130, facecolors="none", edgecolors="k",
            label=f"success ≥ {100 * args.threshold:.0f} %",
        )  # fmt: skip
        d = math.radians(PUBLISHED_DIRECTION_DEG)
        ax.plot([d, d], list(PUBLISHED_SPEEDS_KN), color="b", lw=5, label=PUBLISHED_LABEL)
        ax.set_title(
            f"{pol}, sea state {args.sea_state}: wind over the deck "
            "(kn;\nR = from port, G = from starboard)",
            pad=18,
        )
        ax.set_rlim(0, max(rr + [40.0]) + 5)
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, -0.22), fontsize=8)
        fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.12, label="success (%)")
    fig.tight_layout()
    save_png(fig, out / "shol.png", dpi=100, bbox_inches="tight")
    plt.close(fig)

    record = {
        "envelope": str(args.envelope),
        "env": env_id,
        "seed": seed,
        "episodes_per_cell": n_ep,
        "commit": commit_label(("ship_landing_env", "agents", "predictors", "scripts")),
        "falloff": falloff,
        "shol_sea_state": args.sea_state,
        "shol_cells": rel,
        "published": {
            "label": PUBLISHED_LABEL,
            "direction_deg": PUBLISHED_DIRECTION_DEG,
            "speed_kn": PUBLISHED_SPEEDS_KN,
        },
    }
    (data_out / "shol.json").write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out / 'falloff.png'}, {out / 'shol.png'} and {data_out / 'shol.json'}")
    return record


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
