"""Fit a global linear direct forecaster (the Wiener-style linear reference) by least squares.

    python -m scripts.studies.train_linear_forecaster   # linear_ss5: the LSTM's data
    python -m scripts.studies.train_linear_forecaster --family irregular --window 120  # irregular

``--family sine`` fits on exactly the shipped LSTM's training data
(:mod:`scripts.studies.train_forecaster`): random Table-1 sea-state-5 sine seas, seeds
``TRAIN_SEED0 + i``, 90-s series at dt 0.5 s, MRU-class noise on the inputs,
noise-free targets, window 40, horizon 20; the spread is calibrated on the
LSTM's validation seas (``VAL_SEED0 + i``). ``--family irregular`` fits on
irregular seas of ``sea_state`` (seeds of :mod:`scripts.studies.irregular_data`'s
fitting range) with the data link's noise and calibrates on its validation range.

The fit takes the noise as its variance (:class:`predictors.linear_direct.NormalEquations`),
which equals training on infinitely many fresh noise draws. A few seconds on one core
(window 40); writes ``<name>.npz`` and ``<name>.json`` (command, seeds, metrics).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import json  # noqa: E402
import shlex  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import tyro  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from predictors.linear_direct import LinearDirect, NormalEquations, save_linear_direct  # noqa: E402
from scripts.studies.deck_data import (
    MRU_NOISE,
    TRAIN_SEED0,
    VAL_SEED0,
    add_noise,
    random_seas,
    sample_series,
)  # noqa: E402
from scripts.studies.irregular_data import link_noise_std, sea_seeds, sea_series  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
_DEFAULTS = {
    "sine": {"name": "linear_ss5", "n_train_seas": 8000, "n_val_seas": 400, "series_s": 90.0},
    "irregular": {
        "name": "linear_irregular",
        "n_train_seas": 600,
        "n_val_seas": 50,
        "series_s": 600.0,
    },
}
LEADS_S = (0.5, 1.0, 2.0, 5.0, 8.0)


@dataclass
class Args:
    """Fit a global linear direct deck-motion forecaster by least squares."""

    family: str = "sine"
    """training seas: "sine" (the shipped LSTM's data) or "irregular" (irregular seas)"""
    name: str = ""
    """file stem of the outputs ("" for linear_ss5 / linear_irregular)"""
    out_dir: str = str(REPO / "assets" / "forecaster")
    """where the model (.npz) and its metadata (.json) go"""
    dt: float = 0.5
    """sample interval (s)"""
    window: int = 40
    """history samples"""
    horizon: int = 20
    """forecast samples"""
    n_train_seas: int = 0
    """fitting seas (0: 8000 for sine, the LSTM's; 600 for irregular)"""
    n_val_seas: int = 0
    """calibration seas, other seeds (0: 400 for sine, the LSTM's; 50 for irregular)"""
    series_s: float = 0.0
    """length of each sampled series (s; 0: 90 for sine, the LSTM's; 600 for irregular)"""
    sea_state: int = 5
    """sea state of the irregular family"""
    ridge: float = 1e-6
    """relative ridge on the per-channel-scaled normal equations"""
    stride: int = 1
    """samples between successive fitting windows"""
    chunk_seas: int = 200
    """seas generated at a time (memory)"""


def _setting(args: Args, key: str) -> Any:
    value = getattr(args, key)
    return value if value else _DEFAULTS[args.family][key]


def _batches(args: Args, split: str) -> Any:
    """Yield ``(clean (S, T, 3), measured (S, T, 3), noise variance)`` batches."""
    n = int(round(_setting(args, "series_s") / args.dt))
    count = _setting(args, "n_train_seas" if split == "train" else "n_val_seas")
    for lo in range(0, count, args.chunk_seas):
        hi = min(count, lo + args.chunk_seas)
        if args.family == "sine":
            seed0 = TRAIN_SEED0 if split == "train" else VAL_SEED0
            _, clean = sample_series(random_seas([seed0 + i for i in range(lo, hi)]), n, args.dt)
            measured = add_noise(clean, MRU_NOISE, seed=seed0 + lo)
            var: NDArray | float = np.asarray(MRU_NOISE) ** 2
        else:
            seeds = sea_seeds(split, args.sea_state, count)[lo:hi]
            _, clean, measured = sea_series(seeds, args.sea_state, n, args.dt)
            var = link_noise_std(clean) ** 2
        yield clean, measured, var


def _seed_range(args: Args, split: str) -> list[int]:
    count = _setting(args, "n_train_seas" if split == "train" else "n_val_seas")
    if args.family == "sine":
        seed0 = TRAIN_SEED0 if split == "train" else VAL_SEED0
        return [seed0, seed0 + count - 1]
    seeds = sea_seeds(split, args.sea_state, count)
    return [seeds[0], seeds[-1]]


def main(args: Args) -> dict[str, Any]:
    """Fit, calibrate and write the forecaster; returns the metadata written."""
    if args.family not in _DEFAULTS:
        raise ValueError(f"family: expected 'sine' or 'irregular', got {args.family!r}")
    t0 = time.monotonic()
    ne: NormalEquations | None = None
    for clean, _, var in _batches(args, "train"):
        if ne is None:
            ne = NormalEquations(args.window, args.horizon, clean.reshape(-1, 3).std(axis=0))
        ne.add(clean, var, stride=args.stride)
    assert ne is not None
    weights = ne.solve(args.ridge)
    name = _setting(args, "name")
    model = LinearDirect(weights, args.dt, args.window, args.horizon, meta={"name": name})
    val = _validation(model, args)
    model.std_coef = val.pop("std_coef")
    command = (
        "python -m scripts.studies.train_linear_forecaster " + shlex.join(sys.argv[1:])
        if Path(sys.argv[0]).stem == "train_linear_forecaster"
        else f"python -m scripts.studies.train_linear_forecaster --family {args.family} "
        f"--window {args.window}"
    )
    meta = {
        "description": (
            "global linear direct forecaster (least squares, window to every lead), "
            + (
                "on the shipped LSTM's training data (random sea_state_5 sine seas, MRU noise)"
                if args.family == "sine"
                else f"on irregular sea-state-{args.sea_state} seas (data-link noise)"
            )
        ),
        "command": command,
        "args": asdict(args) | {"out_dir": Path(args.out_dir).name},
        "family": args.family,
        "dt": args.dt,
        "window": args.window,
        "horizon": args.horizon,
        "train_sea_seeds": _seed_range(args, "train"),
        "val_sea_seeds": _seed_range(args, "val"),
        "train_windows": ne.count,
        "ridge": args.ridge,
        "targets": "noise-free true future motion",
        "fit_seconds": round(time.monotonic() - t0, 1),
        "val_nrmse_by_lead_s": val["nrmse"],
        "std_coef_note": "1σ = std_coef[k, c] · rms_c(history), fitted on the validation seas",
    }
    model.meta = {"name": name, "family": args.family, "train_sea_seeds": meta["train_sea_seeds"]}
    out = Path(args.out_dir)
    save_linear_direct(out / f"{name}.npz", model)
    (out / f"{name}.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(json.dumps(meta, indent=2))
    return meta


def _validation(model: LinearDirect, args: Args) -> dict[str, Any]:
    """Spread coefficients and NRMSE per lead on the validation seas."""
    w, hz = model.window, model.horizon
    ratio, sq, count = np.zeros((hz, 3)), np.zeros((hz, 3)), 0
    s1, s2, n = np.zeros(3), np.zeros(3), 0
    for clean, measured, _ in _batches(args, "val"):
        starts = np.arange(w, clean.shape[1] - hz + 1, 4)
        hist = measured[:, starts[:, None] - w + np.arange(w)].reshape(-1, w, 3)
        fut = clean[:, starts[:, None] + np.arange(hz)].reshape(-1, hz, 3)
        err = model.predict(hist) - fut
        ratio += (err**2 / np.mean(hist * hist, axis=1, keepdims=True)).sum(axis=0)
        sq += (err**2).sum(axis=0)
        count += err.shape[0]
        flat = clean.reshape(-1, 3)
        s1, s2, n = s1 + flat.sum(0), s2 + (flat**2).sum(0), n + flat.shape[0]
    sd = np.sqrt(s2 / n - (s1 / n) ** 2)
    nrmse = np.sqrt(sq / count) / sd
    return {
        "std_coef": np.sqrt(ratio / count),
        "nrmse": {
            f"{lead:g}": nrmse[int(round(lead / args.dt)) - 1].round(4).tolist()
            for lead in LEADS_S
            if 0 < int(round(lead / args.dt)) <= hz
        },
    }


if __name__ == "__main__":
    main(tyro.cli(Args))
