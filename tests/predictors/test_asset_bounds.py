"""Bounded asset files and forecasters (predictors.limits): sizes checked when a
forecaster file is read and when an env is given a forecaster, values that would be
infinite in the float32 observation refused, damaged weights, RAO tables and URDFs
named in the error."""

from __future__ import annotations

import json
import re
import shutil
import time
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401
from assets import asset_path
from predictors.ar_long import load_ar_long
from predictors.baselines import Persistence
from predictors.kalman import load_kalman
from predictors.limits import (
    AR_ORDER_MAX,
    DT_MIN_S,
    NPZ_INFLATED_MAX_BYTES,
    WEIGHT_ABS_MAX,
    WINDOW_MAX,
    check_npz_size,
)
from predictors.linear_direct import load_linear_direct
from predictors.lstm_export import load_export
from ship_landing_env.obs import FORECAST_SCALE
from ship_landing_env.seas import raos
from ship_landing_env.sim import world


def _choice_file(tmp_path: Path, name: str, **config: Any) -> Path:
    data = json.loads(asset_path("forecaster", name).read_text())
    data["config"].update(config)
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


# --- forecaster files: sizes with documented upper bounds ---------------------------------
@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("window", 1e7, f"1..{WINDOW_MAX}"),
        ("window", 10**7, f"1..{WINDOW_MAX}"),
        ("order", 5000, f"1..{AR_ORDER_MAX}"),
        ("horizon", 10**6, "1..10000"),
        ("window", 2.5, f"1..{WINDOW_MAX}"),
        ("window", "600", f"1..{WINDOW_MAX}"),
        ("dt", 1e-6, f"[{DT_MIN_S:g}, 10]"),
        ("refit_every", -1, f"1..{WINDOW_MAX}"),
    ],
)
def test_an_ar_long_file_with_a_huge_size_fails_fast_naming_file_and_field(
    tmp_path: Path, field: str, value: object, allowed: str
) -> None:
    path = _choice_file(tmp_path, "ar_long.json", **{field: value})
    start = time.perf_counter()
    with pytest.raises(ValueError) as err:
        load_ar_long(path=path)
    assert time.perf_counter() - start < 1.0  # nothing allocated
    text = str(err.value)
    assert str(path) in text and f"config.{field}" in text and allowed in text, text


def test_a_kalman_file_with_a_huge_periodogram_is_refused(tmp_path: Path) -> None:
    path = _choice_file(tmp_path, "kalman.json", nfft=2**30)
    with pytest.raises(ValueError, match=r"config\.nfft must be an integer in 1\.\.1048576"):
        load_kalman(path=path)


def test_the_shipped_files_are_inside_the_bounds() -> None:
    from predictors.ar_long import load_ar_long_20min

    load_ar_long()
    load_ar_long_20min()
    load_kalman()
    for name in ("linear_ss5.npz", "linear_irregular.npz"):
        load_linear_direct(asset_path("forecaster", name))
    for name in ("lstm_ss5.npz", "lstm_sea.npz", "lstm_sea_long.npz", "lstm_ship_long.npz"):
        load_export(asset_path("forecaster", name))


def _rewrite_npz(src: Path, dst: Path, change: dict[str, Any]) -> Path:
    with np.load(src) as d:
        files = {k: d[k] for k in d.files}
    meta = json.loads(str(files["meta_json"]))
    for key, value in change.items():
        if key.startswith("meta."):
            meta[key[5:]] = value
        elif key.startswith("config."):
            meta["config"][key[7:]] = value
        else:
            files[key] = value(files[key])
    files["meta_json"] = np.array(json.dumps(meta))
    np.savez(dst, **files)
    return dst


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"weights": lambda w: w * 1e300}, "entry 'weights' holds a value of magnitude"),
        ({"weights": lambda w: w * 1e10}, re.escape(f"limit of {WEIGHT_ABS_MAX:g}")),
        ({"std_coef": lambda c: c * np.inf}, "entry 'std_coef' holds NaN or infinite"),
        ({"meta.window": 10**8}, "window must be an integer in 1..100000"),
        ({"meta.dt": 1e-9}, r"dt must be a number of seconds in \[0.01, 10\]"),
    ],
)
def test_a_damaged_linear_forecaster_is_refused_at_load(
    tmp_path: Path, change: dict[str, Any], match: str
) -> None:
    path = _rewrite_npz(asset_path("forecaster", "linear_ss5.npz"), tmp_path / "lin.npz", change)
    with pytest.raises(ValueError, match=match) as err:
        load_linear_direct(path)
    assert str(path) in str(err.value)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"config.hidden": 10**6}, "config.hidden must be an integer in 1..4096"),
        ({"config.layers": 1000}, "config.layers must be an integer in 1..16"),
        ({"config.window": 1e7}, "config.window must be an integer in 1..100000"),
        ({"head_one_w": lambda w: w * 1e30}, "entry 'head_one_w' holds a value of magnitude"),
    ],
)
def test_a_damaged_lstm_export_is_refused_at_load(
    tmp_path: Path, change: dict[str, Any], match: str
) -> None:
    path = _rewrite_npz(asset_path("forecaster", "lstm_ss5.npz"), tmp_path / "lstm.npz", change)
    with pytest.raises(ValueError, match=match) as err:
        load_export(path)
    assert str(path) in str(err.value)


