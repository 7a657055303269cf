"""Multi-horizon forecaster benchmark on held-out random sea-state-5 seas.

    python -m scripts.studies.forecast_benchmark          # the sine suite
    python -m scripts.studies.forecast_benchmark --suite irregular   # the irregular suite

Each writes its table to ``docs/`` and its record to ``results/``:
``forecast_benchmark.{md,json}`` and ``forecast_benchmark_irregular.{md,json}``.

Two suites. ``sine`` (the default) is the first release's table, unchanged:
every forecaster on a 40-sample window of random Table-1 sine seas. ``irregular``
scores every registered forecaster with its own history (up to 300 s) on
irregular seas (:func:`irregular_main`, described there). What the results are
read as, the targets and both suites' Markdown, is in ``scripts/_forecast_report.py``.

The sine suite:

Seas: ``n_seas`` random Table-1 seas with seeds ``BENCH_SEED0 + i`` (disjoint
from the training and validation seeds). Each is sampled every ``dt`` with
MRU-class sensor noise; forecasts are scored against the **noise-free** truth.

* NRMSE per channel at each lead: RMSE over all windows of all seas, divided by
  the channel's standard deviation over the benchmark's true motion.
* Rest prediction, "the deck will be at rest over the next ``rest_horizon_s``":
  predicted when every forecast row up to that lead is inside the rest limits
  (pad vertical speed from finite differences of the forecast heave, pad at
  the centre of rotation); true when the model is at rest on a 0.05 s grid over
  the same interval. Precision and recall of the positive class.
* Cost: µs per forecast at batch 1 and at batch 64, on one BLAS thread
  (this script pins ``OPENBLAS_NUM_THREADS=1`` when run as a program).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import tyro  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from tqdm.auto import tqdm  # noqa: E402

from agents.evaluation.provenance import file_sha256, git_commit  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from predictors import AutoRegressive, LinearExtrapolation, OracleForecaster, Persistence  # noqa: E402
from predictors.lstm import load_lstm  # noqa: E402
from scripts._forecast_report import (  # noqa: E402
    LIMIT_20,
    PRACTICAL,
    SEA_LSTMS,
    TARGET_LEADS,
    irregular_markdown,
    real_sea_targets,
    to_markdown,
    wins_markdown,
)
from scripts._records import write_text  # noqa: E402
from scripts._selection import FORECASTER_CODE  # noqa: E402
from scripts.studies.deck_data import BENCH_SEED0, MRU_NOISE, random_seas  # noqa: E402
from ship_landing_env.deck.rest import RestCriteria, at_rest, model_at_rest  # noqa: E402

__all__ = [
    "CHANNELS",
    "LIMIT_20",
    "PRACTICAL",
    "REPO",
    "SEA_LSTMS",
    "TARGET_LEADS",
    "Args",
    "irregular_main",
    "irregular_markdown",
    "main",
    "real_sea_targets",
    "rest_predicted",
    "sine_main",
    "to_markdown",
    "wins_markdown",
]

REPO = Path(__file__).resolve().parents[2]
CHANNELS = ("heave", "pitch", "roll")


@dataclass
class Args:
    """Benchmark the deck-motion forecasters on held-out random sea-state-5 seas."""

    n_seas: int = 200
    """held-out random seas (seeds BENCH_SEED0 + i)"""
    series_s: float = 300.0
    """sampled length of each sea (s)"""
    stride: int = 4
    """samples between successive forecast windows"""
    dt: float = 0.5
    """sample interval (s)"""
    window: int = 40
    """history samples"""
    horizon: int = 20
    """forecast samples"""
    leads_s: tuple[float, ...] = (0.5, 1.0, 2.0, 5.0, 8.0)
    """lead times scored (s)"""
    noise: bool = True
    """MRU-class sensor noise on the histories"""
    ar_orders: tuple[int, ...] = (8, 12, 16)
    """AR orders compared"""
    ar_ridges: tuple[float, ...] = (1e-8, 1e-4)
    """relative AR ridges compared"""
    lstm_path: str = ""
    """LSTM export (.npz); empty for the shipped weights"""
    rest_horizon_s: float = 5.0
    """the rest question's interval (s)"""
    timing_calls: int = 300
    """predict calls per timing measurement (irregular suite: 0 skips timing)"""
    out_md: str = str(REPO / "docs" / "forecast_benchmark.md")
    """Markdown output ("" to skip)"""
    out_json: str = str(REPO / "results" / "forecast_benchmark.json")
    """JSON output ("" to skip)"""
    progress: bool = True
    """show a tqdm progress bar"""
    suite: str = "sine"
    """"sine" (the first release's table) or "irregular" (irregular seas, own histories)"""
    sea_states: tuple[int, ...] = (5, 3, 4, 6, 7)
    """irregular suite: sea states scored, the headline first"""
    irr_n_seas: tuple[int, ...] = (100, 50, 50, 50, 50)
    """irregular suite: seas per sea state (seeds IRR_BENCH_SEED0 + 10_000·state + i)"""
    sine_n_seas: int = 100
    """irregular suite: Table-1 sine seas also scored with long histories (0: none)"""
    irr_series_s: float = 900.0
    """irregular suite: sampled length of each sea (s); origins start after irr_max_history_s"""
    irr_max_history_s: float = 300.0
    """irregular suite: history available at every origin (s)"""
    irr_stride: int = 8
    """irregular suite: samples between successive forecast origins"""
    split: str = "bench"
    """irregular suite: "bench" (reporting seeds: run once, after freezing) or "val" (trials)"""
    irregular_forecasters: tuple[str, ...] = (
        "lstm",
        "ar",
        "ar_long",
        "kalman",
        "linear_direct",
        "linear_irregular",
        "lstm_sea",
        "lstm_sea_long",
        "lstm_ar_blend",
        "persistence",
    )
    """irregular suite: registered forecasters scored (load_forecaster names)"""
    limit_windows_s: tuple[float, ...] = (20.0, 60.0)
    """irregular suite: histories of the per-sea linear limit rows (s)"""
    limit_record_s: float = 7200.0
    """irregular suite: record of each sea its per-sea limit is fitted on (s)"""
    out_md_irregular: str = str(REPO / "docs" / "forecast_benchmark_irregular.md")
    """irregular suite: Markdown output ("" to skip)"""
    out_json_irregular: str = str(REPO / "results" / "forecast_benchmark_irregular.json")
    """irregular suite: JSON output ("" to skip)"""


