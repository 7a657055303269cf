from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")

from assets import asset_path  # noqa: E402
from predictors.lstm import load_lstm  # noqa: E402
from predictors.lstm_train import load_checkpoint  # noqa: E402
from scripts._cli import parse  # noqa: E402
from scripts.studies import forecast_benchmark, reproduce_paper, train_forecaster  # noqa: E402
from scripts.studies.deck_data import BENCH_SEED0, TRAIN_SEED0, VAL_SEED0  # noqa: E402


@pytest.fixture(scope="module")
def tiny_export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("fc")
    args = train_forecaster.Args(
        out_dir=str(out),
        n_train_seas=6,
        n_val_seas=2,
        series_s=40.0,
        hidden=8,
        steps_per_epoch=3,
        max_epochs=2,
        batch_size=16,
        save_checkpoint=True,
        progress=False,
    )
    meta = train_forecaster.main(args)
    assert meta["epochs"] == 2
    assert meta["train_sea_seeds"] == [TRAIN_SEED0, TRAIN_SEED0 + 5]
    assert meta["val_sea_seeds"] == [VAL_SEED0, VAL_SEED0 + 1]
    assert set(meta["val_nrmse_by_lead_s"]) == {"0.5", "1", "2", "5", "8"}
    assert json.loads((out / "lstm_ss5.json").read_text())["model"]["hidden"] == 8
    return out / "lstm_ss5.npz"


def test_train_forecaster_writes_loadable_outputs(tiny_export: Path) -> None:
    f = load_lstm(tiny_export)
    assert (f.dt, f.window, f.horizon) == (0.5, 40, 20)
    assert f.scale_window and f.skip
    net, mean, std, cfg = load_checkpoint(tiny_export.with_suffix(".pt"))
    assert cfg == f.config
    assert np.all(std > 0)


def test_seed_ranges_are_disjoint() -> None:
    assert TRAIN_SEED0 + 10**6 <= VAL_SEED0 and VAL_SEED0 + 10**6 <= BENCH_SEED0


def test_forecast_benchmark_tiny(tiny_export: Path, tmp_path: Path) -> None:
    args = forecast_benchmark.Args(
        n_seas=2,
        series_s=60.0,
        lstm_path=str(tiny_export),
        ar_orders=(8,),
        ar_ridges=(1e-8,),
        timing_calls=3,
        out_md=str(tmp_path / "b.md"),
        out_json=str(tmp_path / "b.json"),
        progress=False,
    )
    res = forecast_benchmark.main(args)
    rows = res["forecasters"]
    assert set(rows) == {"lstm", "ar(p=8, ridge=1e-08)", "persistence", "linear", "oracle"}
    assert rows["oracle"]["nrmse"]["5"] == [0.0, 0.0, 0.0]
    assert min(rows["persistence"]["nrmse"]["2"]) > 0.3  # 2 s is far for persistence
    assert rows["lstm"]["us_batch1"] > 0 and rows["lstm"]["us_per_forecast_batch64"] > 0
    md = (tmp_path / "b.md").read_text()
    assert "| lstm |" in md and "rest precision" in md
    assert json.loads((tmp_path / "b.json").read_text())["windows"] == res["windows"]
    # the record names the export it scored by its hash, and the commit
    digest = hashlib.sha256(tiny_export.read_bytes()).hexdigest()
    assert res["weight_sha256"] == {tiny_export.name: digest}
    assert res["commit"] and f"commit `{res['commit']}`" in md and digest[:12] in md


def test_rest_prediction_marks_quiet_deck() -> None:
    hist = np.zeros((2, 40, 3))
    fc = np.zeros((2, 20, 3))
    fc[1, 3, 2] = np.radians(5.0)  # roll beyond 3° within 5 s
    np.testing.assert_array_equal(
        forecast_benchmark.rest_predicted(hist, fc, 0.5, 5.0), [True, False]
    )


def test_reproduce_paper_tiny(tmp_path: Path) -> None:
    args = reproduce_paper.Args(
        n_samples=300,
        hidden=8,
        steps_per_epoch=5,
        max_epochs=1,
        batch_size=16,
        out_dir=str(tmp_path),
        progress=False,
    )
    res = reproduce_paper.main(args)
    sets = res["sets"]
    assert sets["knox test"]["n_points"] == 90
    assert sets["sea_state_5_paper"]["n_points"] == 260
    # noise-free sums of four sines: an order-8 AR is nearly exact one step ahead
    assert max(sets["knox test"]["AR(8)"]["rmse"]) < 1e-2
    assert max(sets["knox test"]["persistence"]["rmse"]) > 1e-2
    assert len(list(tmp_path.glob("fig*.png"))) == 6
    assert "| LSTM (one-step head) |" in (tmp_path / "results.md").read_text()


