"""Train the landing forecaster: the multi-horizon composite LSTM on random sea-state-5 seas.

    python -m scripts.studies.train_forecaster  # the shipped weights: 450 epochs, ≈ 12 min, 2 cores

Data: ``n_train_seas`` random Table-1 seas (seeds ``TRAIN_SEED0 + i``) and
``n_val_seas`` validation seas (seeds ``VAL_SEED0 + i``; split by sea
realisation), each sampled every ``dt`` for ``series_s`` seconds. Inputs carry
MRU-class sensor noise (fresh noise every training batch; fixed seeded noise on
validation); targets are the **noise-free** true future motion, which is what a
landing decision needs. Writes a torch checkpoint, the torch-free export
(``.npz``) and a JSON metadata file with the command, seeds and metrics.
"""

from __future__ import annotations

import json
import shlex
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from scripts.studies.deck_data import (
    MRU_NOISE,
    TRAIN_SEED0,
    VAL_SEED0,
    add_noise,
    random_seas,
    sample_series,
)

REPO = Path(__file__).resolve().parents[2]


@dataclass
class Args:
    """Train the multi-horizon LSTM deck-motion forecaster.

    The default patience never triggers: the cosine schedule runs to its end and the
    best epoch is kept."""

    out_dir: str = str(REPO / "assets" / "forecaster")
    """where the export (.npz), metadata (.json) and checkpoint (.pt) go"""
    name: str = "lstm_ss5"
    """file stem of the outputs"""
    save_checkpoint: bool = False
    """also write the torch checkpoint (<name>.pt; not shipped)"""
    n_train_seas: int = 8000
    """random sea-state-5 seas for training"""
    n_val_seas: int = 400
    """random sea-state-5 seas for validation (other seeds)"""
    series_s: float = 90.0
    """length of each sampled series (s)"""
    dt: float = 0.5
    """sample interval (s)"""
    window: int = 40
    """history samples per forecast"""
    horizon: int = 20
    """forecast samples (direct multi-horizon head)"""
    hidden: int = 64
    """LSTM hidden units"""
    layers: int = 1
    """stacked LSTM layers"""
    chunk: int = 4
    """samples per LSTM input step (40 / 4 = 10 recurrent steps)"""
    scale_window: bool = True
    """divide each window by its own RMS per channel (amplitude-invariant network)"""
    skip: bool = True
    """add a linear window-to-forecast map beside the LSTM head"""
    noise: bool = True
    """MRU-class sensor noise on the inputs"""
    lr: float = 3e-3
    """Adam learning rate"""
    schedule: str = "cosine"
    """learning-rate schedule: "plateau" (halve on stalls) or "cosine" (to 0 over max_epochs)"""
    batch_size: int = 256
    """windows per optimiser step"""
    steps_per_epoch: int = 250
    """optimiser steps per epoch"""
    max_epochs: int = 450
    """epoch cap"""
    patience: int = 1000
    """early stopping: epochs without validation improvement (1000 never triggers)"""
    max_minutes: float = 14.0
    """wall-clock cap on the training loop"""
    seed: int = 0
    """torch and batch-sampling seed"""
    threads: int = 2
    """torch CPU threads"""
    progress: bool = True
    """show a tqdm progress bar"""


def make_data(args: Args) -> dict[str, Any]:
    """Sampled training and validation series (inputs noisy, targets true)."""
    n = int(round(args.series_s / args.dt))
    train_seeds = [TRAIN_SEED0 + i for i in range(args.n_train_seas)]
    val_seeds = [VAL_SEED0 + i for i in range(args.n_val_seas)]
    _, train = sample_series(random_seas(train_seeds), n, args.dt)
    _, val = sample_series(random_seas(val_seeds), n, args.dt)
    noise = MRU_NOISE if args.noise else (0.0, 0.0, 0.0)
    return {
        "train_targets": train,
        # training inputs get fresh noise per batch inside the trainer
        "train_inputs": train,
        "val_inputs": add_noise(val, noise, seed=VAL_SEED0) if args.noise else val,
        "val_targets": val,
        "noise": noise,
        "train_seeds": [train_seeds[0], train_seeds[-1]],
        "val_seeds": [val_seeds[0], val_seeds[-1]],
    }


def main(args: Args) -> dict[str, Any]:
    """Train, export and describe the forecaster; returns the metadata written."""
    from predictors.lstm_train import TrainConfig, export_numpy, save_checkpoint, train_lstm

    data = make_data(args)
    cfg = TrainConfig.from_args(args, input_noise_std=tuple(data["noise"]))
    net, info = train_lstm(
        data["train_inputs"], data["train_targets"], data["val_inputs"], data["val_targets"], cfg
    )
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    export = export_numpy(net, info["mean"], info["std"], info["config"], out / f"{args.name}.npz")
    if args.save_checkpoint:
        save_checkpoint(
            out / f"{args.name}.pt",
            net,
            info["mean"],
            info["std"],
            info["config"],
            {"best_val_mse": info["best_val_mse"]},
        )
    val_nrmse = _val_nrmse(export, data, args)
    meta = {
        "description": "multi-horizon composite LSTM, random sea_state_5 seas, MRU noise on inputs",
        "command": "python -m scripts.studies.train_forecaster " + shlex.join(sys.argv[1:])
        if Path(sys.argv[0]).stem == "train_forecaster"
        else "python -m scripts.studies.train_forecaster",
        "args": asdict(args) | {"out_dir": str(Path(args.out_dir).name)},
        "model": info["config"],
        "normalisation": {"mean": info["mean"].tolist(), "std": info["std"].tolist()},
        "targets": "noise-free true future motion",
        "input_noise_std": list(data["noise"]),
        "train_sea_seeds": data["train_seeds"],
        "val_sea_seeds": data["val_seeds"],
        "epochs": info["epochs"],
        "train_seconds": round(info["train_seconds"], 1),
        "best_val_mse_normalised": info["best_val_mse"],
        "val_nrmse_by_lead_s": val_nrmse,
    }
    (out / f"{args.name}.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(json.dumps(meta, indent=2))
    return meta


def _val_nrmse(export: Path, data: dict[str, Any], args: Args) -> dict[str, list[float]]:
    """Validation NRMSE per channel at a few lead times, with the numpy runtime."""
    from predictors.lstm import load_lstm

    f = load_lstm(export)
    x, y = data["val_inputs"], data["val_targets"]
    starts = np.arange(0, x.shape[1] - args.window - args.horizon + 1, 8)
    xi = starts[:, None] + np.arange(args.window)
    yi = starts[:, None] + args.window + np.arange(args.horizon)
    pred = f.predict(x[:, xi].reshape(-1, args.window, 3))
    truth = y[:, yi].reshape(-1, args.horizon, 3)
    sd = y.reshape(-1, 3).std(axis=0)
    out = {}
    for lead in (0.5, 1.0, 2.0, 5.0, 8.0):
        k = int(round(lead / args.dt)) - 1
        if 0 <= k < args.horizon:
            rmse = np.sqrt(np.mean((pred[:, k] - truth[:, k]) ** 2, axis=0))
            out[f"{lead:g}"] = [round(float(v), 4) for v in rmse / sd]
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
