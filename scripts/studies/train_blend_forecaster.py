"""Fit the gated blend of ``lstm_sea_long`` and ``ar_long`` (``predictors.blend``).

    python -m scripts.studies.train_blend_forecaster   # ≈ 2 min on one core; the blend and docs

Seas, none of them a reporting sea of
``python -m scripts.studies.forecast_benchmark --suite irregular``:

* **fitting seas**: irregular seas of sea states 3–7 and Table-1 sine seas from the
  *training* seed ranges, at index ``fit_offset`` (2000) and on, past every seed any
  member was trained on (the LSTMs used indices 0–999, ``linear_irregular`` 0–599);
  ``ar_long`` fits itself on each window and learned nothing from them;
* **validation seas**: the *validation* seed ranges (the seas the members' own
  settings and early stopping were chosen on), where the gate's form is chosen.

Each set gives forecast origins every ``stride`` samples after 300 s of history;
both members forecast every origin (batched), and the blend is fitted on those
forecasts. For each lead and channel the gate (:data:`predictors.blend.GATE_FEATURES`)
minimises the sum over sets of the blend's mean squared error **relative to the
second member's** (so a sine set, whose errors are tiny, counts as much as an
irregular one), by damped Gauss–Newton. Then ``rho`` is the members' error
correlation in σ units, and the spread's log calibration factor, linear in the
bias and the mean log spread ratio, minimises the Gaussian negative log-likelihood;
both pool the fitting sets with each set weighted equally.

Forms tried (which gate inputs are free): ``constant`` (bias only),
``spread_ratio`` (bias, log σ₂/σ₁) and ``spread_ratio_mean`` (bias, log σ₂/σ₁ and its
mean over leads and channels). Criterion, per validation set: the mean over channels
and leads 2, 5 and 8 s of the blend's NRMSE over ``ar_long``'s; averaged over the
sets. Rule: the best criterion (``tolerance`` 0; with a tolerance, the form with
fewest inputs within it of the best).

Outputs: ``assets/forecaster/lstm_ar_blend.json`` (read by
``load_forecaster("lstm_ar_blend")``; it records the members' sha256) and
``docs/forecasters/blend_validation.md`` with its record in
``results/forecasters/blend_validation.json``.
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

from agents.evaluation.provenance import commit_label  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from predictors.blend import (  # noqa: E402
    GATE_FEATURES,
    BlendForecaster,
    combine,
    gate_features,
    load_member,
    member_hashes,
)
from scripts._records import write_text  # noqa: E402
from scripts.studies.deck_data import TRAIN_SEED0, random_seas, sample_series  # noqa: E402
from scripts.studies.irregular_benchmark import SINE, SeaSet, make_set  # noqa: E402
from scripts.studies.irregular_data import measure, sea_seeds, sea_series  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
FORMS: dict[str, tuple[bool, bool, bool]] = {
    "constant": (True, False, False),
    "spread_ratio": (True, True, False),
    "spread_ratio_mean": (True, True, True),
}
"""Which of :data:`GATE_FEATURES` each gate form leaves free."""
MEMBER_FILES = {
    "lstm_sea_long": ["lstm_sea_long.npz", "lstm_sea_long.json"],
    "ar_long": ["ar_long.json"],
}
"""The shipped files that decide each member's forecasts."""
CRITERION_LEADS = (2.0, 5.0, 8.0)


