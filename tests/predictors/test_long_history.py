"""The long-history forecasters: AR on long history, the harmonic Kalman predictor and
the global linear direct predictors (protocol, accuracy on clean signals, spreads, bad input)."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from predictors import (
    AutoRegressive,
    Forecaster,
    HarmonicKalman,
    LinearDirect,
    LongAutoRegressive,
    forecaster_names,
    load_forecaster,
)
from predictors.blend import BlendForecaster
from predictors.linear_direct import NormalEquations, load_linear_direct, save_linear_direct

DT, HORIZON = 0.5, 20
NEW_NAMES = ("ar_long", "kalman", "linear_direct", "linear_irregular", "lstm_ar_blend")
AMP = np.array([1.2, 0.02, 0.05])


def sines(t: np.ndarray, freqs: tuple[float, ...], amps: tuple[float, ...] = (1.0,)) -> np.ndarray:
    """``(len(t), 3)``: a sum of sines per channel, channel scales AMP."""
    x = sum(a * np.sin(w * t + 0.3 + i) for i, (w, a) in enumerate(zip(freqs, amps)))
    return np.stack([x, x, x], axis=1) * AMP


def small_linear(window: int = 12) -> LinearDirect:
    rng = np.random.default_rng(0)
    w = rng.normal(size=(3 * window, 3 * HORIZON)) * 0.05
    return LinearDirect(w, DT, window, HORIZON, std_coef=np.full((HORIZON, 3), 0.3))


def instances() -> list[Forecaster]:
    return [
        LongAutoRegressive(window=120, order=16),
        HarmonicKalman(window=120, n_modes=3),
        small_linear(),
        *(load_forecaster(name) for name in NEW_NAMES),
    ]


def test_new_names_are_registered_after_the_old_ones() -> None:
    assert forecaster_names()[:4] == ("lstm", "ar", "persistence", "linear")
    assert set(NEW_NAMES) <= set(forecaster_names())


@pytest.mark.parametrize("f", instances(), ids=lambda f: f"{type(f).__name__}-{f.window}")
def test_protocol_shapes_and_batch_equals_rows(f: Forecaster) -> None:
    assert isinstance(f, Forecaster)
    assert f.dt == DT and f.horizon == HORIZON
    rng = np.random.default_rng(1)
    t = np.arange(f.window + 5) * DT
    hist = np.stack([sines(t + s, (0.6, 0.9), (1.0, 0.5)) for s in (0.0, 3.0, 7.0)])
    hist = hist + rng.normal(size=hist.shape) * AMP * 0.01
    batch = f.predict(hist[:, -f.window :])
    assert batch.shape == (3, HORIZON, 3)
    # the blend's LSTM member runs float32, with batch-1 and batch loops of its own
    rtol = 1e-6 if isinstance(f, BlendForecaster) else 1e-9
    for i in range(3):
        np.testing.assert_allclose(f.predict(hist[i, -f.window :]), batch[i], rtol=rtol, atol=1e-9)
    # longer histories keep their newest rows
    np.testing.assert_allclose(f.predict(hist[1]), batch[1], rtol=rtol, atol=1e-9)
    mean, std = f.predict_distribution(hist[:, -f.window :])  # type: ignore[attr-defined]
    assert mean.shape == std.shape == (3, HORIZON, 3)
    np.testing.assert_allclose(mean, batch, rtol=1e-9, atol=1e-12)
    assert np.all(std > 0) and np.all(np.isfinite(std))
    m1, s1 = f.predict_distribution(hist[0, -f.window :])  # type: ignore[attr-defined]
    assert m1.shape == s1.shape == (HORIZON, 3)
    np.testing.assert_allclose(s1, std[0], rtol=rtol)


TABLE1 = (1.0, 0.9, 0.6)  # rad/s: heave, pitch, roll inside Table 1's period bands (sine seas)
ENCOUNTER = (0.6, 0.6, 0.55)  # near the irregular sea-state-5 seas' encounter peaks


@pytest.mark.parametrize(
    ("name", "freqs"),
    [
        ("ar_long", TABLE1),
        ("ar_long", ENCOUNTER),
        ("kalman", TABLE1),
        ("kalman", ENCOUNTER),
        # the global fits know only their training seas' band (see docs/forecasters)
        ("linear_direct", TABLE1),
        ("linear_irregular", ENCOUNTER),
    ],
)
def test_beats_persistence_on_a_clean_sine_at_5s(name: str, freqs: tuple[float, ...]) -> None:
    f = load_forecaster(name)
    w = np.asarray(freqs)
    t_last = 100.0 + 1.7 * np.arange(12)  # 12 windows over a few periods
    t = t_last[:, None] - DT * np.arange(f.window)[::-1]
    hist = np.sin(t[..., None] * w) * AMP
    fut = np.sin((t_last + 5.0)[:, None] * w) * AMP  # lead 5 s = row 9
    rms = np.sqrt(np.mean((f.predict(hist)[:, 9] - fut) ** 2, axis=0))
    pers = np.sqrt(np.mean((hist[:, -1] - fut) ** 2, axis=0))
    assert np.all(rms < 0.25 * pers), rms / pers


def test_fitted_linear_direct_beats_persistence_on_a_clean_sine() -> None:
    t = np.arange(600) * DT
    series = np.stack([sines(t + s, (0.8,)) for s in np.linspace(0, 8, 9)])
    ne = NormalEquations(16, HORIZON, AMP)
    ne.add(series, 0.0)
    f = LinearDirect(ne.solve(1e-9), DT, 16, HORIZON)
    hist, fut = sines(t[:16] + 100.0, (0.8,)), sines(t[16:36] + 100.0, (0.8,))
    assert np.max(np.abs(f.predict(hist) - fut) / AMP) < 1e-3


def test_long_ar_matches_the_base_class() -> None:
    rng = np.random.default_rng(3)
    hist = np.cumsum(rng.normal(size=(4, 160, 3)), axis=1) * AMP
    for p in (4, 24):
        a = AutoRegressive(window=160, order=p).predict(hist)
        b = LongAutoRegressive(window=160, order=p).predict(hist)
        np.testing.assert_allclose(b, a, rtol=1e-7, atol=1e-9 * np.abs(a).max())


@pytest.mark.parametrize("window, order", [(600, 96), (160, 24), (40, 20), (41, 20), (10, 1)])
def test_long_ar_gram_is_the_lagged_rows_product(window: int, order: int) -> None:
    """The diagonal-sum Gram matrix is the plain product of the lagged rows."""
    series = np.cumsum(np.random.default_rng(window).normal(size=(5, window)), axis=1)
    rows = np.lib.stride_tricks.sliding_window_view(series, order + 1, axis=1)  # oldest first
    gram = np.einsum("sia,sib->sab", rows, rows)
    got = LongAutoRegressive(window=window, order=order)._gram(series)
    np.testing.assert_allclose(got, gram, rtol=0, atol=1e-12 * np.abs(gram).max())
    np.testing.assert_array_equal(got, got.transpose(0, 2, 1))


def test_long_ar_updates_its_gram_matrix_as_the_window_moves_on() -> None:
    """Called as the env calls it (each window the last one moved on by one
    sample), the forecaster updates the Gram matrix instead of rebuilding it, and
    forecasts as a fresh instance does; any other window is fitted from scratch."""
    rng = np.random.default_rng(5)
    t = np.arange(400) * DT
    record = sines(t, (0.55, 0.8, 1.1), (1.0, 0.6, 0.3))
    record += 0.01 * AMP * rng.normal(size=record.shape)
    f = LongAutoRegressive(window=160, order=24, std_scale=1.0)
    for k in range(30):
        window = record[k : k + 160]
        mean, std = f.predict_distribution(window)
        fresh = LongAutoRegressive(window=160, order=24, std_scale=1.0)
        m0, s0 = fresh.predict_distribution(window)
        np.testing.assert_allclose(mean, m0, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(std, s0, rtol=1e-7)
        assert f._last is not None and np.array_equal(f._last[0], window.T)
    series = np.ascontiguousarray(record[29:189].T)  # the next window: updated ...
    updated = f._gram_of_one(series)
    np.testing.assert_allclose(updated, f._gram(series), rtol=0, atol=1e-12 * np.abs(updated).max())
    assert f._gram_of_one(series) is updated  # ... the same window again: reused
    jump = np.ascontiguousarray(record[100:260].T)  # not moved on by one: rebuilt
    np.testing.assert_array_equal(f._gram_of_one(jump), f._gram(jump))
    assert pickle.loads(pickle.dumps(f))._last is None  # the cache does not travel


def _recursion(window: np.ndarray, coef: np.ndarray, horizon: int) -> np.ndarray:
    """``(horizon, 3)``: the AR recursion with coefficients ``(3, p)`` (newest lag
    first) run from the end of ``window``, written out sample by sample."""
    out = np.empty((horizon, 3))
    for c in range(3):
        xs = list(window[:, c])
        for k in range(horizon):
            xs.append(sum(a * xs[-1 - j] for j, a in enumerate(coef[c])))
            out[k, c] = xs[-1]
    return out


def test_long_ar_refits_every_k_windows_as_the_window_moves_on() -> None:
    """With ``refit_every=4`` and windows that each move on by one sample, a fit
    serves its own window and the next three, each forecast from its own newest
    samples; the fifth window is fitted again. A window that does not follow the
    last call's is fitted at once, and a batch is always fitted afresh."""
    rng = np.random.default_rng(6)
    t = np.arange(400) * DT
    record = sines(t, (0.55, 0.8, 1.1), (1.0, 0.6, 0.3))
    record += 0.01 * AMP * rng.normal(size=record.shape)
    kw = {"window": 160, "order": 24, "std_scale": 1.0}
    f = LongAutoRegressive(**kw, refit_every=4)
    for k in range(10):
        window = record[k : k + 160]
        mean, std = f.predict_distribution(window)
        fitted = record[k - k % 4 : k - k % 4 + 160]  # the window of the fit in use
        ref = LongAutoRegressive(**kw)
        coef = ref.fit_coefficients(np.ascontiguousarray(fitted.T))
        np.testing.assert_allclose(mean, _recursion(window, coef, HORIZON), rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(std, ref.predict_distribution(fitted)[1], rtol=1e-9)
        stale = LongAutoRegressive(**kw).predict(window)
        assert (k % 4 == 0) == bool(np.allclose(mean, stale, rtol=1e-9, atol=1e-12))
    np.testing.assert_array_equal(f.predict(record[9:169]), mean)  # the same window again
    jump = record[200:360]
    np.testing.assert_allclose(
        f.predict(jump), LongAutoRegressive(**kw).predict(jump), rtol=1e-9, atol=1e-12
    )
    batch = np.stack([record[i : i + 160] for i in range(0, 40, 7)])
    np.testing.assert_array_equal(
        LongAutoRegressive(**kw, refit_every=8).predict(batch),
        LongAutoRegressive(**kw).predict(batch),
    )
    restored = pickle.loads(pickle.dumps(f))
    assert restored._model is None and restored._prev is None and restored.refit_every == 4


def test_long_ar_spread_is_the_impulse_response_formula() -> None:
    """With the fit fixed (an AR(2), σ² = 0.3), ``predict_distribution`` gives the
    recursion's forecast and ``σ √(Σ_{j<k} ψ_j²)`` with ψ the impulse response."""
    a1, a2, var = 1.5, -0.8, 0.3
    f = LongAutoRegressive(window=40, order=2, horizon=6, std_scale=1.0)
    f._solve = lambda series: (  # type: ignore[method-assign]
        np.tile([a1, a2], (series.shape[0], 1)),
        np.full(series.shape[0], var),
    )
    hist = np.cumsum(np.random.default_rng(1).normal(size=(40, 3)), axis=0)
    mean, std = f.predict_distribution(hist)
    x = list(hist[-2:].T)  # per channel: the last two samples, oldest first
    psi = [1.0, a1]
    for _ in range(4):
        psi.append(a1 * psi[-1] + a2 * psi[-2])
    for c in range(3):
        xs = list(x[c])
        for k in range(6):
            xs.append(a1 * xs[-1] + a2 * xs[-2])
            assert mean[k, c] == pytest.approx(xs[-1], rel=1e-12)
            assert std[k, c] == pytest.approx(np.sqrt(var * sum(q * q for q in psi[: k + 1])))


def test_kalman_tracks_two_modes() -> None:
    w1, w2 = 0.55, 0.95
    t_last = 321.0
    t = t_last - DT * np.arange(240)[::-1]
    rng = np.random.default_rng(4)
    hist = sines(t, (w1, w2), (1.0, 0.6)) + rng.normal(size=(240, 3)) * AMP * 0.005
    f = HarmonicKalman(window=240, n_modes=2, damping=0.002, floor=1e-6, noise_std=AMP * 0.005)
    omega, power = f.modes(hist.T)
    np.testing.assert_allclose(omega, [[w1, w2]] * 3, atol=0.01)
    np.testing.assert_allclose(power, [[1 / 1.36, 0.36 / 1.36]] * 3, atol=0.03)
    fut = sines(t_last + DT * (np.arange(HORIZON) + 1), (w1, w2), (1.0, 0.6))
    pred = f.predict(hist)
    assert np.max(np.abs(pred[:10] - fut[:10]) / AMP) < 0.06  # within 5 s
    assert np.max(np.abs(pred - fut) / AMP) < 0.12  # within 10 s


def _gaussian_ar2(n: int, seed: int) -> np.ndarray:
    """A narrowband Gaussian AR(2) process (poles 0.97·e^{±0.35i})."""
    r, th = 0.97, 0.35
    a1, a2 = 2 * r * np.cos(th), -r * r
    e = np.random.default_rng(seed).normal(size=n)
    x = np.zeros(n)
    for i in range(2, n):
        x[i] = a1 * x[i - 1] + a2 * x[i - 2] + e[i]
    return x[500:]


def _coverage(f: Forecaster, x: np.ndarray, stride: int = 7) -> np.ndarray:
    """Coverage of ±1σ and ±2σ per lead, pooled over channels: ``(2, horizon)``."""
    series = np.stack([x, 0.02 * x, 0.05 * x], axis=1)
    starts = np.arange(f.window, len(x) - HORIZON, stride)
    hist = series[starts[:, None] - f.window + np.arange(f.window)]
    fut = series[starts[:, None] + np.arange(HORIZON)]
    mean, std = f.predict_distribution(hist)  # type: ignore[attr-defined]
    z = np.abs(mean - fut) / std
    return np.stack([(z <= 1).mean(axis=(0, 2)), (z <= 2).mean(axis=(0, 2))])


def test_ar_spread_is_calibrated_on_a_gaussian_ar_process() -> None:
    f = LongAutoRegressive(window=240, order=4, std_scale=1.0)
    cov = _coverage(f, _gaussian_ar2(20_000, 5))
    for lead in (0, 1, 4, 9):
        assert abs(cov[0, lead] - 0.683) < 0.05, cov[0]
        assert abs(cov[1, lead] - 0.954) < 0.03, cov[1]


def _oscillator_process(n: int, omega: float, damping: float, seed: int) -> np.ndarray:
    """The Kalman model's own process: one mode ``ẍ + 2ζω₀ẋ + ω₀²x = white``, unit
    variance, sampled exactly every DT (its transition and noise from the class)."""
    f, q, _ = HarmonicKalman(n_modes=1, damping=damping)._model(
        np.array([[omega]]), np.ones((1, 1))
    )
    chol = np.linalg.cholesky(q[0] + 1e-15 * np.eye(2))
    e = np.random.default_rng(seed).normal(size=(n, 2)) @ chol.T
    x, out = np.zeros(2), np.empty(n)
    for i in range(n):
        x = f[0] @ x + e[i]
        out[i] = x[0]
    return out[500:]


def test_kalman_spread_is_calibrated_on_its_own_kind_of_process() -> None:
    x = _oscillator_process(20_000, 0.7, 0.05, 6)
    f = HarmonicKalman(
        window=240, n_modes=1, damping=0.05, floor=1e-6, noise_std=(1e-3, 1e-5, 1e-5)
    )
    cov = _coverage(f, x)
    # slightly narrow (≈ 0.91 for ±2σ): the filter ignores the error of its own
    # frequency and power estimates; std_scale (validation) widens it on real seas
    for lead in (0, 4, 9):
        assert abs(cov[0, lead] - 0.683) < 0.06, cov[0]
        assert abs(cov[1, lead] - 0.954) < 0.06, cov[1]


def test_linear_spread_is_calibrated_after_fitting(tmp_path: Path) -> None:
    x_fit, x_cal, x_test = (_gaussian_ar2(20_000, s) for s in (7, 8, 9))
    window = 120  # the spread scales with the window's RMS: a long window estimates it well
    ne = NormalEquations(window, HORIZON, (1.0, 0.02, 0.05))
    ne.add(np.stack([x_fit, 0.02 * x_fit, 0.05 * x_fit], axis=1)[None])
    f = LinearDirect(ne.solve(1e-9), DT, window, HORIZON, std_coef=np.ones((HORIZON, 3)))
    raw = _coverage(f, x_cal)
    assert raw.shape == (2, HORIZON)
    # calibrate std_coef as scripts/studies/train_linear_forecaster does, then test on other data
    series = np.stack([x_cal, 0.02 * x_cal, 0.05 * x_cal], axis=1)
    starts = np.arange(window, len(x_cal) - HORIZON, 3)
    hist = series[starts[:, None] - window + np.arange(window)]
    fut = series[starts[:, None] + np.arange(HORIZON)]
    err = f.predict(hist) - fut
    coef = np.sqrt(np.mean(err**2 / np.mean(hist**2, axis=1, keepdims=True), axis=0))
    g = LinearDirect(f.weights, DT, window, HORIZON, std_coef=coef)
    path = save_linear_direct(tmp_path / "lin.npz", g)
    h = load_linear_direct(path)
    np.testing.assert_array_equal(h.weights, g.weights)
    cov = _coverage(h, x_test)
    for lead in (0, 4, 9):
        assert abs(cov[0, lead] - 0.683) < 0.07, cov[0]
        assert abs(cov[1, lead] - 0.954) < 0.04, cov[1]


def test_choice_files_give_the_validated_settings_and_overrides_drop_the_calibration() -> None:
    ar = load_forecaster("ar_long")
    assert isinstance(ar, LongAutoRegressive) and ar.window >= 40 and ar.std_scale.shape == (20, 3)
    assert np.all(ar.std_scale > 0)
    other = load_forecaster("ar_long", window=2 * ar.order + 10)
    np.testing.assert_array_equal(other.std_scale, np.ones((20, 3)))
    kf = load_forecaster("kalman")
    assert isinstance(kf, HarmonicKalman) and kf.window >= 40
    kept = load_forecaster("kalman", std_scale=2.0)
    np.testing.assert_array_equal(kept.std_scale, np.full((20, 3), 2.0))


def test_refresh_intervals_come_from_the_choice_files(tmp_path: Path) -> None:
    """The validated refresh intervals load with the shipped forecasters; a keyword
    overrides them (keeping the calibration), and another LSTM export reads its own
    sidecar (1 without one; a corrupt one names the path)."""
    import json

    import assets

    ar_file = json.loads(assets.asset_path("forecaster", "ar_long.json").read_text())
    ar = load_forecaster("ar_long")
    assert ar.refit_every == ar_file["config"].get("refit_every", 1)
    one = load_forecaster("ar_long", refit_every=1)
    assert one.refit_every == 1
    np.testing.assert_array_equal(one.std_scale, ar.std_scale)
    meta = json.loads(assets.asset_path("forecaster", "lstm_sea_long.json").read_text())
    assert load_forecaster("lstm_sea_long").context_every == meta.get("context_every", 1)
    assert load_forecaster("lstm_sea_long", context_every=2).context_every == 2
    export = tmp_path / "other.npz"
    export.write_bytes(assets.asset_path("forecaster", "lstm_sea_long.npz").read_bytes())
    assert load_forecaster("lstm_sea_long", path=str(export)).context_every == 1
    export.with_suffix(".json").write_text(json.dumps({"context_every": 5}))
    assert load_forecaster("lstm_sea_long", path=str(export)).context_every == 5
    export.with_suffix(".json").write_text("{not json")
    with pytest.raises(ValueError, match="sidecar"):
        load_forecaster("lstm_sea_long", path=str(export))


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: LongAutoRegressive(order=0), "order"),
        (lambda: LongAutoRegressive(window=40, order=21), "order"),
        (lambda: LongAutoRegressive(std_scale=-1.0), "std_scale"),
        (lambda: LongAutoRegressive(std_scale=np.ones((5, 3))), "std_scale"),
        (lambda: LongAutoRegressive(std_scale="1"), "std_scale"),
        (lambda: LongAutoRegressive(refit_every=0), "refit_every"),
        (lambda: LongAutoRegressive(refit_every=2.5), "refit_every"),
        (lambda: HarmonicKalman(n_modes=0), "n_modes"),
        (lambda: HarmonicKalman(n_modes=True), "n_modes"),
        (lambda: HarmonicKalman(damping=0.0), "damping"),
        (lambda: HarmonicKalman(floor=-1.0), "floor"),
        (lambda: HarmonicKalman(noise_std=(0.1, 0.1)), "noise_std"),
        (lambda: HarmonicKalman(band_rad_s=(2.0, 1.0)), "band_rad_s"),
        (lambda: HarmonicKalman(band_rad_s=(0.2, 100.0)), "band_rad_s"),
        (lambda: HarmonicKalman(window=240, nfft=100), "nfft"),
        (lambda: HarmonicKalman(dt=-0.5), "dt"),
        (lambda: LinearDirect(np.zeros((5, 5)), window=4, horizon=2), "weights"),
        (lambda: LinearDirect(np.full((12, 6), np.nan), window=4, horizon=2), "weights"),
        (
            lambda: LinearDirect(np.zeros((12, 6)), window=4, horizon=2, std_coef=np.zeros((2, 3))),
            "std_coef",
        ),
        (
            lambda: LinearDirect(np.zeros((12, 6)), window=4, horizon=2).predict_distribution(
                np.zeros((4, 3))
            ),
            "std_coef",
        ),
        (lambda: NormalEquations(4, 2, (1.0, 0.0, 1.0)), "scale"),
        (lambda: NormalEquations(4, 2, (1.0, 1.0, 1.0)).solve(ridge=-1.0), "ridge"),
        (lambda: load_linear_direct(True), "path"),
        (lambda: load_forecaster("ar_long", horizon=True), "horizon"),
        (lambda: load_forecaster("kalman", n_modes=99), "n_modes"),
        (lambda: load_forecaster("ar_long", path=3), "path"),
        (lambda: load_forecaster("kalman", hz=2), "unknown keyword"),
        (lambda: load_forecaster("linear_irregular", window=3), "unknown keyword"),
        (lambda: LongAutoRegressive(window=40, order=8).predict(np.zeros((39, 3))), "history"),
        (lambda: HarmonicKalman(window=40).predict(np.full((40, 3), np.nan)), "history"),
    ],
)
def test_bad_arguments_name_the_field(build, field: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=field):
        build()


def test_corrupt_files_raise_naming_the_path(tmp_path: Path) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="path"):
        load_linear_direct(bad)
    with pytest.raises(FileNotFoundError, match="path"):
        load_linear_direct(tmp_path / "missing.npz")
    choice = tmp_path / "c.json"
    choice.write_text('{"kind": "kalman", "config": {}}')
    with pytest.raises(ValueError, match="path"):
        load_forecaster("ar_long", path=str(choice))
