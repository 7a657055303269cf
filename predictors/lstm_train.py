"""Training the composite LSTM (torch). Import this module only to train:
``predictors`` and the numpy runtime (:mod:`predictors.lstm`) import no torch.

One network predicts all three channels [heave, pitch, roll] (the paper's
composite LSTM). It has two heads on the last hidden state: a one-step head
(the paper's protocol) and a direct multi-horizon head that emits all
``horizon`` rows in one pass (no feeding back of its own outputs).

Data are whole series ``(S, T, 3)``, one per sea realisation: ``inputs`` are
what the sensor saw, ``targets`` the motion to learn (for example the
noise-free truth). Training windows are drawn at random offsets inside the
training series; validation uses other series (split by realisation), so no
window straddles the split. Optionally fresh sensor noise is added to the
inputs of every batch (``input_noise_std``).

The network is :class:`~predictors.lstm_net.LSTMNet`, its checkpoint and export
files are written by :mod:`predictors.lstm_checkpoint`; both are importable from
here too.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn
from tqdm.auto import tqdm

from predictors.lstm_checkpoint import (
    CHECKPOINT_FORMAT_VERSION,
    export_numpy,
    load_checkpoint,
    save_checkpoint,
    to_numpy_forecaster,
)
from predictors.lstm_export import check_config
from predictors.lstm_net import LSTMNet

__all__ = [
    "CHECKPOINT_FORMAT_VERSION",
    "LSTMNet",
    "TrainConfig",
    "calibrate_spread",
    "export_numpy",
    "fit_normalisation",
    "load_checkpoint",
    "save_checkpoint",
    "series_windows",
    "to_numpy_forecaster",
    "train_lstm",
]


@dataclass
class TrainConfig:
    """Model and optimisation settings (model keys match :data:`predictors.lstm.CONFIG_KEYS`)."""

    dt: float = 0.5
    window: int = 40
    horizon: int = 20
    hidden: int = 64
    layers: int = 1
    chunk: int = 4
    scale_window: bool = False
    skip: bool = False
    gaussian: bool = False
    context: int = 0
    bands: int = 32
    embed: int = 64
    experts: int = 1
    lr: float = 3e-3
    batch_size: int = 256
    steps_per_epoch: int = 200
    max_epochs: int = 100
    patience: int = 10
    one_step_weight: float = 0.1
    schedule: str = "plateau"
    input_noise_std: tuple[float, float, float] = (0.0, 0.0, 0.0)
    input_noise_fraction: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_minutes: float = 14.0
    seed: int = 0
    threads: int = 2
    progress: bool = True
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_args(cls, args: Any, **overrides: Any) -> TrainConfig:
        """The fields of ``args`` (a script's argument dataclass) that name
        settings here, then ``overrides``; every other setting keeps its default."""
        names = {f.name for f in fields(cls)} - {"extra"}
        return cls(**{n: getattr(args, n) for n in names if hasattr(args, n)} | overrides)

    def model_config(self) -> dict[str, Any]:
        keys = (
            "dt", "window", "horizon", "hidden", "layers", "chunk", "scale_window", "skip",
            "gaussian", "context", "bands", "embed", "experts",
        )  # fmt: skip
        return check_config({k: getattr(self, k) for k in keys})

    @property
    def history(self) -> int:
        """Rows of history per forecast: the long context, or else the window."""
        return max(self.window, self.context)


def fit_normalisation(inputs: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-channel mean and std over training inputs ``(..., 3)``."""
    x = np.asarray(inputs, dtype=np.float64).reshape(-1, 3)
    mean, std = x.mean(axis=0), x.std(axis=0)
    if not np.all(np.isfinite(std)) or np.any(std <= 0):
        raise ValueError(f"inputs: every channel needs a positive finite std, got {std}")
    return mean, std


def _check_series(name: str, x: NDArray, need: int) -> NDArray[np.float32]:
    a = np.asarray(x, dtype=np.float32)
    if a.ndim != 3 or a.shape[-1] != 3 or a.shape[1] < need:
        raise ValueError(f"{name}: expected (series, T >= {need}, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: values must be finite")
    return a


def series_windows(
    inputs: NDArray, targets: NDArray, window: int, horizon: int, stride: int
) -> tuple[NDArray, NDArray]:
    """All windows (every ``stride`` samples) of a set of series."""
    starts = np.arange(0, inputs.shape[1] - window - horizon + 1, stride)
    xi = starts[:, None] + np.arange(window)
    yi = starts[:, None] + window + np.arange(horizon)
    x = inputs[:, xi].reshape(-1, window, 3)
    y = targets[:, yi].reshape(-1, horizon, 3)
    return x, y


def _loss(
    net: LSTMNet, x: torch.Tensor, y: torch.Tensor, w1: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Training loss and the multi-horizon MSE.

    Without a spread head: MSE in normalised units (the first release's loss).
    With one (``gaussian``): the errors are measured in per-window units (divided by
    the window's RMS, so a calm sea weighs as much as a rough one), and the Gaussian
    negative log-likelihood of the spread head is added with the mean *detached*: the
    mean is trained by MSE alone and the spread learns how large its errors are."""
    multi, one, log_std, r = net.forward_full(x)
    if log_std is None:
        mse_multi = torch.mean((multi - y) ** 2)
        mse_one = torch.mean((one - y[:, 0]) ** 2)
        return mse_multi + w1 * mse_one, mse_multi
    err = (multi - y) / r
    mse_multi = torch.mean(err**2)
    mse_one = torch.mean(((one - y[:, 0]) / r[:, 0]) ** 2)
    z = err.detach() * torch.exp(-log_std)
    nll = torch.mean(log_std + 0.5 * z**2)
    return mse_multi + w1 * mse_one + 0.1 * nll, mse_multi


def train_lstm(
    train_inputs: NDArray,
    train_targets: NDArray,
    val_inputs: NDArray,
    val_targets: NDArray,
    cfg: TrainConfig,
) -> tuple[LSTMNet, dict[str, Any]]:
    """Train with Adam and early stopping on validation MSE.

    ``schedule="plateau"`` halves the learning rate when validation stalls;
    ``"cosine"`` anneals it to zero over ``max_epochs`` (per optimiser step).

    Returns the best network (by validation) and a record with the
    normalisation, per-epoch losses, epochs run and wall time.
    """
    model_cfg = cfg.model_config()
    hist = cfg.history
    need = hist + cfg.horizon
    xtr, ytr = (
        _check_series("train_inputs", train_inputs, need),
        _check_series("train_targets", train_targets, need),
    )
    xva, yva = (
        _check_series("val_inputs", val_inputs, need),
        _check_series("val_targets", val_targets, need),
    )
    if xtr.shape != ytr.shape or xva.shape != yva.shape:
        raise ValueError("inputs/targets: must have the same shapes")
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.threads)
    rng = np.random.default_rng(cfg.seed)
    mean, std = fit_normalisation(xtr)
    noise = np.asarray(cfg.input_noise_std, dtype=np.float32)
    noise_frac = np.asarray(cfg.input_noise_fraction, dtype=np.float32)
    norm = lambda a: ((a - mean) / std).astype(np.float32)  # noqa: E731
    vx, vy = series_windows(xva, yva, hist, cfg.horizon, stride=max(1, cfg.chunk))
    vx_t, vy_t = torch.from_numpy(norm(vx)), torch.from_numpy(norm(vy))
    net = LSTMNet.from_config(model_cfg)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    if cfg.schedule not in ("plateau", "cosine"):
        raise ValueError(f"schedule: expected 'plateau' or 'cosine', got {cfg.schedule!r}")
    cosine = cfg.schedule == "cosine"
    sched: Any = (
        torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=cfg.max_epochs * cfg.steps_per_epoch)
        if cosine
        else torch.optim.lr_scheduler.ReduceLROnPlateau(opt, factor=0.5, patience=3)
    )
    best, best_state, bad, record = math.inf, copy.deepcopy(net.state_dict()), 0, []
    t0 = time.monotonic()
    n_series, n_start = xtr.shape[0], xtr.shape[1] - need + 1
    bar = tqdm(range(cfg.max_epochs), desc="train lstm", disable=not cfg.progress)
    for epoch in bar:
        net.train()
        tr_loss = 0.0
        for _ in range(cfg.steps_per_epoch):
            si = rng.integers(0, n_series, cfg.batch_size)
            st = rng.integers(0, n_start, cfg.batch_size)[:, None]
            xb = xtr[si[:, None], st + np.arange(hist)]
            yb = ytr[si[:, None], st + hist + np.arange(cfg.horizon)]
            if np.any(noise) or np.any(noise_frac):
                sd = np.maximum(noise, noise_frac * np.abs(xb)) if np.any(noise_frac) else noise
                xb = xb + rng.normal(size=xb.shape).astype(np.float32) * sd
            loss, _ = _loss(
                net, torch.from_numpy(norm(xb)), torch.from_numpy(norm(yb)), cfg.one_step_weight
            )
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(net.parameters(), 1.0)
            opt.step()
            if cosine:
                sched.step()
            tr_loss += float(loss.detach()) / cfg.steps_per_epoch
        val = _evaluate(net, vx_t, vy_t)
        if not cosine:
            sched.step(val)
        record.append({"epoch": epoch, "train_loss": tr_loss, "val_mse": val})
        bar.set_postfix(train=f"{tr_loss:.4f}", val=f"{val:.4f}")
        if val < best - 1e-6:
            best, best_state, bad = val, copy.deepcopy(net.state_dict()), 0
        else:
            bad += 1
        minutes = (time.monotonic() - t0) / 60.0
        if bad >= cfg.patience or minutes >= cfg.max_minutes:
            break
    net.load_state_dict(best_state)
    net.eval()
    info = {
        "mean": mean,
        "std": std,
        "best_val_mse": best,
        "epochs": len(record),
        "history": record,
        "train_seconds": time.monotonic() - t0,
        "config": model_cfg,
        "train_config": {k: v for k, v in asdict(cfg).items() if k != "extra"},
    }
    return net, info


@torch.no_grad()
def _evaluate(net: LSTMNet, x: torch.Tensor, y: torch.Tensor, batch: int = 4096) -> float:
    net.eval()
    total = 0.0
    for i in range(0, x.shape[0], batch):
        multi, _, log_std, r = net.forward_full(x[i : i + batch])
        err = multi - y[i : i + batch]
        if log_std is not None:  # the loss's own units (per-window)
            err = err / r
        total += float(torch.sum(err**2))
    return total / float(y.numel())


@torch.no_grad()
def calibrate_spread(
    net: LSTMNet, inputs: NDArray, targets: NDArray, mean: NDArray, std: NDArray
) -> NDArray[np.float64]:
    """Scale the spread head so that z = error / std has unit variance per lead and channel.

    ``inputs`` ``(N, window, 3)`` and ``targets`` ``(N, horizon, 3)`` are held-out
    windows in physical units (validation seas, never the reporting ones). The
    factors ``(horizon, 3)`` are folded into the head's bias (log-space) and returned."""
    if net.head_logstd is None:
        raise ValueError("net: has no spread head (train with gaussian=True)")
    net.eval()
    xn = torch.from_numpy(((inputs - mean) / std).astype(np.float32))
    yn = torch.from_numpy(((targets - mean) / std).astype(np.float32))
    z2 = torch.zeros((net.horizon, 3), dtype=torch.float64)
    for i in range(0, xn.shape[0], 4096):
        multi, _, log_std, r = net.forward_full(xn[i : i + 4096])
        assert log_std is not None
        z = (multi - yn[i : i + 4096]) / (r * torch.exp(log_std))
        z2 += torch.sum(z.double() ** 2, dim=0)
    factor = torch.sqrt(z2 / xn.shape[0])
    net.head_logstd.bias.add_(torch.log(factor).reshape(-1).float())
    return factor.numpy()
