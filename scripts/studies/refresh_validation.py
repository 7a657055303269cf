"""Choose how often the long-history forecasters refresh their slow part, on
validation seas, called as the env calls them.

    python -m scripts.studies.refresh_validation    # ≈ 15 min on one core; writes both choices

The env forecasts once per sample, each time with the last window moved on by one
sample. Two forecasters spend most of a call on what a 300-s window barely changes
in a few samples:

* ``ar_long`` refits its AR(96) on the whole window at every call (the LU solve of
  the normal equations). With ``refit_every=k`` it refits on every k-th window and
  in between forecasts from the newest window with the newest coefficients, so the
  coefficients are up to ``(k − 1)·dt`` old.
* ``lstm_sea_long`` summarises the window's spectrum (a periodogram of 600 rows)
  into the embedding that sets its initial state, heads and highway mixture. With
  ``context_every=k`` the embedding is recomputed on every k-th window; the LSTM, the
  highways and the heads still read the newest rows at every call.

``k`` trades a little accuracy for ``1/k`` of that part's cost. This study makes the
choice with :mod:`scripts.studies.forecast_validation`'s seas, criterion and rule:
irregular sea-state-5 **validation** seas (never the reporting seas), the mean
NRMSE over channels at 2, 5 and 8 s, and the cheapest setting (the largest k) within
``tolerance`` (1 %) of the family's best. Unlike that study, which forecasts a batch
of origins at once, each candidate here is called one window at a time, in order,
on every origin of each sea (a fresh forecaster per sea), so each origin's fit or
summary is as old as it would be in the env. The per-call wall time is recorded too
(indicative: it depends on the machine and its load).

Outputs: ``refit_every`` in ``assets/forecaster/ar_long.json``'s config (everything
else in it is left as :mod:`scripts.studies.forecast_validation` wrote it),
``context_every`` in ``assets/forecaster/lstm_sea_long.json`` (the export's
sidecar; the weights file is not touched), and the table in
``docs/forecasters/refresh.md`` with its record in ``results/forecasters/refresh.json``.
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

from agents.jsontext import json_text  # noqa: E402
from predictors.ar_long import load_ar_long  # noqa: E402
from predictors.lstm import load_lstm_sea_long  # noqa: E402
from scripts._selection import choose  # noqa: E402
from scripts._selection import forecaster_commit as _commit  # noqa: E402
from scripts.studies.irregular_benchmark import evaluate, make_set, mean_score  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
LEADS_S = (0.5, 1.0, 2.0, 5.0, 8.0)


FAMILIES = {"ar_long": "refit_every", "lstm_sea_long": "context_every"}
"""Each family's refresh setting (its ``Args`` field of intervals is the plural)."""


@dataclass
class Args:
    """Choose the refresh intervals of ar_long and lstm_sea_long on validation seas."""

    n_seas: int = 50
    """validation seas (the seeds of scripts.studies.forecast_validation)"""
    sea_state: int = 5
    """sea state of the validation seas"""
    series_s: float = 900.0
    """sampled length of each sea (s); every origin after the first full history is scored"""
    refit_everys: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    """ar_long refit intervals tried (windows); empty to skip ar_long"""
    context_everys: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    """lstm_sea_long context intervals tried (windows); empty to skip lstm_sea_long"""
    tolerance: float = 0.01
    """settings within this fraction of the best count as equal; the largest interval wins"""
    criterion_leads: tuple[str, ...] = ("2", "5", "8")
    """leads (s) whose mean NRMSE over channels is the criterion"""
    choice_file: str = str(REPO / "assets" / "forecaster" / "ar_long.json")
    """the validated ar_long choice file: read, and given the chosen refit_every"""
    lstm_export: str = str(REPO / "assets" / "forecaster" / "lstm_sea_long.npz")
    """the lstm_sea_long export; its .json sidecar is given the chosen context_every"""
    write_assets: bool = True
    """write the chosen intervals into choice_file and the export's sidecar"""
    out_md: str = str(REPO / "docs" / "forecasters" / "refresh.md")
    """Markdown report ("" to skip)"""
    out_json: str = str(REPO / "results" / "forecasters" / "refresh.json")
    """JSON report ("" to skip)"""
    progress: bool = True
    """show tqdm progress bars"""


class InOrder:
    """A forecaster called the env's way: one window at a time, in the given order.

    :func:`~scripts.studies.irregular_benchmark.evaluate` passes one sea's windows as a
    batch; this runs them one by one (consecutive origins, so each window is the
    last one moved on by one sample) and stacks the results. ``for_sea`` gives a
    fresh copy for each sea, so no state crosses seas. ``clock`` (shared by the
    copies) adds up the seconds spent in the forecaster and the calls."""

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


def _build(family: str, k: int, args: Args) -> Any:
    if family == "ar_long":
        return load_ar_long(path=args.choice_file, refit_every=k)
    return load_lstm_sea_long(path=args.lstm_export, context_every=k)


