"""``python -m scripts.studies.train_blend_forecaster``: the gate fit and a tiny end-to-end run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from predictors.blend import load_lstm_ar_blend
from scripts.studies import train_blend_forecaster as tb
from scripts.studies.irregular_data import sea_seeds


def _synthetic(weight: float, n: int = 4000, seed: int = 0) -> tb.Forecasts:
    rng = np.random.default_rng(seed)
    shape = (n, 20, 3)
    m1, m2 = rng.normal(size=shape), rng.normal(size=shape)
    s1, s2 = np.exp(rng.normal(size=shape) * 0.3), np.exp(rng.normal(size=shape) * 0.3)
    truth = weight * m1 + (1.0 - weight) * m2
    return tb.Forecasts("synthetic", m1, s1, m2, s2, truth, np.ones(3), [0])


def test_fit_gate_recovers_a_known_mix_and_spread_fit_calibrates() -> None:
    f = _synthetic(0.7)
    gate = tb.fit_gate([f], "constant", iterations=50)
    np.testing.assert_allclose(gate[..., 0], np.log(0.7 / 0.3), atol=1e-6)
    assert np.all(gate[..., 1:] == 0.0)
    # truth = a noisy mix: the fitted spread makes the z-scores unit-variance
    rng = np.random.default_rng(1)
    g = _synthetic(0.5, seed=2)
    g.truth = g.truth + rng.normal(size=g.truth.shape) * 0.4
    gate = tb.fit_gate([g], "spread_ratio", iterations=50)
    rho, coef = tb.fit_spread([g], gate)
    mean, var, x = tb._raw_var(gate, rho, g)
    z = (mean - g.truth) / (np.exp(np.einsum("bkcf,kcf->bkc", x, coef)) * np.sqrt(var))
    np.testing.assert_allclose(np.sqrt(np.mean(z**2, axis=0)), 1.0, atol=0.05)
    assert np.all(np.abs(rho) <= 1.0)


def test_tiny_run_writes_a_loadable_blend(tmp_path: Path) -> None:
    args = tb.Args(
        sea_states=(5,),
        fit_seas=2,
        val_seas=1,
        series_s=360.0,
        stride=16,
        forms=("constant", "spread_ratio_mean"),
        iterations=5,
        out=str(tmp_path / "blend.json"),
        out_md=str(tmp_path / "b.md"),
        out_json=str(tmp_path / "b.json"),
        progress=False,
    )
    report = tb.main(args)
    assert report["chosen"] in args.forms
    data = json.loads((tmp_path / "blend.json").read_text())
    # fitting seeds come after every member's training seeds (indices 0–999)
    assert data["fit_seeds"]["sea state 5"] == sea_seeds("train", 5, 2002)[2000:]
    assert data["members"] == ["lstm_sea_long", "ar_long"]
    f = load_lstm_ar_blend(tmp_path / "blend.json")
    rng = np.random.default_rng(0)
    mean, std = f.predict_distribution(rng.normal(size=(f.window, 3)) * [0.5, 0.01, 0.05])
    assert mean.shape == std.shape == (20, 3) and np.all(std > 0)
    assert "(chosen)" in (tmp_path / "b.md").read_text()
    with pytest.raises(ValueError, match="forms: unknown"):
        tb.main(tb.Args(forms=("quadratic",)))
