from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from predictors import Forecaster, load_forecaster
from predictors.lstm import default_lstm_path
from ship_landing_env.deck import SENSOR_NOISE_LEVELS, deck_model


def test_shipped_weights_are_small_and_described() -> None:
    path = default_lstm_path()
    assert path.stat().st_size < 2_000_000
    meta = json.loads(path.with_suffix(".json").read_text())
    # the command as it was run (the script is scripts/studies/train_forecaster.py now)
    assert meta["command"].startswith("python -m scripts.train_forecaster")
    assert meta["model"]["dt"] == 0.5 and meta["model"]["window"] == 40
    assert meta["train_seconds"] < 15 * 60
    assert {"train_sea_seeds", "val_sea_seeds", "val_nrmse_by_lead_s"} <= set(meta)


def test_shipped_lstm_forecasts_a_held_out_sea() -> None:
    f = load_forecaster("lstm")
    assert isinstance(f, Forecaster)
    assert (f.dt, f.window, f.horizon) == (0.5, 40, 20)
    model = deck_model("sea_state_5", rng=12345)  # not a training seed
    times = np.arange(400) * f.dt
    truth = model.motion(times)
    rng = np.random.default_rng(0)
    noisy = truth + rng.normal(size=truth.shape) * SENSOR_NOISE_LEVELS["mru"]
    starts = np.arange(0, 400 - 60, 3)
    hist = noisy[starts[:, None] + np.arange(40)]
    future = truth[starts[:, None] + 40 + np.arange(20)]
    pred = f.predict(hist)
    assert pred.shape == (len(starts), 20, 3)
    sd = truth.std(axis=0)
    nrmse = np.sqrt(np.mean((pred - future) ** 2, axis=0)) / sd  # (20, 3)
    assert np.all(nrmse[0] < 0.2)  # 0.5 s ahead
    assert np.all(nrmse[9] < 0.5)  # 5 s ahead
    # row k is (k + 1)·dt ahead: the row-shifted comparison is clearly worse
    shifted = np.sqrt(np.mean((pred[:, :-1] - future[:, 1:]) ** 2, axis=0)) / sd
    assert np.all(shifted[0] > 2 * nrmse[0])


@pytest.mark.parametrize("name", ["lstm", "lstm_sea", "lstm_sea_long", "ar", "persistence"])
def test_load_and_predict_import_no_torch(name: str) -> None:
    code = (
        "import sys, numpy as np\n"
        "from predictors import load_forecaster\n"
        f"f = load_forecaster({name!r})\n"
        "assert f.predict(np.zeros((f.window, 3))).shape == (f.horizon, 3)\n"
        "assert f.predict(np.zeros((5, f.window, 3))).shape == (5, f.horizon, 3)\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
        "assert 'ship_landing_env' not in sys.modules, 'the env was imported'\n"
        "print('ok')\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "ok"


@pytest.mark.parametrize(("name", "history_s"), [("lstm_sea", 60.0), ("lstm_sea_long", 300.0)])
def test_lstm_sea_is_described_and_has_a_spread_head(name: str, history_s: float) -> None:
    import assets

    path = assets.asset_path("forecaster", f"{name}.npz")
    assert path.stat().st_size < 2_000_000
    meta = json.loads(path.with_suffix(".json").read_text())
    # as it was run (scripts/studies/train_sea_forecaster.py now)
    assert meta["command"].startswith("python -m scripts.train_sea_forecaster")
    assert meta["train_seconds"] < 30 * 60
    f = load_forecaster(name)
    assert f.gaussian and (f.dt, f.horizon) == (0.5, 20)
    assert f.window * f.dt == meta["history_s"] == history_s
    assert f.recent * f.dt == 60.0  # the LSTM and the highway read the newest 60 s
    assert {"irregular sea state 3", "irregular sea state 7", "sine (Table 1)"} <= set(
        meta["validation"]
    )


@pytest.mark.parametrize("name", ["lstm_sea", "lstm_sea_long"])
def test_lstm_sea_beats_persistence_and_is_calibrated_on_a_held_out_irregular_sea(
    name: str,
) -> None:
    """On one irregular sea-state-5 sea (not a training seed) the LSTM for real seas must be
    far better than persistence at 2 and 5 s, and its 90 % interval must hold roughly 90 %
    of the truth (the first release's LSTM fails the first part: it is worse than
    persistence on irregular seas)."""
    from scripts.studies.irregular_data import irregular_sea, measure

    f = load_forecaster(name)
    model = irregular_sea(777_123, 5)
    n = 1400
    truth = model.motion(np.arange(n) * f.dt)
    noisy = measure(truth, 4)
    starts = np.arange(0, n - f.window - f.horizon, 5)
    hist = noisy[starts[:, None] + np.arange(f.window)]
    future = truth[starts[:, None] + f.window + np.arange(f.horizon)]
    mean, sd = f.predict_distribution(hist)
    naive = np.repeat(hist[:, -1:], f.horizon, axis=1)
    err = np.sqrt(np.mean((mean - future) ** 2, axis=0))
    err_naive = np.sqrt(np.mean((naive - future) ** 2, axis=0))
    for k in (3, 9):  # 2 s and 5 s
        assert np.all(err[k] < 0.6 * err_naive[k])
    inside = np.mean(np.abs(future - mean) <= 1.645 * sd)
    assert 0.8 < inside < 0.97
