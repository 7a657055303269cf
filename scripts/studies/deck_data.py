"""Deck-motion series for training and benchmarking forecasters.

This module bridges the environment's deck models and the env-free
``predictors`` package: it draws seeded random Table-1 seas and samples them.
A module of the forecaster scripts, with no command line of its own.

Seed ranges (disjoint, so no benchmark sea is ever trained on):

* training seas: ``TRAIN_SEED0 + i``; validation seas: ``VAL_SEED0 + i``;
* benchmark seas: ``BENCH_SEED0 + i``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck import SENSOR_NOISE_LEVELS, CompositeSineDeck, deck_model

TRAIN_SEED0 = 1_000_000
VAL_SEED0 = 2_000_000
BENCH_SEED0 = 9_000_000
MRU_NOISE: tuple[float, float, float] = SENSOR_NOISE_LEVELS["mru"]


def random_seas(seeds: Sequence[int]) -> list[CompositeSineDeck]:
    """One random ``sea_state_5`` deck model per seed."""
    return [deck_model("sea_state_5", rng=int(s)) for s in seeds]


def sample_series(
    models: Sequence[CompositeSineDeck], n: int, dt: float, t0: float = 0.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """True motion of each model at ``t0 + k·dt``: ``(times (n,), motion (S, n, 3))``."""
    times = t0 + np.arange(n, dtype=np.float64) * dt
    return times, np.stack([m.motion(times) for m in models])


def add_noise(series: NDArray[np.float64], std: Sequence[float], seed: int) -> NDArray[np.float64]:
    """Series plus seeded Gaussian sensor noise of per-channel ``std`` (m, rad, rad)."""
    rng = np.random.default_rng(seed)
    return series + rng.normal(size=series.shape) * np.asarray(std, dtype=np.float64)