def _forecasters(args: Args) -> dict[str, Any]:
    kw: dict[str, Any] = {"dt": args.dt, "window": args.window, "horizon": args.horizon}
    out: dict[str, Any] = {"lstm": load_lstm(args.lstm_path or None)}
    for order in args.ar_orders:
        for ridge in args.ar_ridges:
            out[f"ar(p={order}, ridge={ridge:g})"] = AutoRegressive(order=order, ridge=ridge, **kw)
    out["persistence"] = Persistence(**kw)
    out["linear"] = LinearExtrapolation(**kw)
    lstm = out["lstm"]
    if (lstm.dt, lstm.window, lstm.horizon) != (args.dt, args.window, args.horizon):
        raise ValueError(
            f"lstm_path: export has dt/window/horizon {lstm.dt}/{lstm.window}/{lstm.horizon}, "
            f"benchmark uses {args.dt}/{args.window}/{args.horizon}"
        )
    return out


def _sea_windows(args: Args, seed: int) -> dict[str, NDArray]:
    """Histories, true futures and rest truth of one sea."""
    model = random_seas([seed])[0]
    n = int(round(args.series_s / args.dt))
    times = np.arange(n) * args.dt
    truth = model.motion(times)
    rng = np.random.default_rng(seed)
    noisy = truth + (rng.normal(size=truth.shape) * MRU_NOISE if args.noise else 0.0)
    starts = np.arange(0, n - args.window - args.horizon + 1, args.stride)
    hist = noisy[starts[:, None] + np.arange(args.window)]
    t_last = times[starts + args.window - 1]
    oracle = OracleForecaster(model.motion, args.dt, args.window, args.horizon)
    future = np.stack([oracle.forecast_at(t) for t in t_last])
    fine = np.arange(0.0, args.rest_horizon_s + 1e-9, 0.05)
    rest_true = np.array([bool(np.all(model_at_rest(model, t + fine))) for t in t_last], dtype=bool)
    return {"hist": hist, "future": future, "rest_true": rest_true}


