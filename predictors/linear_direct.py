"""Global linear direct predictors: one least-squares map from the history window to
every forecast row (the Wiener-style linear reference).

``forecast = vec(history) @ W``: the ``(window, 3)`` history, flattened row-major,
times a ``(3·window, 3·horizon)`` matrix fitted once, by least squares, on many
seas (a direct multi-step predictor: each lead has its own weights, nothing is
fed back). On a stationary Gaussian process this is the best linear predictor
from ``window`` samples of the process whose statistics the training seas
average; it cannot adapt to the sea at hand, which an AR or Kalman fit on the
history itself does.

Fitting (:func:`fit_linear_direct`) works on clean series plus the sensor's
noise *variance*: since the noise is white, zero-mean and independent of the
targets, the expected normal equations over all noise draws are
``XᵀX + diag(Σ noise variance)`` and ``XᵀY``, so the fit is the one that infinitely
many fresh noise draws would give, in one pass. Inputs are scaled per channel
for the (relative) ridge only; the stored matrix is in SI units.

Spread (:meth:`LinearDirect.predict_distribution`): the forecast error of a linear
predictor on a Gaussian sea scales with the sea's amplitude, so the 1σ is
``std_coef[k, c] · rms_c(history)``, ``std_coef`` fitted on held-out seas as
``sqrt(mean(error² / rms²))`` (calibrated z-scores).

Files: a ``.npz`` with ``weights``, ``std_coef`` and a ``meta_json`` entry
(kind, format version, dt, window, horizon and free-form provenance), read
without pickle.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import ArgumentTypeError, check_integer, check_number, describe
from predictors.base import check_history
from predictors.limits import check_file_fields, check_file_weights, check_npz_size

__all__ = [
    "LINEAR_FORMAT_VERSION",
    "LinearDirect",
    "NormalEquations",
    "fit_linear_direct",
    "load_linear_direct",
    "load_linear_irregular",
    "load_linear_ss5",
    "save_linear_direct",
    "shipped_linear_path",
]

LINEAR_FORMAT_VERSION = 1
_KIND = "ship_landing_env.linear_direct_forecaster"


def shipped_linear_path(name: str) -> Path:
    """A shipped export, ``assets/forecaster/<name>.npz``."""
    import assets

    return assets.asset_path("forecaster", f"{name}.npz")


class LinearDirect:
    """``forecast = vec(history) @ weights``, with a spread proportional to the window's RMS.

    Parameters
    ----------
    weights:
        ``(3·window, 3·horizon)``: input index ``3·row + channel`` (history rows
        oldest first), output index ``3·k + channel`` (forecast row k).
    dt, window, horizon:
        Sample interval (s), history rows, forecast rows.
    std_coef:
        ``(horizon, 3)`` positive factors of :meth:`predict_distribution` (None:
        the method raises).
    meta:
        Free-form provenance kept with the model (``meta["name"]`` names it).
    """

    def __init__(
        self,
        weights: ArrayLike,
        dt: float = 0.5,
        window: int = 40,
        horizon: int = 20,
        std_coef: ArrayLike | None = None,
        meta: dict[str, Any] | None = None,
    ) -> None:
        self.dt = check_number("dt", dt, 0.0, lo_open=True)
        self.window = check_integer("window", window, 1)
        self.horizon = check_integer("horizon", horizon, 1)
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (3 * self.window, 3 * self.horizon):
            raise ValueError(
                f"weights: expected shape ({3 * self.window}, {3 * self.horizon}) for "
                f"window={self.window}, horizon={self.horizon}, got {w.shape}"
            )
        if not np.all(np.isfinite(w)):
            raise ValueError("weights: values must be finite")
        self.weights = w
        self.std_coef: NDArray[np.float64] | None = None
        if std_coef is not None:
            c = np.asarray(std_coef, dtype=np.float64)
            if c.shape != (self.horizon, 3) or not np.all(np.isfinite(c)) or np.any(c <= 0):
                raise ValueError(
                    f"std_coef: expected ({self.horizon}, 3) finite numbers > 0, "
                    f"got shape {c.shape}"
                )
            self.std_coef = c
        self.meta = dict(meta or {})

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        h, batched = check_history(history, self.window)
        out = (h.reshape(h.shape[0], -1) @ self.weights).reshape(-1, self.horizon, 3)
        return out if batched else out[0]

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)``, each shaped like :meth:`predict`'s output (Gaussian 1σ
        of the noise-free motion, ``std_coef · rms(history)`` per channel)."""
        if self.std_coef is None:
            raise ValueError("std_coef: this model was built without one; no spread to give")
        h, batched = check_history(history, self.window)
        mean = (h.reshape(h.shape[0], -1) @ self.weights).reshape(-1, self.horizon, 3)
        rms = np.sqrt(np.mean(h * h, axis=1, keepdims=True))  # (B, 1, 3)
        std = np.maximum(self.std_coef[None] * rms, 1e-12)
        return (mean, std) if batched else (mean[0], std[0])


