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


@pytest.mark.parametrize("name", ["lstm", "ar", "persistence"])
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