@dataclass
class Args:
    """Fit the lstm_sea_long + ar_long blend; choose its gate form on validation seas."""

    sea_states: tuple[int, ...] = (3, 4, 5, 6, 7)
    """irregular sea states of the fitting and validation sets (plus one sine set each)"""
    fit_seas: int = 40
    """fitting seas per set"""
    fit_offset: int = 2000
    """index of the first fitting seed in each training seed range (past every member's)"""
    val_seas: int = 20
    """validation seas per set"""
    series_s: float = 900.0
    """sampled length of each sea (s)"""
    history_s: float = 300.0
    """history before the first origin (s): the longer member's window"""
    stride: int = 8
    """samples between forecast origins"""
    forms: tuple[str, ...] = ("constant", "spread_ratio", "spread_ratio_mean")
    """gate forms tried"""
    tolerance: float = 0.0
    """forms within this fraction of the best criterion count as equal; fewest inputs win"""
    iterations: int = 50
    """Gauss–Newton iterations per lead and channel"""
    out: str = str(REPO / "assets" / "forecaster" / "lstm_ar_blend.json")
    """the fitted blend ("" to skip)"""
    out_md: str = str(REPO / "docs" / "forecasters" / "blend_validation.md")
    """Markdown report ("" to skip)"""
    out_json: str = str(REPO / "results" / "forecasters" / "blend_validation.json")
    """JSON report ("" to skip)"""
    progress: bool = True
    """show progress bars"""


@dataclass
class Forecasts:
    """Both members' forecasts of one set's origins, and the truth."""

    label: str
    mean1: NDArray[np.float64]
    std1: NDArray[np.float64]
    mean2: NDArray[np.float64]
    std2: NDArray[np.float64]
    truth: NDArray[np.float64]
    channel_std: NDArray[np.float64]
    seeds: list[int]


def fitting_set(state: int | str, args: Args, max_window: int, horizon: int, dt: float) -> SeaSet:
    """Seas of the training seed ranges from ``fit_offset`` on (no member saw them)."""
    n = int(round(args.series_s / dt))
    if state == SINE:
        seeds = [TRAIN_SEED0 + args.fit_offset + i for i in range(args.fit_seas)]
        models: list[Any] = list(random_seas(seeds))
        _, truth = sample_series(models, n, dt)
        measured = np.stack([measure(x, s) for x, s in zip(truth, seeds)])
    else:
        seeds = sea_seeds("train", int(state), args.fit_offset + args.fit_seas)[args.fit_offset :]
        irr, truth, measured = sea_series(seeds, int(state), n, dt)
        models = list(irr)
    origins = np.arange(max_window, n - horizon + 1, args.stride)
    return SeaSet(state, seeds, models, truth, measured, origins, dt, horizon)


def member_forecasts(sea_set: SeaSet, first: Any, second: Any, progress: bool) -> Forecasts:
    label = "sine seas" if sea_set.sea_state == SINE else f"sea state {sea_set.sea_state}"
    parts: dict[str, list[NDArray[np.float64]]] = {k: [] for k in ("m1", "s1", "m2", "s2", "y")}
    for si in tqdm(range(len(sea_set.seeds)), desc=label, disable=not progress):
        hist, fut = sea_set.windows(si, max(first.window, second.window))
        m1, s1 = first.predict_distribution(hist[:, -first.window :])
        m2, s2 = second.predict_distribution(hist[:, -second.window :])
        for k, v in zip(("m1", "s1", "m2", "s2", "y"), (m1, s1, m2, s2, fut)):
            parts[k].append(v)
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    return Forecasts(
        label,
        cat["m1"],
        np.maximum(cat["s1"], 1e-12),
        cat["m2"],
        np.maximum(cat["s2"], 1e-12),
        cat["y"],
        sea_set.channel_std,
        list(sea_set.seeds),
    )