def main(args: Args) -> dict[str, Any]:
    """Run the study; returns (and writes) the choices and the scores."""
    tried = {"ar_long": args.refit_everys, "lstm_sea_long": args.context_everys}
    tried = {fam: ks for fam, ks in tried.items() if ks}
    if not tried:
        raise ValueError("refit_everys, context_everys: give intervals for at least one")
    for fam, ks in tried.items():
        if min(ks) < 1:
            raise ValueError(f"{FAMILIES[fam]}s: need intervals >= 1, got {ks!r}")
    t0 = time.monotonic()
    cands = {
        f"{fam}({FAMILIES[fam]}={k})": (fam, k, InOrder(_build(fam, k, args)))
        for fam, ks in tried.items()
        for k in ks
    }
    window = max(f.window for _, _, f in cands.values())
    first = next(iter(cands.values()))[2]
    val = make_set(
        "val", args.sea_state, args.n_seas, args.series_s, first.dt, window, 1, first.horizon
    )
    res = evaluate({n: c[2] for n, c in cands.items()}, val, LEADS_S, progress=args.progress)
    rows: dict[str, Any] = {}
    settings: dict[str, dict[str, Any]] = {}
    for name, (fam, k, f) in cands.items():
        row = res["forecasters"][name]
        rows[name] = {
            "family": fam,
            FAMILIES[fam]: k,
            "criterion": mean_score(row, args.criterion_leads),
            "nrmse": row["nrmse"],
            "coverage_90": row["coverage"]["1.64sigma"],
            "rest_precision": row["rest_precision"],
            "rest_recall": row["rest_recall"],
            "us_per_forecast": round(1e6 * f.clock[0] / max(f.clock[1], 1), 1),
        }
        settings[name] = {"family": fam, "cost": -k}
    scores = {n: r["criterion"] for n, r in rows.items()}
    chosen = {fam: choose(scores, settings, fam, args.tolerance) for fam in tried}
    picked = {fam: int(rows[name][FAMILIES[fam]]) for fam, name in chosen.items()}
    commit = _commit()
    results: dict[str, Any] = {
        "args": asdict(args),
        "commit": commit,
        "seconds": round(time.monotonic() - t0, 1),
        "val_sea_seeds": [val.seeds[0], val.seeds[-1]],
        "origins_per_sea": int(len(val.origins)),
        "windows": {fam: f.window for fam, _, f in cands.values()},
        "criterion": f"mean NRMSE over channels at leads {', '.join(args.criterion_leads)} s",
        "rule": f"largest interval within {args.tolerance:.0%} of the family's best",
        "chosen": chosen,
        "picked": picked,
        "rows": rows,
    }
    if args.write_assets:
        if "ar_long" in picked:
            choice = json.loads(Path(args.choice_file).read_text())
            choice["config"]["refit_every"] = picked["ar_long"]
            choice |= {
                "refit_every_chosen_by": "python -m scripts.studies.refresh_validation",
                "refit_every_commit": commit,
            }
            Path(args.choice_file).write_text(json_text(choice))
        if "lstm_sea_long" in picked:
            sidecar = Path(args.lstm_export).with_suffix(".json")
            meta = json.loads(sidecar.read_text()) if sidecar.is_file() else {}
            meta["context_every"] = picked["lstm_sea_long"]
            meta |= {
                "context_every_chosen_by": "python -m scripts.studies.refresh_validation",
                "context_every_commit": commit,
            }
            sidecar.write_text(json_text(meta))
    if args.out_json:
        Path(args.out_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_json).write_text(json_text(results))
    md = to_markdown(results)
    if args.out_md:
        Path(args.out_md).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_md).write_text(md)
    print(md)
    return results


def to_markdown(res: dict[str, Any]) -> str:
    """The study as Markdown, one table per family."""
    a = res["args"]
    lines = [
        "# How often `ar_long` refits and `lstm_sea_long` re-reads its context",
        "",
        f"`python -m scripts.studies.refresh_validation` at commit `{res['commit']}`, "
        f"{res['seconds']:.0f} s. {a['n_seas']} irregular sea-state-{a['sea_state']} "
        f"validation seas (seeds {res['val_sea_seeds'][0]}–{res['val_sea_seeds'][1]}), "
        f"{res['origins_per_sea']} consecutive origins each, every one scored; each "
        "forecaster called one window at a time, in order, as the env calls it (a fresh "
        "one per sea).",
        "",
        f"Criterion: {res['criterion']}. Rule: {res['rule']}.",
        "",
    ]

    def tri(v: list[float]) -> str:
        return " / ".join(f"{x:.3f}" for x in v)

    for fam in res["chosen"]:
        key = FAMILIES[fam]
        lines += [
            f"## `{fam}`: `{key}` (chosen: **{res['picked'][fam]}**)",
            "",
            f"| {key} | criterion | NRMSE 2 s (h / p / r) | NRMSE 5 s | NRMSE 8 s "
            "| 90 % coverage at 5 s | rest precision / recall | µs per forecast |",
            "|---:|---:|---|---|---|---|---|---:|",
        ]
        for r in res["rows"].values():
            if r["family"] != fam:
                continue
            lines.append(
                f"| {r[key]} | {r['criterion']:.4f} | {tri(r['nrmse']['2'])} "
                f"| {tri(r['nrmse']['5'])} | {tri(r['nrmse']['8'])} "
                f"| {tri(r['coverage_90']['5'])} "
                f"| {r['rest_precision']:.3f} / {r['rest_recall']:.3f} "
                f"| {r['us_per_forecast']:.0f} |"
            )
        lines.append("")
    lines += [
        "The µs column is the mean wall time per call in this run, refreshes included "
        "(one process on a shared machine: indicative only; `python -m scripts.benchmark` "
        "measures the cost in the env).",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main(tyro.cli(Args))