def test_parse_args_from_dataclass() -> None:
    a = parse(forecast_benchmark.Args, ["--n-seas", "3", "--leads-s", "1", "2", "--no-noise"])
    assert a.n_seas == 3 and a.leads_s == (1.0, 2.0) and a.noise is False


# --- the irregular-sea scripts -------------------------------------------------


def test_irregular_seed_ranges_are_disjoint() -> None:
    from scripts.studies.irregular_data import sea_seeds

    seen: set[int] = set()
    for split in ("train", "val", "bench"):
        for state in (4, 5, 6):
            seeds = set(sea_seeds(split, state, 10_000))
            assert not seeds & seen
            seen |= seeds
    sine = {s + i for s in (TRAIN_SEED0, VAL_SEED0, BENCH_SEED0) for i in range(10_000)}
    assert not seen & sine
    with pytest.raises(ValueError, match="split"):
        sea_seeds("test", 5, 3)


def test_train_linear_forecaster_tiny(tmp_path: Path) -> None:
    from predictors.linear_direct import load_linear_direct
    from scripts.studies import train_linear_forecaster

    meta = train_linear_forecaster.main(
        train_linear_forecaster.Args(
            out_dir=str(tmp_path), n_train_seas=12, n_val_seas=3, chunk_seas=5, name="lin"
        )
    )
    assert meta["train_sea_seeds"] == [TRAIN_SEED0, TRAIN_SEED0 + 11]
    assert meta["val_sea_seeds"] == [VAL_SEED0, VAL_SEED0 + 2]
    f = load_linear_direct(tmp_path / "lin.npz")
    assert (f.dt, f.window, f.horizon) == (0.5, 40, 20)
    assert f.std_coef is not None and np.all(f.std_coef > 0)
    assert max(meta["val_nrmse_by_lead_s"]["1"]) < 0.5  # a 1-s lead on sine seas is easy
    with pytest.raises(ValueError, match="family"):
        train_linear_forecaster.main(train_linear_forecaster.Args(family="swell"))


def test_forecast_validation_tiny(tmp_path: Path) -> None:
    from predictors import load_forecaster
    from scripts.studies import forecast_validation

    args = forecast_validation.Args(
        n_seas=2,
        series_s=160.0,
        windows_s=(10.0, 30.0),
        ar_orders=(4, 8),
        kf_windows_s=(30.0,),
        kf_modes=(2,),
        kf_dampings=(0.05,),
        linear_windows_s=(10.0,),
        linear_train_seas=4,
        linear_series_s=120.0,
        limit_windows_s=(10.0,),
        limit_record_s=300.0,
        out_dir=str(tmp_path / "assets"),
        out_md=str(tmp_path / "v.md"),
        out_json=str(tmp_path / "v.json"),
        out_png="",
        refit_everys=(1, 3),
        context_everys=(),
        refresh_out_md=str(tmp_path / "r.md"),
        refresh_out_json=str(tmp_path / "r.json"),
        progress=False,
    )
    res = forecast_validation.main(args)
    assert set(res["chosen"]) == {"ar_long", "kalman", "linear_irregular"}
    assert res["val_sea_seeds"][0] == VAL_SEED0 + 500_000 + 50_000
    ar = load_forecaster("ar_long", path=str(tmp_path / "assets" / "ar_long.json"))
    assert ar.window in (20, 60) and np.asarray(ar.std_scale).shape == (20, 3)
    kf = load_forecaster("kalman", path=str(tmp_path / "assets" / "kalman.json"))
    assert kf.window == 60 and kf.n_modes == 2
    assert (tmp_path / "assets" / "linear_irregular.npz").is_file()
    md = (tmp_path / "v.md").read_text()
    assert "Accuracy against history length" in md and "unattainable" in md
    refresh = json.loads((tmp_path / "r.json").read_text())  # then the refit interval
    assert ar.refit_every == refresh["picked"]["ar_long"] in (1, 3)
    assert [r["refit_every"] for r in refresh["rows"].values()] == [1, 3]
    assert set(refresh["picked"]) == {"ar_long"}  # context_everys=(): the LSTM is not run


