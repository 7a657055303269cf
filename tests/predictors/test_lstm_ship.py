"""``lstm_ship_long``: the LSTM retrained across hulls and spectra loads from its
shipped export or a given one, refuses a path that is no path, and forecasts the
``-v2`` ship sea as its sidecar says it was trained to."""

from __future__ import annotations

import json

import numpy as np
import pytest

from assets import asset_path
from predictors import load_forecaster
from predictors.lstm import load_lstm_ship_long


def test_the_shipped_export_and_its_sidecar_agree() -> None:
    f = load_lstm_ship_long()
    meta = json.loads(asset_path("forecaster", "lstm_ship_long.json").read_text())
    assert meta["args"]["data"] == "ship"
    assert meta["args"]["ships"] == ["frigate", "destroyer"]  # the held-out opv is not in it
    assert f.window == max(meta["args"]["window"], meta["args"]["context"]) == 600
    assert f.dt == meta["args"]["dt"] == 0.5
    assert type(load_forecaster("lstm_ship_long")) is type(f)


def test_a_path_that_is_no_path_is_refused_by_name() -> None:
    with pytest.raises(TypeError, match=r"^path: expected a file path or None, got"):
        load_lstm_ship_long(path=3)  # type: ignore[arg-type]


def test_another_export_can_be_given() -> None:
    other = load_lstm_ship_long(path=asset_path("forecaster", "lstm_sea_long.npz"))
    assert other.window == 600


def test_it_forecasts_a_ship_sea_with_a_finite_calibrated_spread() -> None:
    from scripts.studies.ship_data import validation_series

    f = load_lstm_ship_long()
    (measured, truth) = validation_series(["frigate"], [5], 2, f.window + 20, f.dt)[
        "frigate sea state 5"
    ]
    mean, std = f.predict_distribution(measured[:, : f.window])
    assert mean.shape == std.shape == (2, 20, 3)
    assert np.isfinite(mean).all() and (std > 0).all()
    err = truth[:, f.window :] - mean
    sd = truth.reshape(-1, 3).std(axis=0)
    # its 2-s NRMSE on these two seas is 0.13-0.36; a broken
    # export or a wrong normalisation is far off
    nrmse_2s = np.sqrt(np.mean(err[:, 3] ** 2, axis=0)) / sd
    assert nrmse_2s.max() < 0.6, nrmse_2s  # a zero forecast: 0.89
