"""A forecaster that a test adds to :mod:`predictors.registry`: the deck at rest.

It forecasts zero motion at every lead with a spread of one, so it has the
interface of a forecaster with ``predict_distribution`` and nothing else.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors.base import check_history


class ZeroForecaster:
    """Zero heave, pitch and roll at every lead; a spread of one."""

    def __init__(self, dt: float = 0.5, window: int = 8, horizon: int = 20) -> None:
        self.dt, self.window, self.horizon = float(dt), int(window), int(horizon)

    def predict(self, history: ArrayLike) -> NDArray[np.float64]:
        h, batched = check_history(history, self.window)
        out = np.zeros((h.shape[0], self.horizon, 3))
        return out if batched else out[0]

    def predict_distribution(
        self, history: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        mean = self.predict(history)
        return mean, np.ones_like(mean)


def load_zero(dt: float = 0.5, window: int = 8, horizon: int = 20) -> ZeroForecaster:
    """The builder the registry entry names."""
    return ZeroForecaster(dt, window, horizon)
