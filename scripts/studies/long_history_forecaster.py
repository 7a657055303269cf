"""``ar_long`` on a longer history: calibrate its spread and write its choice file.

The ship's motion sensor runs the whole sortie, and the env fills any history length at
reset, so a long-history AR need not stop at ``ar_long``'s 300 s. On the training
families' validation seas an AR(96) on 20 minutes forecasts 7–11 % better at 5 s than
on 5 (``docs/forecasting/families.md``). Its textbook spread (``std_scale`` 1) is not
the 300-s fit's calibration, so this study sets ``std_scale`` per lead and channel to
the RMS of the standardised errors ``(truth − mean) / std`` over the **frigate's
fitting seas** (``window_calibration``'s ``train`` split: not the destroyer's, whose
fitting seeds are the frigate's validation seeds) and writes
``assets/forecaster/ar_long_20min.json`` with ``ar_long.json``'s other settings and the
window changed. Score it afterwards on the validation seas::

    python -m scripts.studies.long_history_forecaster
    python -m scripts.studies.family_forecasters --forecasters ar_long ar_long_20min \\
        --out-json results/forecasting/ar_long_20min_val_frigate_destroyer.json
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.evaluation.provenance import provenance
from scripts._records import write_text
from scripts.studies.family_forecasters import ROOT, sea_record
from scripts.studies.window_calibration import SEED0


@dataclass
class Args:
    """Calibrate a longer-history ar_long's spread on the frigate's fitting seas."""

    window: int = 2400
    """History rows (0.5 s each): 2400 is 20 minutes."""
    sea_states: tuple[int, ...] = (4, 5, 6)
    """Sea states of the fitting seas."""
    seas: int = 20
    """Fitting seas per sea state."""
    origins: int = 10
    """Forecasts per sea, 15 s apart."""
    out: Path = ROOT / "assets" / "forecaster" / "ar_long_20min.json"
    """The choice file written."""


def check_args(args: Args) -> None:
    """``ValueError`` naming the flag: window in [600, 20000], seas and origins >= 1."""
    if not (600 <= args.window <= 20_000):
        raise ValueError(f"--window: rows in [600, 20000], got {args.window!r}")
    for name, v in (("--seas", args.seas), ("--origins", args.origins)):
        if v < 1:
            raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
    if not args.sea_states:
        raise ValueError("--sea-states: name at least one sea state")


def spread_scale(args: Args) -> tuple[np.ndarray, int]:
    """RMS of the standardised errors per (lead, channel) over the fitting seas, and the
    number of forecasts."""
    from tqdm import tqdm

    from predictors.ar_long import load_ar_long

    model = load_ar_long(window=args.window)  # std_scale 1: the textbook spread
    z_sq, count = 0.0, 0
    keys = [(s, i) for s in args.sea_states for i in range(args.seas)]
    for s, i in tqdm(keys, desc="frigate fitting seas"):
        hist, fut, _ = sea_record("frigate", "train", s, i, args.window, args.origins)
        mean, std = model.predict_distribution(hist)
        z_sq = z_sq + (((np.asarray(fut) - mean) / std) ** 2).sum(axis=0)
        count += len(hist)
    return np.sqrt(np.asarray(z_sq) / count), count


def main(args: Args) -> dict[str, Any]:
    check_args(args)
    from assets import asset_path

    base = json.loads(asset_path("forecaster", "ar_long.json").read_text())
    scale, count = spread_scale(args)
    doc = {
        "kind": "ar_long",
        "config": {**base["config"], "window": int(args.window)},
        "std_scale": scale.round(4).tolist(),
        "chosen_by": "python -m scripts.studies.long_history_forecaster " + " ".join(sys.argv[1:]),
        "std_scale_from": (
            f"RMS of (truth - mean)/std per lead and channel over {count} forecasts on the "
            f"frigate's fitting seas (window_calibration split 'train', seeds from "
            f"{SEED0['train']}; sea states {list(args.sea_states)}, {args.seas} seas each)"
        ),
        "other_settings_from": "assets/forecaster/ar_long.json (order, ridge, refit_every)",
        "commit": provenance()["commit"],
    }
    write_text(args.out, json.dumps(doc, indent=1) + "\n")
    at = " / ".join(str(scale[k].round(3)) for k in (3, 9, 15))
    print(f"std_scale at 2 / 5 / 8 s: {at}")
    print(f"wrote {args.out}")
    return doc


if __name__ == "__main__":
    main(tyro.cli(Args))