def fit_gate(sets: list[Forecasts], form: str, iterations: int) -> NDArray[np.float64]:
    """``(horizon, 3, 3)`` gate minimising the summed relative MSE (module docstring)."""
    free = np.array(FORMS[form])
    hz = sets[0].mean1.shape[1]
    gate = np.zeros((hz, 3, len(GATE_FEATURES)))
    # per set: inputs, the members' difference and the second's error (in channel-std
    # units), and each window's weight 1 / (N · MSE of the second member)
    data = []
    for f in sets:
        x = gate_features(f.std1, f.std2)[..., free]
        d = (f.mean1 - f.mean2) / f.channel_std
        e2 = (f.mean2 - f.truth) / f.channel_std
        wt = 1.0 / (len(d) * np.mean(e2**2, axis=0))
        data.append((x, d, e2, wt))

    def loss_and_step(theta: NDArray) -> tuple[NDArray, NDArray]:
        k = theta.shape[-1]
        h = np.zeros((hz, 3, k, k))
        g = np.zeros((hz, 3, k))
        loss = np.zeros((hz, 3))
        for x, d, e2, wt in data:
            w = 0.5 * (1.0 + np.tanh(0.5 * np.einsum("bkcf,kcf->bkc", x, theta)))
            r = w * d + e2
            jac = (w * (1.0 - w) * d)[..., None] * x
            loss += wt * np.sum(r * r, axis=0)
            h += wt[..., None, None] * np.einsum("bkcf,bkcg->kcfg", jac, jac)
            g += wt[..., None] * np.einsum("bkcf,bkc->kcf", jac, r)
        h += 1e-8 * np.eye(k)
        return loss, -np.linalg.solve(h, g[..., None])[..., 0]

    theta = np.zeros((hz, 3, int(free.sum())))
    loss, step = loss_and_step(theta)
    for _ in range(iterations):
        accepted = np.zeros(loss.shape, dtype=bool)
        scale = np.ones(loss.shape)
        for _halving in range(8):  # backtrack per lead and channel where the loss rose
            trial = theta + np.where(accepted[..., None], 0.0, scale[..., None] * step)
            trial_loss, _ = loss_and_step(trial)
            better = (trial_loss <= loss) & ~accepted
            theta = np.where(better[..., None], trial, theta)
            accepted |= better
            if accepted.all():
                break
            scale = np.where(accepted, scale, 0.5 * scale)
        new_loss, step = loss_and_step(theta)
        converged = np.all(loss - new_loss <= 1e-10 * np.maximum(loss, 1e-300))
        loss = new_loss
        if converged:
            break
    gate[..., free] = theta
    return gate


SPREAD_INPUTS = np.array([True, False, True])
"""The spread's log calibration factor is linear in the bias and the mean log ratio."""


def _raw_var(gate: NDArray, rho: NDArray, f: Forecasts) -> tuple[NDArray, NDArray, NDArray]:
    """The blend's mean, its uncalibrated spread variance, and the gate inputs."""
    _, mean, std = combine(f.mean1, f.std1, f.mean2, f.std2, gate, rho, np.zeros_like(gate))
    return mean, std * std, gate_features(f.std1, f.std2)


