"""Files of a trained composite LSTM: the torch checkpoint (:func:`save_checkpoint`,
:func:`load_checkpoint`: weights, normalisation, model config and format version) and
the torch-free export that :class:`predictors.lstm.LSTMForecaster` reads
(:func:`export_numpy`, or :func:`to_numpy_forecaster` without a file).

Import this module only to train: it imports torch.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray

from predictors.lstm import LSTMForecaster
from predictors.lstm_export import check_config, save_export
from predictors.lstm_net import LSTMNet

__all__ = [
    "CHECKPOINT_FORMAT_VERSION",
    "export_numpy",
    "load_checkpoint",
    "save_checkpoint",
    "to_numpy_forecaster",
]

CHECKPOINT_FORMAT_VERSION = 1
_KIND = "ship_landing_env.lstm_checkpoint"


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
