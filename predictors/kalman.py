"""A harmonic-tracking Kalman predictor: a few damped resonant modes per channel.

The Kalman approach to ship-motion prediction models the motion as the output of
a low-order linear state-space system driven by white noise and estimates its
state from the measurements (Triantafyllou, Bodson & Athans 1983, "Real time
estimation of ship motions using Kalman filtering techniques", IEEE J. Oceanic
Eng. OE-8(1), 9–20, for landing VTOL aircraft on a destroyer; their model came
from the ship's hydrodynamics and a sea-spectrum shaping filter, and their
companion MIT LIDS report R-1220 (1982) puts the useful prediction time near
5 s for heave and pitch and up to 10 s for roll). Here the modes come from the
history itself instead of a hull model, per channel and per history window:

1. **Modes from the history's spectrum.** A Hann-tapered, zero-padded
   periodogram of the window over ``band_rad_s``; its ``n_modes`` highest local
   maxima, refined by a parabola through the log spectrum, are the mode
   frequencies ω_m. Each periodogram bin's power goes to the nearest mode, so
   the mode variances ``P_m`` split the window's variance (less the sensor
   noise) the way the spectrum does.
2. **State-space model.** Each mode is a damped oscillator driven by white
   noise, ``ẍ + 2ζω₀ẋ + ω₀²x = w`` with damped frequency ``ω₀√(1−ζ²) = ω_m``
   (``damping`` = ζ, a relative spectral bandwidth), state ``(x, ẋ/ω₀)``,
   discretised exactly (``F = exp(A dt)``, ``Q = P_m (I − F Fᵀ)``), so its
   stationary variance is P_m and its paths are smooth, as ship motions are
   (a rotation driven on both states, the simpler choice, has rough paths and
   was clearly worse at short leads on the validation seas). The measurement is
   the sum of the modes' positions plus white noise of variance
   ``noise_std² + floor · var(window)`` (``floor`` stands for the motion no
   few-mode model explains).
3. **Steady-state Kalman filter over the window.** The Riccati equation is solved
   by the doubling algorithm (Anderson 1978, "Second-order convergent
   algorithms for the steady-state Riccati equation", Int. J. Control 28(2);
   reviewed by Poloni 2020, arXiv:2005.08903), and the steady-state filter is run
   over the whole window from a zero state in closed form (eigen-decomposition
   of the closed-loop matrix), so no Python loop runs over the rows.
4. **Extrapolation.** The filtered state is propagated ``k`` steps through the
   model (mean) and its covariance with it: :meth:`HarmonicKalman.predict_distribution`
   returns the model's 1σ of the noise-free motion, times ``std_scale`` (chosen
   on validation seas).

Everything is vectorised over batch and channel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import check_integer, check_number, check_vector
from predictors.ar_long import check_std_scale, load_choice
from predictors.base import check_history

__all__ = ["DEFAULT_NOISE_STD", "HarmonicKalman", "load_kalman"]

DEFAULT_NOISE_STD: tuple[float, float, float] = (0.05, math.radians(0.02), math.radians(0.02))
"""MRU-class white noise of [heave m, pitch rad, roll rad] assumed by default."""

_MIN_DOUBLINGS, _MAX_DOUBLINGS = 7, 20
"""Doubling steps of the Riccati solver: each doubles the Riccati steps covered
(2^20 ≈ 10⁶); it stops once a step changes the solution by ≤ 1e-12 relative."""


def _dare_filter(
    f: NDArray[np.float64], q: NDArray[np.float64], h: NDArray[np.float64], r: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Steady-state prior covariance ``P = F P Fᵀ − F P Hᵀ (H P Hᵀ + r)⁻¹ H P Fᵀ + Q``
    for stacks ``f, q (S, n, n)``, ``h (n,)``, ``r (S,)``: doubling (SDA) on the dual
    control-form equation ``X = Aᵀ X (I + G X)⁻¹ A + Q`` with ``A = Fᵀ``, ``G = Hᵀ H / r``."""
    n = f.shape[-1]
    eye = np.eye(n)
    a = f.transpose(0, 2, 1).copy()
    g = np.outer(h, h)[None] / r[:, None, None]
    x = q.copy()
    for it in range(_MAX_DOUBLINGS):
        w = np.linalg.inv(eye + g @ x)
        aw = a @ w
        at = a.transpose(0, 2, 1)
        step = at @ x @ w @ a
        x = x + step
        if it >= _MIN_DOUBLINGS and np.max(np.abs(step)) <= 1e-12 * np.max(np.abs(x)):
            break
        g = g + aw @ g @ at
        a = aw @ a
    return 0.5 * (x + x.transpose(0, 2, 1))


