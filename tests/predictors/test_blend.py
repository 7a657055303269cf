"""The gated blend of two forecasters (`predictors.blend`, the shipped `lstm_ar_blend`)."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

import assets
from predictors import Persistence, load_forecaster
from predictors.ar_long import LongAutoRegressive
from predictors.blend import BlendForecaster, load_lstm_ar_blend

DT, HZ = 0.5, 20


def _history(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    x = np.stack([np.sin(0.6 * t + p) + 0.5 * np.sin(0.9 * t + 2 * p) for p in (0.0, 1.0, 2.0)], 1)
    return x * np.array([1.0, 0.02, 0.05]) + rng.normal(size=(n, 3)) * 1e-3


def _pair() -> tuple[LongAutoRegressive, LongAutoRegressive]:
    return LongAutoRegressive(window=120, order=16), LongAutoRegressive(window=80, order=8)


def test_gate_extremes_pick_one_member_and_equal_members_agree() -> None:
    a, b = _pair()
    h = _history(150)
    for bias, member in ((40.0, a), (-40.0, b)):
        gate = np.zeros((HZ, 3, 3))
        gate[..., 0] = bias
        blend = BlendForecaster(a, b, gate, rho=0.3)
        mean, std = blend.predict_distribution(h)
        ref_mean, ref_std = member.predict_distribution(h)
        np.testing.assert_allclose(mean, ref_mean, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(std, ref_std, rtol=1e-9)
    # the window is the longer member's; the same forecaster twice, with rho 1, is itself
    assert BlendForecaster(a, b, np.zeros((HZ, 3, 3))).window == 120
    same = BlendForecaster(a, a, np.zeros((HZ, 3, 3)), rho=1.0)
    np.testing.assert_allclose(same.predict_distribution(h)[1], a.predict_distribution(h)[1])
    np.testing.assert_allclose(same.weights(h), 0.5)


def test_the_spread_ratio_moves_the_weight_and_the_calibration_scales_the_spread() -> None:
    a, b = _pair()
    h = _history(150, seed=1)
    gate = np.zeros((HZ, 3, 3))
    gate[..., 1] = 2.0  # w = sigmoid(2·log(σ_b/σ_a)): the member with the smaller spread
    blend = BlendForecaster(a, b, gate)
    sa, sb = a.predict_distribution(h)[1], b.predict_distribution(h)[1]
    w = blend.weights(h)
    np.testing.assert_allclose(w, 1.0 / (1.0 + (sa / sb) ** 2), rtol=1e-9)
    coef = np.zeros((HZ, 3, 3))
    coef[..., 0] = np.log(2.0)
    doubled = BlendForecaster(a, b, gate, spread_coef=coef)
    np.testing.assert_allclose(
        doubled.predict_distribution(h)[1], 2 * blend.predict_distribution(h)[1]
    )


def test_bad_parameters_and_members_name_the_field() -> None:
    a, b = _pair()
    with pytest.raises(ValueError, match="gate: expected one number or shape"):
        BlendForecaster(a, b, np.zeros((HZ, 3)))
    with pytest.raises(ValueError, match="rho: correlations must lie in"):
        BlendForecaster(a, b, np.zeros((HZ, 3, 3)), rho=1.5)
    with pytest.raises(ValueError, match="spread_coef: values must be finite"):
        BlendForecaster(a, b, np.zeros((HZ, 3, 3)), spread_coef=np.nan)
    with pytest.raises(ValueError, match="first: a blend member needs predict_distribution"):
        BlendForecaster(Persistence(), b, np.zeros((HZ, 3, 3)))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="second: members must share dt and horizon"):
        BlendForecaster(a, LongAutoRegressive(horizon=10), np.zeros((HZ, 3, 3)))
    blend = BlendForecaster(a, b, np.zeros((HZ, 3, 3)))
    with pytest.raises(ValueError, match="history: needs at least window=120"):
        blend.predict(_history(100))
    bad = _history(150)
    bad[-1, 0] = np.nan
    with pytest.raises(ValueError, match="history: values must be finite"):
        blend.predict(bad)


def test_the_shipped_blend_leans_on_ar_long_on_sines_and_refuses_other_members(
    tmp_path: Path,
) -> None:
    f = load_forecaster("lstm_ar_blend")
    assert isinstance(f, BlendForecaster) and (f.dt, f.window, f.horizon) == (0.5, 600, 20)
    # on a noise-free sum of two sines ar_long is all but exact, and the gate knows it
    sines = _history(f.window, seed=2)
    assert float(f.weights(sines).mean()) < 0.2
    # a random walk is no sine: the LSTM gets a larger share
    rng = np.random.default_rng(3)
    walk = np.cumsum(rng.normal(size=(f.window, 3)), axis=0) * np.array([0.02, 4e-4, 2e-3])
    assert float(f.weights(walk).mean()) > float(f.weights(sines).mean())
    # a pickled copy (a worker's) forecasts the same
    copy = pickle.loads(pickle.dumps(f))
    np.testing.assert_array_equal(copy.predict(walk), f.predict(walk))
    data = json.loads(assets.asset_path("forecaster", "lstm_ar_blend.json").read_text())
    assert data["members"] == ["lstm_sea_long", "ar_long"]
    data["member_sha256"]["forecaster/ar_long.json"] = "0" * 64
    other = tmp_path / "blend.json"
    other.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="fitted with other member files"):
        load_lstm_ar_blend(other)
    with pytest.raises(FileNotFoundError, match="no blend file"):
        load_lstm_ar_blend(tmp_path / "missing.json")


@pytest.mark.parametrize("shipped", [True, False])
def test_the_one_history_path_gives_combine_s_bits(shipped: bool) -> None:
    from predictors.blend import combine

    if shipped:
        f = load_forecaster("lstm_ar_blend")
    else:  # every gate and spread coefficient free, rho of both signs
        rng = np.random.default_rng(4)
        a, b = _pair()
        f = BlendForecaster(
            a, b, rng.normal(size=(HZ, 3, 3)), rng.uniform(-1, 1, (HZ, 3)),
            rng.normal(size=(HZ, 3, 3)) * 0.3,
        )  # fmt: skip
    assert isinstance(f, BlendForecaster)
    for seed in range(3):
        h = _history(f.window + 5, seed=seed)
        m1, s1 = f.first.predict_distribution(h[-f.first.window :])
        m2, s2 = f.second.predict_distribution(h[-f.second.window :])
        _, mean, std = combine(m1, s1, m2, s2, f.gate, f.rho, f.spread_coef)
        got_mean, got_std = f.predict_distribution(h)
        np.testing.assert_array_equal(got_mean, mean)
        np.testing.assert_array_equal(got_std, std)
        np.testing.assert_array_equal(f.predict(h), mean)
        # and the batched path agrees with it
        bm, bs = f.predict_distribution(h[None])
        np.testing.assert_allclose(bm[0], mean, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(bs[0], std, rtol=1e-6)
