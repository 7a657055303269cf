"""The LSTM's long-history context: a spectral summary of the whole history sets the
initial state, while the recurrent layer and the highway read only the recent rows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from predictors.lstm import (  # noqa: E402
    check_config,
    context_features,
    context_filterbank,
    context_size,
    load_export,
    load_lstm,
)
from predictors.lstm_train import LSTMNet, export_numpy, to_numpy_forecaster  # noqa: E402

MEAN = np.array([0.01, -0.002, 0.003])
STD = np.array([0.7, 0.015, 0.06])


def make_net(layers: int = 1, gaussian: bool = True, experts: int = 1) -> tuple[LSTMNet, dict]:
    cfg = check_config(
        dict(dt=0.5, window=24, horizon=6, hidden=8, layers=layers, chunk=6, scale_window=True,
             skip=True, gaussian=gaussian, context=80, bands=8, embed=5, experts=experts)
    )  # fmt: skip
    torch.manual_seed(2)
    net = LSTMNet.from_config(cfg)
    with torch.no_grad():  # large enough that the context and every gate matter
        for p in net.parameters():
            p.normal_(0.0, 0.4)
    net.eval()
    return net, cfg


def histories(b: int, n: int = 80) -> np.ndarray:
    rng = np.random.default_rng(5)
    return rng.normal(size=(b, n, 3)) * STD + MEAN


@pytest.mark.parametrize(("layers", "experts"), [(1, 1), (2, 1), (1, 3)])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_context_numpy_matches_torch(layers: int, experts: int, dtype: type) -> None:
    net, cfg = make_net(layers, experts=experts)
    x = histories(6)
    with torch.no_grad():
        multi, one, log_std, r = net.forward_full(
            torch.from_numpy(((x - MEAN) / STD).astype(np.float32))
        )
    f = to_numpy_forecaster(net, MEAN, STD, cfg, dtype=dtype)
    assert (f.window, f.recent) == (80, 24)  # the forecaster asks for the long history
    mean, sd = f.predict_distribution(x)
    np.testing.assert_allclose((mean - (multi.numpy() * STD + MEAN)) / STD, 0.0, atol=2e-5)
    ref_sd = np.exp(log_std.numpy()) * r.numpy() * STD
    np.testing.assert_allclose(sd / ref_sd, 1.0, rtol=2e-4)
    np.testing.assert_allclose(f.predict_one_step(x), one.numpy() * STD + MEAN, atol=2e-5)
    np.testing.assert_allclose(f.predict(x[3]), mean[3], atol=2e-6)  # batch 1 = batched
    # one layer takes the batch-1 plan (fewer numpy calls), deeper stacks the batched path
    assert (f._batch1 is not None) == (layers == 1)  # these models all have a context
    mean3, sd3 = f.predict_distribution(x[3])
    np.testing.assert_allclose(mean3, mean[3], atol=2e-6)
    np.testing.assert_allclose(sd3 / sd[3], 1.0, rtol=2e-6 if dtype is np.float32 else 1e-12)


def test_old_rows_reach_the_forecast_only_through_the_context() -> None:
    net, cfg = make_net()
    f = to_numpy_forecaster(net, MEAN, STD, cfg, dtype=np.float64)
    x = histories(1)[0]
    older = x.copy()
    older[:40] = older[:40] * 3.0 + 0.2 * STD  # change only rows before the recent window
    assert np.abs(f.predict(older) - f.predict(x)).max() > 1e-3
    # without a context the same change is invisible (only the newest rows are read)
    plain_cfg = {k: v for k, v in cfg.items() if k not in ("context", "bands", "embed", "experts")}
    plain = LSTMNet.from_config(plain_cfg)
    g = to_numpy_forecaster(plain, MEAN, STD, plain_cfg, dtype=np.float64)
    assert g.window == 24
    np.testing.assert_allclose(g.predict(older), g.predict(x), atol=1e-12)


def test_context_features_are_amplitude_free_and_find_the_peak() -> None:
    n, dt, bands = 600, 0.5, 32
    taper, weights = context_filterbank(n, dt, bands)
    assert taper.shape == (n,) and weights.shape == (n // 2 + 1, bands)
    assert np.all(weights.sum(axis=1) > 0.99)  # every periodogram bin is counted
    t = np.arange(n) * dt
    freqs = (0.08, 0.15, 0.3)  # one tone per channel (Hz)
    x = np.stack([np.sin(2 * np.pi * fr * t) for fr in freqs], axis=-1)[None]
    x = x + 0.01 * np.random.default_rng(0).normal(size=x.shape)
    feat = context_features(x, taper, weights, recent=120)
    assert feat.shape == (1, context_size(bands))
    np.testing.assert_allclose(context_features(7.0 * x, taper, weights, 120), feat, atol=1e-5)
    freq = np.fft.rfftfreq(n, dt)
    centres = freq[np.argmax(weights, axis=0)]
    for c, fr in enumerate(freqs):
        peak = int(np.argmax(feat[0, c * bands : (c + 1) * bands]))
        assert abs(centres[peak] - fr) < 0.25 * fr
    np.testing.assert_allclose(feat[0, -3:], 0.0, atol=0.05)  # a stationary tone
    grown = x.copy()
    grown[:, -120:] *= 2.0  # the sea has grown over the recent window
    assert np.all(context_features(grown, taper, weights, 120)[0, -3:] < -0.3)


def test_context_export_round_trip(tmp_path: Path) -> None:
    net, cfg = make_net()
    path = export_numpy(net, MEAN, STD, cfg, tmp_path / "ctx.npz")
    _, cfg2 = load_export(path)
    assert (cfg2["context"], cfg2["bands"], cfg2["embed"]) == (80, 8, 5)
    f = load_lstm(path)
    x = histories(2)
    with torch.no_grad():
        multi, _ = net(torch.from_numpy(((x - MEAN) / STD).astype(np.float32)))
    np.testing.assert_allclose(f.predict(x), multi.numpy() * STD + MEAN, atol=2e-5)
    with pytest.raises(ValueError, match="history"):
        f.predict(np.zeros((79, 3)))  # the long history is required
    with pytest.raises(ValueError, match="config.context"):
        check_config({**cfg, "context": 10})  # shorter than the recent window
    with pytest.raises(ValueError, match="config.experts"):
        check_config({**cfg, "experts": 4, "skip": False})  # no highway to mix
    no_context = {k: v for k, v in cfg.items() if k not in ("bands", "embed")} | {"context": 0}
    plain = check_config(no_context)
    assert "experts" not in plain
    assert "context" not in plain and "bands" not in plain  # older exports read unchanged


def test_models_without_a_context_keep_the_batched_path() -> None:
    from predictors.lstm import load_lstm
    from predictors.lstm_batch1 import BatchOnePlan

    f = load_lstm()  # the paper's LSTM: Timing-v0's episodes are frozen bit for bit
    assert f.layers == 1 and not f.context and f._batch1 is None
    with pytest.raises(ValueError, match="context"):
        BatchOnePlan(f, 1e-3, 1e-4)


def test_context_every_reuses_the_context_between_refreshes() -> None:
    """With ``context_every=3`` and histories that each move on by one sample, the
    context's embedding is computed on every third history and reused for the next
    two, while the LSTM and the heads read each history's own recent rows; any
    other history refreshes it at once, and batches always compute it."""
    from predictors.lstm import LSTMForecaster
    from predictors.lstm_checkpoint import _arrays

    net, cfg = make_net()
    arrays = _arrays(net, MEAN, STD)
    every = LSTMForecaster(arrays, cfg, dtype=np.float64, context_every=3)
    fresh = LSTMForecaster(arrays, cfg, dtype=np.float64)
    record = histories(1, 120)[0]
    for k in range(8):
        h = record[k : k + 80]
        mean, std = every.predict_distribution(h)
        m0, s0 = fresh.predict_distribution(h)
        assert every._batch1 is not None and every._batch1._age == k % 3
        same = np.allclose(mean, m0, rtol=1e-12, atol=1e-14) and np.allclose(std, s0, rtol=1e-12)
        assert same == (k % 3 == 0)
        state = every._batch1._state_in_use
        assert state is not None
        if k % 3 == 0:  # refreshed: the state of this history, as a fresh model has it
            kept = state.copy()
            fresh._batch1._prev = None  # type: ignore[union-attr]
            np.testing.assert_array_equal(fresh._batch1._state(h)[0], kept)  # type: ignore[union-attr]
        np.testing.assert_array_equal(state, kept)  # reused unchanged in between
    np.testing.assert_array_equal(every.predict(record[7:87]), mean)  # the same history
    jump = record[30:110]
    np.testing.assert_allclose(every.predict(jump), fresh.predict(jump), rtol=1e-12, atol=1e-14)
    batch = np.stack([record[i : i + 80] for i in range(0, 40, 9)])
    np.testing.assert_array_equal(every.predict(batch), fresh.predict(batch))
    with pytest.raises(ValueError, match="context_every"):
        LSTMForecaster(arrays, cfg, context_every=0)
    no_context = {k: v for k, v in cfg.items() if k not in ("bands", "embed", "experts")}
    with pytest.raises(ValueError, match="context_every"):
        LSTMForecaster(arrays, no_context | {"context": 0}, context_every=2)
