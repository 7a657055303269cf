"""AR fitted on long history, with a forecast spread.

The ship's motion sensor runs continuously, so an AR model need not be fitted on
a 20-s window: :class:`LongAutoRegressive` is :class:`~predictors.baselines.AutoRegressive`
(the same least-squares covariance-method fit, the same relative ridge, the same
recursive forecast) made fast for windows of hundreds of rows, plus
:meth:`~LongAutoRegressive.predict_distribution`.

Fit cost: the normal equations of the covariance-method fit (Box, Jenkins &
Reinsel, *Time Series Analysis*, ch. 7) need the Gram matrix
``G[a, b] = Σ_{t<m} x_{t+a} x_{t+b}`` (``a, b = 0…p``, ``m = n − p`` rows) of the
window's lagged rows. It is almost Toeplitz: each entry is the lag-``|b − a|``
correlation of the first ``m`` samples with the series (one ``np.correlate``
per channel), minus the products that slide out at the window's head and plus
those that slide in at its tail, ``Σ_{t<min(a,b)} (x_{m+t} x_{m+t+d} − x_t x_{t+d})``
— a cumulative sum over ``p`` rows. That is ``O(n p + p²)`` per channel instead
of the ``O(n p²)`` product (the same sums, so the same matrix to rounding). At
the validated 600 rows and order 96 that took about 0.6× the time of one batched
BLAS product of the lagged rows, and a whole forecast with its spread
(the solve, the residual variance from the solved system, and the recursion
as one matrix product per lead) about 0.6× the former code's.

Spread: the textbook AR forecast-error variance (Box, Jenkins & Reinsel, ch. 5),
``var_k = σ² Σ_{j<k} ψ_j²`` with ψ the impulse response of the fitted recursion and
σ² the window's own one-step residual variance, times a per-lead and per-channel
factor ``std_scale`` (chosen on validation seas: the formula ignores the
coefficients' own error and that the targets are the noise-free motion).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import check_number
from predictors.base import check_history
from predictors.baselines import AutoRegressive

__all__ = ["LongAutoRegressive", "check_std_scale", "load_ar_long", "load_choice"]


def check_std_scale(value: ArrayLike | float, horizon: int) -> NDArray[np.float64]:
    """``std_scale`` as a ``(horizon, 3)`` array of positive finite factors (a
    number, 3 per-channel numbers or a ``(horizon, 3)`` array); ``ValueError``
    naming the field otherwise."""
    if isinstance(value, (bool, np.bool_, str)):
        raise ValueError(f"std_scale: must be a positive number or array, got {value!r}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"std_scale: must be a positive number or array, got {value!r}") from exc
    if a.ndim == 0:
        check_number("std_scale", float(a), 0.0, lo_open=True)
    if a.shape not in ((), (3,), (horizon, 3)):
        raise ValueError(
            f"std_scale: expected a number, 3 numbers or shape ({horizon}, 3), got {a.shape}"
        )
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError("std_scale: every factor must be a finite number > 0")
    return np.broadcast_to(a, (horizon, 3)).copy()


class LongAutoRegressive(AutoRegressive):
    """AR(p) fitted on each (long) history window, per channel, run recursively.

    The model and fit are those of :class:`~predictors.baselines.AutoRegressive`
    (coefficients agree to rounding); only the cost differs. ``std_scale``
    multiplies the textbook forecast spread (see the module docstring) in
    :meth:`predict_distribution`.
    """

    def __init__(
        self,
        dt: float = 0.5,
        window: int = 240,
        horizon: int = 20,
        order: int = 32,
        ridge: float = 1e-8,
        std_scale: ArrayLike | float = 1.0,
    ) -> None:
        super().__init__(dt=dt, window=window, horizon=horizon, order=order, ridge=ridge)
        self.std_scale = check_std_scale(std_scale, self.horizon)
        p = self.order
        # where XᵀX, Xᵀy in the reversed lag order [lag 1 … lag p] sit in G: entry
        # (u, v) is G[a, a + d] with a = p − 1 − max(u, v), d = |u − v|; Xᵀy[v] is
        # G[p − 1 − v, p]. Flat indices into the (p + 1, p + 1) correction table [a, d].
        u, v = np.meshgrid(np.arange(p), np.arange(p), indexing="ij")
        a, d = (p - 1 - np.maximum(u, v)).ravel(), np.abs(u - v).ravel()
        self._lag_xtx, self._cell_xtx = d, a * (p + 1) + d
        self._lag_xty = np.arange(1, p + 1)
        self._cell_xty = (p - 1 - np.arange(p)) * (p + 1) + self._lag_xty

    def _normal_equations(
        self, series: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``XᵀX (S, p, p)``, ``Xᵀy (S, p)`` and ``yᵀy (S,)`` of the window's AR regression."""
        p = self.order
        s, n = series.shape
        m = n - p
        # G[a, a + d] = first[d] + cum[a, d] (module docstring): first[d] = Σ_{t<m} x_t x_{t+d}
        first = np.empty((s, p + 1))
        for k in range(s):
            first[k] = np.correlate(series[k], series[k, :m], "valid")
        padded = np.zeros((s, n + p))  # zeros past the end: products there are never used
        padded[:, :n] = series
        windows = np.lib.stride_tricks.sliding_window_view
        head = windows(padded[:, : 2 * p], p + 1, axis=1)  # head[t, d] = x_{t+d}, t < p
        tail = windows(padded[:, m : m + 2 * p], p + 1, axis=1)  # x_{m+t+d}
        slide = tail * tail[:, :, :1]
        slide -= head * head[:, :, :1]
        cum = np.zeros((s, p + 1, p + 1))
        np.cumsum(slide, axis=1, out=cum[:, 1:])
        flat = cum.reshape(s, -1)
        xtx = np.take(first, self._lag_xtx, axis=1) + np.take(flat, self._cell_xtx, axis=1)
        xty = np.take(first, self._lag_xty, axis=1) + np.take(flat, self._cell_xty, axis=1)
        return xtx.reshape(s, p, p), xty, first[:, 0] + flat[:, p * (p + 1)]

    def _solve(
        self, series: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Coefficients ``(S, p)`` and one-step residual variances ``(S,)``."""
        p = self.order
        reg, xty, yty = self._normal_equations(series)  # XᵀX, a new array: regularised in place
        diag = reg.reshape(reg.shape[0], -1)[:, :: p + 1]
        lam = self.ridge * diag.sum(axis=1) / p + 1e-300
        diag += lam[:, None]
        coef = np.linalg.solve(reg, xty[..., None])[..., 0].astype(np.float64, copy=False)
        # rss = yᵀy − 2 aᵀXᵀy + aᵀXᵀX a, and (XᵀX + λI) a = Xᵀy gives aᵀXᵀX a = aᵀXᵀy − λ|a|²
        rss = yty - np.einsum("sp,sp->s", coef, xty) - lam * np.einsum("sp,sp->s", coef, coef)
        var = np.maximum(rss, 0.0) / (series.shape[1] - p)
        return coef, var

    def fit_coefficients(self, series: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``(S, p)`` for series ``(S, window)``; ``a[:, 0]`` weighs the newest lag."""
        return self._solve(series)[0]

    def _run(
        self, history: ArrayLike, spread: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, bool]:
        h, batched = check_history(history, self.window)
        b = h.shape[0]
        series = h.transpose(0, 2, 1).reshape(b * 3, self.window)
        coef, var = self._solve(series)
        p, hz = self.order, self.horizon
        # One buffer per series, oldest first: the last p samples, then the forecasts;
        # with the spread, a second row runs the same recursion on an impulse (ψ₀ = 1
        # at p − 1, zeros before), so its entries p − 1 … are ψ₀, ψ₁, … Each step is
        # then one product of the reversed coefficients with the last p entries.
        rows = 2 if spread else 1
        buf = np.zeros((b * 3, rows, p + hz))
        buf[:, 0, :p] = series[:, -p:]
        if spread:
            buf[:, 1, p - 1] = 1.0
        back = np.ascontiguousarray(coef[:, ::-1])[:, :, None]  # (S, p, 1): oldest lag first
        for k in range(hz):
            buf[:, :, p + k] = np.matmul(buf[:, :, k : k + p], back)[..., 0]
        mean = buf[:, 0, p:].reshape(b, 3, hz).transpose(0, 2, 1)
        if not spread:
            return mean, None, batched
        psi = buf[:, 1, p - 1 : p - 1 + hz]
        psi_sq = np.cumsum(psi * psi, axis=1)
        std = np.sqrt(var[:, None] * psi_sq).reshape(b, 3, hz).transpose(0, 2, 1)
        return mean, std * self.std_scale, batched

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        mean, _, batched = self._run(history, spread=False)
        return mean if batched else mean[0]

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)``, each shaped like :meth:`predict`'s output; ``std`` is the
        1σ of the noise-free motion about ``mean`` (Gaussian)."""
        mean, std, batched = self._run(history, spread=True)
        assert std is not None
        std = np.maximum(std, 1e-12)
        return (mean, std) if batched else (mean[0], std[0])


_STRUCTURE = ("dt", "window", "horizon", "order", "ridge")


def _read_config(path: Any, kind: str) -> dict[str, Any]:
    """The ``config`` and ``std_scale`` of a validated-choice file (JSON)."""
    import json
    import os
    from pathlib import Path

    from predictors._validation import ArgumentTypeError, describe

    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no {kind} choice file at {p}")
    try:
        data = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"path: {p} is not a readable JSON choice file: {exc}") from exc
    if not isinstance(data, dict) or data.get("kind") != kind or "config" not in data:
        raise ValueError(f"path: {p} is not a {kind!r} choice file (kind and config needed)")
    return data


def load_choice(
    kind: str, default_file: str, path: Any, overrides: dict[str, Any], structure: tuple[str, ...]
) -> dict[str, Any]:
    """Keyword arguments of a forecaster from its validated-choice file, then
    ``overrides`` (entries that are None are ignored). The file's calibrated
    ``std_scale`` applies only when no entry of ``structure`` is overridden (the
    calibration belongs to the validated model), unless ``std_scale`` is given."""
    if path is None:
        import assets

        path = assets.asset_path("forecaster", default_file)
    data = _read_config(path, kind)
    given = {k: v for k, v in overrides.items() if v is not None}
    kwargs: dict[str, Any] = dict(data["config"]) | given
    if "std_scale" not in given:
        same = not any(k in given for k in structure)
        kwargs["std_scale"] = data.get("std_scale", 1.0) if same else 1.0
    return kwargs


def load_ar_long(
    dt: float | None = None,
    window: int | None = None,
    horizon: int | None = None,
    order: int | None = None,
    ridge: float | None = None,
    std_scale: ArrayLike | float | None = None,
    path: Any = None,
) -> LongAutoRegressive:
    """The validated long-history AR (``assets/forecaster/ar_long.json``, written by
    ``python -m scripts.forecast_validation``); keywords override the file's choices."""
    over = {"dt": dt, "window": window, "horizon": horizon, "order": order, "ridge": ridge}
    kwargs = load_choice(
        "ar_long", "ar_long.json", path, over | {"std_scale": std_scale}, _STRUCTURE
    )
    return LongAutoRegressive(**kwargs)
