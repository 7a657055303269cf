"""Honest baselines: persistence (more to come with the forecaster issue)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors.base import check_history

__all__ = ["Persistence"]


class Persistence:
    """Forecast that the deck stays where it was last measured."""

    def __init__(self, dt: float = 0.5, window: int = 40, horizon: int = 20) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be a finite number > 0 s, got {dt!r}")
        if int(window) != window or window < 1:
            raise ValueError(f"window: must be an integer >= 1, got {window!r}")
        if int(horizon) != horizon or horizon < 1:
            raise ValueError(f"horizon: must be an integer >= 1, got {horizon!r}")
        self.dt, self.window, self.horizon = float(dt), int(window), int(horizon)

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        h, batched = check_history(history, self.window)
        out = np.repeat(h[:, -1:, :], self.horizon, axis=1)
        return out if batched else out[0]
