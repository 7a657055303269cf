from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from predictors.lstm import LSTMForecaster, load_export, load_lstm  # noqa: E402
from predictors.lstm_train import (  # noqa: E402
    LSTMNet,
    TrainConfig,
    export_numpy,
    load_checkpoint,
    save_checkpoint,
    to_numpy_forecaster,
    train_lstm,
)

MEAN = np.array([0.01, -0.002, 0.003])
STD = np.array([0.7, 0.015, 0.06])
SCALE = np.array([1.0, 0.02, 0.08])


def make_net(
    window: int = 40,
    horizon: int = 20,
    hidden: int = 16,
    layers: int = 1,
    chunk: int = 4,
    scale_window: bool = False,
    skip: bool = False,
    gaussian: bool = False,
) -> tuple[LSTMNet, dict]:
    torch.manual_seed(1)
    net = LSTMNet(window, horizon, hidden, layers, chunk, scale_window, skip, gaussian)
    with torch.no_grad():  # make the weights large enough that every gate matters
        for p in net.parameters():
            p.mul_(3.0)
    net.eval()
    cfg = dict(dt=0.5, window=window, horizon=horizon, hidden=hidden, layers=layers, chunk=chunk)
    cfg |= {"scale_window": scale_window, "skip": skip, "gaussian": gaussian}
    return net, cfg