def test_an_npz_that_inflates_past_the_limit_is_refused_before_loading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import predictors.limits as limits

    assert NPZ_INFLATED_MAX_BYTES == 256 * 2**20
    path = tmp_path / "lin.npz"
    shutil.copy(asset_path("forecaster", "linear_ss5.npz"), path)
    with zipfile.ZipFile(path) as zf:
        size = sum(i.file_size for i in zf.infolist())
    monkeypatch.setattr(limits, "NPZ_INFLATED_MAX_BYTES", size - 1)
    with pytest.raises(ValueError, match=f"inflate to {size} bytes") as err:
        load_linear_direct(path)
    assert str(path) in str(err.value) and str(size - 1) in str(err.value)
    check_npz_size(tmp_path / "missing.npz")  # not a zip: np.load's own error comes later


# --- forecasters given to an env: checked at gym.make --------------------------------------
class _Fixed(Persistence):
    """Persistence whose forecast is a constant (to overflow float32)."""

    def __init__(self, value: float, **kw: Any) -> None:
        super().__init__(**kw)
        self.value = value

    def predict(self, history: Any) -> np.ndarray:
        return np.full((self.horizon, 3), self.value)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"dt": 1e-6}, r"forecaster\.dt.*0\.01.*\(forecaster _Fixed\)"),
        ({"dt": 0.005}, r"forecaster\.dt"),
        ({"window": WINDOW_MAX + 1}, r"forecaster\.window.*\(forecaster _Fixed\)"),
    ],
)
def test_a_custom_forecaster_too_fine_or_too_long_is_refused_at_make(
    kw: dict[str, Any], match: str
) -> None:
    with pytest.raises(ValueError, match=match):
        gym.make("ShipLanding/Timing-v0", forecaster=_Fixed(0.0, **kw))


def test_the_smallest_dt_is_accepted() -> None:
    env = gym.make("ShipLanding/Timing-v0", forecaster=_Fixed(0.0, dt=DT_MIN_S, window=40))
    env.reset(seed=0)
    env.close()


@pytest.mark.parametrize("value", [1e39, -1e39, 3.5e38 * 3.0])
def test_a_forecast_infinite_in_float32_is_refused_naming_the_forecaster(value: float) -> None:
    env = gym.make("ShipLanding/Timing-v0", forecaster=_Fixed(value))
    with pytest.raises(ValueError, match="forecaster _Fixed: .*too large for the float32"):
        env.reset(seed=0)
    env.close()


def test_a_forecast_just_inside_float32_passes() -> None:
    top = float(np.finfo(np.float32).max) * float(np.min(FORECAST_SCALE))
    env = gym.make("ShipLanding/Timing-v0", forecaster=_Fixed(top * 0.99))
    obs, _ = env.reset(seed=0)  # scaled by FORECAST_SCALE, it stays below float32's max
    assert np.all(np.isfinite(obs))
    env.close()


# --- the ship's RAO table and the vehicle URDFs ------------------------------------------------
def _rao_copy(tmp_path: Path, key: str, factor: float) -> Path:
    with np.load(asset_path("ship", "frigate_raos.npz")) as d:
        files = {k: d[k] for k in d.files}
    files[key] = files[key] * factor
    path = tmp_path / "raos.npz"
    np.savez(path, **files)
    return path


@pytest.mark.parametrize(
    ("key", "factor"), [("rao", 1e200), ("excitation", 1e200), ("added_mass", np.nan)]
)
def test_a_damaged_rao_table_is_refused_naming_file_and_field(
    tmp_path: Path, key: str, factor: float
) -> None:
    path = _rao_copy(tmp_path, key, factor)
    with pytest.raises(ValueError, match=f"{key} holds NaN, infinite or too large") as err:
        raos.read_rao_table(path, asset_path("ship", "frigate_raos.json"))
    assert str(path) in str(err.value)


def test_the_shipped_rao_table_reads_unchanged() -> None:
    table = raos.read_rao_table(
        asset_path("ship", "frigate_raos.npz"), asset_path("ship", "frigate_raos.json")
    )
    shipped = raos.load_rao_table()
    for key in ("omega", "mass_matrix", "added_mass", "excitation", "rao"):
        np.testing.assert_array_equal(getattr(table, key), getattr(shipped, key))


def test_a_urdf_pybullet_cannot_load_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='broken'><link")
    monkeypatch.setattr(world, "asset_path", lambda *parts: bad)
    with pytest.raises(ValueError, match="pybullet cannot load this URDF") as err:
        gym.make("ShipLanding/Timing-v0")
    assert str(bad) in str(err.value)


def test_the_lstm_context_reuse_is_bounded_like_a_window() -> None:
    from predictors.lstm import load_lstm_sea_long

    assert load_lstm_sea_long(context_every=100_000).context_every == 100_000
    for bad in (100_001, 10**9, 0):
        with pytest.raises(
            ValueError, match=rf"^context_every: must be an integer in 1..100000, got {bad}$"
        ):
            load_lstm_sea_long(context_every=bad)
