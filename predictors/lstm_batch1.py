"""The LSTM forecaster's forward pass for one history at a time (batch 1).

The env forecasts one history at a time, and at batch 1 the cost of a numpy
forward is the number of numpy calls (about a microsecond each), not the
arithmetic. :class:`BatchOnePlan` runs the same model as
:meth:`LSTMForecaster._heads <predictors.lstm.LSTMForecaster>` with fewer calls,
using weights rearranged once at load time:

* the context's periodogram is the squared real and imaginary parts of the
  ``rfft`` output (a float view, no ``abs``), summed into the bands by one
  product whose extra column gives the total power;
* both mean squares of the context (all rows, the newest ``window`` rows) come
  from one product, and their log ratio is folded into the embedding's weights
  (``½ (log a − log b)``, two weight rows per channel);
* the embedding's three products (the LSTM's initial ``h`` and ``c`` and the
  heads' share of it) are one product;
* the output is rescaled by one per-channel factor (window RMS × training std);
* with ``context_every = k > 1`` the embedding is computed on every k-th history
  and reused for the next ``k − 1``, when each history is the last one moved on by
  one sample (as the env calls it): a 300-s spectrum barely changes in a few
  samples, and the LSTM, the highways and the heads still read the newest rows;
  between refreshes only those rows are normalised, and the histories are compared
  by their bytes;
* each LSTM step's recurrent product and its share of the input projection are one
  product (:meth:`BatchOnePlan._lstm`).

The results are those of the batched path to float32 rounding
(``tests/predictors/test_lstm_context.py`` and ``test_lstm.py`` compare them).
One LSTM layer with a long-history context only: deeper stacks, and models without
a context (the paper's ``lstm``, whose ``-v0`` episodes are frozen bit for bit,
and ``lstm_sea``), take the batched path.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["BatchOnePlan"]


class BatchOnePlan:
    """A one-layer :class:`~predictors.lstm.LSTMForecaster`'s batch-1 forward."""

    def __init__(self, f: Any, band_floor: float, scale_eps: float) -> None:
        if f.layers != 1:
            raise ValueError(f"layers: the batch-1 plan runs one layer, got {f.layers}")
        if not f.context:
            raise ValueError("context: the batch-1 plan needs a long-history context, got 0")
        dt_ = f.dtype
        hd = f.hidden
        self.f, self.hidden, self.dtype = f, hd, dt_
        self.recent, self.steps, self.n_out = f.recent, f.steps, f._n_out
        self.horizon = f.horizon
        self.mean_in, self.inv_std = f._mean, f._inv_std
        self.std, self.mean_out = f._std_h[:3].copy(), f._mean_h[:3].copy()
        self.w_in, self.b_in, self.w_rec = f._w_in[0], f._b[0], f._w_rec[0]
        self.scale = bool(f.scale_window)
        self.skip_w, self.experts, self.gaussian = f._skip_w, f.experts, f.gaussian
        self.eps = np.array(scale_eps, dtype=dt_)
        self.mean_recent = np.full(self.recent, 1.0 / self.recent, dtype=dt_)  # a row average
        self.lo, self.hi = np.array(-20.0, dtype=dt_), np.array(20.0, dtype=dt_)
        self.w_heads = np.ascontiguousarray(f._heads_w[:hd])
        self.context = int(f.context)
        n, nb = self.context, f._bands.shape[1]
        self.n_bands = nb
        self.mean_all = np.full(n, 1.0 / n, dtype=dt_)
        self.taper = f._taper
        bands = f._bands.astype(np.float64)
        # rows interleaved as the float view of the complex spectrum: re, im, re, ...
        inter = np.repeat(bands, 2, axis=0)
        self.bands = np.concatenate([inter, inter.sum(axis=1, keepdims=True)], axis=1).astype(dt_)
        self.band_scale = np.array(nb, dtype=dt_)
        self.band_floor = np.array(band_floor, dtype=dt_)
        self.tiny = np.array(1e-12, dtype=dt_)
        ms = np.zeros((n, 2))
        ms[:, 0] = 1.0 / n
        ms[-self.recent :, 1] = 1.0 / self.recent
        self.ms_w = ms.astype(dt_)
        ctx_w = f._ctx_w.astype(np.float64)  # (3·bands + 3, embed)
        rms_rows = np.zeros((6, ctx_w.shape[1]))
        rms_rows[0::2] = 0.5 * ctx_w[3 * nb :]
        rms_rows[1::2] = -0.5 * ctx_w[3 * nb :]
        self.embed_w = np.concatenate([ctx_w[: 3 * nb], rms_rows]).astype(dt_)
        self.embed_b = f._ctx_b
        (wh, bh), (wc, bc) = f._ctx_state[0]
        self.from_e_w = np.ascontiguousarray(np.concatenate([wh, wc, f._heads_w[hd:]], axis=1))
        self.from_e_b = np.concatenate([bh, bc, f._heads_b])
        self.feat = np.empty(3 * nb + 6, dtype=dt_)
        # the LSTM's buffers (see _lstm): [W_rec ; this call's input projection],
        # [h | one-hot step], the gates with the cell state after them, the products
        self.half = f._half
        self.w_aug = np.zeros((hd + self.steps, 4 * hd), dtype=dt_)
        self.w_aug[:hd] = self.w_rec
        self.h_aug = np.zeros(hd + self.steps, dtype=dt_)
        self.buf = np.empty(5 * hd, dtype=dt_)
        self.prod = np.empty(2 * hd, dtype=dt_)
        self.tc = np.empty(hd, dtype=dt_)
        # the last call's history (its bytes), and the embedding in use (h0 through its
        # tanh) and its age in calls: see _state (the interval is the forecaster's
        # context_every)
        self._prev: bytes | None = None
        self._state_in_use: NDArray | None = None
        self._age = 0

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_prev"] = state["_state_in_use"] = None  # a cache, not the model
        return state

    def _normalise(self, x: NDArray[np.float64]) -> NDArray:
        xn = x.astype(self.dtype)
        xn -= self.mean_in
        xn *= self.inv_std
        return xn

    def _state(self, x: NDArray[np.float64]) -> tuple[NDArray, NDArray | None]:
        """``[tanh h0 | c0 | the heads' context part]``: :meth:`_embedding`, reused for
        ``context_every − 1`` calls whose history is the last one moved on by one;
        with the normalised history when it was computed (None when reused).

        The histories are compared by their bytes (a new history equal to the last
        one moved on by one sample starts with the bytes of the last one's rows
        1 … n−1), which is cheaper than an element-wise comparison at this size."""
        every = self.f.context_every
        if every == 1:  # nothing to reuse: no comparisons, no copies
            xn = self._normalise(x)
            return self._fresh_state(xn), xn
        kept = self._state_in_use
        moved = False
        if self._prev is not None and kept is not None:
            if x.tobytes() == self._prev:
                return kept, None
            moved = x[:-1].tobytes() == self._prev[x.itemsize * 3 :]
        self._prev = x.tobytes()
        if moved and kept is not None and self._age + 1 < every:
            self._age += 1
            return kept, None
        xn = self._normalise(x)
        s = self._fresh_state(xn)
        self._state_in_use, self._age = s, 0
        return s, xn

    def _fresh_state(self, xn: NDArray) -> NDArray:
        s = self._embedding(xn)
        h0 = s[: self.hidden]
        np.tanh(h0, h0)
        return s

    def _embedding(self, xn: NDArray) -> NDArray:
        """``[h0 | c0 | the heads' context part + their bias]`` of a normalised
        ``(context, 3)`` history."""
        nb = self.n_bands
        xt = np.ascontiguousarray(xn.T)  # (3, n): each series contiguous
        mu = np.dot(xt, self.mean_all)
        xt -= mu[:, None]
        ms = np.dot(xt * xt, self.ms_w)  # (3, 2): all rows, the newest rows
        spec = np.fft.rfft(xt * self.taper, axis=1)
        power = spec.view(spec.real.dtype)
        np.multiply(power, power, power)
        band = np.dot(power.astype(self.dtype, copy=False), self.bands)  # (3, bands + 1)
        total = band[:, -1:]
        total += self.tiny
        np.divide(self.band_scale, total, total)
        frac = band[:, :-1]
        np.multiply(frac, total, frac)
        frac += self.band_floor
        feat = self.feat
        np.log(frac, feat[: 3 * nb].reshape(3, nb))
        ms += self.eps
        np.log(ms, feat[3 * nb :].reshape(3, 2))
        e = np.dot(feat, self.embed_w)
        e += self.embed_b
        np.tanh(e, e)
        out = np.dot(e, self.from_e_w)
        out += self.from_e_b
        return out

    def _lstm(self, xn: NDArray, h0: NDArray, c0: NDArray) -> NDArray:
        """The LSTM layer over the newest ``recent`` normalised rows from ``(h0, c0)``;
        its last hidden state.

        :meth:`LSTMForecaster._layer_one <predictors.lstm.LSTMForecaster>`'s steps
        (the same gate layout), with the input projection appended to the recurrent
        weights as ``steps`` extra rows and a one-hot entry for step ``t`` appended
        to the hidden state: ``[h | e_t] · [W_rec ; P]`` is ``h · W_rec + P_t`` in one
        product, so a step takes eight numpy calls instead of nine."""
        hd, half = self.hidden, self.half
        w, hx, buf, prod, tc = self.w_aug, self.h_aug, self.buf, self.prod, self.tc
        proj = w[hd:]
        np.dot(xn.reshape(self.steps, -1), self.w_in, proj)
        proj += self.b_in
        z, sig, go = buf[: 4 * hd], buf[: 3 * hd], buf[:hd]
        i_f, g_c, c = buf[hd : 3 * hd], buf[3 * hd :], buf[4 * hd :]
        p_ig, p_fc = prod[:hd], prod[hd:]
        hid = hx[:hd]
        hid[:], c[:] = h0, c0
        hx[hd:] = 0.0
        for t in range(self.steps):  # out= given by position: cheaper per call
            hx[hd + t] = 1.0
            if t:
                hx[hd + t - 1] = 0.0
            np.dot(hx, w, z)
            np.tanh(z, z)
            np.multiply(sig, half, sig)
            np.add(sig, half, sig)
            np.multiply(i_f, g_c, prod)
            np.add(p_ig, p_fc, c)
            np.tanh(c, tc)
            np.multiply(go, tc, hid)
        return hid

    def run(
        self, x: NDArray[np.float64], spread: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """``(window, 3)`` validated history → ``(horizon, 3)`` mean and spread (or None)."""
        hd, n = self.hidden, self.n_out
        s, xn_all = self._state(x)
        head_bias = s[2 * hd :]
        xn = self._normalise(x[-self.recent :]) if xn_all is None else xn_all[-self.recent :]
        if self.scale:
            r = np.dot(self.mean_recent, xn * xn)
            r += self.eps
            np.sqrt(r, r)
            xn = xn / r
            rs = r * self.std
        else:
            rs = self.std
        hid = self._lstm(xn, s[:hd], s[hd : 2 * hd])
        z = np.dot(hid, self.w_heads)  # [mean | log-spread | gate logits]
        z += head_bias
        out = z[:n]
        if self.skip_w is not None:
            lin = np.dot(xn.reshape(-1), self.skip_w)
            if self.experts > 1:  # the highways' softmax mixture
                g = z[-self.experts :]
                g = np.exp(g - g.max())
                g /= g.sum()
                lin = np.dot(g, lin.reshape(self.experts, -1))
            out += lin
        mean = out.reshape(self.horizon, 3)
        mean *= rs
        mean += self.mean_out
        sd = None
        if spread:
            sd = z[n : 2 * n]
            np.maximum(sd, self.lo, out=sd)
            np.minimum(sd, self.hi, out=sd)
            np.exp(sd, sd)
            sd = sd.reshape(self.horizon, 3)
            sd *= rs
            sd = sd.astype(np.float64)
        return mean.astype(np.float64), sd
