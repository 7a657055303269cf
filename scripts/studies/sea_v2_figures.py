"""Figures and statistics of the ``-v2`` ship sea (:mod:`ship_landing_env.seas.ship_sea`).

Writes the figures into ``--out`` (default ``docs/ship/v2``) and the numbers into
``--data-out`` (default ``results/ship/v2``):

* ``autocorrelation.png``: the heave autocorrelation ``R(τ) = Σ a² cos ωτ / Σ a²`` of
  the realised components, v1 (200 components) against v2, and its largest |R| over
  60–300 s for every seed;
* ``spectrum.png``: the Torsethaugen wind sea + swell of a wind-dominated and a
  swell-dominated sea-state-5 draw, each partition and the total;
* ``lateral.png``: σ of the pad's sideways motion (and of roll) against the wind
  direction off the bow, with and without swell, and v1's roll over all headings;
* ``sea_v2.json``: every number plotted, with the seeds and options.

Run: ``python -m scripts.studies.sea_v2_figures --out docs/ship/v2`` (well under a minute).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tyro

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.figures import save_png  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from scripts._records import results_twin  # noqa: E402
from ship_landing_env.deck import deck_model  # noqa: E402
from ship_landing_env.seas.ship_sea import (  # noqa: E402
    heave_autocorrelation,
    ship_sea_deck,
    torsethaugen_partitions,
)
from ship_landing_env.sim.ship_kinematics import DECK_HEIGHT_ABOVE_G_M  # noqa: E402


@dataclass
class Args:
    """Draw the v2 sea's figures and write their numbers."""

    out: Path = field(default_factory=lambda: ROOT / "docs" / "ship" / "v2")
    """Output directory of the figures."""
    data_out: Path | None = None
    """Output directory of sea_v2.json (default: --out's twin under results/)."""
    seeds: int = 20
    """Seas per statistic."""
    sea_state: int = 5
    """NATO sea state of the draws."""


def _two_sigma(a: np.ndarray) -> float:
    return float(2.0 * math.sqrt(float(np.sum(a * a)) / 2.0))


def _lateral_sigma(deck, arm_x: float = -55.0, d: float = DECK_HEIGHT_ABOVE_G_M) -> float:
    """σ of the pad's sideways motion ``y_s + x_p ψ − d φ`` (small angles), from the
    components: every channel shares one frequency per component, so the complex
    amplitudes add per component."""
    z = lambda c: c[:, 0] * np.exp(1j * c[:, 2])  # noqa: E731
    lat = z(deck.sway) + arm_x * z(deck.yaw) - d * z(deck.roll)
    return float(math.sqrt(float(np.sum(np.abs(lat) ** 2)) / 2.0))


def _autocorrelation(args: Args, lags: np.ndarray) -> dict:
    v1, v2, v1max, v2max = [], [], [], []
    for s in range(args.seeds):
        a = heave_autocorrelation(deck_model("irregular", rng=s, sea_state=args.sea_state), lags)
        gen = np.random.default_rng(s)
        deck = ship_sea_deck(gen, sea_state=args.sea_state, wind_from_deg=gen.uniform(0, 30))
        b = heave_autocorrelation(deck, lags)
        win = (lags >= 60) & (lags <= 300)
        v1max.append(float(np.abs(a[win]).max()))
        v2max.append(float(np.abs(b[win]).max()))
        if s < 3:
            v1.append(a.tolist())
            v2.append(b.tolist())
    return {"lags_s": lags.tolist(), "v1_examples": v1, "v2_examples": v2,
            "v1_max_abs_60_300": v1max, "v2_max_abs_60_300": v2max}  # fmt: skip