class HarmonicKalman:
    """Kalman filter on ``n_modes`` damped resonant modes per channel (see the module docstring).

    Parameters
    ----------
    dt, window, horizon:
        Sample interval (s), history rows, forecast rows.
    n_modes:
        Modes per channel, 1–8.
    damping:
        Relative damping ζ of every mode (``ρ = exp(−ζ ω dt)``), in (0, 1].
    floor:
        Unexplained-motion variance, as a fraction of the window's variance, added to
        the measurement noise (≥ 0).
    noise_std:
        Sensor noise 1σ of [heave m, pitch rad, roll rad].
    band_rad_s:
        Frequency band searched for modes, (lo, hi) rad/s, inside (0, π/dt).
    nfft:
        Periodogram length (zero padding), ≥ window.
    std_scale:
        Factor on the model's spread (a number, 3 per channel, or ``(horizon, 3)``).
    """

    def __init__(
        self,
        dt: float = 0.5,
        window: int = 240,
        horizon: int = 20,
        n_modes: int = 3,
        damping: float = 0.03,
        floor: float = 0.01,
        noise_std: Sequence[float] | NDArray[np.float64] = DEFAULT_NOISE_STD,
        band_rad_s: Sequence[float] = (0.2, 2.0),
        nfft: int = 2048,
        std_scale: ArrayLike | float = 1.0,
    ) -> None:
        self.dt = check_number("dt", dt, 0.0, lo_open=True)
        self.window = check_integer("window", window, 8)
        self.horizon = check_integer("horizon", horizon, 1)
        self.n_modes = check_integer("n_modes", n_modes, 1, 8)
        self.damping = check_number("damping", damping, 0.0, 1.0, lo_open=True)
        self.floor = check_number("floor", floor, 0.0, 10.0)
        self.noise_std = np.array(
            check_vector(
                "noise_std",
                noise_std,
                [("heave", 0.0, 10.0), ("pitch", 0.0, 1.0), ("roll", 0.0, 1.0)],
            )
        )
        nyquist = math.pi / self.dt
        lo, hi = check_vector(
            "band_rad_s", band_rad_s, [("lo", 0.0, nyquist), ("hi", 0.0, nyquist)]
        )
        if not 0.0 < lo < hi:
            raise ValueError(
                f"band_rad_s: need 0 < lo < hi <= pi/dt = {nyquist:.3g} rad/s, got {band_rad_s!r}"
            )
        self.band_rad_s = (lo, hi)
        self.nfft = check_integer("nfft", nfft, self.window)
        self.std_scale = check_std_scale(std_scale, self.horizon)
        freqs = 2.0 * np.pi * np.fft.rfftfreq(self.nfft, self.dt)
        self._bins = np.flatnonzero((freqs >= lo) & (freqs <= hi))
        if self._bins.size < 3:
            raise ValueError(f"band_rad_s: {band_rad_s!r} holds fewer than 3 periodogram bins")
        self._omega = freqs[self._bins]
        self._taper = np.hanning(self.window)
        self._steps = np.arange(1, self.horizon + 1, dtype=np.float64)

    # --- step 1: modes from the periodogram -----------------------------------
    def modes(self, series: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mode frequencies (rad/s) and powers (fractions of the band's power),
        each ``(S, n_modes)``, for series ``(S, window)``.

        Peaks are refined by a parabola through the log periodogram at the peak
        bin and its neighbours. Each bin's power goes to the nearest mode (split
        at the midpoints between sorted mode frequencies). A band with fewer
        local maxima than modes gives the missing modes zero power."""
        x = series - series.mean(axis=1, keepdims=True)
        spec = np.abs(np.fft.rfft(x * self._taper, n=self.nfft, axis=1)[:, self._bins]) ** 2
        s, nb, m = spec.shape[0], spec.shape[1], self.n_modes
        peak = np.zeros_like(spec, dtype=bool)
        peak[:, 1:-1] = (spec[:, 1:-1] > spec[:, :-2]) & (spec[:, 1:-1] >= spec[:, 2:])
        score = np.where(peak, spec, -1.0)
        top = np.argsort(-score, axis=1)[:, :m]
        valid = np.take_along_axis(score, top, axis=1) > 0
        rows = np.arange(s)[:, None]
        lo_i, hi_i = np.clip(top - 1, 0, nb - 1), np.clip(top + 1, 0, nb - 1)
        ls = np.log(np.maximum(spec, 1e-300))
        a, b, c = ls[rows, lo_i], ls[rows, top], ls[rows, hi_i]
        den = a - 2.0 * b + c
        shift = np.where(valid & (den < 0), 0.5 * (a - c) / np.where(den < 0, den, -1.0), 0.0)
        step = self._omega[1] - self._omega[0]
        omega = self._omega[top] + np.clip(shift, -0.5, 0.5) * step
        # missing peaks sort last (beyond the band) and collect no power
        omega = np.where(valid, omega, self._omega[-1] + step * (2.0 + np.arange(m)))
        order = np.argsort(omega, axis=1)
        omega = np.take_along_axis(omega, order, axis=1)
        valid = np.take_along_axis(valid, order, axis=1)
        edges = np.concatenate(
            [
                np.full((s, 1), -1),
                np.floor((0.5 * (omega[:, 1:] + omega[:, :-1]) - self._omega[0]) / step),
                np.full((s, 1), nb - 1),
            ],
            axis=1,
        )
        edges = np.clip(edges, -1, nb - 1).astype(np.intp) + 1
        csum = np.concatenate([np.zeros((s, 1)), np.cumsum(spec, axis=1)], axis=1)
        cum = np.take_along_axis(csum, edges, axis=1)
        power = np.diff(cum, axis=1)
        power /= np.maximum(power.sum(axis=1, keepdims=True), 1e-300)
        omega = np.where(valid, omega, self._omega[0])
        return omega, np.where(valid, power, 0.0)

    def _model(
        self, omega: NDArray[np.float64], p_mode: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Transition ``F``, process noise ``Q`` (each ``(S, 2m, 2m)``) and the
        observation rows ``H F^k``, k = 1 … horizon (``(S, horizon, 2m)``).

        Each mode is ``ẍ + 2ζω₀ẋ + ω₀²x = white noise`` with state ``(x, ẋ/ω₀)``,
        whose damped frequency ``ω₀√(1−ζ²)`` is the mode frequency; it is
        discretised exactly: ``F = exp(A dt)``, and since the stationary state
        covariance is ``P_m I``, ``Q = P_m (I − F Fᵀ)``."""
        s, m = omega.shape
        z = self.damping
        wd = omega
        w0 = wd / math.sqrt(max(1.0 - z * z, 1e-12))
        sig = z * w0
        t = self.dt * np.concatenate([[1.0], self._steps])  # F itself, then F^k
        e = np.exp(-sig[:, None, :] * t[None, :, None])
        c, sn = np.cos(wd[:, None, :] * t[None, :, None]), np.sin(wd[:, None, :] * t[None, :, None])
        a11 = e * (c + (sig / wd)[:, None, :] * sn)
        a12 = e * (w0 / wd)[:, None, :] * sn
        a21 = -a12
        a22 = e * (c - (sig / wd)[:, None, :] * sn)
        i = 2 * np.arange(m)
        f = np.zeros((s, 2 * m, 2 * m))
        f[:, i, i], f[:, i, i + 1] = a11[:, 0], a12[:, 0]
        f[:, i + 1, i], f[:, i + 1, i + 1] = a21[:, 0], a22[:, 0]
        blk = np.stack(
            [np.stack([a11[:, 0], a12[:, 0]], -1), np.stack([a21[:, 0], a22[:, 0]], -1)], -2
        )
        qb = p_mode[..., None, None] * (np.eye(2) - blk @ blk.transpose(0, 1, 3, 2))
        q = np.zeros((s, 2 * m, 2 * m))
        q[:, i, i], q[:, i, i + 1] = qb[..., 0, 0], qb[..., 0, 1]
        q[:, i + 1, i], q[:, i + 1, i + 1] = qb[..., 1, 0], qb[..., 1, 1]
        first = np.empty((s, self.horizon, 2 * m))
        first[:, :, i], first[:, :, i + 1] = a11[:, 1:], a12[:, 1:]
        return f, q, first

    # --- steps 2-4 ------------------------------------------------------------
    def _run(
        self, history: ArrayLike, spread: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, bool]:
        h, batched = check_history(history, self.window)
        b, m, n = h.shape[0], self.n_modes, self.window
        y = h.transpose(0, 2, 1).reshape(b * 3, n)
        s = y.shape[0]
        noise_var = np.tile(self.noise_std**2, b)
        var_y = y.var(axis=1)
        omega, frac = self.modes(y)
        signal = np.maximum(var_y - noise_var, 1e-6 * var_y + 1e-30)
        p_mode = np.maximum(frac * signal[:, None], 1e-9 * signal[:, None])
        r = noise_var + self.floor * var_y + 1e-30
        f, q, first = self._model(omega, p_mode)
        i = 2 * np.arange(m)
        hvec = np.zeros(2 * m)
        hvec[i] = 1.0
        prior = _dare_filter(f, q, hvec, r)
        ph = prior[:, :, i].sum(axis=2)  # P Hᵀ, (S, 2m)
        gain = ph / (ph[:, i].sum(axis=1) + r)[:, None]
        closed = f - gain[:, :, None] * (hvec @ f)[:, None, :]  # (I − K H) F
        lam, vec = np.linalg.eig(closed)
        coef = np.linalg.solve(vec, gain[..., None].astype(complex))[..., 0]
        # z = Σ_j λ^(n−1−j) y_j: powers λ^0 … λ^(n−1) by a running product (|λ| < 1)
        powers = np.empty((s, 2 * m, n), dtype=complex)
        powers[:, :, 0] = 1.0
        powers[:, :, 1:] = lam[:, :, None]
        np.cumprod(powers, axis=2, out=powers)
        z = np.einsum("skn,sn->sk", powers, y[:, ::-1].astype(complex))
        state = np.real(np.einsum("sij,sj->si", vec, coef * z))
        g = first  # (S, K, 2m): row k is H F^(k+1), so forecast row k is g_k·state
        mean = np.einsum("skn,sn->sk", g, state)
        mean_out = mean.reshape(b, 3, self.horizon).transpose(0, 2, 1)
        if not spread:
            return mean_out, None, batched
        filtered = prior - gain[:, :, None] * ph[:, None, :]
        var = np.einsum("skn,snj,skj->sk", g, filtered, g)
        gm = g.reshape(s, self.horizon, m, 2)
        var += np.einsum("sm,skm->sk", p_mode, 1.0 - np.sum(gm * gm, axis=3))
        var += (self.floor * var_y)[:, None]
        std = np.sqrt(np.maximum(var, 0.0)).reshape(b, 3, self.horizon).transpose(0, 2, 1)
        return mean_out, std * self.std_scale, batched

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        mean, _, batched = self._run(history, spread=False)
        return mean if batched else mean[0]

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)``, each shaped like :meth:`predict`'s output: the filter's
        forecast of the noise-free motion and its 1σ (Gaussian)."""
        mean, std, batched = self._run(history, spread=True)
        assert std is not None
        std = np.maximum(std, 1e-12)
        return (mean, std) if batched else (mean[0], std[0])


_STRUCTURE = (
    "dt",
    "window",
    "horizon",
    "n_modes",
    "damping",
    "floor",
    "noise_std",
    "band_rad_s",
    "nfft",
)


def load_kalman(
    dt: float | None = None,
    window: int | None = None,
    horizon: int | None = None,
    n_modes: int | None = None,
    damping: float | None = None,
    floor: float | None = None,
    noise_std: Sequence[float] | NDArray[np.float64] | None = None,
    band_rad_s: Sequence[float] | None = None,
    nfft: int | None = None,
    std_scale: ArrayLike | float | None = None,
    path: Any = None,
) -> HarmonicKalman:
    """The validated harmonic Kalman predictor (``assets/forecaster/kalman.json``,
    written by ``python -m scripts.studies.forecast_validation``); keywords override the
    file's choices."""
    over = {
        "dt": dt,
        "window": window,
        "horizon": horizon,
        "n_modes": n_modes,
        "damping": damping,
        "floor": floor,
        "noise_std": noise_std,
        "band_rad_s": band_rad_s,
        "nfft": nfft,
        "std_scale": std_scale,
    }
    return HarmonicKalman(**load_choice("kalman", "kalman.json", path, over, _STRUCTURE))
