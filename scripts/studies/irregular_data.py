"""Irregular-sea deck-motion series for fitting, validating and benchmarking forecasters.

The irregular counterpart of :mod:`scripts.studies.deck_data` (a module of the forecaster
scripts, with no command line of its own). A sea is
``deck_model("irregular", sea_state=s, rng=seed)``: JONSWAP waves × the frigate's
RAOs, heading uniform in 0–180° and speed uniform in 0–20 kn (the defaults of
:func:`ship_landing_env.seas.irregular_deck`, as the ``*Irregular-v1`` ids draw
them). Channels are [heave, pitch, roll] at the ship's centre of gravity, which
is what the data link delivers; the pad is at ``FLIGHT_DECK_LEVER_ARM``.

Seed ranges (disjoint from each other and from the sine seas' ranges of
:mod:`scripts.studies.deck_data`, which use ``SEED0 + i`` with ``i < 10_000``):

* fitting seas: ``IRR_TRAIN_SEED0 + 10_000·sea_state + i``;
* validation seas (every choice of order, window and damping is made on these):
  ``IRR_VAL_SEED0 + 10_000·sea_state + i``;
* reporting seas (run once, after the choices are frozen):
  ``IRR_BENCH_SEED0 + 10_000·sea_state + i``.

Sensor noise is the realistic data link's (:class:`~ship_landing_env.sim.sensors.ShipLinkParams`
defaults, the ``-v1`` ids' MRU): heave ``1σ = max(5 cm, 5 % of |h|)``, pitch and
roll 0.02°, white. The link's 0.1 s latency does not change a history: rows are
the MRU's samples at their own time stamps, and forecast row k is ``(k+1)·dt``
after the newest one (the consumer accounts for the age).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from scripts.studies.deck_data import BENCH_SEED0, TRAIN_SEED0, VAL_SEED0
from ship_landing_env.deck import deck_model
from ship_landing_env.seas import IrregularSeaDeck
from ship_landing_env.sim.sensors import ShipLinkParams

IRR_OFFSET = 500_000
IRR_TRAIN_SEED0 = TRAIN_SEED0 + IRR_OFFSET
IRR_VAL_SEED0 = VAL_SEED0 + IRR_OFFSET
IRR_BENCH_SEED0 = BENCH_SEED0 + IRR_OFFSET
_PER_STATE = 10_000

_LINK = ShipLinkParams()
LINK_NOISE: tuple[float, float, float] = (
    _LINK.heave_noise_m,
    _LINK.angle_noise_rad,
    _LINK.angle_noise_rad,
)
"""White 1σ floor of the data link's [h, θ, φ] (m, rad, rad)."""
LINK_HEAVE_FRACTION: float = _LINK.heave_noise_fraction
"""Heave 1σ is at least this fraction of |h|."""


def sea_seeds(split: str, sea_state: int, n: int) -> list[int]:
    """Seeds of ``n`` seas of one split (``"train"``, ``"val"`` or ``"bench"``)."""
    base = {"train": IRR_TRAIN_SEED0, "val": IRR_VAL_SEED0, "bench": IRR_BENCH_SEED0}
    if split not in base:
        raise ValueError(f"split: expected 'train', 'val' or 'bench', got {split!r}")
    if not 0 < n <= _PER_STATE:
        raise ValueError(f"n: must be in [1, {_PER_STATE}], got {n!r}")
    return [base[split] + _PER_STATE * int(sea_state) + i for i in range(n)]


def irregular_sea(seed: int, sea_state: int = 5) -> IrregularSeaDeck:
    """One random irregular sea (random heading and speed), drawn from ``seed``."""
    model = deck_model("irregular", sea_state=int(sea_state), rng=int(seed))
    assert isinstance(model, IrregularSeaDeck)
    return model


def link_noise_std(truth: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per-sample 1σ of the link's noise on ``truth`` ``(..., 3)``."""
    std = np.broadcast_to(np.asarray(LINK_NOISE, dtype=np.float64), truth.shape).copy()
    std[..., 0] = np.maximum(std[..., 0], LINK_HEAVE_FRACTION * np.abs(truth[..., 0]))
    return std


def measure(truth: NDArray[np.float64], seed: int) -> NDArray[np.float64]:
    """``truth`` as the data link delivers it: plus seeded white noise (:func:`link_noise_std`)."""
    rng = np.random.default_rng([int(seed), 7])
    return truth + rng.standard_normal(truth.shape) * link_noise_std(truth)


def sea_series(
    seeds: Sequence[int], sea_state: int, n: int, dt: float, t0: float = 0.0
) -> tuple[list[IrregularSeaDeck], NDArray[np.float64], NDArray[np.float64]]:
    """Models, true motion ``(S, n, 3)`` and measured motion ``(S, n, 3)`` at ``t0 + k·dt``."""
    models = [irregular_sea(s, sea_state) for s in seeds]
    times = t0 + np.arange(n, dtype=np.float64) * dt
    truth = np.stack([m.motion(times) for m in models])
    measured = np.stack([measure(x, s) for x, s in zip(truth, seeds)])
    return models, truth, measured
