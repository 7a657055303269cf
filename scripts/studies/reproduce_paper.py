"""Reproduce the paper's experiment end to end (Yu et al., composite LSTM, Figs. 2-7).

    python -m scripts.studies.reproduce_paper   # docs/paper/*.png, results.md, results/paper/

Protocol (the paper's): a Knox-class series of 2000 samples (noise-free, as in
the paper), first 70 % train, last 30 % test; one composite LSTM predicts the
next sample of all three channels from the 40 previous ones. The Knox-trained
network then predicts samples 41…2000 (1960 points) of the ``sea_state_5_paper``
series. The paper gives no sampling interval; this script uses ``dt`` (default
0.1 s, so 2000 samples are 200 s and the window is 4 s). Persistence, linear
extrapolation and an in-window AR fit are scored on exactly the same points.

Validation for early stopping: the last ``val_fraction`` of the training part
(windows whose targets lie there); the test part is never seen in training.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro
from numpy.typing import NDArray

from agents.jsontext import json_text
from predictors import AutoRegressive, Forecaster, LinearExtrapolation, Persistence
from scripts._records import results_twin
from ship_landing_env.deck import deck_model

REPO = Path(__file__).resolve().parents[2]
CHANNELS = ("heave", "pitch", "roll")
UNITS = ("m", "deg", "deg")
_TO_REPORT = np.array([1.0, 180.0 / math.pi, 180.0 / math.pi])  # SI → report units


@dataclass
class Args:
    """Reproduce the paper's one-step composite LSTM experiment."""

    dt: float = 0.1
    """sample interval (s); the paper states none"""
    n_samples: int = 2000
    """samples per series (the paper's 2000)"""
    train_fraction: float = 0.7
    """first part used for training (the paper's 70 %)"""
    val_fraction: float = 0.2
    """tail of the training part held out for early stopping"""
    window: int = 40
    """history samples (the paper's 40)"""
    hidden: int = 64
    """LSTM hidden units"""
    lr: float = 3e-3
    """Adam learning rate"""
    batch_size: int = 128
    """windows per optimiser step"""
    steps_per_epoch: int = 100
    """optimiser steps per epoch"""
    max_epochs: int = 60
    """epoch cap"""
    patience: int = 10
    """early stopping patience (epochs)"""
    max_minutes: float = 6.0
    """wall-clock cap on training"""
    ar_order: int = 8
    """AR order (2K = 8 for four sines per channel)"""
    seed: int = 0
    """torch and sampling seed"""
    threads: int = 1
    """torch CPU threads (a 64-unit LSTM over 40 steps gains nothing from more)"""
    out_dir: str = str(REPO / "docs" / "paper")
    """where figures and the table go"""
    data_dir: str = ""
    """where results.json goes ("": out_dir's twin under results/, or out_dir itself)"""
    figures: bool = True
    """write the PNG figures"""
    progress: bool = True
    """show a tqdm progress bar"""


def one_step_points(series: NDArray, first: int, last: int, window: int) -> tuple[NDArray, NDArray]:
    """Histories and truths for targets ``first … last-1`` (each from the ``window`` before)."""
    idx = np.arange(first, last)
    hist = series[idx[:, None] - window + np.arange(window)]
    return hist, series[idx]


def metrics(pred: NDArray, truth: NDArray) -> dict[str, list[float]]:
    """RMSE and MAE per channel in report units (m, deg, deg)."""
    err = (pred - truth) * _TO_REPORT
    return {
        "rmse": np.sqrt(np.mean(err**2, axis=0)).tolist(),
        "mae": np.mean(np.abs(err), axis=0).tolist(),
    }


def main(args: Args) -> dict[str, Any]:
    """Run the experiment; returns the metrics (and writes figures and table)."""
    from predictors.lstm_train import TrainConfig, to_numpy_forecaster, train_lstm

    times = np.arange(args.n_samples) * args.dt
    knox = deck_model("knox").motion(times)
    ss5 = deck_model("sea_state_5_paper").motion(times)
    n_train = int(round(args.train_fraction * args.n_samples))
    n_fit = int(round((1.0 - args.val_fraction) * n_train))
    w = args.window
    cfg = TrainConfig.from_args(args, horizon=1, layers=1, chunk=1, one_step_weight=1.0)
    train_part, val_part = knox[None, :n_fit], knox[None, n_fit - w : n_train]
    net, info = train_lstm(train_part, train_part, val_part, val_part, cfg)
    lstm = to_numpy_forecaster(net, info["mean"], info["std"], info["config"], dtype=np.float64)
    kw: dict[str, Any] = {"dt": args.dt, "window": w, "horizon": 1}
    baselines: dict[str, Forecaster] = {
        "persistence": Persistence(**kw),
        "linear extrapolation": LinearExtrapolation(**kw),
        f"AR({args.ar_order})": AutoRegressive(order=args.ar_order, **kw),
    }
    sets = {
        "knox train": one_step_points(knox, w, n_train, w),
        "knox test": one_step_points(knox, n_train, args.n_samples, w),
        "sea_state_5_paper": one_step_points(ss5, w, args.n_samples, w),
    }
    preds: dict[str, dict[str, NDArray]] = {}
    results: dict[str, Any] = {"args": asdict(args), "epochs": info["epochs"], "sets": {}}
    for set_name, (hist, truth) in sets.items():
        preds[set_name] = {"LSTM (one-step head)": lstm.predict_one_step(hist)}
        for name, f in baselines.items():
            preds[set_name][name] = f.predict(hist)[:, 0]
        results["sets"][set_name] = {name: metrics(p, truth) for name, p in preds[set_name].items()}
        results["sets"][set_name]["n_points"] = int(truth.shape[0])
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.md").write_text(to_markdown(results))
    data = Path(args.data_dir) if args.data_dir else results_twin(out)
    data.mkdir(parents=True, exist_ok=True)
    (data / "results.json").write_text(json_text(results))
    if args.figures:
        from scripts.studies.paper_figures import write_figures

        write_figures(out, times, knox, ss5, n_train, w, sets, preds)
    print(to_markdown(results))
    return results


def to_markdown(res: dict[str, Any]) -> str:
    a = res["args"]
    lines = [
        "# Paper reproduction: one-step composite LSTM vs linear baselines",
        "",
        f"dt = {a['dt']} s (the paper gives none), {a['n_samples']} samples, window "
        f"{a['window']} ({a['window'] * a['dt']:g} s), noise-free series as in the paper; "
        f"LSTM hidden {a['hidden']}, trained {res['epochs']} epochs on the first "
        f"{a['train_fraction']:.0%} of the Knox series. Units: heave m, pitch and roll deg. "
        "Command: `python -m scripts.studies.reproduce_paper`.",
        "",
    ]
    for set_name, rows in res["sets"].items():
        lines += [
            f"## {set_name} ({rows['n_points']} points)",
            "",
            "| predictor | RMSE heave | RMSE pitch | RMSE roll "
            "| MAE heave | MAE pitch | MAE roll |",
            "|---|---|---|---|---|---|---|",
        ]
        for name, m in rows.items():
            if name == "n_points":
                continue
            cells = [f"{v:.2e}" for v in m["rmse"] + m["mae"]]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    main(tyro.cli(Args))
