"""The composite LSTM network in torch (:class:`LSTMNet`), trained by
:mod:`predictors.lstm_train`; :mod:`predictors.lstm` runs its export in numpy.

Import this module only to train: it imports torch.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from predictors.lstm_context import (
    _SCALE_EPS,
    context_features,
    context_filterbank,
    context_size,
)
from predictors.lstm_export import check_config

__all__ = ["LSTMNet"]


class LSTMNet(nn.Module):
    """Composite LSTM on normalised inputs ``(B, window, 3)`` → heads in normalised units.

    With ``context`` the input is ``(B, context, 3)``: the whole of it is summarised
    (:meth:`context_features`) into an embedding that sets the initial state, feeds
    the heads and (``experts`` > 1) weights a mixture of linear highways; the LSTM
    and the highways read its newest ``window`` rows."""

    def __init__(
        self,
        window: int,
        horizon: int,
        hidden: int,
        layers: int,
        chunk: int,
        scale_window: bool = False,
        skip: bool = False,
        gaussian: bool = False,
        context: int = 0,
        bands: int = 32,
        embed: int = 64,
        experts: int = 1,
        dt: float = 0.5,
    ) -> None:
        super().__init__()
        if window % chunk:
            raise ValueError(f"chunk: must divide window={window}, got {chunk}")
        self.window, self.horizon, self.chunk = window, horizon, chunk
        self.scale_window = scale_window
        self.context, self.layers, self.hidden = context, layers, hidden
        e = embed if context else 0
        self.lstm = nn.LSTM(3 * chunk, hidden, num_layers=layers, batch_first=True)
        self.head_multi = nn.Linear(hidden + e, 3 * horizon)
        self.head_one = nn.Linear(hidden, 3)
        self.experts = experts if (context and skip) else 1
        self.head_skip = (
            nn.Linear(3 * window, 3 * horizon * self.experts, bias=False) if skip else None
        )
        if self.head_skip is not None:
            nn.init.zeros_(self.head_skip.weight)
            if self.experts > 1:  # small distinct starts, so the experts can part
                nn.init.normal_(self.head_skip.weight, 0.0, 1e-3)
        self.head_logstd = nn.Linear(hidden + e, 3 * horizon) if gaussian else None
        self.ctx: nn.Linear | None = None
        if context:
            self._filterbank = tuple(
                v.astype(np.float32) for v in context_filterbank(context, dt, bands)
            )
            self.ctx = nn.Linear(context_size(bands), e)
            self.ctx_h = nn.Linear(e, layers * hidden)
            self.ctx_c = nn.Linear(e, layers * hidden)
            if self.experts > 1:
                self.ctx_gate = nn.Linear(e, self.experts)

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> LSTMNet:
        c = check_config(cfg)
        keys = (
            "window", "horizon", "hidden", "layers", "chunk", "scale_window", "skip", "gaussian",
        )  # fmt: skip
        extra = {k: c[k] for k in ("context", "bands", "embed", "experts") if k in c}
        return cls(**{k: c[k] for k in keys}, **extra, dt=c["dt"])

    def context_features(self, x: torch.Tensor) -> torch.Tensor:
        """The numpy runtime's :func:`predictors.lstm.context_features` of ``x``: the
        summary is an input, with no gradient, so both sides share one definition."""
        taper, weights = self._filterbank
        xn = x.detach().cpu().numpy().astype(np.float32, copy=False)
        return torch.from_numpy(context_features(xn, taper, weights, self.window))

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return ``(multi (B, horizon, 3), one_step (B, 3))``."""
        multi, one, _, _ = self.forward_full(x)
        return multi, one

    def forward_full(
        self, x: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor]:
        """``(multi, one_step, log_std or None, r)``: ``log_std`` (B, horizon, 3) in
        per-window units (add ``log r`` for normalised units); ``r`` (B, 1, 3) is the
        per-window RMS (ones without ``scale_window``)."""
        b = x.shape[0]
        r, state, e = None, None, None
        if self.ctx is not None:
            e = torch.tanh(self.ctx(self.context_features(x)))
            shape = (b, self.layers, self.hidden)
            h0 = torch.tanh(self.ctx_h(e)).reshape(shape).transpose(0, 1).contiguous()
            c0 = self.ctx_c(e).reshape(shape).transpose(0, 1).contiguous()
            state = (h0, c0)
            x = x[:, -self.window :]
        if self.scale_window:
            r = torch.sqrt(torch.mean(x * x, dim=1, keepdim=True) + _SCALE_EPS)
            x = x / r
        seq = x.reshape(b, self.window // self.chunk, 3 * self.chunk)
        out, _ = self.lstm(seq, state)
        last = out[:, -1]
        feat = last if e is None else torch.cat([last, e], dim=1)
        multi = self.head_multi(feat)
        if self.head_skip is not None:
            lin = self.head_skip(x.reshape(b, -1))
            if self.experts > 1:  # a mixture of linear highways, weighted by the context
                gate = torch.softmax(self.ctx_gate(e), dim=1)
                lin = torch.einsum("bm,bmk->bk", gate, lin.reshape(b, self.experts, -1))
            multi = multi + lin
        multi, one = multi.reshape(b, self.horizon, 3), self.head_one(last)
        log_std = None
        if self.head_logstd is not None:
            log_std = self.head_logstd(feat).reshape(b, self.horizon, 3)
        if r is not None:
            multi, one = multi * r, one * r[:, 0]
        else:
            r = torch.ones((b, 1, 3), dtype=x.dtype)
        return multi, one, log_std, r
