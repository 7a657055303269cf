"""Train the LSTM for real seas: sine and irregular seas of sea states 3–7, with a spread head.

    python -m scripts.studies.train_sea_forecaster    # the shipped lstm_sea: ≈ 20 min on one core
    python -m scripts.studies.train_sea_forecaster --window 40 --chunk 4 --name try20 \\
        --out-dir /tmp/x

The first release's ``lstm`` (``scripts.studies.train_forecaster``, the paper's model) saw
only 20 s of the paper's sine seas. This one is the same composite LSTM
(per-window RMS scaling, a linear highway beside the recurrent head) trained on
what the ``-v1`` ids produce:

* **seas:** irregular seas (JONSWAP × the frigate's RAOs, heading 0–180°, speed
  0–20 kn) of every sea state in ``sea_states``, ``n_irregular`` fitting seas per
  state (seeds of ``scripts.studies.irregular_data``'s ``"train"`` range), plus
  ``n_sine`` random Table-1 sine seas (seeds ``TRAIN_SEED0 + i``);
* **sensor:** the data link's MRU noise, fresh every batch (heave
  ``max(5 cm, 5 % of |h|)``, pitch and roll 0.02°). The link's 0.1 s latency
  does not change a history (rows are stamped at their sample times; the env
  accounts for the age), so it is not simulated here;
* **targets:** the noise-free future motion, 1 to ``horizon`` samples ahead;
* **spread:** a Gaussian head (``gaussian``) trained by the negative log-likelihood
  on the detached mean, then scaled per lead and channel on validation windows so
  that z = error / std has unit variance (:func:`predictors.lstm_train.calibrate_spread`).

Validation (early stopping and calibration) uses the ``"val"`` seeds of every sea
state and ``VAL_SEED0 + i`` sine seas, never the reporting seas of
``scripts.studies.forecast_benchmark``. The history length (``window`` × ``dt``) is chosen
on validation seas from candidates trained by this script with equal budgets
(``docs/forecasters/lstm_sea_history/``, where the commands are).

Writes ``<name>.npz`` (the torch-free export), ``<name>.json`` (command, seeds,
data, validation NRMSE per sea state and the spread factors).
"""

from __future__ import annotations

import json
import shlex
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import tyro

from scripts.studies.deck_data import TRAIN_SEED0, VAL_SEED0, random_seas, sample_series
from scripts.studies.irregular_data import (
    LINK_HEAVE_FRACTION,
    LINK_NOISE,
    link_noise_std,
    sea_seeds,
    sea_series,
)

REPO = Path(__file__).resolve().parents[2]


@dataclass
class Args:
    """Train the composite LSTM with a spread head on sine and irregular seas."""

    out_dir: str = str(REPO / "assets" / "forecaster")
    """where the export (.npz) and metadata (.json) go"""
    name: str = "lstm_sea"
    """file stem of the outputs"""
    data: Literal["v1", "ship"] = "v1"
    """v1: irregular (JONSWAP x frigate) and sine seas; ship: the v2 ship sea, hulls and spectra"""
    ships: tuple[str, ...] = ("frigate", "destroyer")
    """data ship: hull classes of the fitting seas (training families only)"""
    n_ship: int = 240
    """data ship: fitting seas per hull class and sea state"""
    val_sea_states: tuple[int, ...] = (4, 5, 6)
    """data ship: sea states of the validation seas (window_calibration's val split)"""
    sea_states: tuple[int, ...] = (3, 4, 5, 6, 7)
    """irregular sea states trained on"""
    n_irregular: int = 1000
    """irregular fitting seas per sea state"""
    n_sine: int = 1000
    """random Table-1 sine seas"""
    n_val: int = 40
    """validation seas per sea state (and sine validation seas)"""
    series_s: float = 600.0
    """length of each sampled series (s)"""
    dt: float = 0.5
    """sample interval (s)"""
    window: int = 120
    """history samples per forecast (120 = 60 s)"""
    horizon: int = 20
    """forecast samples (direct multi-horizon head)"""
    hidden: int = 64
    """LSTM hidden units"""
    chunk: int = 12
    """samples per LSTM input step (window / chunk recurrent steps)"""
    context: int = 0
    """long-history samples summarised into the LSTM's initial state (0: none)"""
    bands: int = 32
    """spectral bands per channel of the context summary"""
    embed: int = 64
    """width of the context embedding"""
    experts: int = 1
    """linear highways mixed by the context (1: one fixed highway)"""
    lr: float = 3e-3
    """Adam learning rate"""
    batch_size: int = 256
    """windows per optimiser step"""
    steps_per_epoch: int = 250
    """optimiser steps per epoch"""
    max_epochs: int = 360
    """epochs of the cosine schedule"""
    max_minutes: float = 28.0
    """wall-clock cap on the training loop"""
    seed: int = 0
    """torch and batch-sampling seed"""
    threads: int = 1
    """torch CPU threads (the shipped weights: 1)"""
    progress: bool = True
    """show a tqdm progress bar"""


