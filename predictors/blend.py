"""A gated combination of two forecasters: each lead and channel mixes their forecasts.

Forecast combination (Bates & Granger 1969): when two forecasts err partly
independently, a weighted mean of them errs less than either. Here the weight is
not a constant: for lead ``k`` and channel ``c`` it is

    w = sigmoid(g₀ + g₁·r + g₂·r̄),    r = log(σ₂ / σ₁),    r̄ = mean of r over leads and channels,

where ``σ₁`` and ``σ₂`` are the members' own forecast spreads
(``predict_distribution``) for this history. So the mix leans to the member that
expects to be right, per lead and channel (``r``), and for the whole history
(``r̄``): on a sum of a few sines a long-history AR pins the future down and says so,
with a spread far below the LSTM's, and the gate then all but ignores the LSTM.
The mean is ``w·μ₁ + (1 − w)·μ₂``. Its spread is the Gaussian spread of that mean
with a per-lead, per-channel error correlation ``ρ`` of the members, times a
calibration factor that depends on the same inputs as the gate:

    σ = exp(a₀ + a₁·r + a₂·r̄) · sqrt(w²σ₁² + (1 − w)²σ₂² + 2w(1 − w)ρσ₁σ₂).

On sine seas ``ar_long``'s own spread is too wide, so one constant factor cannot
calibrate both families; the fit leaves ``a₀`` and ``a₂`` free (``a₁ = 0``). ``g``,
``ρ`` and ``a`` are fitted by ``python -m scripts.studies.train_blend_forecaster`` on
irregular and sine seas that neither member was trained or tuned on; the gate's
form (which of ``g₁``, ``g₂`` are free) is chosen there on validation seas.
The shipped blend (``load_forecaster("lstm_ar_blend")``) mixes ``lstm_sea_long``
and ``ar_long``; its file records the sha256 of the member files it was fitted
with, and loading refuses other members.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import describe
from predictors.ar_long import read_kind_file
from predictors.base import Forecaster, check_history

__all__ = [
    "BlendForecaster",
    "DistributionForecaster",
    "GATE_FEATURES",
    "combine",
    "gate_features",
    "load_lstm_ar_blend",
    "load_member",
    "member_hashes",
]


@runtime_checkable
class DistributionForecaster(Forecaster, Protocol):
    """A forecaster with a Gaussian spread: what a blend member must be."""

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...


GATE_FEATURES = ("bias", "log_spread_ratio", "mean_log_spread_ratio")
"""The gate's inputs, in the order of the last axis of ``gate``."""