def _lateral(args: Args) -> dict:
    winds = np.arange(0.0, 181.0, 15.0)
    out: dict = {"wind_from_deg": winds.tolist()}
    for swell in (False, True):
        lat, roll = [], []
        for wf in winds:
            decks = [ship_sea_deck(s, sea_state=args.sea_state, wind_from_deg=float(wf),
                                   swell=swell) for s in range(args.seeds // 2)]  # fmt: skip
            lat.append(float(np.mean([_lateral_sigma(d) for d in decks])))
            roll.append(float(np.degrees(np.mean([_two_sigma(d.roll[:, 0]) for d in decks]))))
        key = "swell" if swell else "wind_sea_only"
        out[key] = {"lateral_sigma_m": lat, "roll_2sigma_deg": roll}
    # "over all headings": wind direction uniform over the circle (by symmetry 0–180°)
    for key in ("swell", "wind_sea_only"):
        sig: np.ndarray = np.asarray(out[key]["lateral_sigma_m"], dtype=float)
        out[key]["lateral_sigma_all_headings_m"] = float(math.sqrt(np.mean(sig**2)))
        out[key]["lateral_sigma_head_0_30_m"] = float(math.sqrt(np.mean(sig[:3] ** 2)))
        out[key]["roll_2sigma_head_0_30_deg"] = float(np.mean(out[key]["roll_2sigma_deg"][:3]))
    v1 = [deck_model("irregular", rng=s, sea_state=args.sea_state) for s in range(args.seeds)]
    out["v1_roll_2sigma_all_headings_deg"] = float(
        np.degrees(np.mean([_two_sigma(d.roll[:, 0]) for d in v1]))
    )
    return out


def main(args: Args) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    start = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    lags = np.arange(0.0, 400.0, 0.5)
    ac = _autocorrelation(args, lags)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4))
    for k, (a, b) in enumerate(zip(ac["v1_examples"], ac["v2_examples"])):
        ax.plot(lags, a, color="tab:red", lw=0.7, alpha=0.8, label="v1 (200)" if k == 0 else None)
        ax.plot(lags, b, color="tab:blue", lw=0.7, alpha=0.8, label="v2" if k == 0 else None)
    ax.axvspan(60, 300, color="0.9")
    ax.axhline(0.15, color="k", ls="--", lw=0.8)
    ax.axhline(-0.15, color="k", ls="--", lw=0.8)
    ax.set(xlabel="lag τ (s)", ylabel="R(τ) of heave", ylim=(-0.5, 1.0))
    ax.legend()
    seeds = np.arange(args.seeds)
    bx.bar(seeds - 0.2, ac["v1_max_abs_60_300"], 0.4, color="tab:red", label="v1")
    bx.bar(seeds + 0.2, ac["v2_max_abs_60_300"], 0.4, color="tab:blue", label="v2")
    bx.axhline(0.15, color="k", ls="--", lw=0.8)
    bx.set(xlabel="seed", ylabel="max |R| over 60–300 s")
    bx.legend()
    fig.tight_layout()
    save_png(fig, args.out / "autocorrelation.png", dpi=90)
    plt.close(fig)

    w = np.linspace(0.2, 2.0, 1000)
    spec: dict = {"omega_rad_s": w.tolist()}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, tp in zip(axes, (8.5, 12.0)):
        parts = torsethaugen_partitions(3.25, tp, 0.0, 90.0)
        total = np.zeros_like(w)
        rows = []
        for p in parts:
            s = p.spectrum(w)
            total += s
            ax.plot(
                w, s, lw=1, label=f"{p.kind} Hs {p.hs_m:.2f} m Tp {p.tp_s:.1f} s γ {p.gamma:.1f}"
            )
            rows.append({"kind": p.kind, "hs_m": p.hs_m, "tp_s": p.tp_s, "gamma": p.gamma})
        ax.plot(w, total, "k", lw=1.5, label="total")
        ax.set(xlabel="ω (rad/s)", ylabel="S(ω) (m²·s/rad)", title=f"Hs 3.25 m, Tp {tp} s")
        ax.legend(fontsize=7)
        spec[f"tp_{tp:g}"] = {"partitions": rows, "total": total.tolist()}
    fig.tight_layout()
    save_png(fig, args.out / "spectrum.png", dpi=90)
    plt.close(fig)

    lat = _lateral(args)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4))
    for key, style in (("wind_sea_only", "-o"), ("swell", "-s")):
        ax.plot(lat["wind_from_deg"], lat[key]["lateral_sigma_m"], style, label=key)
        bx.plot(lat["wind_from_deg"], lat[key]["roll_2sigma_deg"], style, label=key)
    bx.axhline(lat["v1_roll_2sigma_all_headings_deg"], color="tab:red", ls="--",
               label="v1, all headings")  # fmt: skip
    ax.set(xlabel="wind from (° off the bow)", ylabel="σ of pad sideways motion (m)")
    bx.set(xlabel="wind from (° off the bow)", ylabel="roll 2σ (°)")
    for a in (ax, bx):
        a.axvspan(0, 30, color="0.9")
        a.legend()
        a.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, args.out / "lateral.png", dpi=90)
    plt.close(fig)

    record = {
        "args": {"seeds": args.seeds, "sea_state": args.sea_state},
        "autocorrelation": {k: v for k, v in ac.items() if "examples" not in k},
        "spectrum": {k: v["partitions"] for k, v in spec.items() if k.startswith("tp_")},
        "lateral": lat,
        "seconds": time.perf_counter() - start,
    }
    data_out = results_twin(args.out) if args.data_out is None else args.data_out
    data_out.mkdir(parents=True, exist_ok=True)
    (data_out / "sea_v2.json").write_text(json_text(record, indent=1))
    report(record)
    return record


def report(rec: dict[str, Any]) -> None:
    """Print the headline numbers of a record."""
    lat = rec["lateral"]
    for key in ("wind_sea_only", "swell"):
        print(key, {k: round(v, 3) for k, v in lat[key].items() if not isinstance(v, list)})
    print("v1 roll 2σ all headings", round(lat["v1_roll_2sigma_all_headings_deg"], 2))
    print("max |R| 60-300 s: v1", round(max(rec["autocorrelation"]["v1_max_abs_60_300"]), 3),
          "v2", round(max(rec["autocorrelation"]["v2_max_abs_60_300"]), 3))  # fmt: skip
    print(f"{rec['seconds']:.1f} s")


if __name__ == "__main__":
    main(tyro.cli(Args))
