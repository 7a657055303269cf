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
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn
from tqdm.auto import tqdm

from predictors.lstm import (
    _SCALE_EPS,
    LSTMForecaster,
    check_config,
    context_features,
    context_filterbank,
    context_size,
    save_export,
)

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
    "train_lstm",
]

CHECKPOINT_FORMAT_VERSION = 1
_KIND = "ship_landing_env.lstm_checkpoint"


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


class LSTMNet(nn.Module):
    """Composite LSTM on normalised inputs ``(B, window, 3)`` → heads in normalised units.

    With ``context`` the input is ``(B, context, 3)``: the whole of it is summarised
    (:meth:`context_features`) into an embedding that sets the initial state, feeds
    the heads and (``experts`` > 1) weights a mixture of linear highways; the LSTM
    and the highways read its newest ``window`` rows."""

    def __init__(
        self,
        window: int,
        horizon: int,
        hidden: int,
        layers: int,
        chunk: int,
        scale_window: bool = False,
        skip: bool = False,
        gaussian: bool = False,
        context: int = 0,
        bands: int = 32,
        embed: int = 64,
        experts: int = 1,
        dt: float = 0.5,
    ) -> None:
        super().__init__()
        if window % chunk:
            raise ValueError(f"chunk: must divide window={window}, got {chunk}")
        self.window, self.horizon, self.chunk = window, horizon, chunk
        self.scale_window = scale_window
        self.context, self.layers, self.hidden = context, layers, hidden
        e = embed if context else 0
        self.lstm = nn.LSTM(3 * chunk, hidden, num_layers=layers, batch_first=True)
        self.head_multi = nn.Linear(hidden + e, 3 * horizon)
        self.head_one = nn.Linear(hidden, 3)
        self.experts = experts if (context and skip) else 1
        self.head_skip = (
            nn.Linear(3 * window, 3 * horizon * self.experts, bias=False) if skip else None
        )
        if self.head_skip is not None:
            nn.init.zeros_(self.head_skip.weight)
            if self.experts > 1:  # small distinct starts, so the experts can part
                nn.init.normal_(self.head_skip.weight, 0.0, 1e-3)
        self.head_logstd = nn.Linear(hidden + e, 3 * horizon) if gaussian else None
        self.ctx: nn.Linear | None = None
        if context:
            self._filterbank = tuple(
                v.astype(np.float32) for v in context_filterbank(context, dt, bands)
            )
            self.ctx = nn.Linear(context_size(bands), e)
            self.ctx_h = nn.Linear(e, layers * hidden)
            self.ctx_c = nn.Linear(e, layers * hidden)
            if self.experts > 1:
                self.ctx_gate = nn.Linear(e, self.experts)

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> LSTMNet:
        c = check_config(cfg)
        keys = (
            "window", "horizon", "hidden", "layers", "chunk", "scale_window", "skip", "gaussian",
        )  # fmt: skip
        extra = {k: c[k] for k in ("context", "bands", "embed", "experts") if k in c}
        return cls(**{k: c[k] for k in keys}, **extra, dt=c["dt"])

    def context_features(self, x: torch.Tensor) -> torch.Tensor:
        """The numpy runtime's :func:`predictors.lstm.context_features` of ``x``: the
        summary is an input, with no gradient, so both sides share one definition."""
        taper, weights = self._filterbank
        xn = x.detach().cpu().numpy().astype(np.float32, copy=False)
        return torch.from_numpy(context_features(xn, taper, weights, self.window))

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return ``(multi (B, horizon, 3), one_step (B, 3))``."""
        multi, one, _, _ = self.forward_full(x)
        return multi, one

    def forward_full(
        self, x: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor]:
        """``(multi, one_step, log_std or None, r)``: ``log_std`` (B, horizon, 3) in
        per-window units (add ``log r`` for normalised units); ``r`` (B, 1, 3) is the
        per-window RMS (ones without ``scale_window``)."""
        b = x.shape[0]
        r, state, e = None, None, None
        if self.ctx is not None:
            e = torch.tanh(self.ctx(self.context_features(x)))
            shape = (b, self.layers, self.hidden)
            h0 = torch.tanh(self.ctx_h(e)).reshape(shape).transpose(0, 1).contiguous()
            c0 = self.ctx_c(e).reshape(shape).transpose(0, 1).contiguous()
            state = (h0, c0)
            x = x[:, -self.window :]
        if self.scale_window:
            r = torch.sqrt(torch.mean(x * x, dim=1, keepdim=True) + _SCALE_EPS)
            x = x / r
        seq = x.reshape(b, self.window // self.chunk, 3 * self.chunk)
        out, _ = self.lstm(seq, state)
        last = out[:, -1]
        feat = last if e is None else torch.cat([last, e], dim=1)
        multi = self.head_multi(feat)
        if self.head_skip is not None:
            lin = self.head_skip(x.reshape(b, -1))
            if self.experts > 1:  # a mixture of linear highways, weighted by the context
                gate = torch.softmax(self.ctx_gate(e), dim=1)
                lin = torch.einsum("bm,bmk->bk", gate, lin.reshape(b, self.experts, -1))
            multi = multi + lin
        multi, one = multi.reshape(b, self.horizon, 3), self.head_one(last)
        log_std = None
        if self.head_logstd is not None:
            log_std = self.head_logstd(feat).reshape(b, self.horizon, 3)
        if r is not None:
            multi, one = multi * r, one * r[:, 0]
        else:
            r = torch.ones((b, 1, 3), dtype=x.dtype)
        return multi, one, log_std, r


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


def _arrays(net: LSTMNet, mean: NDArray, std: NDArray) -> dict[str, NDArray]:
    sd = {k: v.detach().cpu().numpy() for k, v in net.state_dict().items()}
    out: dict[str, NDArray] = {"mean": np.asarray(mean), "std": np.asarray(std)}
    names = {"w_ih": "weight_ih", "w_hh": "weight_hh", "b_ih": "bias_ih", "b_hh": "bias_hh"}
    for layer in range(net.lstm.num_layers):
        for ours, theirs in names.items():
            out[f"{ours}_l{layer}"] = sd[f"lstm.{theirs}_l{layer}"]
    out["head_multi_w"], out["head_multi_b"] = sd["head_multi.weight"], sd["head_multi.bias"]
    out["head_one_w"], out["head_one_b"] = sd["head_one.weight"], sd["head_one.bias"]
    if net.head_skip is not None:
        out["head_skip_w"] = sd["head_skip.weight"]
    if net.head_logstd is not None:
        out["head_logstd_w"], out["head_logstd_b"] = (
            sd["head_logstd.weight"],
            sd["head_logstd.bias"],
        )
    if net.ctx is not None:
        for name in ("ctx", "ctx_h", "ctx_c") + (("ctx_gate",) if net.experts > 1 else ()):
            out[f"{name}_w"], out[f"{name}_b"] = sd[f"{name}.weight"], sd[f"{name}.bias"]
    return out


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


def export_numpy(
    net: LSTMNet, mean: NDArray, std: NDArray, config: dict[str, Any], path: str | Path
) -> Path:
    """Write the torch-free export read by :class:`predictors.lstm.LSTMForecaster`."""
    return save_export(path, _arrays(net, mean, std), config)


def to_numpy_forecaster(
    net: LSTMNet, mean: NDArray, std: NDArray, config: dict[str, Any], dtype: Any = np.float32
) -> LSTMForecaster:
    """The numpy runtime of a trained net, without a file round trip."""
    return LSTMForecaster(_arrays(net, mean, std), config, dtype=dtype)


def save_checkpoint(
    path: str | Path,
    net: LSTMNet,
    mean: NDArray,
    std: NDArray,
    config: dict[str, Any],
    metrics: dict[str, float] | None = None,
) -> Path:
    """One file: weights, normalisation, model config and format version."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    torch.save(
        {
            "kind": _KIND,
            "format_version": CHECKPOINT_FORMAT_VERSION,
            "config": check_config(config),
            "state_dict": net.state_dict(),
            "mean": torch.as_tensor(np.asarray(mean, dtype=np.float64)),
            "std": torch.as_tensor(np.asarray(std, dtype=np.float64)),
            "metrics": dict(metrics or {}),
        },
        p,
    )
    return p


