"""The export file of the LSTM forecaster: one ``.npz`` holding the torch-layout
weights, the per-channel normalisation fitted on training data, and the model config
as JSON (:func:`save_export`, :func:`load_export`; :func:`check_config` validates a
config). :class:`predictors.lstm.LSTMForecaster` runs what :func:`load_export` reads.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from predictors._validation import check_integer, check_number
from predictors.limits import check_file_fields, check_file_weights, check_npz_size
from predictors.lstm_context import context_size

__all__ = [
    "CONFIG_KEYS",
    "CONTEXT_KEYS",
    "EXPORT_FORMAT_VERSION",
    "OPTIONAL_KEYS",
    "check_config",
    "load_export",
    "save_export",
]

EXPORT_FORMAT_VERSION = 1
_KIND = "ship_landing_env.lstm_forecaster"
CONFIG_KEYS = ("dt", "window", "horizon", "hidden", "layers", "chunk")
OPTIONAL_KEYS = {"scale_window": False, "skip": False, "gaussian": False}
CONTEXT_KEYS = {"context": 0, "bands": 32, "embed": 64, "experts": 1}
"""Integer keys of the long-history context (``context`` = 0: none)."""


def _expected_shapes(cfg: dict[str, Any]) -> dict[str, tuple[int, ...]]:
    h, n_in = cfg["hidden"], 3 * cfg["chunk"]
    shapes: dict[str, tuple[int, ...]] = {"mean": (3,), "std": (3,)}
    for layer in range(cfg["layers"]):
        shapes[f"w_ih_l{layer}"] = (4 * h, n_in if layer == 0 else h)
        shapes[f"w_hh_l{layer}"] = (4 * h, h)
        shapes[f"b_ih_l{layer}"] = (4 * h,)
        shapes[f"b_hh_l{layer}"] = (4 * h,)
    e = cfg["embed"] if cfg.get("context") else 0
    shapes["head_multi_w"] = (3 * cfg["horizon"], h + e)
    shapes["head_multi_b"] = (3 * cfg["horizon"],)
    shapes["head_one_w"] = (3, h)
    shapes["head_one_b"] = (3,)
    experts = cfg.get("experts", 1) if e else 1
    if cfg.get("skip"):
        shapes["head_skip_w"] = (3 * cfg["horizon"] * experts, 3 * cfg["window"])
        if experts > 1:
            shapes["ctx_gate_w"], shapes["ctx_gate_b"] = (experts, e), (experts,)
    if cfg.get("gaussian"):
        shapes["head_logstd_w"] = (3 * cfg["horizon"], h + e)
        shapes["head_logstd_b"] = (3 * cfg["horizon"],)
    if e:
        shapes["ctx_w"], shapes["ctx_b"] = (e, context_size(cfg["bands"])), (e,)
        for part in ("h", "c"):
            shapes[f"ctx_{part}_w"] = (cfg["layers"] * h, e)
            shapes[f"ctx_{part}_b"] = (cfg["layers"] * h,)
    return shapes


def check_config(cfg: dict[str, Any]) -> dict[str, Any]:
    """Validate a model config dict; raise ``ValueError`` naming the bad key."""
    for key in CONFIG_KEYS:
        if key not in cfg:
            raise ValueError(f"config: missing key {key!r} (need {', '.join(CONFIG_KEYS)})")
    out = {**OPTIONAL_KEYS, **cfg}
    for key in OPTIONAL_KEYS:
        if not isinstance(out[key], (bool, np.bool_)):
            raise ValueError(f"config.{key}: must be true or false, got {out[key]!r}")
        out[key] = bool(out[key])
    out["dt"] = check_number("config.dt", cfg["dt"], 0.0, lo_open=True)
    for key in ("window", "horizon", "hidden", "layers", "chunk"):
        out[key] = check_integer(f"config.{key}", cfg[key], 1)
    if out["window"] % out["chunk"]:
        raise ValueError(f"config.chunk: must divide window={out['window']}, got {out['chunk']}")
    if int(cfg.get("context", 0) or 0):
        out["context"] = check_integer("config.context", cfg["context"], out["window"])
        out["bands"] = check_integer("config.bands", cfg.get("bands", 32), 2)
        out["embed"] = check_integer("config.embed", cfg.get("embed", 64), 1)
        out["experts"] = check_integer("config.experts", cfg.get("experts", 1), 1)
        if out["experts"] > 1 and not out["skip"]:
            raise ValueError(f"config.experts: {out['experts']} highways need skip=true")
    else:  # no context: the keys are left out, so older exports read unchanged
        for key in CONTEXT_KEYS:
            out.pop(key, None)
    return out


def save_export(path: str | Path, arrays: dict[str, NDArray], config: dict[str, Any]) -> Path:
    """Write a torch-free export (``.npz``): weights, normalisation and config."""
    cfg = check_config(config)
    shapes = _expected_shapes(cfg)
    for key, shape in shapes.items():
        if key not in arrays or tuple(np.shape(arrays[key])) != shape:
            got = None if key not in arrays else np.shape(arrays[key])
            raise ValueError(f"arrays.{key}: expected shape {shape}, got {got}")
    meta = {"kind": _KIND, "format_version": EXPORT_FORMAT_VERSION, "config": cfg}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    payload: dict[str, Any] = {k: np.asarray(arrays[k], dtype=np.float32) for k in shapes}
    with open(p, "wb") as fh:
        np.savez_compressed(fh, meta_json=np.array(json.dumps(meta)), **payload)
    return p


def load_export(path: str | Path) -> tuple[dict[str, NDArray[np.float64]], dict[str, Any]]:
    """Read and validate an export; ``ValueError`` on a corrupt, truncated or mismatched file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no LSTM export at {p}")
    check_npz_size(p)
    try:
        with np.load(p, allow_pickle=False) as data:
            files = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(
            f"path: {p} is not a readable LSTM export (corrupt or truncated): {exc}"
        ) from exc
    if "meta_json" not in files:
        raise ValueError(f"path: {p} has no meta_json entry; not an LSTM export")
    try:
        meta = json.loads(str(files.pop("meta_json")))
    except json.JSONDecodeError as exc:
        raise ValueError(f"path: {p} has unreadable metadata: {exc}") from exc
    if not isinstance(meta, dict) or not isinstance(meta.get("config", {}), dict):
        raise ValueError(f"path: {p} has unreadable metadata: not a JSON object")
    if meta.get("kind") != _KIND:
        raise ValueError(f"path: {p} holds kind {meta.get('kind')!r}, expected {_KIND!r}")
    if meta.get("format_version") != EXPORT_FORMAT_VERSION:
        raise ValueError(
            f"path: {p} has format_version {meta.get('format_version')!r}; this code reads "
            f"{EXPORT_FORMAT_VERSION}"
        )
    check_file_fields(p, meta.get("config", {}), "config.")
    try:
        cfg = check_config(meta.get("config", {}))
    except ValueError as exc:
        raise ValueError(f"path: {p}: {exc}") from None
    for key, shape in _expected_shapes(cfg).items():
        if key not in files or files[key].shape != shape:
            got = None if key not in files else files[key].shape
            raise ValueError(f"path: {p} entry {key!r} has shape {got}, config expects {shape}")
    check_file_weights(p, files)
    arrays = {k: v.astype(np.float64) for k, v in files.items()}
    if not all(np.all(np.isfinite(v)) for v in arrays.values()) or np.any(arrays["std"] <= 0):
        raise ValueError(f"path: {p} holds non-finite weights or a non-positive std")
    return arrays, cfg