def rest_predicted(hist: NDArray, forecast: NDArray, dt: float, rest_s: float) -> NDArray:
    """Predicted "at rest over the next ``rest_s``" from forecast rows (pad at centre)."""
    k = int(round(rest_s / dt))
    rows = np.concatenate([hist[:, -1:], forecast[:, :k]], axis=1)
    vz = np.gradient(rows[..., 0], dt, axis=1)[:, 1:]
    return np.all(at_rest(rows[:, 1:], vz, RestCriteria()), axis=1)


def _time_us(f: Any, hist: NDArray, calls: int) -> tuple[float, float]:
    """µs per forecast, best of 7 runs: at batch 1 on successive windows, each the
    last one moved on by one sample (how the env calls a forecaster, so work a
    forecaster reuses between such windows counts as it does in the env: ``ar_long``'s
    refit interval, for one), and at batch 64 on one batch."""
    batch = np.ascontiguousarray(np.resize(hist, (64,) + hist.shape[1:]))
    seq = [np.roll(hist[0], -k, axis=0) for k in range(7 * calls + 1)]
    res = []
    for xs, n, b in (
        (seq, calls, 1),
        ([batch] * (7 * max(10, calls // 8) + 1), max(10, calls // 8), 64),
    ):
        f.predict(xs[0])
        samples = []
        for r in range(7):  # best of 7 (timeit-style: the least-disturbed run)
            run = xs[1 + r * n : 1 + (r + 1) * n]
            t0 = time.perf_counter()
            for x in run:
                f.predict(x)
            samples.append((time.perf_counter() - t0) / n / b * 1e6)
        res.append(min(samples))
    return res[0], res[1]


def main(args: Args) -> dict[str, Any]:
    """Run the benchmark suite ``args.suite``; returns (and writes) the results."""
    if args.suite == "irregular":
        return irregular_main(args)
    if args.suite != "sine":
        raise ValueError(f"suite: expected 'sine' or 'irregular', got {args.suite!r}")
    return sine_main(args)


def sine_main(args: Args) -> dict[str, Any]:
    """The first release's benchmark (random sine seas, window 40)."""
    fcs = _forecasters(args)
    seeds = [BENCH_SEED0 + i for i in range(args.n_seas)]
    sq = {name: np.zeros((args.horizon, 3)) for name in [*fcs, "oracle"]}
    rest_counts = {name: np.zeros(3) for name in [*fcs, "oracle"]}  # tp, fp, fn
    truth_sum, truth_sq, count, n_pos = np.zeros(3), np.zeros(3), 0, 0
    for seed in tqdm(seeds, desc="benchmark seas", disable=not args.progress):
        w = _sea_windows(args, seed)
        y, rt = w["future"], w["rest_true"]
        truth_sum += y[:, 0].sum(0)
        truth_sq += (y[:, 0] ** 2).sum(0)
        count += y.shape[0]
        n_pos += int(rt.sum())
        preds = {name: f.predict(w["hist"]) for name, f in fcs.items()} | {"oracle": y}
        for name, p in preds.items():
            sq[name] += ((p - y) ** 2).sum(0)
            rp = rest_predicted(w["hist"], p, args.dt, args.rest_horizon_s)
            rest_counts[name] += [np.sum(rp & rt), np.sum(rp & ~rt), np.sum(~rp & rt)]
    sd = np.sqrt(truth_sq / count - (truth_sum / count) ** 2)
    example = _sea_windows(args, seeds[0])["hist"]
    results: dict[str, Any] = {"args": asdict(args), **_provenance(args)}
    results |= {"channel_std": sd.tolist(), "windows": count}
    results["rest_base_rate"] = n_pos / count
    rows: dict[str, Any] = {}
    for name in sq:
        nrmse = np.sqrt(sq[name] / count) / sd
        tp, fp, fn = rest_counts[name]
        row = {
            "nrmse": {
                f"{lead:g}": nrmse[int(round(lead / args.dt)) - 1].round(4).tolist()
                for lead in args.leads_s
            },
            "rest_precision": float(tp / (tp + fp)) if tp + fp else float("nan"),
            "rest_recall": float(tp / (tp + fn)) if tp + fn else float("nan"),
        }
        if name != "oracle":
            row["us_batch1"], row["us_per_forecast_batch64"] = _time_us(
                fcs[name], example, args.timing_calls
            )
        rows[name] = row
    results["forecasters"] = rows
    results["targets"] = _targets(rows, args)
    md = to_markdown(results)
    write_text(args.out_json, json_text(results))
    write_text(args.out_md, md)
    print(md)
    return results


def _provenance(args: Args) -> dict[str, Any]:
    """The sine suite's commit, whether the forecaster code had uncommitted edits,
    and the sha256 of the LSTM export it scored (the other forecasters have no files)."""
    import assets

    lstm = (
        Path(args.lstm_path) if args.lstm_path else assets.asset_path("forecaster", "lstm_ss5.npz")
    )
    return {**_commit(), "weight_sha256": {lstm.name: file_sha256(lstm)}}


def _commit() -> dict[str, Any]:
    """The short commit (``"unknown"`` without git) and whether the forecaster code
    (:data:`_CODE`) had uncommitted edits (None without git)."""
    commit, dirty = git_commit(_CODE, short=True)
    return {"commit": commit or "unknown", "uncommitted_changes_in_forecaster_code": dirty}


def _targets(rows: dict[str, Any], args: Args) -> dict[str, Any]:
    """The issue's accuracy targets: LSTM vs the best AR (chosen per lead and channel)."""
    ars = [r for n, r in rows.items() if n.startswith("ar(")]
    out: dict[str, Any] = {}
    for lead in ("2", "5", "8"):
        if lead not in rows["lstm"]["nrmse"]:
            continue
        best = np.min([r["nrmse"][lead] for r in ars], axis=0)
        lstm = np.array(rows["lstm"]["nrmse"][lead])
        out[f"best_ar_nrmse_{lead}s"] = best.round(4).tolist()
        out[f"lstm_beats_best_ar_{lead}s"] = bool(np.all(lstm < best))
        if lead == "5":
            out["lstm_over_best_ar_5s"] = (lstm / best).round(3).tolist()
            out["lstm_at_most_half_best_ar_5s"] = bool(np.all(lstm <= 0.5 * best))
    return out


# --- the irregular suite --------------------------------------------------------

_WEIGHT_FILES = {
    "lstm": ("lstm_ss5.npz",),
    "ar_long": ("ar_long.json",),
    "kalman": ("kalman.json",),
    "linear_direct": ("linear_ss5.npz",),
    "linear_irregular": ("linear_irregular.npz",),
    "lstm_sea": ("lstm_sea.npz",),
    "lstm_sea_long": ("lstm_sea_long.npz",),
    "lstm_ar_blend": ("lstm_ar_blend.json",),
}
_CODE = (*FORECASTER_CODE, "scripts/studies/train_sea_forecaster.py")
"""The tracked files a result depends on (the validation studies' and the sea LSTM's
training script); uncommitted edits to them are flagged."""


def irregular_main(args: Args) -> dict[str, Any]:
    """Irregular-sea benchmark: every forecaster with its own history, on the same origins.

    Seas: for each of ``sea_states``, ``irr_n_seas`` irregular seas (random
    heading 0–180° and speed 0–20 kn, JONSWAP × the frigate's RAOs) of the
    ``split`` seed range of :mod:`scripts.studies.irregular_data` (``"bench"``: the
    reporting seeds, disjoint from the fitting and validation seeds every
    choice was made on). Inputs carry the data link's noise (MRU: heave
    max(5 cm, 5 %), angles 0.02°); forecasts are scored against the noise-free
    truth at origins every ``irr_stride`` samples after ``irr_max_history_s``.
    Channels are [heave, pitch, roll] at the centre of gravity (what the link
    sends); ``pad`` is the pad height at ``FLIGHT_DECK_LEVER_ARM`` computed from
    them, and the rest question is asked at the pad
    (:mod:`scripts.studies.irregular_benchmark`). The per-sea linear limit rows are fitted
    on a long record of the very sea they are scored on: unattainable in practice.

    Records the commit, whether the forecaster code or assets differ from it,
    and the sha256 of every weight or choice file used.
    """
    from predictors import load_forecaster
    from scripts.studies.irregular_benchmark import PerSeaLimit, evaluate, make_set

    if args.split not in ("bench", "val"):
        raise ValueError(f"split: expected 'bench' or 'val', got {args.split!r}")
    if len(args.irr_n_seas) != len(args.sea_states):
        raise ValueError(
            f"irr_n_seas: needs one count per sea state {args.sea_states}, got {args.irr_n_seas}"
        )
    fcs: dict[str, Any] = {name: load_forecaster(name) for name in args.irregular_forecasters}
    for name, f in fcs.items():
        if (f.dt, f.horizon) != (args.dt, args.horizon):
            raise ValueError(
                f"irregular_forecasters: {name} has dt/horizon {f.dt}/{f.horizon}, "
                f"benchmark uses {args.dt}/{args.horizon}"
            )
    limits = {
        f"per-sea linear limit, {w:g} s (unattainable)": PerSeaLimit(
            int(round(w / args.dt)), args.horizon, args.dt, args.limit_record_s
        )
        for w in args.limit_windows_s
    }
    max_w = int(round(args.irr_max_history_s / args.dt))
    need = max(f.window for f in [*fcs.values(), *limits.values()])
    if need > max_w:
        raise ValueError(f"irr_max_history_s: a forecaster needs {need} rows, more than {max_w}")
    t0 = time.monotonic()
    states = []
    sets: list[tuple[int | str, int]] = list(zip(args.sea_states, args.irr_n_seas))
    if args.sine_n_seas > 0:
        sets.append(("sine", args.sine_n_seas))
    for state, n in sets:
        sea_set = make_set(
            args.split, state, n, args.irr_series_s, args.dt, max_w, args.irr_stride, args.horizon
        )
        states.append(
            evaluate(fcs | limits, sea_set, args.leads_s, args.rest_horizon_s, args.progress)
        )
    costs = {}
    rng = np.random.default_rng(0)
    timed = fcs if args.timing_calls > 0 else {}
    for name, f in timed.items():
        example = rng.normal(size=(64, f.window, 3)) * np.array([0.6, 0.01, 0.07])
        costs[name] = dict(
            zip(("us_batch1", "us_per_forecast_batch64"), _time_us(f, example, args.timing_calls))
        )
    import assets

    files = {
        fname: file_sha256(assets.asset_path("forecaster", fname))
        for name in fcs
        for fname in _WEIGHT_FILES.get(name, ())
    }
    results: dict[str, Any] = {
        "suite": "irregular",
        "args": asdict(args),
        **_commit(),
        "weight_sha256": files,
        "seconds": round(time.monotonic() - t0, 1),
        "windows_rows": {name: int(f.window) for name, f in (fcs | limits).items()},
        "sea_states": states,
        "cost": costs,
    }
    results["targets"] = {
        model: real_sea_targets(results, model) for model in SEA_LSTMS if model in fcs
    }
    write_text(args.out_json_irregular, json_text(results))
    md = irregular_markdown(results)
    write_text(args.out_md_irregular, md)
    print(md)
    return results


if __name__ == "__main__":
    main(tyro.cli(Args))