def fit_spread(
    sets: list[Forecasts], gate: NDArray, iterations: int = 30
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``rho (horizon, 3)`` and ``spread_coef (horizon, 3, 3)``, each set weighted equally.

    ``rho`` is the members' error correlation in σ units. The log calibration factor
    ``a · x`` (inputs :data:`SPREAD_INPUTS`) minimises the Gaussian negative
    log-likelihood of the blend's errors, by Newton's method (the NLL is convex in ``a``)."""
    z12 = z11 = z22 = 0.0
    for f in sets:
        z1 = (f.mean1 - f.truth) / f.std1
        z2 = (f.mean2 - f.truth) / f.std2
        z12 = z12 + np.mean(z1 * z2, axis=0)
        z11 = z11 + np.mean(z1 * z1, axis=0)
        z22 = z22 + np.mean(z2 * z2, axis=0)
    rho = np.clip(z12 / np.sqrt(z11 * z22), -1.0, 1.0)
    data = []
    for f in sets:
        mean, var, x = _raw_var(gate, rho, f)
        data.append(((mean - f.truth) ** 2 / var, x[..., SPREAD_INPUTS], 1.0 / len(mean)))
    k = int(SPREAD_INPUTS.sum())
    a = np.zeros((*sets[0].mean1.shape[1:], k))
    for _ in range(iterations):
        g = np.zeros(a.shape)
        h = np.zeros((*a.shape, k))
        for q, x, wt in data:  # NLL = Σ a·x + q·exp(−2a·x)/2 (q: squared z before scaling)
            e = q * np.exp(-2.0 * np.einsum("bkcf,kcf->bkc", x, a))
            g += wt * np.einsum("bkcf,bkc->kcf", x, 1.0 - e)
            h += wt * 2.0 * np.einsum("bkcf,bkcg,bkc->kcfg", x, x, e)
        step = np.linalg.solve(h + 1e-9 * np.eye(k), g[..., None])[..., 0]
        a -= step
        if np.max(np.abs(step)) < 1e-9:
            break
    coef = np.zeros((*a.shape[:2], len(GATE_FEATURES)))
    coef[..., SPREAD_INPUTS] = a
    return rho, coef


def score(f: Forecasts, gate: NDArray, rho: NDArray, coef: NDArray, dt: float) -> dict[str, Any]:
    """NRMSE of the blend and both members at the criterion leads; the blend's 90 % coverage."""
    w, mean, std = combine(f.mean1, f.std1, f.mean2, f.std2, gate, rho, coef)

    def nrmse(m: NDArray) -> NDArray:
        return np.sqrt(np.mean((m - f.truth) ** 2, axis=0)) / f.channel_std

    rows = {"blend": nrmse(mean), "first": nrmse(f.mean1), "second": nrmse(f.mean2)}
    idx = [int(round(lead / dt)) - 1 for lead in CRITERION_LEADS]
    cover = np.mean(np.abs(mean - f.truth) <= 1.6448536269514722 * std, axis=0)
    return {
        "nrmse": {
            name: {f"{lead:g}": r[i].round(4).tolist() for lead, i in zip(CRITERION_LEADS, idx)}
            for name, r in rows.items()
        },
        "relative_to_second": float(np.mean(rows["blend"][idx] / rows["second"][idx])),
        "coverage90_range": [round(float(cover.min()), 3), round(float(cover.max()), 3)],
        "mean_weight_of_first": {
            f"{lead:g}": w[:, i].mean(axis=0).round(3).tolist()
            for lead, i in zip(CRITERION_LEADS, idx)
        },
    }


def main(args: Args) -> dict[str, Any]:
    """Fit every form on the fitting seas, choose one on the validation seas, write it."""
    unknown = sorted(set(args.forms) - set(FORMS))
    if unknown or not args.forms:
        raise ValueError(f"forms: unknown {unknown or 'none given'}; allowed: {', '.join(FORMS)}")
    if args.fit_seas < 1 or args.val_seas < 1:
        raise ValueError("fit_seas, val_seas: need at least 1 sea per set")
    t0 = time.monotonic()
    names = tuple(MEMBER_FILES)
    first, second = (load_member(n) for n in names)
    dt, hz = first.dt, first.horizon
    max_w = int(round(args.history_s / dt))
    if max(first.window, second.window) > max_w:
        raise ValueError(f"history_s: the members need {max(first.window, second.window)} rows")
    states: list[int | str] = [*args.sea_states, SINE]
    fit = [
        member_forecasts(fitting_set(s, args, max_w, hz, dt), first, second, args.progress)
        for s in states
    ]
    val = [
        member_forecasts(
            make_set("val", s, args.val_seas, args.series_s, dt, max_w, args.stride, hz),
            first,
            second,
            args.progress,
        )
        for s in states
    ]
    tried: dict[str, Any] = {}
    for form in args.forms:
        gate = fit_gate(fit, form, args.iterations)
        rho, coef = fit_spread(fit, gate)
        per_set = {f.label: score(f, gate, rho, coef, dt) for f in val}
        crit = float(np.mean([r["relative_to_second"] for r in per_set.values()]))
        tried[form] = {"criterion": crit, "validation": per_set, "_fit": (gate, rho, coef)}
        print(f"{form}: validation criterion {crit:.4f} (blend NRMSE / ar_long's)")
    best = min(t["criterion"] for t in tried.values())
    ok = [f for f in args.forms if tried[f]["criterion"] <= best * (1.0 + args.tolerance)]
    chosen = min(ok, key=lambda f: (sum(FORMS[f]), args.forms.index(f)))
    gate, rho, coef = tried[chosen]["_fit"]
    BlendForecaster(first, second, gate, rho, coef)  # validates the arrays
    blend = {
        "kind": "blend",
        "description": "gated per-lead, per-channel mix of lstm_sea_long and ar_long",
        "members": list(names),
        "member_files": MEMBER_FILES,
        "member_sha256": member_hashes(MEMBER_FILES),
        "form": chosen,
        "gate_features": list(GATE_FEATURES),
        "gate": np.round(gate, 6).tolist(),
        "rho": np.round(rho, 6).tolist(),
        "spread_coef": np.round(coef, 6).tolist(),
        "fit_seeds": {f.label: [f.seeds[0], f.seeds[-1]] for f in fit},
        "val_seeds": {f.label: [f.seeds[0], f.seeds[-1]] for f in val},
        "validation_criterion": round(tried[chosen]["criterion"], 5),
        "chosen_by": "python -m scripts.studies.train_blend_forecaster",
        "rule": f"fewest gate inputs within {args.tolerance:g} of the best validation criterion",
        "commit": commit_label(("predictors", "scripts")),
    }
    report = {
        "args": asdict(args),
        "seconds": round(time.monotonic() - t0, 1),
        "chosen": chosen,
        "tried": {k: {kk: vv for kk, vv in v.items() if kk != "_fit"} for k, v in tried.items()},
        "blend": {k: v for k, v in blend.items() if k not in ("gate", "rho", "spread_coef")},
    }
    write_text(args.out, json_text(blend, indent=1))
    write_text(args.out_json, json_text(report))
    md = to_markdown(report)
    write_text(args.out_md, md)
    print(md)
    return report


def _t(v: list[float]) -> str:
    return " / ".join(f"{x:.3f}" for x in v)


def to_markdown(report: dict[str, Any]) -> str:
    """The validation study as Markdown."""
    a = report["args"]
    lines = [
        "# The lstm_sea_long + ar_long blend: gate form chosen on validation seas",
        "",
        f"Fitting seas: {a['fit_seas']} per set (training seed ranges from index "
        f"{a['fit_offset']}); validation seas: {a['val_seas']} per set; sea states "
        f"{', '.join(map(str, a['sea_states']))} and the sine seas; {a['history_s']:g} s of "
        f"history, origins every {a['stride']} samples. Command: "
        "`python -m scripts.studies.train_blend_forecaster` "
        f"({report['seconds']:.0f} s).",
        "",
        "Criterion per set: the blend's NRMSE over `ar_long`'s, averaged over channels and "
        "leads 2, 5, 8 s (below 1: the blend is better).",
        "",
        "| form | " + " | ".join(report["tried"][report["chosen"]]["validation"]) + " | mean |",
        "|---|" + "---|" * (len(report["tried"][report["chosen"]]["validation"]) + 1),
    ]
    for form, t in report["tried"].items():
        cells = [f"{r['relative_to_second']:.4f}" for r in t["validation"].values()]
        mark = " (chosen)" if form == report["chosen"] else ""
        lines.append(f"| `{form}`{mark} | " + " | ".join(cells) + f" | {t['criterion']:.4f} |")
    lines += [
        "",
        f"The chosen form, `{report['chosen']}`, on the validation seas: NRMSE heave / pitch / "
        "roll of the blend, `lstm_sea_long` and `ar_long`, and the blend's 90 % coverage:",
        "",
        "| set | lead | blend | lstm_sea_long | ar_long | coverage 90 % |",
        "|---|---|---|---|---|---|",
    ]
    for label, r in report["tried"][report["chosen"]]["validation"].items():
        for lead in r["nrmse"]["blend"]:
            n = r["nrmse"]
            lines.append(
                f"| {label} | {lead} s | {_t(n['blend'][lead])} | {_t(n['first'][lead])} | "
                f"{_t(n['second'][lead])} | {r['coverage90_range'][0]:.3f}–"
                f"{r['coverage90_range'][1]:.3f} |"
            )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main(tyro.cli(Args))