def test_refresh_validation_scores_each_interval_in_order(tmp_path: Path) -> None:
    """Each interval of each family is scored on every consecutive origin, one
    window at a time; the choice is the largest interval within the tolerance of
    the family's best, and only the interval keys of the choice files change."""
    import shutil

    from predictors import load_forecaster
    from scripts.studies import refresh_validation

    src = json.loads(asset_path("forecaster", "ar_long.json").read_text())
    src["config"] |= {"window": 80, "order": 12}
    src["config"].pop("refit_every", None)
    choice = tmp_path / "ar_long.json"
    choice.write_text(json.dumps(src))
    export = tmp_path / "lstm_sea_long.npz"
    shutil.copy(asset_path("forecaster", "lstm_sea_long.npz"), export)
    meta = json.loads(asset_path("forecaster", "lstm_sea_long.json").read_text())
    meta.pop("context_every", None)
    export.with_suffix(".json").write_text(json.dumps(meta))
    window = load_forecaster("lstm_sea_long").window
    args = refresh_validation.Args(
        n_seas=1,
        series_s=(window + 40) * 0.5,
        refit_everys=(1, 4),
        context_everys=(1, 3),
        tolerance=10.0,  # every interval counts as equal: the largest wins
        choice_file=str(choice),
        lstm_export=str(export),
        out_md=str(tmp_path / "r.md"),
        out_json="",
        progress=False,
    )
    res = refresh_validation.main(args)
    assert res["origins_per_sea"] == 40 - 20 + 1
    assert res["picked"] == {"ar_long": 4, "lstm_sea_long": 3}
    assert set(res["rows"]) == {
        "ar_long(refit_every=1)",
        "ar_long(refit_every=4)",
        "lstm_sea_long(context_every=1)",
        "lstm_sea_long(context_every=3)",
    }
    assert all(r["us_per_forecast"] > 0 for r in res["rows"].values())
    written = json.loads(choice.read_text())
    assert written["config"] == src["config"] | {"refit_every": 4}
    assert written["std_scale"] == src["std_scale"]
    side = json.loads(export.with_suffix(".json").read_text())
    assert side["context_every"] == 3 and side["args"] == meta["args"]
    assert load_forecaster("lstm_sea_long", path=str(export)).context_every == 3
    md = (tmp_path / "r.md").read_text()
    assert "chosen: **4**" in md and "chosen: **3**" in md
    with pytest.raises(ValueError, match="refit_everys"):
        refresh_validation.main(refresh_validation.Args(refit_everys=(0,), choice_file=str(choice)))
    with pytest.raises(ValueError, match="at least one"):
        refresh_validation.main(refresh_validation.Args(refit_everys=(), context_everys=()))


def test_forecast_benchmark_irregular_tiny(tmp_path: Path) -> None:
    args = forecast_benchmark.Args(
        suite="irregular",
        split="val",
        sea_states=(5,),
        irr_n_seas=(2,),
        irr_series_s=340.0,
        sine_n_seas=1,
        irregular_forecasters=(
            "lstm",
            "ar_long",
            "kalman",
            "linear_direct",
            "lstm_sea",
            "lstm_sea_long",
            "lstm_ar_blend",
            "persistence",
        ),  # fmt: skip
        limit_windows_s=(20.0,),
        limit_record_s=300.0,
        timing_calls=0,
        out_md_irregular=str(tmp_path / "i.md"),
        out_json_irregular=str(tmp_path / "i.json"),
        progress=False,
    )
    res = forecast_benchmark.main(args)
    head = res["sea_states"][0]
    rows = head["forecasters"]
    assert rows["oracle"]["nrmse"]["5"] == [0.0, 0.0, 0.0]
    assert "coverage" in rows["ar_long"] and "coverage" in rows["kalman"]
    assert "coverage" not in rows["lstm"] and "coverage" not in rows["persistence"]
    assert "coverage" in rows["lstm_sea"]
    assert [r["sea_state"] for r in res["sea_states"]] == [5, "sine"]
    assert "coverage" in rows["lstm_sea_long"]
    # the targets are measured for each LSTM for real seas, against the same baselines
    assert set(res["targets"]) == {"lstm_sea", "lstm_sea_long", "lstm_ar_blend"}
    blend = res["targets"]["lstm_ar_blend"]["sea state 5"]
    assert set(blend["beats_the_other_sea_lstms"]) == {"lstm_sea", "lstm_sea_long"}
    assert blend["beats_every_other"] == (
        blend["beats_every_practical"] and all(blend["beats_the_other_sea_lstms"].values())
    )
    assert (
        "lstm_sea"
        not in res["targets"]["lstm_sea_long"]["sea state 5"]["beats_at_2_5_8s_every_channel"]
    )
    t = res["targets"]["lstm_sea"]
    assert set(t) == {"sea state 5", "sine seas"}
    assert set(t["sea state 5"]["beats_at_2_5_8s_every_channel"]) == {
        "lstm", "ar_long", "kalman", "linear_direct", "persistence",
    }  # fmt: skip
    assert isinstance(t["sea state 5"]["within_1.2x_limit"], bool)
    lo, hi = t["sine seas"]["coverage90_range"]
    assert 0.0 <= lo <= hi <= 1.0
    cov = rows["ar_long"]["coverage"]["1.64sigma"]["5"]
    assert all(0.0 <= c <= 1.0 for c in cov)
    assert set(res["weight_sha256"]) == {
        "lstm_ss5.npz",
        "ar_long.json",
        "kalman.json",
        "linear_ss5.npz",
        "lstm_sea.npz",
        "lstm_sea_long.npz",
        "lstm_ar_blend.json",
    }
    assert all(len(h) == 64 for h in res["weight_sha256"].values())
    assert res["cost"] == {}  # timing_calls=0 skips the cost measurement
    md = (tmp_path / "i.md").read_text()
    assert "VALIDATION" in md and "(unattainable)" in md and "| kalman |" in md
    assert "## Where each forecaster wins" in md and "## Sine seas" in md
    with pytest.raises(ValueError, match="suite"):
        forecast_benchmark.main(forecast_benchmark.Args(suite="swell"))
    with pytest.raises(ValueError, match="irr_n_seas"):
        forecast_benchmark.main(
            forecast_benchmark.Args(suite="irregular", sea_states=(5, 6), irr_n_seas=(2,))
        )