def _measure(truth: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng([int(seed), 11])
    return truth + rng.standard_normal(truth.shape) * link_noise_std(truth)


def make_ship_data(args: Args) -> dict[str, Any]:
    """Fitting seas of the v2 ship sea (hulls and spectra drawn, ``ship_data``) and the
    training families' validation seas of ``window_calibration``."""
    from scripts.studies.ship_data import fit_series, validation_series

    n = int(round(args.series_s / args.dt))
    train, records = fit_series(
        args.ships, args.sea_states, args.n_ship, n, args.dt, progress=args.progress
    )
    groups = validation_series(args.ships, args.val_sea_states, args.n_val, n, args.dt)
    return {
        "train": train,
        "val_inputs": np.concatenate([g[0] for g in groups.values()]),
        "val_targets": np.concatenate([g[1] for g in groups.values()]),
        "val_groups": groups,
        "records": records,
    }


def make_data(args: Args) -> dict[str, Any]:
    """True training series and noisy validation series, sine and irregular."""
    if args.data == "ship":
        return make_ship_data(args)
    n = int(round(args.series_s / args.dt))
    train: list[np.ndarray] = []
    val_groups: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for state in args.sea_states:
        _, truth, _ = sea_series(sea_seeds("train", state, args.n_irregular), state, n, args.dt)
        train.append(truth)
        _, vt, vm = sea_series(sea_seeds("val", state, args.n_val), state, n, args.dt)
        val_groups[f"irregular sea state {state}"] = (vm, vt)
    _, sine = sample_series(random_seas([TRAIN_SEED0 + i for i in range(args.n_sine)]), n, args.dt)
    train.append(sine)
    _, sv = sample_series(random_seas([VAL_SEED0 + i for i in range(args.n_val)]), n, args.dt)
    val_groups["sine (Table 1)"] = (_measure(sv, VAL_SEED0), sv)
    val_in = np.concatenate([g[0] for g in val_groups.values()])
    val_tg = np.concatenate([g[1] for g in val_groups.values()])
    return {
        "train": np.concatenate(train),
        "val_inputs": val_in,
        "val_targets": val_tg,
        "val_groups": val_groups,
    }


def val_report(f: Any, groups: dict[str, tuple], args: Args) -> dict[str, Any]:
    """Validation NRMSE per group at 2, 5, 8 s and the 90 % coverage at 5 s."""
    from predictors.lstm_train import series_windows

    out: dict[str, Any] = {}
    for name, (x, y) in groups.items():
        xw, yw = series_windows(x, y, f.window, f.horizon, 8)
        mean, sd = f.predict_distribution(xw)
        chan_sd = y.reshape(-1, 3).std(axis=0)
        row: dict[str, Any] = {}
        for lead in (2.0, 5.0, 8.0):
            k = int(round(lead / args.dt)) - 1
            rmse = np.sqrt(np.mean((mean[:, k] - yw[:, k]) ** 2, axis=0))
            row[f"nrmse_{lead:g}s"] = [round(float(v), 4) for v in rmse / chan_sd]
        k5 = int(round(5.0 / args.dt)) - 1
        inside = np.abs(yw[:, k5] - mean[:, k5]) <= 1.6448536269514722 * sd[:, k5]
        row["coverage90_5s"] = [round(float(v), 3) for v in inside.mean(axis=0)]
        row["criterion"] = round(
            float(np.mean([np.mean(row[f"nrmse_{s}s"]) for s in ("2", "5", "8")])), 4
        )
        out[name] = row
    return out


def _description(args: Args) -> str:
    if args.data == "ship":
        return (
            "composite LSTM with a Gaussian spread head, trained on the v2 ship sea of hulls "
            f"{list(args.ships)} in sea states {list(args.sea_states)}, the spectrum drawn per "
            "sea (Torsethaugen wind sea + swell, or JONSWAP without swell of gamma 1-5), "
            "data-link MRU noise on inputs"
        )
    return (
        "composite LSTM with a Gaussian spread head, trained on irregular seas of sea "
        f"states {list(args.sea_states)} and Table-1 sine seas, data-link MRU noise on inputs"
    )


def _ship_seeds(data: dict[str, Any]) -> dict[str, Any]:
    recs = data["records"]
    swell = sum(1 for r in recs if r["swell"])
    return {
        "first_last": [recs[0]["seed"], recs[-1]["seed"]],
        "seas": len(recs),
        "with_swell": swell,
        "gamma_range_drawn": [
            round(min(r["gamma"] for r in recs if not r["swell"]), 3),
            round(max(r["gamma"] for r in recs if not r["swell"]), 3),
        ],
    }


def main(args: Args) -> dict[str, Any]:
    """Train, calibrate, export and describe the forecaster; returns the metadata written."""
    from predictors.lstm import LSTMForecaster
    from predictors.lstm_train import (
        TrainConfig,
        calibrate_spread,
        export_numpy,
        series_windows,
        train_lstm,
    )

    if args.window % args.chunk:
        raise ValueError(f"chunk: must divide window={args.window}, got {args.chunk}")
    if args.context and args.context < args.window:
        raise ValueError(f"context: must be 0 or >= window={args.window}, got {args.context}")
    data = make_data(args)
    cfg = TrainConfig.from_args(
        args,
        layers=1,
        scale_window=True,
        skip=True,
        gaussian=True,
        schedule="cosine",
        patience=10_000,
        input_noise_std=LINK_NOISE,
        input_noise_fraction=(LINK_HEAVE_FRACTION, 0.0, 0.0),
    )
    net, info = train_lstm(
        data["train"], data["train"], data["val_inputs"], data["val_targets"], cfg
    )
    # calibrate the spread on validation windows (the same seas early stopping saw)
    hist = max(args.window, args.context)
    xw, yw = series_windows(data["val_inputs"], data["val_targets"], hist, args.horizon, 4)
    factor = calibrate_spread(net, xw, yw, info["mean"], info["std"])
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    export = export_numpy(net, info["mean"], info["std"], info["config"], out / f"{args.name}.npz")
    f = LSTMForecaster.from_file(export)
    report = val_report(f, data["val_groups"], args)
    meta = {
        "description": _description(args),
        "command": "python -m scripts.studies.train_sea_forecaster " + shlex.join(sys.argv[1:])
        if Path(sys.argv[0]).stem == "train_sea_forecaster"
        else "python -m scripts.studies.train_sea_forecaster",
        "args": asdict(args) | {"out_dir": str(Path(args.out_dir).name)},
        "model": info["config"],
        "history_s": max(args.window, args.context) * args.dt,
        "normalisation": {"mean": info["mean"].tolist(), "std": info["std"].tolist()},
        "targets": "noise-free true future motion",
        "train_seeds": _ship_seeds(data)
        if args.data == "ship"
        else {
            **{
                f"irregular_ss{s}": [sea_seeds("train", s, args.n_irregular)[i] for i in (0, -1)]
                for s in args.sea_states
            },
            "sine": [TRAIN_SEED0, TRAIN_SEED0 + args.n_sine - 1],
        },  # fmt: skip
        "val_seeds": "window_calibration val split"
        if args.data == "ship"
        else {
            **{
                f"irregular_ss{s}": [sea_seeds("val", s, args.n_val)[i] for i in (0, -1)]
                for s in args.sea_states
            },
            "sine": [VAL_SEED0, VAL_SEED0 + args.n_val - 1],
        },  # fmt: skip
        "epochs": info["epochs"],
        "train_seconds": round(info["train_seconds"], 1),
        "best_val_mse_per_window_units": info["best_val_mse"],
        "spread_factor_range": [round(float(factor.min()), 3), round(float(factor.max()), 3)],
        "validation": report,
    }
    (out / f"{args.name}.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(json.dumps(meta["validation"], indent=2))
    return meta


if __name__ == "__main__":
    main(tyro.cli(Args))
