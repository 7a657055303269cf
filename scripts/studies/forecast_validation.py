"""Choose each forecaster's history length and settings on validation seas; calibrate spreads.

    python -m scripts.studies.forecast_validation   # ≈ 20 min on one core; writes choices, docs

Every choice of this pass is made here, on irregular sea-state-5 **validation**
seas (seeds ``IRR_VAL_SEED0 + 50_000 + i``, :mod:`scripts.studies.irregular_data`), never
on the reporting seas of ``python -m scripts.studies.forecast_benchmark --suite irregular``:

* ``ar_long``: history length (10–300 s) and AR order;
* ``kalman``: history length, number of modes and damping;
* ``linear_irregular``: history length of a global linear direct predictor fitted
  on the irregular fitting seas (then written by :mod:`scripts.studies.train_linear_forecaster`);
* the spread factors (``std_scale``, per lead and channel) of ``ar_long`` and
  ``kalman``: ``sqrt(mean(z²))`` of their raw z-scores, so that z has unit variance.

Criterion: mean NRMSE over the three channels at 2, 5 and 8 s (the leads a
landing decision uses). Rule: among the settings within ``tolerance`` (1 %) of
the family's best, the cheapest (shortest history, then fewest parameters).
Every forecaster is scored on the same origins (300 s of history available).

With ``write_assets`` it then runs :mod:`scripts.studies.refresh_validation` on the same
seas, which adds ``ar_long``'s refit interval to ``ar_long.json`` and chooses
``lstm_sea_long``'s context interval.

Outputs: ``assets/forecaster/ar_long.json`` and ``kalman.json`` (read by
``load_forecaster``), ``assets/forecaster/linear_irregular.{npz,json}``, and the
history-length study in ``docs/forecasters/validation.md`` (its record in
``results/forecasters/validation.json``) and ``docs/forecasters/history_length.png``.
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

from agents.figures import save_png  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from predictors import Persistence  # noqa: E402
from predictors.ar_long import LongAutoRegressive  # noqa: E402
from predictors.kalman import HarmonicKalman  # noqa: E402
from predictors.linear_direct import LinearDirect, NormalEquations  # noqa: E402
from predictors.lstm import load_lstm  # noqa: E402
from scripts._selection import choose  # noqa: E402
from scripts._selection import forecaster_commit as _commit  # noqa: E402
from scripts.studies import train_linear_forecaster  # noqa: E402
from scripts.studies.irregular_benchmark import PerSeaLimit, evaluate, make_set, mean_score  # noqa: E402
from scripts.studies.irregular_data import link_noise_std, sea_seeds, sea_series  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
LEADS_S = (0.5, 1.0, 2.0, 5.0, 8.0)


@dataclass
class Args:
    """Choose forecaster settings and history lengths on irregular validation seas."""

    n_seas: int = 50
    """validation seas (seeds IRR_VAL_SEED0 + 10_000·sea_state + i)"""
    sea_state: int = 5
    """sea state of the validation seas"""
    series_s: float = 900.0
    """sampled length of each sea (s); origins start after the longest history"""
    stride: int = 8
    """samples between successive forecast origins"""
    dt: float = 0.5
    """sample interval (s)"""
    horizon: int = 20
    """forecast samples"""
    windows_s: tuple[float, ...] = (10.0, 20.0, 40.0, 60.0, 90.0, 120.0, 180.0, 240.0, 300.0)
    """history lengths tried for ar_long (s)"""
    ar_orders: tuple[int, ...] = (8, 12, 16, 24, 32, 48, 64, 96, 128)
    """AR orders tried (each needs 2·order <= window rows)"""
    ar_ridge: float = 1e-8
    """relative AR ridge"""
    kf_windows_s: tuple[float, ...] = (20.0, 60.0, 120.0, 240.0, 300.0)
    """history lengths tried for kalman (s)"""
    kf_modes: tuple[int, ...] = (4, 8)
    """Kalman modes per channel tried"""
    kf_dampings: tuple[float, ...] = (0.02, 0.05)
    """Kalman relative mode dampings tried"""
    kf_floor: float = 1e-4
    """Kalman unexplained-variance floor (fraction of the window's variance)"""
    linear_windows_s: tuple[float, ...] = (10.0, 20.0, 40.0, 60.0, 120.0)
    """history lengths tried for linear_irregular (s)"""
    linear_train_seas: int = 600
    """fitting seas of linear_irregular (seeds IRR_TRAIN_SEED0 + 10_000·sea_state + i)"""
    linear_series_s: float = 600.0
    """length of each fitting sea (s)"""
    linear_ridge: float = 1e-6
    """relative ridge of linear_irregular"""
    limit_windows_s: tuple[float, ...] = (20.0, 60.0)
    """history lengths of the per-sea linear limit (reference only)"""
    limit_record_s: float = 7200.0
    """record of each sea that its per-sea limit is fitted on (s)"""
    tolerance: float = 0.01
    """settings within this fraction of a family's best count as equal; the cheapest wins"""
    criterion_leads: tuple[str, ...] = ("2", "5", "8")
    """leads (s) whose mean NRMSE over channels is the criterion"""
    write_assets: bool = True
    """write ar_long.json, kalman.json and linear_irregular.{npz,json} to out_dir"""
    out_dir: str = str(REPO / "assets" / "forecaster")
    """where the chosen settings go"""
    out_md: str = str(REPO / "docs" / "forecasters" / "validation.md")
    """Markdown report ("" to skip)"""
    out_json: str = str(REPO / "results" / "forecasters" / "validation.json")
    """JSON report ("" to skip)"""
    out_png: str = str(REPO / "docs" / "forecasters" / "history_length.png")
    """history-length figure ("" to skip)"""
    refit_everys: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    """ar_long refit intervals then tried by scripts.studies.refresh_validation (write_assets)"""
    context_everys: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    """lstm_sea_long context intervals tried in the same study (empty to skip)"""
    refresh_out_md: str = str(REPO / "docs" / "forecasters" / "refresh.md")
    """refresh_validation's Markdown report ("" to skip)"""
    refresh_out_json: str = str(REPO / "results" / "forecasters" / "refresh.json")
    """refresh_validation's JSON report ("" to skip)"""
    progress: bool = True
    """show tqdm progress bars"""


def _rows(seconds: float, dt: float) -> int:
    return int(round(seconds / dt))


def _linear_candidates(args: Args) -> dict[str, tuple[dict[str, Any], LinearDirect]]:
    seeds = sea_seeds("train", args.sea_state, args.linear_train_seas)
    n = _rows(args.linear_series_s, args.dt)
    out: dict[str, tuple[dict[str, Any], LinearDirect]] = {}
    eqs: dict[float, NormalEquations] = {}
    for lo in range(0, len(seeds), 100):
        _, clean, _ = sea_series(seeds[lo : lo + 100], args.sea_state, n, args.dt)
        var = link_noise_std(clean) ** 2
        for w_s in args.linear_windows_s:
            w = _rows(w_s, args.dt)
            if w_s not in eqs:
                eqs[w_s] = NormalEquations(w, args.horizon, clean.reshape(-1, 3).std(axis=0))
            eqs[w_s].add(
                clean, var, stride=2, first_target=_rows(max(args.linear_windows_s), args.dt)
            )
    for w_s, ne in eqs.items():
        w = _rows(w_s, args.dt)
        f = LinearDirect(ne.solve(args.linear_ridge), args.dt, w, args.horizon)
        out[f"linear_irregular(w={w_s:g}s)"] = ({"family": "linear_irregular", "window_s": w_s}, f)
    return out


def candidates(args: Args) -> dict[str, tuple[dict[str, Any], Any]]:
    """Every setting tried, by name: ``(settings, forecaster)``."""
    dt, hz = args.dt, args.horizon
    out: dict[str, tuple[dict[str, Any], Any]] = {}
    f: Any
    for w_s in args.windows_s:
        w = _rows(w_s, args.dt)
        for p in args.ar_orders:
            if 2 * p > w:
                continue
            f = LongAutoRegressive(dt, w, hz, order=p, ridge=args.ar_ridge)
            out[f"ar_long(w={w_s:g}s, p={p})"] = (
                {"family": "ar_long", "window_s": w_s, "order": p, "cost": (w, p)},
                f,
            )
    for w_s in args.kf_windows_s:
        w = _rows(w_s, args.dt)
        for m in args.kf_modes:
            for z in args.kf_dampings:
                f = HarmonicKalman(dt, w, hz, n_modes=m, damping=z, floor=args.kf_floor)
                out[f"kalman(w={w_s:g}s, m={m}, z={z:g})"] = (
                    {
                        "family": "kalman",
                        "window_s": w_s,
                        "n_modes": m,
                        "damping": z,
                        "cost": (w, m, -z),
                    },
                    f,
                )
    for name, (s, f) in _linear_candidates(args).items():
        out[name] = (s | {"cost": (f.window,)}, f)
    out["persistence"] = (
        {"family": "persistence", "window_s": args.dt},
        Persistence(dt, 1, hz),
    )
    out["lstm (shipped)"] = ({"family": "lstm", "window_s": 20.0}, load_lstm())
    for w_s in args.limit_windows_s:
        out[f"per-sea linear limit (w={w_s:g}s)"] = (
            {"family": "limit", "window_s": w_s},
            PerSeaLimit(_rows(w_s, args.dt), args.horizon, args.dt, args.limit_record_s),
        )
    return out


def main(args: Args) -> dict[str, Any]:
    """Run the study; returns (and writes) the choices and scores."""
    t0 = time.monotonic()
    max_w = max(
        _rows(
            max(
                (*args.windows_s, *args.kf_windows_s, *args.linear_windows_s, *args.limit_windows_s)
            ),
            args.dt,
        ),
        40,
    )
    val = make_set(
        "val", args.sea_state, args.n_seas, args.series_s, args.dt, max_w, args.stride, args.horizon
    )
    cands = candidates(args)
    settings = {n: s for n, (s, _) in cands.items()}
    res = evaluate(
        {n: f for n, (_, f) in cands.items()},
        val,
        LEADS_S,
        progress=args.progress,
        with_distribution=False,
    )
    rows = res["forecasters"]
    scores = {n: mean_score(rows[n], args.criterion_leads) for n in cands}
    chosen = {
        fam: choose(scores, settings, fam, args.tolerance)
        for fam in ("ar_long", "kalman", "linear_irregular")
    }

    # spread factors of the chosen AR and Kalman settings, on the same validation seas
    picked = {fam: cands[name][1] for fam, name in chosen.items() if fam in ("ar_long", "kalman")}
    cal = evaluate(picked, val, LEADS_S, progress=args.progress)["forecasters"]
    std_scale = {fam: np.asarray(cal[fam]["rms_z_all_leads"]).round(4).tolist() for fam in picked}

    commit = _commit()
    provenance = {
        "chosen_by": "python -m scripts.studies.forecast_validation",
        "commit": commit,
        "val_sea_seeds": res["seeds"],
        "sea_state": args.sea_state,
        "criterion": f"mean NRMSE over channels at leads {', '.join(args.criterion_leads)} s",
        "rule": f"cheapest setting within {args.tolerance:.0%} of the family's best",
    }
    ar_f, kf_f = picked["ar_long"], picked["kalman"]
    choice_files = {
        "ar_long": {
            "kind": "ar_long",
            "config": {
                "dt": ar_f.dt,
                "window": ar_f.window,
                "horizon": ar_f.horizon,
                "order": ar_f.order,
                "ridge": ar_f.ridge,
            },
            "std_scale": std_scale["ar_long"],
            "validation_score": scores[chosen["ar_long"]],
        }
        | provenance,
        "kalman": {
            "kind": "kalman",
            "config": {
                "dt": kf_f.dt,
                "window": kf_f.window,
                "horizon": kf_f.horizon,
                "n_modes": kf_f.n_modes,
                "damping": kf_f.damping,
                "floor": kf_f.floor,
                "noise_std": kf_f.noise_std.tolist(),
                "band_rad_s": list(kf_f.band_rad_s),
                "nfft": kf_f.nfft,
            },
            "std_scale": std_scale["kalman"],
            "validation_score": scores[chosen["kalman"]],
        }
        | provenance,
    }
    linear_window = _rows(settings[chosen["linear_irregular"]]["window_s"], args.dt)
    if args.write_assets:
        out = Path(args.out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for fam, data in choice_files.items():
            (out / f"{fam}.json").write_text(json_text(data))
        train_linear_forecaster.main(
            train_linear_forecaster.Args(
                family="irregular",
                out_dir=str(out),
                window=linear_window,
                horizon=args.horizon,
                dt=args.dt,
                sea_state=args.sea_state,
                n_train_seas=args.linear_train_seas,
                n_val_seas=args.n_seas,
                series_s=args.linear_series_s,
                ridge=args.linear_ridge,
                stride=2,
            )
        )
        from scripts.studies import refresh_validation

        refresh_validation.main(
            refresh_validation.Args(
                n_seas=args.n_seas,
                sea_state=args.sea_state,
                series_s=args.series_s,
                refit_everys=args.refit_everys,
                context_everys=args.context_everys,
                tolerance=args.tolerance,
                criterion_leads=args.criterion_leads,
                choice_file=str(out / "ar_long.json"),
                out_md=args.refresh_out_md,
                out_json=args.refresh_out_json,
                progress=args.progress,
            )
        )
    results: dict[str, Any] = {
        "args": asdict(args),
        "commit": commit,
        "seconds": round(time.monotonic() - t0, 1),
        "sea_state": args.sea_state,
        "val_sea_seeds": res["seeds"],
        "windows": res["windows"],
        "channel_std": res["channel_std"],
        "chosen": chosen,
        "choice_files": choice_files,
        "linear_irregular_window": linear_window,
        "scores": {
            n: {
                "settings": {k: v for k, v in settings[n].items() if k != "cost"},
                "criterion": scores[n],
                "nrmse": rows[n]["nrmse"],
            }
            for n in cands
        },
        "history_length": history_table(scores, settings, rows),
    }
    if args.out_json:
        Path(args.out_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_json).write_text(json_text(results))
    if args.out_md:
        Path(args.out_md).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out_md).write_text(to_markdown(results))
    if args.out_png:
        plot_history(results, args.out_png)
    print(to_markdown(results))
    return results


def history_table(
    scores: dict[str, float], settings: dict[str, dict[str, Any]], rows: dict[str, Any]
) -> dict[str, list[dict[str, Any]]]:
    """Per family and history length: the best setting, its criterion and 5-s NRMSE."""
    out: dict[str, list[dict[str, Any]]] = {}
    for name, s in settings.items():
        fam, w = s["family"], s["window_s"]
        entry = {
            "window_s": w,
            "best": name,
            "criterion": scores[name],
            "nrmse_5s": rows[name]["nrmse"]["5"],
        }
        lst = out.setdefault(fam, [])
        same = [e for e in lst if e["window_s"] == w]
        if not same:
            lst.append(entry)
        elif scores[name] < same[0]["criterion"]:
            lst[lst.index(same[0])] = entry
    for lst in out.values():
        lst.sort(key=lambda e: e["window_s"])
    return out


def to_markdown(res: dict[str, Any]) -> str:
    """The study as Markdown."""
    a, ch = res["args"], res["chosen"]
    lines = [
        f"# Forecaster validation on irregular sea-state-{res['sea_state']} seas",
        "",
        f"{a['n_seas']} validation seas (seeds {res['val_sea_seeds'][0]}…"
        f"{res['val_sea_seeds'][1]}; never the reporting seeds) × {a['series_s']:g} s, "
        f"dt = {a['dt']} s, {res['windows']} forecast origins with the longest history "
        "available, data-link noise on the inputs, scored against the noise-free truth. "
        f"Criterion: mean NRMSE over channels at {', '.join(a['criterion_leads'])} s. "
        f"Rule: the cheapest setting within {a['tolerance']:.0%} of the family's best. "
        f"Commit `{res['commit']}`; command: `python -m scripts.studies.forecast_validation`.",
        "",
        "## Chosen",
        "",
    ]
    for fam, name in ch.items():
        lines.append(f"- `{fam}`: **{name}**, criterion {res['scores'][name]['criterion']:.3f}")
    lines += [
        "",
        "## Accuracy against history length",
        "",
        "Best setting of each family at each history length "
        "(criterion; 5-s NRMSE heave / pitch / roll):",
        "",
        "| family | history (s) | best setting | criterion | 5 s NRMSE |",
        "|---|---|---|---|---|",
    ]
    for fam, lst in res["history_length"].items():
        for e in lst:
            n5 = " / ".join(f"{v:.3f}" for v in e["nrmse_5s"])
            lines.append(
                f"| {fam} | {e['window_s']:g} | {e['best']} | {e['criterion']:.3f} | {n5} |"
            )
    lines += [
        "",
        "The per-sea linear limit is fitted on a long record of the very sea it is scored "
        "on: a reference line, unattainable in practice.",
        "",
        "## Every setting",
        "",
        "| setting | criterion | 0.5 s | 2 s | 5 s | 8 s |",
        "|---|---|---|---|---|---|",
    ]
    for name, s in sorted(res["scores"].items(), key=lambda kv: kv[1]["criterion"]):
        cells = [" / ".join(f"{v:.3f}" for v in s["nrmse"][k]) for k in ("0.5", "2", "5", "8")]
        lines.append(f"| {name} | {s['criterion']:.3f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_history(res: dict[str, Any], path: str) -> None:
    """Criterion against history length, one line per family."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    top, off = 1.5, []
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for fam, lst in res["history_length"].items():
        xs = [e["window_s"] for e in lst]
        ys = [e["criterion"] for e in lst]
        label = "per-sea linear limit (unattainable)" if fam == "limit" else fam
        if fam == "persistence":
            ax.axhline(ys[0], color="grey", ls=":", label="persistence")
            continue
        shown = [(x, y) for x, y in zip(xs, ys) if y <= top]
        style = "--" if fam == "limit" else ("s" if len(xs) == 1 else "-o")
        ax.plot([x for x, _ in shown], [y for _, y in shown], style, label=label)
        off += [f"{fam} at {x:g} s: {y:.3g}" for x, y in zip(xs, ys) if y > top]
    if off:
        ax.text(
            0.98,
            0.04,
            "off scale: " + "; ".join(off),
            transform=ax.transAxes,
            ha="right",
            fontsize=7,
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"},
        )
    ax.set_xlabel("history length (s)")
    ax.set_ylabel("mean NRMSE at 2, 5, 8 s")
    ax.set_ylim(0, top)
    ax.set_title(f"Irregular sea-state-{res['sea_state']} validation seas")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main(tyro.cli(Args))
