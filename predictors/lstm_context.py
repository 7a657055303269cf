"""The long-history context of the LSTM forecaster: a spectral summary of a long
history (:func:`context_features`) that the numpy runtime (:mod:`predictors.lstm`) and
the torch trainer (:mod:`predictors.lstm_train`) share, so both compute one definition.

The summary is the band-power fractions of each channel's Hann-tapered periodogram
over a filterbank uniform in ``log(1 + f / 0.05 Hz)`` (:func:`context_filterbank`),
and how much the sea has changed: the long history's RMS over the recent window's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["context_features", "context_filterbank", "context_size"]

_SCALE_EPS = 1e-4  # added to the per-window mean square (normalised units)
_BAND_FLOOR = 1e-3  # added to the band-power fractions × bands before the log
_WARP_HZ = 0.05  # the filterbank is uniform in log(1 + f / _WARP_HZ)


def context_size(bands: int) -> int:
    """Length of the context vector: ``bands`` band-power fractions per channel, plus
    each channel's log RMS ratio of the long history to the recent window."""
    return 3 * bands + 3


def context_filterbank(
    n: int, dt: float, bands: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The Hann taper ``(n,)`` and triangular band weights ``(n // 2 + 1, bands)``.

    Bands are uniform in ``log(1 + f / 0.05 Hz)`` from 0 to the Nyquist frequency, so
    they are narrow (a few periodogram bins) at ship-motion frequencies and wide
    above; neighbouring triangles overlap by half and every bin belongs to one."""
    freq = np.fft.rfftfreq(n, dt)
    warp = np.log1p(freq / _WARP_HZ)
    centres = np.linspace(0.0, warp[-1], bands)
    width = centres[1] - centres[0] if bands > 1 else warp[-1] + 1.0
    weights = np.clip(1.0 - np.abs(warp[:, None] - centres[None, :]) / width, 0.0, None)
    taper = np.hanning(n + 2)[1:-1]
    return taper, weights


def context_features(xn: NDArray, taper: NDArray, weights: NDArray, recent: int) -> NDArray:
    """The context vector of normalised histories ``(B, n, 3)``: ``(B, 3·bands + 3)``.

    Per channel, the Hann-tapered periodogram of the de-meaned history is summed
    into the bands and divided by its total (so the vector does not depend on the
    amplitude, like the per-window RMS scaling); then ``log(bands · fraction + 1e-3)``.
    The last three entries are ``log`` of the long history's RMS over the newest
    ``recent`` rows' RMS (one per channel), how much the sea has changed."""
    b, n = xn.shape[0], xn.shape[1]
    x = np.ascontiguousarray(np.swapaxes(xn, 1, 2))  # (B, 3, n): each series contiguous
    x -= x.sum(axis=2, keepdims=True) * (1.0 / n)
    sq = x * x
    power = np.abs(np.fft.rfft(x * taper, axis=2))
    power *= power
    band = power.astype(xn.dtype, copy=False) @ weights  # (B, 3, bands)
    band *= weights.shape[1] / (band.sum(axis=2, keepdims=True) + 1e-12)
    band += _BAND_FLOOR
    out = np.empty((b, 3 * weights.shape[1] + 3), dtype=xn.dtype)
    np.log(band.reshape(b, -1), out=out[:, :-3])
    ms_all = sq.sum(axis=2) * (1.0 / n) + _SCALE_EPS
    ms_recent = sq[:, :, -recent:].sum(axis=2) * (1.0 / recent) + _SCALE_EPS
    np.log(ms_all / ms_recent, out=out[:, -3:])
    out[:, -3:] *= 0.5
    return out
