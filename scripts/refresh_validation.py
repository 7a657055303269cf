"""Choose how often ``ar_long`` refits its AR model, on validation seas, as the env calls it.

    python -m scripts.refresh_validation    # ≈ 10 min on one core; writes refit_every

The env forecasts once per sample, each time with the last window moved on by one
sample. ``ar_long`` refits its AR(96) on the whole 300-s window at every call, and
the fit (the LU solve of the normal equations) is most of the call's cost. With
``refit_every=k`` it refits on every k-th window and in between forecasts from the
newest window with the newest coefficients, so the coefficients are up to
``(k − 1)·dt`` old: ``k`` trades a little accuracy for ``1/k`` of the fit's cost.

This study makes that choice with :mod:`scripts.forecast_validation`'s seas, criterion
and rule: irregular sea-state-5 **validation** seas (never the reporting seas), the
mean NRMSE over channels at 2, 5 and 8 s, and the cheapest setting (the largest k)
within ``tolerance`` (1 %) of the best. Unlike that study, which forecasts a batch
of origins at once, each candidate here is called one window at a time, in order,
on every origin of each sea (a fresh forecaster per sea), so each origin's
coefficients are as old as they would be in the env. The per-call wall time is
recorded too (indicative: it depends on the machine and its load).

Outputs: ``refit_every`` in ``assets/forecaster/ar_long.json``'s config (everything
else in that file is left as :mod:`scripts.forecast_validation` wrote it), and the
table in ``docs/forecasters/refresh.{md,json}``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import json  # noqa: E402
import pickle  # noqa: E402
import time  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import tyro  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from predictors.ar_long import load_ar_long  # noqa: E402
from scripts.forecast_validation import _commit, choose  # noqa: E402
from scripts.irregular_benchmark import evaluate, make_set, mean_score  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
LEADS_S = (0.5, 1.0, 2.0, 5.0, 8.0)


@dataclass
class Args:
    """Choose ar_long's refit interval on irregular validation seas, one window at a time."""

    n_seas: int = 50
    """validation seas (the seeds of scripts.forecast_validation)"""
    sea_state: int = 5
    """sea state of the validation seas"""
    series_s: float = 900.0
    """sampled length of each sea (s); every origin after the first full history is scored"""
    refit_everys: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    """refit intervals tried (windows)"""
    tolerance: float = 0.01
    """settings within this fraction of the best count as equal; the largest interval wins"""
    criterion_leads: tuple[str, ...] = ("2", "5", "8")
    """leads (s) whose mean NRMSE over channels is the criterion"""
    choice_file: str = str(REPO / "assets" / "forecaster" / "ar_long.json")
    """the validated ar_long choice file: read, and given the chosen refit_every"""
    write_assets: bool = True
    """write the chosen refit_every into choice_file"""
    out_md: str = str(REPO / "docs" / "forecasters" / "refresh.md")
    """Markdown report ("" to skip)"""
    out_json: str = str(REPO / "docs" / "forecasters" / "refresh.json")
    """JSON report ("" to skip)"""
    progress: bool = True
    """show tqdm progress bars"""


