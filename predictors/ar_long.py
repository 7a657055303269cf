"""AR fitted on long history, with a forecast spread.

The ship's motion sensor runs continuously, so an AR model need not be fitted on
a 20-s window: :class:`LongAutoRegressive` is :class:`~predictors.baselines.AutoRegressive`
(the same least-squares covariance-method fit, the same relative ridge, the same
recursive forecast) made fast for windows of hundreds of rows, plus
:meth:`~LongAutoRegressive.predict_distribution`.

Fit cost: the normal equations of the covariance-method fit (Box, Jenkins &
Reinsel, *Time Series Analysis*, ch. 7) come from the Gram matrix
``G[a, b] = Σ_{t<m} x_{t+a} x_{t+b}`` (``a, b = 0…p``, ``m = n − p`` rows) of the
window's lagged rows ``[x_t … x_{t+p}]``, oldest first: ``XᵀX = G[:p, :p]``,
``Xᵀy = G[:p, p]``, ``yᵀy = G[p, p]``. ``G`` is almost Toeplitz: along each
diagonal, ``G[a + 1, b + 1] − G[a, b] = x_{m+a} x_{m+b} − x_a x_b`` (the product that
slides in at the window's tail minus the one that slides out at its head). So its
first row is one ``np.correlate`` per channel and each diagonal a cumulative sum over
``p`` rows: ``O(n p + p²)`` per channel instead of the ``O(n p²)`` product (the same
sums, so the same matrix to rounding).

The env calls a forecaster with each window the last one moved on by one sample.
Then ``G_new[a, b] = G_old[a + 1, b + 1]`` for ``a, b < p``, and only the last row
and column are new (one ``np.correlate`` per channel), so a batch-1 call keeps its
window's ``G`` and updates it when the next window is the same one moved on by
one. Each entry is still a sum computed once, not a running total, so nothing
drifts: the forecasts are those of a fresh fit to about 1e-9 relative (the fit's
conditioning, with the validated ridge, amplifies the rounding). What is left is
the solve (LU, ``O(p³)``) and the recursion.

Refit interval: a 300-s fit barely changes in a few samples, so with
``refit_every = k`` a batch-1 call refits only on every k-th of such successive
windows and in between forecasts from the new window with the newest fit (chosen
on validation seas by ``python -m scripts.studies.refresh_validation``: every k up to 32
scored within 0.2 % of k = 1). A fit is kept as its k-step forecast weights and
its spread, so a call between refits is one product of the newest ``p`` samples
with those weights.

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

from predictors._validation import check_integer, check_number
from predictors.base import check_history
from predictors.baselines import AutoRegressive
from predictors.limits import check_file_fields, check_file_weights

__all__ = [
    "LongAutoRegressive",
    "check_std_scale",
    "load_ar_long",
    "load_ar_long_20min",
    "load_choice",
]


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
    :meth:`predict_distribution`. A batch-1 call keeps its window's Gram matrix and
    updates it when the next call's window is that one moved on by one sample
    (module docstring); any other window is fitted from scratch. With
    ``refit_every = k``, such successive batch-1 windows are refitted only every k
    calls, and the calls in between forecast with the newest fit (so a forecast
    depends on the calls before it). Batches are always fitted afresh. The caches
    are never modified in place, and they are dropped when the instance is pickled.
    """

    def __init__(
        self,
        dt: float = 0.5,
        window: int = 240,
        horizon: int = 20,
        order: int = 32,
        ridge: float = 1e-8,
        std_scale: ArrayLike | float = 1.0,
        refit_every: int = 1,
    ) -> None:
        super().__init__(dt=dt, window=window, horizon=horizon, order=order, ridge=ridge)
        self.std_scale = check_std_scale(std_scale, self.horizon)
        self.refit_every = check_integer("refit_every", refit_every, 1)
        # batch-1 caches (see _gram_of_one and _model_of_one): the last fitted window
        # and its Gram matrices; the last call's window; the fit in use and its age
        self._last: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._prev: NDArray[np.float64] | None = None
        self._model: tuple[int, NDArray[np.float64], NDArray[np.float64]] | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_last"] = state["_prev"] = state["_model"] = None  # caches, not the model
        return state

    def _gram(self, series: NDArray[np.float64]) -> NDArray[np.float64]:
        """``G (S, p + 1, p + 1)``, ``G[a, b] = Σ_{t<m} x_{t+a} x_{t+b}``: the Gram
        matrix of the lagged rows ``[x_t … x_{t+p}]`` (``m = n − p`` rows), oldest first.

        Built along its diagonals (module docstring): ``skew[d, a] = G[a, a + d]`` is
        ``first[d]`` plus a cumulative sum over ``t < a`` of the products that slide
        in at the window's tail minus those that slide out at its head. ``skew`` sits
        after ``p²`` zeros, so one strided view of the buffer reads it as the upper
        triangle of ``G`` (and zeros below), and adding that view's transpose gives ``G``.
        """
        p = self.order
        s, n = series.shape
        q, m = p + 1, n - p
        x = np.zeros((s, n + p))  # zeros past the end: products there are never read
        f8 = x.itemsize
        x[:, :n] = series
        rs = x.strides[0]
        head = np.ndarray((s, q, p), np.float64, x, 0, (rs, f8, f8))  # [d, t] = x_{t+d}
        tail = np.ndarray((s, q, p), np.float64, x, m * f8, (rs, f8, f8))  # x_{m+t+d}
        slide = tail * x[:, None, m:n]
        slide -= head * x[:, None, :p]
        buf = np.zeros((s, p * p + q * q))
        skew = buf[:, p * p :].reshape(s, q, q)
        np.cumsum(slide, axis=2, out=skew[:, :, 1:])
        for k in range(s):
            skew[k, :, 0] = np.correlate(series[k], series[k, :m], "valid")
        skew[:, :, 1:] += skew[:, :, :1]
        skew[:, 0] *= 0.5  # the diagonal, counted twice below (exact in binary)
        upper = np.ndarray(
            (s, q, q), np.float64, buf, p * p * f8, (buf.strides[0], (1 - q) * f8, q * f8)
        )
        return upper + upper.transpose(0, 2, 1)

    def _gram_of_one(self, series: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`_gram` for one history's 3 series, updated from the previous call's
        when the window has moved on by one sample (as the env calls it).

        When the new window is the last one moved on by one sample,
        ``G_new[a, b] = G_old[a + 1, b + 1]`` for ``a, b < p`` (the same sums), and only
        the last row and column are new: one ``np.correlate`` per channel. Every
        entry is still a sum computed once, never a running total, so nothing drifts.
        """
        last = self._last
        gram: NDArray[np.float64]
        if last is not None and last[0].shape == series.shape:
            old, g_old = last
            if np.array_equal(series, old):
                return g_old
            if np.array_equal(series[:, :-1], old[:, 1:]):
                p = self.order
                gram = np.empty_like(g_old)
                gram[:, :p, :p] = g_old[:, 1:, 1:]
                for k in range(series.shape[0]):
                    gram[k, :, p] = np.correlate(series[k], series[k, p:], "valid")
                gram[:, p, :p] = gram[:, :p, p]
                self._last = (series.copy(), gram)
                return gram
        gram = self._gram(series)
        self._last = (series.copy(), gram)
        return gram

    def _solve(
        self, series: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Coefficients ``(S, p)`` (``[:, 0]`` weighs the newest lag) and one-step
        residual variances ``(S,)``."""
        p = self.order
        series = np.ascontiguousarray(series, dtype=np.float64)
        gram = self._gram_of_one(series) if series.shape[0] == 3 else self._gram(series)
        reg = gram[:, :p, :p].copy()  # XᵀX, oldest lag first
        xty, yty = gram[:, :p, p], gram[:, p, p]
        diag = reg.reshape(reg.shape[0], -1)[:, :: p + 1]
        lam = self.ridge * diag.sum(axis=1) / p + 1e-300
        diag += lam[:, None]
        coef = np.linalg.solve(reg, xty[..., None])[..., 0].astype(np.float64, copy=False)
        # rss = yᵀy − 2 aᵀXᵀy + aᵀXᵀX a, and (XᵀX + λI) a = Xᵀy gives aᵀXᵀX a = aᵀXᵀy − λ|a|²
        rss = yty - np.einsum("sp,sp->s", coef, xty) - lam * np.einsum("sp,sp->s", coef, coef)
        var = np.maximum(rss, 0.0) / (series.shape[1] - p)
        return coef[:, ::-1], var

    def fit_coefficients(self, series: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``(S, p)`` for series ``(S, window)``; ``a[:, 0]`` weighs the newest lag."""
        return self._solve(series)[0]

    def _forecast_model(
        self, series: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Fit ``series (S, window)``; return the forecast weights ``(S, horizon, p)``
        (lead ``k`` is ``weights[:, k] @`` the newest ``p`` samples, newest first) and
        the textbook spread ``(S, horizon)`` before ``std_scale``.

        The recursion ``x̂_{t+k} = Σ_j a_j x̂_{t+k−j}`` is linear in the newest ``p``
        samples: lead ``k``'s weight on ``x_{t−j}`` is ``c⁽ᵏ⁾_j = Σ_{m=1…k} ψ_{k−m}
        a_{j+m}`` (Box, Jenkins & Reinsel, ch. 5), where ψ is the impulse response of
        the recursion (``a_i = 0`` past ``p``). As matrices, ``C = L_ψ H``, with ``L_ψ``
        the lower-triangular Toeplitz matrix of ψ and ``H[k, j] = a_{j+k+1}`` (a Hankel
        view of the coefficients). ``L_ψ`` is the inverse of ``I − L_a``, the
        recursion's own lower-triangular Toeplitz matrix, and its first column is ψ.
        """
        coef, var = self._solve(series)
        s, p, hz = coef.shape[0], self.order, self.horizon
        f8 = 8  # float64 strides of the views below (np.ndarray: no Python-level views)
        lower = np.zeros((s, 2 * hz - 1))  # [hz − 1 + d] = a_d (1-based lags, zero for d ≤ 0)
        n = min(p, hz - 1)
        lower[:, hz : hz + n] = coef[:, :n]
        toeplitz = np.ndarray(  # [k, c] = lower[hz − 1 + k − c] = a_{k−c}
            (s, hz, hz), np.float64, lower, (hz - 1) * f8, (lower.strides[0], f8, -f8)
        )
        padded = np.zeros((s, p + hz))
        padded[:, :p] = coef
        hankel = np.ndarray(  # [k, j] = padded[k + j] = a_{j+k+1}
            (s, hz, p), np.float64, padded, 0, (padded.strides[0], f8, f8)
        )
        l_psi = np.linalg.inv(np.eye(hz) - toeplitz)
        psi_sq = np.cumsum(np.square(l_psi[:, :, 0]), axis=1)
        return np.matmul(l_psi, hankel), np.sqrt(var[:, None] * psi_sq)

    def _model_of_one(
        self, series: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`_forecast_model` for one history's 3 series, refitted every
        ``refit_every`` windows when each call's window is the last one moved on by
        one sample (as the env calls it); any other window is fitted at once. Between
        refits the newest coefficients forecast from the newest window."""
        prev, model = self._prev, self._model
        moved = False
        if prev is not None and model is not None and prev.shape == series.shape:
            if np.array_equal(series, prev):
                return model[1], model[2]
            moved = np.array_equal(series[:, :-1], prev[:, 1:])
        self._prev = series.copy()
        if moved and model is not None and model[0] + 1 < self.refit_every:
            self._model = (model[0] + 1, model[1], model[2])
            return model[1], model[2]
        w, sd = self._forecast_model(series)
        self._model = (0, w, sd)
        return w, sd

    def _run(
        self, history: ArrayLike, spread: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, bool]:
        h, batched = check_history(history, self.window)
        b, p, hz = h.shape[0], self.order, self.horizon
        series = np.ascontiguousarray(h.transpose(0, 2, 1).reshape(b * 3, self.window))
        w, sd = self._model_of_one(series) if b == 1 else self._forecast_model(series)
        lags = series[:, : -p - 1 : -1, None]  # (S, p, 1): the newest p samples, newest first
        mean = np.matmul(w, lags)[..., 0].reshape(b, 3, hz).transpose(0, 2, 1)
        if not spread:
            return mean, None, batched
        std = sd.reshape(b, 3, hz).transpose(0, 2, 1)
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


def read_kind_file(
    path: Any, kind: str, required: tuple[str, ...] = ("config",), what: str = "choice file"
) -> dict[str, Any]:
    """A forecaster's JSON file of ``kind`` (its ``"kind"`` entry) with the ``required``
    keys. ``ArgumentTypeError``, ``FileNotFoundError`` or ``ValueError`` naming ``path``
    otherwise; ``what`` names the file in those messages."""
    import json
    import os
    from pathlib import Path

    from predictors._validation import ArgumentTypeError, describe

    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no {kind} {what} at {p}")
    try:
        data = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"path: {p} is not a readable JSON {what}: {exc}") from exc
    if (
        not isinstance(data, dict)
        or data.get("kind") != kind
        or any(k not in data for k in required)
    ):
        raise ValueError(
            f"path: {p} is not a {kind!r} {what} (kind and {', '.join(required)} needed)"
        )
    return data


def _numeric(path: Any, key: str, value: Any) -> Any:
    """``value`` as an array, or ``ValueError`` naming the file and the field."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"path: {path}: {key} must be numbers, got {value!r:.60}") from None


def load_choice(
    kind: str, default_file: str, path: Any, overrides: dict[str, Any], structure: tuple[str, ...]
) -> dict[str, Any]:
    """Keyword arguments of a forecaster from its validated-choice file, then
    ``overrides`` (entries that are None are ignored). The file's sizes are checked
    against :mod:`predictors.limits` first (``ValueError`` naming the file, the
    field and the range). The file's calibrated
    ``std_scale`` applies only when no entry of ``structure`` is overridden (the
    calibration belongs to the validated model), unless ``std_scale`` is given."""
    if path is None:
        import assets

        path = assets.asset_path("forecaster", default_file)
    data = read_kind_file(path, kind)
    config = data["config"]
    if not isinstance(config, dict):
        raise ValueError(f"path: {path}: config must be a JSON object, got {config!r}")
    check_file_fields(path, config, "config.")
    if data.get("std_scale") is not None:
        check_file_weights(path, {"std_scale": _numeric(path, "std_scale", data["std_scale"])})
    given = {k: v for k, v in overrides.items() if v is not None}
    kwargs: dict[str, Any] = dict(config) | given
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
    refit_every: int | None = None,
) -> LongAutoRegressive:
    """The validated long-history AR (``assets/forecaster/ar_long.json``, written by
    ``python -m scripts.studies.forecast_validation``; its ``refit_every`` by
    ``python -m scripts.studies.refresh_validation``); keywords override the file's choices."""
    over = {
        "dt": dt,
        "window": window,
        "horizon": horizon,
        "order": order,
        "ridge": ridge,
        "refit_every": refit_every,
    }
    kwargs = load_choice(
        "ar_long", "ar_long.json", path, over | {"std_scale": std_scale}, _STRUCTURE
    )
    return LongAutoRegressive(**kwargs)


def load_ar_long_20min(
    path: Any = None, std_scale: ArrayLike | float | None = None, refit_every: int | None = None
) -> LongAutoRegressive:
    """``ar_long`` on 20 minutes of history (``assets/forecaster/ar_long_20min.json``: the
    same AR(96) fitted on 2,400 rows, its spread calibrated on the frigate's fitting seas
    by ``python -m scripts.studies.long_history_forecaster``); ``path`` reads another such
    file. Only ``std_scale`` and ``refit_every`` may be overridden (another window is
    another forecaster: ``load_ar_long(window=...)``)."""
    over = {"refit_every": refit_every, "std_scale": std_scale}
    kwargs = load_choice("ar_long", "ar_long_20min.json", path, over, _STRUCTURE)
    return LongAutoRegressive(**kwargs)
