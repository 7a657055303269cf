"""scripts/studies/ship_data.py: the fitting seas keep the held-out families out."""

from __future__ import annotations

import numpy as np
import pytest

from scripts.studies.ship_data import (
    FIT_SEED0,
    GAMMA_RANGE,
    fit_sea,
    fit_seed,
    fit_series,
    validation_series,
)
from scripts.studies.window_calibration import HELD_OUT, SEED0, TRAINING, sea


def test_fitting_seeds_are_none_of_the_window_studys_seeds() -> None:
    fitting = {fit_seed(c, s, i) for c in TRAINING for s in (3, 4, 5, 6, 7) for i in (0, 999)}
    assert min(fitting) >= FIT_SEED0
    studied = {sea(f, sp, s, i)[1] for f in TRAINING + HELD_OUT for sp in SEED0
               for s in (3, 4, 5, 6, 7) for i in (0, 999)}  # fmt: skip
    assert not fitting & studied
    assert max(studied) < FIT_SEED0


def test_no_patrol_vessel_and_no_peaked_gamma_in_the_fitting_seas() -> None:
    with pytest.raises(ValueError, match="ship: must be a training family's hull"):
        fit_seed("opv", 5, 0)
    with pytest.raises(ValueError, match=r"i: must be in \[0, 1000\)"):
        fit_seed("frigate", 5, 1000)
    drawn = [fit_sea(c, 5, i)[2] for c in TRAINING for i in range(12)]
    gammas = [d["gamma"] for d in drawn if not d["swell"]]
    assert gammas and all(GAMMA_RANGE[0] <= g <= GAMMA_RANGE[1] < 7.0 for g in gammas)
    assert any(d["swell"] for d in drawn)
    model, seed, opts = fit_sea("destroyer", 4, 3)
    assert model.ship.ship == "destroyer" and seed == fit_seed("destroyer", 4, 3)
    assert fit_sea("destroyer", 4, 3)[2] == opts  # a seed is one sea


def test_series_shapes_and_validation_groups() -> None:
    truth, records = fit_series(("frigate",), (5,), 2, 40, 0.5)
    assert truth.shape == (2, 40, 3) and np.isfinite(truth).all()
    assert [r["seed"] for r in records] == [fit_seed("frigate", 5, i) for i in (0, 1)]
    groups = validation_series(("destroyer",), (6,), 1, 40, 0.5)
    ((measured, true),) = groups.values()
    assert list(groups) == ["destroyer sea state 6"] and measured.shape == true.shape == (1, 40, 3)
    assert not np.array_equal(measured, true)  # the link's noise is on the inputs