def gate_features(std1: NDArray[np.float64], std2: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(B, horizon, 3, 3)`` gate inputs from the members' spreads ``(B, horizon, 3)``."""
    r = np.log(std2) - np.log(std1)
    mean = np.broadcast_to(r.mean(axis=(1, 2), keepdims=True), r.shape)
    return np.stack([np.ones_like(r), r, mean], axis=-1)


def combine(
    mean1: NDArray[np.float64],
    std1: NDArray[np.float64],
    mean2: NDArray[np.float64],
    std2: NDArray[np.float64],
    gate: NDArray[np.float64],
    rho: NDArray[np.float64] | float,
    spread_coef: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The blend of two forecasts ``(..., horizon, 3)``: the weight of the first, the
    mean and the std (module docstring). ``gate`` and ``spread_coef`` are
    ``(horizon, 3, 3)`` on :data:`GATE_FEATURES`; a ``(horizon, 3)`` forecast is one
    history, a ``(B, horizon, 3)`` one a batch (``r̄`` is taken per history)."""
    std1, std2 = np.maximum(std1, 1e-12), np.maximum(std2, 1e-12)
    r = np.log(std2 / std1)  # the gate_features, without building their array
    r_mean = r.mean() if r.ndim == 2 else r.mean(axis=(-2, -1), keepdims=True)
    w = np.tanh(0.5 * (gate[..., 0] + gate[..., 1] * r + gate[..., 2] * r_mean))
    w += 1.0
    w *= 0.5  # the logistic function, without overflow
    v = 1.0 - w
    mean = w * mean1 + v * mean2
    ws1, vs2 = w * std1, v * std2
    var = ws1 * ws1 + vs2 * vs2 + 2.0 * rho * ws1 * vs2
    a = spread_coef
    log_scale = np.clip(a[..., 0] + a[..., 1] * r + a[..., 2] * r_mean, -20.0, 20.0)
    std = np.maximum(np.exp(log_scale) * np.sqrt(np.maximum(var, 0.0)), 1e-12)
    return w, mean, std


def _array(name: str, value: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected numbers shaped {shape}, got {describe(value)}") from exc
    if a.ndim == 0:  # one number for every entry
        a = np.full(shape, float(a))
    if a.shape != shape:
        raise ValueError(f"{name}: expected one number or shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: values must be finite")
    return a


_Four = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


class _OnePlan:
    """:func:`combine` for one history, in fewer numpy calls and no temporaries.

    The same operations on the same values in the same order, so the same bits
    (``tests/predictors/test_blend.py`` compares them): the gate's ½ is folded into
    its coefficients and ``2ρ`` is taken once (both exact: powers of two), ``r̄`` is
    a Python float, and a spread coefficient that is zero everywhere is skipped
    (adding ``0·r`` changes nothing). Without ``spread`` the std is not computed."""

    def __init__(
        self, gate: NDArray[np.float64], rho: NDArray[np.float64], coef: NDArray[np.float64]
    ) -> None:
        self.h0, self.h1, self.h2 = (np.ascontiguousarray(0.5 * gate[..., i]) for i in range(3))
        self.a0, self.a1, self.a2 = (np.ascontiguousarray(coef[..., i]) for i in range(3))
        self.use_a1 = bool(np.any(self.a1))
        self.two_rho = 2.0 * rho
        shape = rho.shape
        self.r, self.u, self.v = np.empty(shape), np.empty(shape), np.empty(shape)

    def run(
        self,
        m1: NDArray[np.float64],
        s1: NDArray[np.float64],
        m2: NDArray[np.float64],
        s2: NDArray[np.float64],
        spread: bool,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        r, u, v = self.r, self.u, self.v
        s1, s2 = np.maximum(s1, 1e-12), np.maximum(s2, 1e-12)
        np.divide(s2, s1, r)
        np.log(r, r)
        r_mean = r.mean()
        np.multiply(self.h1, r, u)  # ½(g₀ + g₁·r + g₂·r̄), summed in combine's order
        np.add(self.h0, u, u)
        u += self.h2 * r_mean
        w = np.tanh(u)
        w += 1.0
        w *= 0.5
        np.subtract(1.0, w, v)
        mean = w * m1
        mean += v * m2
        if not spread:
            return mean, None
        ws1 = w * s1
        np.multiply(v, s2, v)  # v·σ₂ from here on
        var = ws1 * ws1
        var += v * v
        cross = self.two_rho * ws1
        cross *= v
        var += cross
        if self.use_a1:
            np.multiply(self.a1, r, u)
            np.add(self.a0, u, u)
        else:
            u[:] = self.a0
        u += self.a2 * r_mean
        np.clip(u, -20.0, 20.0, out=u)
        np.exp(u, u)
        np.maximum(var, 0.0, out=var)
        np.sqrt(var, var)
        var *= u
        np.maximum(var, 1e-12, out=var)
        return mean, var


class BlendForecaster:
    """Mix two forecasters' forecasts per lead and channel (module docstring).

    Parameters
    ----------
    first, second:
        Forecasters with ``predict_distribution``, the same ``dt`` and ``horizon``.
        The blend's ``window`` is the longer of theirs; each reads its own newest rows.
    gate:
        ``(horizon, 3, 3)`` gate coefficients on :data:`GATE_FEATURES`; the weight
        is that of ``first``.
    rho:
        ``(horizon, 3)`` error correlation of the members, in [-1, 1].
    spread_coef:
        ``(horizon, 3, 3)`` coefficients of the spread's log calibration factor on
        :data:`GATE_FEATURES` (zeros: no calibration).
    """

    def __init__(
        self,
        first: DistributionForecaster,
        second: DistributionForecaster,
        gate: ArrayLike,
        rho: ArrayLike | float = 0.0,
        spread_coef: ArrayLike | float = 0.0,
    ) -> None:
        for label, f in (("first", first), ("second", second)):
            if not callable(getattr(f, "predict_distribution", None)):
                raise ValueError(
                    f"{label}: a blend member needs predict_distribution; "
                    f"{type(f).__name__} has none"
                )
        if first.dt != second.dt or first.horizon != second.horizon:
            raise ValueError(
                "second: members must share dt and horizon; got "
                f"dt {first.dt} and {second.dt}, horizon {first.horizon} and {second.horizon}"
            )
        self.first, self.second = first, second
        self.dt = float(first.dt)
        self.horizon = int(first.horizon)
        self.window = int(max(first.window, second.window))
        shape = (self.horizon, 3)
        self.gate = _array("gate", gate, (*shape, len(GATE_FEATURES)))
        self.rho = _array("rho", rho, shape)
        if np.any(np.abs(self.rho) > 1.0):
            raise ValueError("rho: correlations must lie in [-1, 1]")
        self.spread_coef = _array("spread_coef", spread_coef, (*shape, len(GATE_FEATURES)))
        self._plan = _OnePlan(self.gate, self.rho, self.spread_coef)

    def _combine(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], bool]:
        """Weight of ``first``, mean and std, each ``(B, horizon, 3)``, and whether batched."""
        if isinstance(history, np.ndarray) and history.ndim == 2:
            # one history (the env's case): straight to the members' batch-1 paths,
            # which check it and keep their own newest rows
            x: NDArray[np.float64] = history
            batched = False
            if history.shape[0] < self.window:
                check_history(history, self.window)  # raises, naming the blend's window
        else:
            x, batched = check_history(history, self.window)
            if x.shape[0] == 1:
                x = x[0]
        m1, s1 = self.first.predict_distribution(x[..., -self.first.window :, :])
        m2, s2 = self.second.predict_distribution(x[..., -self.second.window :, :])
        w, mean, std = combine(m1, s1, m2, s2, self.gate, self.rho, self.spread_coef)
        if x.ndim == 2:
            w, mean, std = w[None], mean[None], std[None]
        return w, mean, std, batched

    def weights(self, history: ArrayLike) -> NDArray[np.float64]:
        """The weight of ``first`` per lead and channel, shaped like :meth:`predict`."""
        w, _, _, batched = self._combine(history)
        return w if batched else w[0]

    def _members_one(self, x: ArrayLike) -> _Four | None:
        """The members' ``(mean, std)`` for one ``(n, 3)`` history, or None when it is
        not one (the batched path handles, and checks, everything else)."""
        if not (isinstance(x, np.ndarray) and x.ndim == 2 and x.shape[0] >= self.window):
            return None
        m1, s1 = self.first.predict_distribution(x[-self.first.window :])
        m2, s2 = self.second.predict_distribution(x[-self.second.window :])
        return m1, s1, m2, s2

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)``, each shaped like :meth:`predict`'s output (Gaussian 1σ)."""
        one = self._members_one(history)
        if one is not None:
            mean, std = self._plan.run(*one, spread=True)
            assert std is not None
            return mean, std
        _, mean, std, batched = self._combine(history)
        return (mean, std) if batched else (mean[0], std[0])

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        """``(window, 3)`` → ``(horizon, 3)``; ``(B, window, 3)`` → ``(B, horizon, 3)``."""
        one = self._members_one(history)
        if one is not None:
            return self._plan.run(*one, spread=False)[0]
        return self.predict_distribution(history)[0]


def load_member(name: str) -> DistributionForecaster:
    """A registered forecaster by name, checked to have ``predict_distribution``."""
    from predictors.registry import load_forecaster

    f = load_forecaster(name)
    if not isinstance(f, DistributionForecaster):
        raise ValueError(f"members: {name!r} has no predict_distribution, so it cannot be blended")
    return f


def member_hashes(files: dict[str, list[str]]) -> dict[str, str]:
    """sha256 of each member's shipped files, keyed ``forecaster/<file>``."""
    import assets

    out = {}
    for names in files.values():
        for name in names:
            data = assets.asset_path("forecaster", name).read_bytes()
            out[f"forecaster/{name}"] = hashlib.sha256(data).hexdigest()
    return out


def load_lstm_ar_blend(path: str | os.PathLike[str] | None = None) -> BlendForecaster:
    """The shipped blend of ``lstm_sea_long`` and ``ar_long``
    (``assets/forecaster/lstm_ar_blend.json``, written by
    ``python -m scripts.studies.train_blend_forecaster``); ``path=`` loads another fit.

    Raises ``ValueError`` when the shipped member files differ from those the
    blend was fitted with (their sha256 is in the file): refit the blend then."""
    if path is None:
        import assets

        path = assets.asset_path("forecaster", "lstm_ar_blend.json")
    data = read_kind_file(path, "blend", ("members", "member_sha256", "member_files"), "file")
    members, fitted, files = data["members"], data["member_sha256"], data["member_files"]
    p = Path(path)
    now = member_hashes(files)
    changed = sorted(k for k in fitted if now.get(k) != fitted[k])
    if changed:
        raise ValueError(
            f"path: {p} was fitted with other member files ({', '.join(changed)} changed); "
            "refit it with python -m scripts.studies.train_blend_forecaster"
        )
    first, second = (load_member(name) for name in members)
    return BlendForecaster(
        first, second, data["gate"], rho=data["rho"], spread_coef=data["spread_coef"]
    )