class InOrder:
    """A forecaster called the env's way: one window at a time, in the given order.

    :func:`~scripts.irregular_benchmark.evaluate` passes one sea's windows as a
    batch; this runs them one by one (consecutive origins, so each window is the
    last one moved on by one sample) and stacks the results. ``for_sea`` gives a
    fresh copy for each sea, so no state crosses seas. ``seconds`` and ``calls``
    add up the time spent in the forecaster."""

    def __init__(self, forecaster: Any, clock: list[float] | None = None) -> None:
        self.f = forecaster
        self.window, self.horizon, self.dt = forecaster.window, forecaster.horizon, forecaster.dt
        self.clock = clock if clock is not None else [0.0, 0.0]  # [seconds, calls], shared

    def for_sea(self, model: Any) -> InOrder:  # noqa: ARG002 (evaluate's hook)
        return InOrder(pickle.loads(pickle.dumps(self.f)), self.clock)

    def predict_distribution(
        self, history: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        means, stds = [], []
        t0 = time.perf_counter()
        for h in history:
            m, s = self.f.predict_distribution(h)
            means.append(m)
            stds.append(s)
        self.clock[0] += time.perf_counter() - t0
        self.clock[1] += len(history)
        return np.stack(means), np.stack(stds)

    def predict(self, history: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.predict_distribution(history)[0]


def main(args: Args) -> dict[str, Any]:
    """Run the study; returns (and writes) the choice and the scores."""
    if not args.refit_everys or min(args.refit_everys) < 1:
        raise ValueError(f"refit_everys: need intervals >= 1, got {args.refit_everys!r}")
    t0 = time.monotonic()
    choice = json.loads(Path(args.choice_file).read_text())
    base = load_ar_long(path=args.choice_file, refit_every=1)
    val = make_set(
        "val", args.sea_state, args.n_seas, args.series_s, base.dt, base.window, 1, base.horizon
    )
    cands = {
        f"ar_long(refit_every={k})": (
            k,
            InOrder(load_ar_long(path=args.choice_file, refit_every=k)),
        )
        for k in args.refit_everys
    }
    res = evaluate({n: f for n, (_, f) in cands.items()}, val, LEADS_S, progress=args.progress)
    rows: dict[str, Any] = {}
    settings: dict[str, dict[str, Any]] = {}
    for name, (k, f) in cands.items():
        row = res["forecasters"][name]
        rows[name] = {
            "refit_every": k,
            "criterion": mean_score(row, args.criterion_leads),
            "nrmse": row["nrmse"],
            "coverage_90": row["coverage"]["1.64sigma"],
            "rest_precision": row["rest_precision"],
            "rest_recall": row["rest_recall"],
            "us_per_forecast": round(1e6 * f.clock[0] / max(f.clock[1], 1), 1),
        }
        settings[name] = {"family": "ar_long", "cost": -k}
    scores = {n: r["criterion"] for n, r in rows.items()}
    chosen = choose(scores, settings, "ar_long", args.tolerance)
    k_chosen = int(rows[chosen]["refit_every"])
    commit = _commit()
    results: dict[str, Any] = {
        "args": asdict(args),
        "commit": commit,
        "seconds": round(time.monotonic() - t0, 1),
        "val_sea_seeds": [val.seeds[0], val.seeds[-1]],
        "origins_per_sea": int(len(val.origins)),
        "ar_long": {k: v for k, v in choice["config"].items() if k != "refit_every"},
        "criterion": f"mean NRMSE over channels at leads {', '.join(args.criterion_leads)} s",
        "rule": f"largest refit interval within {args.tolerance:.0%} of the best",
        "chosen": chosen,
        "refit_every": k_chosen,
        "rows": rows,
    }
    if args.write_assets:
        choice["config"]["refit_every"] = k_chosen
        choice["refit_every_chosen_by"] = "python -m scripts.refresh_validation"
        choice["refit_every_commit"] = commit
        Path(args.choice_file).write_text(json.dumps(choice, indent=2) + "\n")
    if args.out_json:
        Path(args.out_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_json).write_text(json.dumps(results, indent=2) + "\n")
    md = to_markdown(results)
    if args.out_md:
        Path(args.out_md).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_md).write_text(md)
    print(md)
    return results


def to_markdown(res: dict[str, Any]) -> str:
    """The study as a Markdown table."""
    a = res["args"]
    lines = [
        "# How often `ar_long` refits (validation seas, one window at a time)",
        "",
        f"`python -m scripts.refresh_validation` at commit `{res['commit']}`, "
        f"{res['seconds']:.0f} s. {a['n_seas']} irregular sea-state-{a['sea_state']} "
        f"validation seas (seeds {res['val_sea_seeds'][0]}–{res['val_sea_seeds'][1]}), "
        f"{res['origins_per_sea']} consecutive origins each, every one scored; the "
        f"validated `ar_long` ({res['ar_long']['window']} rows, order "
        f"{res['ar_long']['order']}) called one window at a time, in order, as the env calls it.",
        "",
        f"Criterion: {res['criterion']}. Rule: {res['rule']}. "
        f"Chosen: **refit_every = {res['refit_every']}**.",
        "",
        "| refit_every | criterion | NRMSE 2 s (h / p / r) | NRMSE 5 s | NRMSE 8 s "
        "| 90 % coverage at 5 s | rest precision / recall | µs per forecast |",
        "|---:|---:|---|---|---|---|---|---:|",
    ]
    for r in res["rows"].values():

        def tri(v: list[float]) -> str:
            return " / ".join(f"{x:.3f}" for x in v)

        lines.append(
            f"| {r['refit_every']} | {r['criterion']:.4f} | {tri(r['nrmse']['2'])} "
            f"| {tri(r['nrmse']['5'])} | {tri(r['nrmse']['8'])} | {tri(r['coverage_90']['5'])} "
            f"| {r['rest_precision']:.3f} / {r['rest_recall']:.3f} | {r['us_per_forecast']:.0f} |"
        )
    lines += [
        "",
        "The µs column is the mean wall time per call in this run, refits included "
        "(one process on a shared machine: indicative only; `python -m scripts.benchmark` "
        "measures the env's cost).",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main(tyro.cli(Args))
