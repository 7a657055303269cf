"""Torch-free inference of the composite LSTM forecaster (numpy only).

The export (:mod:`predictors.lstm_export`) is one ``.npz`` holding the torch-layout
weights, the per-channel normalisation fitted on training data, and the model config
as JSON. At load time the weights are *fused* for a fast forward:

* inputs are normalised per channel with the training statistics (and, when
  ``scale_window`` is set, divided by each window's own RMS per channel, the
  output multiplied back, which makes the network amplitude-invariant);
* with ``skip`` a linear map from the whole window to the forecast is added to
  the LSTM head (an "autoregressive highway" as in LSTNet);
* gates are reordered to ``[i, f, o, g]`` and the sigmoid rows pre-scaled by
  ½, so one ``tanh`` over all ``4H`` gate pre-activations gives every gate
  (``σ(z) = ½ tanh(z/2) + ½``);
* the input projection of every time step is one matmul before the loop; each
  recurrent step is one ``(B, H) @ (H, 4H)`` matmul plus a few in-place ops.

With ``gaussian`` a third head gives the log standard deviation of every
forecast row (in the same per-window units as the mean), so
:meth:`LSTMForecaster.predict_distribution` returns ``(mean, std)``; its bias
holds the calibration factor fitted on validation seas.

With ``context`` (rows of a longer history, e.g. 600 = 300 s) the forecaster
reads that many rows: a spectral summary of all of them
(:func:`~predictors.lstm_context.context_features`) is embedded, and the embedding
sets the LSTM's initial state, feeds the heads and, with ``experts`` > 1, weights a
softmax mixture of linear highways; the LSTM and the highways still read the newest
``window`` rows.

``chunk`` consecutive samples form one LSTM input vector (``3·chunk``
features), so a 40-sample window is ``40 / chunk`` recurrent steps; every
sample is still seen. The shipped landing model uses ``chunk = 4``
(10 steps), which is what makes batch-1 forecasts fast in plain numpy.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import ArgumentTypeError, check_integer, describe
from predictors.base import check_history
from predictors.limits import WINDOW_MAX
from predictors.lstm_batch1 import BatchOnePlan
from predictors.lstm_context import (
    _BAND_FLOOR,
    _SCALE_EPS,
    context_features,
    context_filterbank,
    context_size,
)
from predictors.lstm_export import (
    CONFIG_KEYS,
    CONTEXT_KEYS,
    EXPORT_FORMAT_VERSION,
    OPTIONAL_KEYS,
    check_config,
    load_export,
    save_export,
)

__all__ = [
    "CONFIG_KEYS",
    "CONTEXT_KEYS",
    "EXPORT_FORMAT_VERSION",
    "OPTIONAL_KEYS",
    "LSTMForecaster",
    "check_config",
    "context_features",
    "context_filterbank",
    "context_size",
    "default_lstm_path",
    "load_export",
    "load_lstm",
    "load_lstm_sea",
    "save_export",
]


def lstm_sea_path() -> Path:
    """The LSTM for real seas (``assets/forecaster/lstm_sea.npz``, with a spread head)."""
    import assets

    return assets.asset_path("forecaster", "lstm_sea.npz")


def lstm_sea_long_path() -> Path:
    """The LSTM for real seas with a long-history context (``lstm_sea_long.npz``)."""
    import assets

    return assets.asset_path("forecaster", "lstm_sea_long.npz")


def lstm_ship_long_path() -> Path:
    """The long-history LSTM retrained across hulls and spectra (``lstm_ship_long.npz``)."""
    import assets

    return assets.asset_path("forecaster", "lstm_ship_long.npz")


def default_lstm_path() -> Path:
    """The shipped landing forecaster export (``assets/forecaster/lstm_ss5.npz``)."""
    # ``assets`` is a data package installed beside ``predictors``; locate it
    # without importing the environment.
    import assets

    return assets.asset_path("forecaster", "lstm_ss5.npz")


def _fuse_gates(w: NDArray[np.float64], hidden: int) -> NDArray[np.float64]:
    """torch gate order [i, f, g, o] → [o, i, f, g], sigmoid rows scaled by ½.

    The order puts the two gates of the cell update, [i, f], next to each other,
    so that with the cell state stored right after g one multiply gives
    [i·g, f·c] (see :meth:`LSTMForecaster._last_hidden`)."""
    i, f, g, o = (w[k * hidden : (k + 1) * hidden] for k in range(4))
    return np.concatenate([0.5 * o, 0.5 * i, 0.5 * f, g], axis=0)


class LSTMForecaster:
    """The composite LSTM forecaster, run in numpy (imports no torch).

    ``predict`` returns the direct multi-horizon head (all ``horizon`` rows in
    one pass); :meth:`predict_one_step` returns the one-step head.
    """

    def __init__(
        self,
        arrays: dict[str, NDArray],
        config: dict[str, Any],
        dtype: Any = np.float32,
        context_every: int = 1,
    ) -> None:
        cfg = check_config(config)
        self.context_every = check_integer("context_every", context_every, 1, WINDOW_MAX)
        self.dtype = np.dtype(dtype)
        self.config = cfg
        self.dt, self.window, self.horizon = cfg["dt"], cfg["window"], cfg["horizon"]
        self.hidden, self.layers, self.chunk = cfg["hidden"], cfg["layers"], cfg["chunk"]
        self.scale_window, self.skip = cfg["scale_window"], cfg["skip"]
        self.steps = self.window // self.chunk
        self.recent = self.window  # rows the LSTM and the highway read
        self.context = int(cfg.get("context", 0))
        if self.context:  # the forecaster consumes the long history; the LSTM its tail
            self.window = self.context
        self._half = np.array(0.5, dtype=self.dtype)
        self._inv_window = np.array(1.0 / self.recent, dtype=self.dtype)
        self._eps = np.array(_SCALE_EPS, dtype=self.dtype)
        a = {k: np.asarray(v, dtype=np.float64) for k, v in arrays.items()}
        dt_ = self.dtype
        self._mean, self._inv_std = a["mean"].astype(dt_), (1.0 / a["std"]).astype(dt_)
        self._std_h = np.tile(a["std"], self.horizon).astype(dt_)
        self._mean_h = np.tile(a["mean"], self.horizon).astype(dt_)
        h = self.hidden
        self._w_in = [
            np.ascontiguousarray(_fuse_gates(a[f"w_ih_l{k}"], h).T).astype(dt_)
            for k in range(self.layers)
        ]
        self._b = [
            _fuse_gates((a[f"b_ih_l{k}"] + a[f"b_hh_l{k}"])[:, None], h)[:, 0].astype(dt_)
            for k in range(self.layers)
        ]
        self._w_rec = [
            np.ascontiguousarray(_fuse_gates(a[f"w_hh_l{k}"], h).T).astype(dt_)
            for k in range(self.layers)
        ]
        self._skip_w = np.ascontiguousarray(a["head_skip_w"].T).astype(dt_) if self.skip else None
        self._one_w = np.ascontiguousarray(a["head_one_w"].T).astype(dt_)
        self._one_b = a["head_one_b"].astype(dt_)
        if self.context:
            self._taper, self._bands = (
                v.astype(dt_) for v in context_filterbank(self.context, self.dt, cfg["bands"])
            )
            self._ctx_w = np.ascontiguousarray(a["ctx_w"].T).astype(dt_)
            self._ctx_b = a["ctx_b"].astype(dt_)
            rows = [slice(k * h, (k + 1) * h) for k in range(self.layers)]
            self._ctx_state = [  # per layer: ((W, b) of h0, (W, b) of c0)
                tuple(
                    (
                        np.ascontiguousarray(a[f"ctx_{part}_w"][r].T).astype(dt_),
                        a[f"ctx_{part}_b"][r].astype(dt_),
                    )
                    for part in ("h", "c")
                )
                for r in rows
            ]
        self.experts = int(cfg.get("experts", 1)) if self.skip else 1
        self.gaussian = cfg["gaussian"]
        # The heads that read [last hidden, context] side by side in one product:
        # the mean, the log-spread (gaussian) and the highways' gate logits (which
        # read the context only: zero rows for the hidden state).
        w_parts, b_parts = [a["head_multi_w"]], [a["head_multi_b"]]
        if self.gaussian:
            w_parts.append(a["head_logstd_w"])
            b_parts.append(a["head_logstd_b"])
        if self.experts > 1:
            w_parts.append(np.concatenate([np.zeros((self.experts, h)), a["ctx_gate_w"]], axis=1))
            b_parts.append(a["ctx_gate_b"])
        self._heads_w = np.ascontiguousarray(np.concatenate(w_parts, axis=0).T).astype(dt_)
        self._heads_b = np.concatenate(b_parts).astype(dt_)
        self._n_out = 3 * self.horizon
        # Long-context models only: the others (the paper's `lstm`, whose -v0 episodes
        # are frozen bit for bit, and `lstm_sea`) keep the batched path's rounding.
        one_layer_context = self.layers == 1 and bool(self.context)
        if self.context_every > 1 and not one_layer_context:
            raise ValueError(
                "context_every: only a one-layer model with a long-history context reuses "
                f"its context (config.context > 0, layers 1); got {self.context_every} "
                f"for context {self.context} and {self.layers} layer(s): use 1"
            )
        self._batch1 = BatchOnePlan(self, _BAND_FLOOR, _SCALE_EPS) if one_layer_context else None

    @classmethod
    def from_file(
        cls, path: str | Path, dtype: Any = np.float32, context_every: int = 1
    ) -> LSTMForecaster:
        arrays, cfg = load_export(path)
        return cls(arrays, cfg, dtype=dtype, context_every=context_every)

    def _embed(self, xn: NDArray) -> NDArray:
        """The context embedding ``(B, embed)`` of normalised long histories."""
        e = context_features(xn, self._taper, self._bands, self.recent) @ self._ctx_w
        e += self._ctx_b
        return np.tanh(e, out=e)

    def _initial_state(self, e: NDArray, layer: int) -> tuple[NDArray, NDArray]:
        """``(h0, c0)`` of one layer from the context embedding."""
        (wh, bh), (wc, bc) = self._ctx_state[layer]
        return np.tanh(e @ wh + bh), e @ wc + bc

    def _normalise(self, x: NDArray[np.float64]) -> tuple[NDArray, NDArray | None, NDArray | None]:
        """The recent rows normalised (and, with ``scale_window``, rescaled by their RMS),
        the scales, and the context embedding (None without a context)."""
        xn = x.astype(self.dtype)
        xn -= self._mean
        xn *= self._inv_std
        e = None
        if self.context:
            e = self._embed(xn)
            xn = np.ascontiguousarray(xn[:, -self.recent :])
        if not self.scale_window:
            return xn, None, e
        r = np.einsum("bwc,bwc->bc", xn, xn)[:, None, :]
        r *= self._inv_window  # 0-d constants: cheaper per call than Python floats
        r += self._eps
        np.sqrt(r, out=r)
        xn /= r
        return xn, r, e

    def _last_hidden(self, xn: NDArray, e: NDArray | None = None) -> NDArray:
        """Run the stack over normalised ``(B, window, 3)``; return the last ``(B, H)``.

        Gate rows are fused ``[o, i, f, g]`` with the sigmoid rows pre-scaled by ½,
        so one ``tanh`` gives all four gates (σ(x) = (tanh(x/2) + 1) / 2). Buffers
        and views are made once per layer. Batch 1 (the env's case) and batches
        run the same arithmetic in two loops, each laid out for its cost: at batch
        1 numpy's per-call overhead is the cost, at batch 64 memory access."""
        b, hd = xn.shape[0], self.hidden
        seq = xn.reshape(b, self.steps, 3 * self.chunk)
        hid = np.zeros((b, hd), dtype=self.dtype)
        for layer in range(self.layers):
            proj = seq @ self._w_in[layer]
            proj += self._b[layer]
            last = layer + 1 == self.layers
            outs = None if last else np.empty((b, self.steps, hd), dtype=self.dtype)
            run = self._layer_one if b == 1 else self._layer_batch
            init = None if e is None else self._initial_state(e, layer)
            hid = run(proj, self._w_rec[layer], outs, init)
            if outs is not None:
                seq = outs
        return hid

    def _layer_one(
        self,
        proj: NDArray,
        w_rec: NDArray,
        outs: NDArray | None,
        init: tuple[NDArray, NDArray] | None = None,
    ) -> NDArray:
        """One layer at batch 1 on 1-D views, with ``np.dot`` and 0-d constants (both
        cheaper per call than their 2-D and Python-scalar forms). The cell state
        sits right after ``g`` in the gate buffer, so ``[i, f] · [g, c]`` is one
        multiply."""
        hd, half, steps = self.hidden, self._half, proj[0]
        buf = np.empty(5 * hd, dtype=self.dtype)
        z, sig, go = buf[: 4 * hd], buf[: 3 * hd], buf[:hd]
        gi, gg = buf[hd : 2 * hd], buf[3 * hd : 4 * hd]
        i_f, g_c, c = buf[hd : 3 * hd], buf[3 * hd :], buf[4 * hd :]
        prod = np.empty(2 * hd, dtype=self.dtype)
        p_ig, p_fc = prod[:hd], prod[hd:]
        tc, hid = np.empty(hd, dtype=self.dtype), np.empty(hd, dtype=self.dtype)
        zero = init is None  # the state starts at zero, so step 0 has no recurrent term
        if init is not None:
            hid[:], c[:] = init[0][0], init[1][0]
        for t in range(self.steps):  # out= given by position: cheaper per call
            if t == 0 and zero:
                np.tanh(steps[0], z)
            else:
                np.dot(hid, w_rec, z)
                np.add(z, steps[t], z)
                np.tanh(z, z)
            np.multiply(sig, half, sig)
            np.add(sig, half, sig)
            if t == 0 and zero:
                np.multiply(gi, gg, c)  # c starts at zero
            else:
                np.multiply(i_f, g_c, prod)
                np.add(p_ig, p_fc, c)
            np.tanh(c, tc)
            np.multiply(go, tc, hid)
            if outs is not None:
                outs[0, t] = hid
        return hid[None]

    def _layer_batch(
        self,
        proj: NDArray,
        w_rec: NDArray,
        outs: NDArray | None,
        init: tuple[NDArray, NDArray] | None = None,
    ) -> NDArray:
        """One layer on a batch: contiguous ``(B, ·)`` buffers for the gates and the cell."""
        b, hd = proj.shape[0], self.hidden
        z = np.empty((b, 4 * hd), dtype=self.dtype)
        sig, go, gi = z[:, : 3 * hd], z[:, :hd], z[:, hd : 2 * hd]
        gf, gg = z[:, 2 * hd : 3 * hd], z[:, 3 * hd :]
        c, tc = np.empty((b, hd), dtype=self.dtype), np.empty((b, hd), dtype=self.dtype)
        hid = np.empty((b, hd), dtype=self.dtype)
        zero = init is None
        if init is not None:
            hid[:], c[:] = init
        for t in range(self.steps):
            if t == 0 and zero:
                np.tanh(proj[:, 0], out=z)
            else:
                np.matmul(hid, w_rec, out=z)
                z += proj[:, t]
                np.tanh(z, out=z)
            sig *= 0.5
            sig += 0.5
            if t == 0 and zero:
                np.multiply(gi, gg, out=c)  # c starts at zero
            else:
                np.multiply(gi, gg, out=tc)
                c *= gf
                c += tc
            np.tanh(c, out=tc)
            np.multiply(go, tc, out=hid)
            if outs is not None:
                outs[:, t] = hid
        return hid

    def _heads(
        self, history: ArrayLike, spread: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, bool]:
        x, batched = check_history(history, self.window)
        if not batched and self._batch1 is not None:  # the env's case: fewer numpy calls
            mean1, sd1 = self._batch1.run(x[0], spread)
            return mean1[None], None if sd1 is None else sd1[None], False
        b = x.shape[0]
        xn, r, e = self._normalise(x)
        last = self._last_hidden(xn, e)
        feat = last if e is None else np.concatenate([last, e], axis=1)
        z = feat @ self._heads_w  # [mean | log-spread | gate logits]
        z += self._heads_b
        n = self._n_out
        out = z[:, :n]
        if self._skip_w is not None:
            lin = xn.reshape(b, -1) @ self._skip_w
            if self.experts > 1:  # a mixture of linear highways, weighted by the context
                g = z[:, -self.experts :]
                g = np.exp(g - g.max(axis=1, keepdims=True))
                g /= g.sum(axis=1, keepdims=True)
                lin = np.einsum("bm,bmk->bk", g, lin.reshape(b, self.experts, -1))
            out += lin
        out = out.reshape(b, self.horizon, 3)
        sd = None
        if spread:
            sd = z[:, n : 2 * n]
            np.maximum(sd, -20.0, out=sd)
            np.minimum(sd, 20.0, out=sd)
            np.exp(sd, out=sd)
            sd = sd.reshape(b, self.horizon, 3)
            if r is not None:
                sd *= r
            sd = (sd.reshape(b, -1) * self._std_h).astype(np.float64).reshape(b, self.horizon, 3)
        if r is not None:
            out *= r
        flat = out.reshape(b, -1)
        flat *= self._std_h
        flat += self._mean_h
        return out.astype(np.float64), sd, batched

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        """``(window, 3)`` → ``(horizon, 3)``; ``(B, window, 3)`` → ``(B, horizon, 3)``."""
        res, _, batched = self._heads(history, spread=False)
        return res if batched else res[0]

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)`` of a Gaussian forecast, each shaped as :meth:`predict`'s output.

        Only exports trained with ``gaussian`` have a spread head; others raise
        ``ValueError``."""
        if not self.gaussian:
            raise ValueError(
                "predict_distribution: this export has no spread head (config.gaussian is "
                "false); train with gaussian=True"
            )
        mean, sd, batched = self._heads(history, spread=True)
        assert sd is not None
        return (mean, sd) if batched else (mean[0], sd[0])

    def predict_one_step(self, history: ArrayLike) -> NDArray[np.float64]:
        """One-step head: the sample ``dt`` after the last row; ``(3,)`` or ``(B, 3)``."""
        x, batched = check_history(history, self.window)
        xn, r, e = self._normalise(x)
        out = self._last_hidden(xn, e) @ self._one_w + self._one_b
        if r is not None:
            out *= r[:, 0]
        res = (out / self._inv_std + self._mean).astype(np.float64)
        return res if batched else res[0]


def load_lstm(path: str | Path | None = None) -> LSTMForecaster:
    """Load an export (default: the shipped landing forecaster) into the numpy runtime."""
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    return LSTMForecaster.from_file(default_lstm_path() if path is None else path)


def load_lstm_sea(path: str | Path | None = None) -> LSTMForecaster:
    """Load the LSTM trained for real seas (sine and irregular seas of sea states 3–7,
    the data link's noise, a calibrated Gaussian spread head); ``path=`` loads another
    export. Trained by ``python -m scripts.studies.train_sea_forecaster``."""
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    return LSTMForecaster.from_file(lstm_sea_path() if path is None else path)


def load_lstm_sea_long(
    path: str | Path | None = None, context_every: int | None = None
) -> LSTMForecaster:
    """Load the LSTM for real seas that also reads a long history: a spectral summary of
    the last ``context`` rows sets its initial state (``config.context``), and it
    declares that long ``window``; ``path=`` loads another export. Trained by
    ``python -m scripts.studies.train_sea_forecaster --context N``.

    ``context_every``: at batch 1, the summary is recomputed on every n-th history
    when each is the last one moved on by one sample (the env's calls), and reused in
    between. None takes the validated choice from the export's sidecar (its
    ``.json`` beside the ``.npz``: ``assets/forecaster/lstm_sea_long.json`` for the
    shipped model, written by ``python -m scripts.studies.refresh_validation``), and 1 when
    the sidecar has none."""
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    export = Path(lstm_sea_long_path() if path is None else path)
    if context_every is None:
        context_every = 1
        sidecar = export.with_suffix(".json")
        if sidecar.is_file():
            try:
                context_every = json.loads(sidecar.read_text()).get("context_every", 1)
            except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError) as exc:
                raise ValueError(f"path: unreadable sidecar {sidecar}: {exc}") from exc
    return LSTMForecaster.from_file(export, context_every=context_every)


def load_lstm_ship_long(
    path: str | Path | None = None, context_every: int | None = None
) -> LSTMForecaster:
    """Load ``lstm_sea_long``'s network retrained on the ``-v2`` ship sea across the
    training hull classes (frigate, destroyer) and spectral shapes (Torsethaugen wind
    sea + swell, JONSWAP of γ 1–5), by ``python -m scripts.studies.train_sea_forecaster
    --data ship`` (the command is in its ``.json``); ``path=`` and ``context_every`` as
    for :func:`load_lstm_sea_long` (no interval was validated for this export, so the
    shipped file re-reads its context on every window)."""
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path: expected a file path or None, got {describe(path)}")
    return load_lstm_sea_long(
        path=lstm_ship_long_path() if path is None else path, context_every=context_every
    )