def test_pad_rest_prediction_uses_the_lever_arm() -> None:
    from scripts.studies.irregular_benchmark import rest_predicted_pad

    hist = np.zeros((2, 4, 3))
    fc = np.zeros((2, 20, 3))
    # pitch 1.7° (inside 2°) for one row: ±1.65 m/s at the pad 55 m aft, none at the centre
    fc[1, 0, 1] = 0.03
    assert rest_predicted_pad(hist, fc, 0.5, 5.0).tolist() == [True, False]
    assert rest_predicted_pad(hist, fc, 0.5, 5.0, lever_arm=(0.0, 0.0)).tolist() == [True, True]


def test_parse_suite_flags() -> None:
    a = parse(
        forecast_benchmark.Args, ["--suite", "irregular", "--sea-states", "5", "--irr-n-seas", "3"]
    )
    assert a.suite == "irregular" and a.sea_states == (5,) and a.irr_n_seas == (3,)


def test_train_sea_forecaster_tiny(tmp_path: Path) -> None:
    from predictors.lstm import load_lstm_sea
    from scripts.studies import train_sea_forecaster

    args = train_sea_forecaster.Args(
        out_dir=str(tmp_path), name="tiny", sea_states=(4, 6), n_irregular=3, n_sine=3, n_val=2,
        series_s=80.0, window=24, chunk=6, hidden=8, steps_per_epoch=3, max_epochs=2,
        batch_size=16, threads=1, progress=False,
    )  # fmt: skip
    meta = train_sea_forecaster.main(args)
    f = load_lstm_sea(tmp_path / "tiny.npz")
    assert (f.window, f.chunk, f.gaussian) == (24, 6, True)
    assert set(meta["validation"]) == {
        "irregular sea state 4", "irregular sea state 6", "sine (Table 1)",
    }  # fmt: skip
    lo, hi = meta["spread_factor_range"]
    assert 0 < lo <= hi
    mean, sd = f.predict_distribution(np.zeros((24, 3)) + [0.3, 0.01, 0.02])
    assert mean.shape == sd.shape == (20, 3) and np.all(sd > 0)
    with pytest.raises(ValueError, match="chunk"):
        train_sea_forecaster.main(train_sea_forecaster.Args(window=25, chunk=6))


def test_train_sea_forecaster_with_a_long_context(tmp_path: Path) -> None:
    from predictors.lstm import load_lstm_sea_long
    from scripts.studies import train_sea_forecaster

    args = train_sea_forecaster.Args(
        out_dir=str(tmp_path), name="ctx", sea_states=(5,), n_irregular=3, n_sine=3, n_val=2,
        series_s=90.0, window=24, chunk=6, hidden=8, context=80, bands=8, embed=6, experts=3,
        steps_per_epoch=3, max_epochs=2, batch_size=16, threads=1, progress=False,
    )  # fmt: skip
    meta = train_sea_forecaster.main(args)
    assert meta["history_s"] == 40.0 and meta["model"]["experts"] == 3
    f = load_lstm_sea_long(tmp_path / "ctx.npz")
    assert (f.window, f.recent, f.experts) == (80, 24, 3)
    mean, sd = f.predict_distribution(np.zeros((80, 3)) + [0.3, 0.01, 0.02])
    assert mean.shape == sd.shape == (20, 3) and np.all(sd > 0)
    with pytest.raises(ValueError, match="context"):
        train_sea_forecaster.main(train_sea_forecaster.Args(window=120, chunk=12, context=100))