class NormalEquations:
    """Accumulated ``XᵀX`` and ``XᵀY`` of the window → forecast regression.

    :meth:`add` takes clean series and the per-sample noise variance of the
    sensor; :meth:`solve` returns the SI-unit weight matrix."""

    def __init__(self, window: int, horizon: int, scale: ArrayLike) -> None:
        self.window = check_integer("window", window, 1)
        self.horizon = check_integer("horizon", horizon, 1)
        s = np.asarray(scale, dtype=np.float64)
        if s.shape != (3,) or not np.all(np.isfinite(s)) or np.any(s <= 0):
            raise ValueError(f"scale: expected 3 positive channel scales, got {s!r}")
        self.scale = s
        n_in, n_out = 3 * self.window, 3 * self.horizon
        self.xtx = np.zeros((n_in, n_in))
        self.xty = np.zeros((n_in, n_out))
        self.count = 0

    def add(
        self,
        series: NDArray[np.float64],
        noise_var: NDArray[np.float64] | float = 0.0,
        stride: int = 1,
        chunk: int = 4096,
        first_target: int | None = None,
    ) -> None:
        """Add every ``stride``-th window of clean ``series`` ``(S, T, 3)``;
        ``noise_var`` (broadcast to the series) is the sensor's noise variance at
        each sample. ``first_target`` (default ``window``) is the first sample
        index a forecast may start at."""
        x = np.asarray(series, dtype=np.float64)
        if x.ndim != 3 or x.shape[-1] != 3:
            raise ValueError(f"series: expected (S, T, 3), got {x.shape}")
        nv = np.broadcast_to(np.asarray(noise_var, dtype=np.float64), x.shape)
        w, hz = self.window, self.horizon
        lo = w if first_target is None else max(w, int(first_target))
        starts = np.arange(lo, x.shape[1] - hz + 1, int(stride))
        if starts.size == 0:
            raise ValueError(f"series: {x.shape[1]} samples hold no window of {w} + {hz}")
        inv = np.tile(1.0 / self.scale, w)
        inv_out = np.tile(1.0 / self.scale, hz)
        xi = starts[:, None] - w + np.arange(w)
        yi = starts[:, None] + np.arange(hz)
        per = max(1, int(chunk) // starts.size)  # series per chunk
        for i in range(0, x.shape[0], per):
            xs, vs = x[i : i + per], nv[i : i + per]
            xb = xs[:, xi].reshape(-1, 3 * w) * inv
            yb = xs[:, yi].reshape(-1, 3 * hz) * inv_out
            self.xtx += xb.T @ xb
            self.xty += xb.T @ yb
            noise = vs[:, xi].reshape(-1, 3 * w).sum(axis=0) * inv * inv
            self.xtx[np.diag_indices_from(self.xtx)] += noise
            self.count += xb.shape[0]

    def solve(self, ridge: float = 1e-6) -> NDArray[np.float64]:
        """Weights ``(3·window, 3·horizon)`` in SI units; ``ridge`` is relative to
        the mean diagonal of the scaled ``XᵀX``."""
        lam = check_number("ridge", ridge, 0.0) * np.trace(self.xtx) / self.xtx.shape[0]
        a = self.xtx + lam * np.eye(self.xtx.shape[0])
        beta = np.linalg.solve(a, self.xty)
        inv = np.tile(1.0 / self.scale, self.window)
        out = np.tile(self.scale, self.horizon)
        return beta * inv[:, None] * out[None, :]


def fit_linear_direct(
    series: Iterable[NDArray[np.float64]],
    noise_var: Iterable[NDArray[np.float64] | float],
    window: int,
    horizon: int,
    scale: ArrayLike,
    ridge: float = 1e-6,
    stride: int = 1,
) -> NDArray[np.float64]:
    """Weights from batches of clean series ``(S, T, 3)`` and their noise
    variances (see :class:`NormalEquations`)."""
    ne = NormalEquations(window, horizon, scale)
    for x, nv in zip(series, noise_var):
        ne.add(x, nv, stride=stride)
    return ne.solve(ridge)


def save_linear_direct(path: str | Path, model: LinearDirect) -> Path:
    """Write ``model`` as a ``.npz`` (float64 weights, no pickle)."""
    meta = {
        "kind": _KIND,
        "format_version": LINEAR_FORMAT_VERSION,
        "dt": model.dt,
        "window": model.window,
        "horizon": model.horizon,
        "meta": model.meta,
    }
    arrays: dict[str, Any] = {"weights": model.weights}
    if model.std_coef is not None:
        arrays["std_coef"] = model.std_coef
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with open(p, "wb") as fh:
        np.savez_compressed(fh, meta_json=np.array(json.dumps(meta)), **arrays)
    return p


def load_linear_direct(path: str | Path) -> LinearDirect:
    """Read a file written by :func:`save_linear_direct`; ``ValueError`` naming
    ``path`` on a corrupt, truncated or mismatched file."""
    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path, got {describe(path)}")
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no linear forecaster at {p}")
    check_npz_size(p)
    try:
        with np.load(p, allow_pickle=False) as data:
            files = {k: data[k] for k in data.files}
        meta = json.loads(str(files.pop("meta_json")))
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(f"path: {p} is not a readable linear forecaster: {exc}") from exc
    if not isinstance(meta, dict):
        raise ValueError(
            f"path: {p} is not a readable linear forecaster: its metadata is no object"
        )
    if meta.get("kind") != _KIND or meta.get("format_version") != LINEAR_FORMAT_VERSION:
        raise ValueError(
            f"path: {p} holds kind {meta.get('kind')!r} version {meta.get('format_version')!r}; "
            f"expected {_KIND!r} version {LINEAR_FORMAT_VERSION}"
        )
    if "weights" not in files:
        raise ValueError(f"path: {p} has no weights entry")
    check_file_fields(p, meta)
    check_file_weights(p, files)
    try:
        return LinearDirect(
            files["weights"],
            dt=meta["dt"],
            window=meta["window"],
            horizon=meta["horizon"],
            std_coef=files.get("std_coef"),
            meta=meta.get("meta", {}),
        )
    except (KeyError, ValueError) as exc:
        raise ValueError(f"path: {p} does not match its metadata: {exc}") from exc


def load_linear_ss5(path: str | Path | None = None) -> LinearDirect:
    """The shipped global linear forecaster fitted on the LSTM's training data
    (``assets/forecaster/linear_ss5.npz``: window 40, horizon 20, dt 0.5 s)."""
    return load_linear_direct(shipped_linear_path("linear_ss5") if path is None else path)


def load_linear_irregular(path: str | Path | None = None) -> LinearDirect:
    """The shipped global linear forecaster fitted on irregular sea-state-5 seas
    (``assets/forecaster/linear_irregular.npz``; window chosen on validation seas)."""
    return load_linear_direct(shipped_linear_path("linear_irregular") if path is None else path)
