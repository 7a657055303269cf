"""The ship's motion sensor (an MRU) of the first release: noisy samples of a deck
model's ``[heave m, pitch rad, roll rad]``. ``ship_landing_env.deck`` re-exports
these names (and ``ship_landing_env.deck_sensor``, the module's former path)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from ship_landing_env.deck.models import CompositeSineDeck

__all__ = ["SENSOR_NOISE_LEVELS", "DeckSensor", "sensor_noise_std"]

_DEG = math.pi / 180.0

SENSOR_NOISE_LEVELS: dict[str, tuple[float, float, float]] = {
    "none": (0.0, 0.0, 0.0),
    # MRU-class motion reference unit: heave 5 cm, pitch and roll 0.02° RMS
    "mru": (0.05, 0.02 * _DEG, 0.02 * _DEG),
}
"""Named per-channel Gaussian noise levels (standard deviations, [m, rad, rad])."""


def sensor_noise_std(noise: str | Sequence[float] | None) -> NDArray[np.float64]:
    """Resolve a noise spec (level name, 3 standard deviations, or None) to an array."""
    if noise is None:
        return np.zeros(3)
    if isinstance(noise, str):
        if noise not in SENSOR_NOISE_LEVELS:
            raise ValueError(
                f"sensor_noise: unknown level {noise!r}; allowed: {', '.join(SENSOR_NOISE_LEVELS)}"
                " or three standard deviations [m, rad, rad]"
            )
        return np.array(SENSOR_NOISE_LEVELS[noise], dtype=float)
    std = np.asarray(noise, dtype=float).ravel()
    if std.shape != (3,) or not np.all(np.isfinite(std)) or np.any(std < 0):
        raise ValueError(
            "sensor_noise: expected three finite standard deviations >= 0 [m, rad, rad], "
            f"got {noise!r}"
        )
    return std


class DeckSensor:
    """A ship motion sensor: samples [heave, pitch, roll] with Gaussian noise.

    ``noise`` is a level name from :data:`SENSOR_NOISE_LEVELS` (default
    ``"none"``, as in the paper's data) or three standard deviations.
    """

    def __init__(
        self,
        model: CompositeSineDeck,
        rate_hz: float = 2.0,
        noise: str | Sequence[float] | None = "none",
        rng: np.random.Generator | int | None = None,
    ) -> None:
        if not np.isfinite(rate_hz) or rate_hz <= 0:
            raise ValueError(f"rate_hz: must be a finite number > 0, got {rate_hz!r}")
        self.model = model
        self.rate_hz = float(rate_hz)
        self.noise_std = sensor_noise_std(noise)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)

    @property
    def dt(self) -> float:
        """Sample interval (s)."""
        return 1.0 / self.rate_hz

    def measure(self, t: ArrayLike) -> NDArray[np.float64]:
        """Noisy [heave, pitch, roll] at time(s) ``t``; shape ``t.shape + (3,)``."""
        true = self.model.motion(t)
        if not np.any(self.noise_std):
            return true
        return true + self.rng.normal(size=true.shape) * self.noise_std

    def sample(self, n: int, t0: float = 0.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``n`` samples ``dt`` apart from ``t0``: returns ``(times (n,), values (n, 3))``."""
        if int(n) != n or n < 1:
            raise ValueError(f"n: must be an integer >= 1, got {n!r}")
        times = np.asarray(float(t0) + np.arange(int(n)) * self.dt, dtype=np.float64)
        return times, self.measure(times)