def torch_forward(net: LSTMNet, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    xn = torch.from_numpy(((x - MEAN) / STD).astype(np.float32))
    with torch.no_grad():
        multi, one = net(xn)
    return multi.double().numpy() * STD + MEAN, one.double().numpy() * STD + MEAN


def histories(b: int, window: int = 40) -> np.ndarray:
    rng = np.random.default_rng(3)
    return rng.normal(size=(b, window, 3)) * SCALE


@pytest.mark.parametrize(
    ("layers", "chunk", "scale", "skip"),
    [(1, 4, False, False), (2, 1, False, False), (1, 8, True, False), (1, 4, True, True)],
)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_numpy_matches_torch(layers: int, chunk: int, scale: bool, skip: bool, dtype: type) -> None:
    net, cfg = make_net(layers=layers, chunk=chunk, scale_window=scale, skip=skip)
    if skip:
        with torch.no_grad():
            net.head_skip.weight.normal_(0.0, 0.1)
    x = histories(7)
    ref_multi, ref_one = torch_forward(net, x)
    f = to_numpy_forecaster(net, MEAN, STD, cfg, dtype=dtype)
    assert isinstance(f, LSTMForecaster)
    multi = f.predict(x)
    assert multi.shape == (7, 20, 3)
    # compare in normalised units (each channel's scale) and in SI units
    np.testing.assert_allclose((multi - ref_multi) / STD, 0.0, atol=1e-5)
    np.testing.assert_allclose(multi, ref_multi, atol=1e-5)
    np.testing.assert_allclose(f.predict_one_step(x), ref_one, atol=1e-5)
    np.testing.assert_allclose(f.predict(x[2]), multi[2], atol=1e-6)
    assert np.abs(multi[0] - multi[1]).max() > 1e-3  # inputs actually matter


def test_export_round_trip_and_errors(tmp_path: Path) -> None:
    net, cfg = make_net()
    path = export_numpy(net, MEAN, STD, cfg, tmp_path / "m.npz")
    f = load_lstm(path)
    assert (f.dt, f.window, f.horizon) == (0.5, 40, 20)
    x = histories(3)
    np.testing.assert_allclose(f.predict(x), torch_forward(net, x)[0], atol=1e-5)
    arrays, cfg2 = load_export(path)
    assert cfg2 == {**cfg, "dt": 0.5}

    raw = path.read_bytes()
    (tmp_path / "trunc.npz").write_bytes(raw[: len(raw) // 2])
    (tmp_path / "junk.npz").write_bytes(b"not a zip at all" * 10)
    bad = dict(arrays)
    bad["w_hh_l0"] = bad["w_hh_l0"][:, :-1]
    np.savez(tmp_path / "shape.npz", meta_json=np.array('{"kind": "x"}'), **bad)
    for name, match in [
        ("trunc", "corrupt or truncated"),
        ("junk", "corrupt or truncated"),
        ("shape", "kind"),
    ]:
        with pytest.raises(ValueError, match=match):
            load_lstm(tmp_path / f"{name}.npz")
    with pytest.raises(ValueError, match="arrays.w_hh_l0"):
        from predictors.lstm import save_export

        save_export(tmp_path / "x.npz", bad, cfg)
    with pytest.raises(ValueError, match="config expects"):
        load_lstm_with_config(tmp_path, arrays, {**cfg, "hidden": 8})
    with pytest.raises(ValueError, match="history"):
        f.predict(np.zeros((39, 3)))
    with pytest.raises(ValueError, match="history"):
        f.predict(np.full((40, 3), np.nan))
    with pytest.raises(FileNotFoundError):
        load_lstm(tmp_path / "missing.npz")


def load_lstm_with_config(tmp_path: Path, arrays: dict, cfg: dict) -> None:
    """Write an export whose metadata claims another size, then load it."""
    import json

    meta = {"kind": "ship_landing_env.lstm_forecaster", "format_version": 1, "config": cfg}
    np.savez(tmp_path / "mismatch.npz", meta_json=np.array(json.dumps(meta)), **arrays)
    load_lstm(tmp_path / "mismatch.npz")


def test_checkpoint_round_trip_and_errors(tmp_path: Path) -> None:
    net, cfg = make_net(layers=2, chunk=2, scale_window=True, skip=True)
    path = save_checkpoint(tmp_path / "m.pt", net, MEAN, STD, cfg, {"val": 0.1})
    net2, mean, std, cfg2 = load_checkpoint(path)
    assert cfg2 == cfg
    np.testing.assert_array_equal(mean, MEAN)
    x = histories(2)
    np.testing.assert_array_equal(torch_forward(net2, x)[0], torch_forward(net, x)[0])

    raw = path.read_bytes()
    (tmp_path / "trunc.pt").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ValueError, match="corrupt or truncated"):
        load_checkpoint(tmp_path / "trunc.pt")
    ck = torch.load(path, weights_only=True)
    ck["config"]["hidden"] = 8
    torch.save(ck, tmp_path / "mismatch.pt")
    with pytest.raises(ValueError, match="does not match"):
        load_checkpoint(tmp_path / "mismatch.pt")
    ck["format_version"] = 99
    torch.save(ck, tmp_path / "version.pt")
    with pytest.raises(ValueError, match="format_version"):
        load_checkpoint(tmp_path / "version.pt")
    torch.save({"a": torch.zeros(2)}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not an LSTM"):
        load_checkpoint(tmp_path / "other.pt")


@pytest.mark.parametrize("schedule", ["plateau", "cosine"])
def test_overfits_one_small_batch(schedule: str) -> None:
    t = np.arange(80) * 0.5
    series = np.stack([np.sin(0.9 * t[:, None] + p) * SCALE for p in (0.0, 1.0)])  # (2, 80, 3)
    cfg = TrainConfig(
        hidden=32,
        batch_size=16,
        steps_per_epoch=60,
        max_epochs=6,
        lr=1e-2,
        patience=100,
        schedule=schedule,
        progress=False,
        threads=1,
    )
    net, info = train_lstm(series, series, series, series, cfg)
    first, last = info["history"][0]["val_mse"], info["best_val_mse"]
    assert last < 0.1 * first
    assert last < 0.02


def test_training_rejects_bad_data() -> None:
    ok = np.zeros((2, 80, 3))
    with pytest.raises(ValueError, match="train_inputs"):
        train_lstm(np.zeros((2, 30, 3)), ok, ok, ok, TrainConfig(progress=False))
    with pytest.raises(ValueError, match="std"):
        train_lstm(ok, ok, ok, ok, TrainConfig(progress=False))
    noisy = np.random.default_rng(0).normal(size=(2, 80, 3))
    with pytest.raises(ValueError, match="schedule"):
        train_lstm(noisy, noisy, noisy, noisy, TrainConfig(progress=False, schedule="step"))


def test_runtime_imports_no_torch(tmp_path: Path) -> None:
    net, cfg = make_net()
    path = export_numpy(net, MEAN, STD, cfg, tmp_path / "m.npz")
    code = (
        "import sys, numpy as np\n"
        "import predictors\n"
        "from predictors import load_forecaster\n"
        f"f = load_forecaster('lstm', path={str(path)!r})\n"
        "out = f.predict(np.zeros((40, 3)))\n"
        "assert out.shape == (20, 3), out.shape\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
        "print('ok')\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "ok"


@pytest.mark.parametrize("scale", [False, True])
def test_spread_head_matches_torch_and_calibrates(scale: bool) -> None:
    from predictors.lstm_train import calibrate_spread

    net, cfg = make_net(scale_window=scale, skip=True, gaussian=True)
    f = to_numpy_forecaster(net, MEAN, STD, cfg, dtype=np.float64)
    x = histories(5)
    mean, sd = f.predict_distribution(x)
    np.testing.assert_allclose(mean, f.predict(x), atol=1e-12)
    xn = torch.from_numpy(((x - MEAN) / STD).astype(np.float32))
    with torch.no_grad():
        _, _, log_std, r = net.forward_full(xn)
    want = torch.exp(log_std).double().numpy() * r.double().numpy() * STD
    np.testing.assert_allclose(sd, want, rtol=1e-5)
    m1, s1 = f.predict_distribution(x[0])
    assert m1.shape == s1.shape == (20, 3) and np.all(s1 > 0)
    # calibration: after folding the factors in, z has unit RMS on the same windows
    rng = np.random.default_rng(0)
    xs, ys = histories(400), rng.normal(size=(400, 20, 3)) * SCALE
    factor = calibrate_spread(net, xs, ys, MEAN, STD)
    assert factor.shape == (20, 3) and np.all(factor > 0)
    g = to_numpy_forecaster(net, MEAN, STD, cfg, dtype=np.float64)
    mu, sd2 = g.predict_distribution(xs)
    z_rms = np.sqrt(np.mean(((ys - mu) / sd2) ** 2, axis=0))
    np.testing.assert_allclose(z_rms, 1.0, rtol=1e-3)


def test_predict_distribution_needs_a_spread_head() -> None:
    net, cfg = make_net()
    f = to_numpy_forecaster(net, MEAN, STD, cfg)
    with pytest.raises(ValueError, match="config.gaussian"):
        f.predict_distribution(histories(1)[0])


def test_gaussian_training_learns_the_noise_level() -> None:
    """On a pure-noise target the spread head must learn the noise std (it can fail:
    a spread head that is not trained stays near exp(0) = 1 normalised unit)."""
    rng = np.random.default_rng(0)
    t = np.arange(200) * 0.5
    series = np.stack([np.stack([np.sin(0.7 * t + p) * a for a in (1.0, 0.02, 0.05)], axis=-1)
                       for p in rng.uniform(0, 6, 16)])  # fmt: skip
    targets = series + rng.normal(size=series.shape) * np.array([0.3, 0.006, 0.015])
    cfg = TrainConfig(window=8, horizon=4, hidden=8, chunk=4, gaussian=True, skip=True,
                      steps_per_epoch=60, max_epochs=6, batch_size=64, progress=False,
                      threads=1, lr=1e-2)  # fmt: skip
    net, _ = train_lstm(series, targets, series, targets, cfg)
    # noise std / channel std ≈ 0.42 for every channel: the learnt spread must be near it
    with torch.no_grad():
        xn = torch.from_numpy(((series[:, :8] - _mean(series)) / _std(series)).astype(np.float32))
        _, _, log_std, r = net.forward_full(xn)
    spread = float(torch.exp(log_std).mean())
    assert 0.25 < spread < 0.7


def _mean(x: np.ndarray) -> np.ndarray:
    return x.reshape(-1, 3).mean(axis=0)


def _std(x: np.ndarray) -> np.ndarray:
    return x.reshape(-1, 3).std(axis=0)