def load_checkpoint(path: str | Path) -> tuple[LSTMNet, NDArray, NDArray, dict[str, Any]]:
    """Load with ``weights_only=True``; ``ValueError`` on corrupt, truncated or mismatched files.

    Returns ``(net, mean, std, config)``.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no checkpoint at {p}")
    try:
        ck = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for damaged files
        raise ValueError(
            f"path: {p} is not a readable checkpoint (corrupt or truncated): {exc}"
        ) from exc
    if not isinstance(ck, dict) or ck.get("kind") != _KIND:
        raise ValueError(f"path: {p} is not an LSTM forecaster checkpoint")
    if ck.get("format_version") != CHECKPOINT_FORMAT_VERSION:
        raise ValueError(
            f"path: {p} has format_version {ck.get('format_version')!r}; this code reads "
            f"{CHECKPOINT_FORMAT_VERSION}"
        )
    try:
        cfg = check_config(ck["config"])
        net = LSTMNet.from_config(cfg)
        net.load_state_dict(ck["state_dict"], strict=True)
        mean, std = ck["mean"].numpy(), ck["std"].numpy()
    except (KeyError, RuntimeError, AttributeError, TypeError) as exc:
        raise ValueError(f"path: {p} does not match its config: {exc}") from exc
    if mean.shape != (3,) or std.shape != (3,):
        raise ValueError(f"path: {p} normalisation must be 3 means and 3 stds")
    net.eval()
    return net, mean, std, cfg
