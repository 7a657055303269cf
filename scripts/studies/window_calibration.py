"""The landing-window probability: its error correlation, fitted on training families,
and its calibration on sea families no model or choice ever saw.

Sea families (``deck_model("ship_sea", sea_state=s, wind_from_deg=w, **options)``,
``s`` in ``--sea-states``, the wind ``w`` uniform within 30° of the bow):

* training families (every fit and every choice): ``frigate`` (the ``-v2`` sea) and
  ``destroyer`` (the same sea through the 154-m hull);
* held-out families (flown once, at the end): ``opv`` (the 88-m patrol vessel: a hull
  class no model saw) and ``peaked`` (the frigate in a JONSWAP wind sea of γ = 7 and no
  swell: a spectral shape no model saw; the training seas are Torsethaugen wind sea +
  swell).

For each sea a record of ``window·dt`` s of history is sampled every ``dt`` (the
forecaster's), with the data link's noise (:func:`scripts.studies.irregular_data.measure`),
and ``--origins`` forecasts are made 15 s apart after it. ``fit`` measures the
correlation of the standardised errors ``(truth − mean)/σ`` of the forecaster's
``predict_distribution`` over the fitting seas (``train`` split) of the training
families and writes
``assets/forecaster/window_<forecaster>.json``; ``report`` scores the probabilities
of :func:`predictors.load_window_predictor` at ``--leads-s`` against the judge's own
test (:func:`ship_landing_env.deck.rest.rest_window_ok` at the class's pad): Brier
score, the base rate's Brier score, expected calibration error (10 equal-width bins)
and a reliability diagram per family (``docs/forecasting/window/``).

Run: ``python -m scripts.studies.window_calibration --mode fit`` then ``--mode report``
(``--families`` picks the families; the held-out ones only at the end, with
``--split report``).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import tyro
from numpy.typing import NDArray

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.evaluation.provenance import provenance  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from scripts._records import write_text  # noqa: E402
from scripts.studies.irregular_data import measure  # noqa: E402

FAMILIES: dict[str, dict[str, Any]] = {
    "frigate": {"ship": "frigate"},
    "destroyer": {"ship": "destroyer"},
    "opv": {"ship": "opv"},
    "peaked": {"ship": "frigate", "swell": False, "gamma": 7.0},
}
"""Sea family → ``ship_sea`` options."""
TRAINING = ("frigate", "destroyer")
HELD_OUT = ("opv", "peaked")
SEED0 = {"train": 7_000_000, "val": 7_100_000, "report": 7_200_000}
"""First seed of each split; sea i of state s in family f: SEED0 + 100_000·k_f + 1_000·s + i.
The family offset equals the split offset, so the frigate's validation seeds are the
destroyer's fitting seeds (the same waves through another hull): a flaw found after the
fit, kept so that the shipped fit reproduces; the held-out families' report seeds are none
of the training families' seeds (``tests/scripts/test_window_calibration.py``)."""
ORIGIN_SPACING_S = 15.0


@dataclass
class Args:
    """Fit or report the landing-window probability."""

    mode: Literal["fit", "report"] = "fit"
    """fit: the error correlation (training families); report: the predictor's calibration."""
    forecaster: str = "ar_long"
    """The forecaster whose distribution is turned into a probability."""
    families: tuple[str, ...] = TRAINING
    """Sea families (fit: training families only)."""
    split: Literal["val", "report"] = "val"
    """Report seeds: val (choices, training families) or report (held-out families, once)."""
    sea_states: tuple[int, ...] = (4, 5, 6)
    """Sea states."""
    seas: int = 20
    """Seas per family and sea state."""
    origins: int = 10
    """Forecasts per sea, 15 s apart."""
    leads_s: tuple[float, ...] = (2.0, 3.0, 4.0, 5.0, 6.0)
    """Window starts after the last sample (report)."""
    spread_scales: tuple[float, ...] = ()
    """Report: score these factors on the forecaster's spread too (the spread_scale choice)."""
    out_json: Path | None = None
    """Report JSON (default results/window/<split>_<families>.json)."""
    figures: Path = field(default_factory=lambda: ROOT / "docs" / "forecasting" / "window")
    """Folder of the reliability diagrams (report)."""


def sea(family: str, split: str, sea_state: int, i: int) -> tuple[Any, int]:
    """One sea of a family and its seed."""
    from ship_landing_env.deck import deck_model

    k = list(FAMILIES).index(family)
    seed = SEED0[split] + 100_000 * k + 1_000 * sea_state + i
    rng = np.random.default_rng(seed)
    wind = float(rng.uniform(-30.0, 30.0))
    opts = FAMILIES[family]
    return deck_model("ship_sea", rng=rng, sea_state=sea_state, wind_from_deg=wind, **opts), seed


def sea_records(
    model: Any, seed: int, dt: float, window: int, horizon: int, origins: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """One sea's noisy histories ``(origins, window, 3)``, true futures ``(origins,
    horizon, 3)``, sampled true motion and the last history samples' times: ``origins``
    forecast origins 15 s apart after the first full history, from 100 s on."""
    spacing = int(round(ORIGIN_SPACING_S / dt))
    n = window + spacing * (origins - 1) + horizon
    times = 100.0 + dt * np.arange(n)
    truth = model.motion(times)
    measured = measure(truth, seed)
    ends = [window + spacing * k for k in range(origins)]  # history rows [end − window, end)
    hist = np.stack([measured[e - window : e] for e in ends])
    fut = np.stack([truth[e : e + horizon] for e in ends])
    last = np.array([times[e - 1] for e in ends])
    return hist, fut, truth, last


def forecasts(
    model: Any, seed: int, forecaster: Any, origins: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Means, spreads, truths (origins, horizon, 3) and the last samples' times."""
    f = forecaster
    hist, fut, _, last = sea_records(model, seed, f.dt, f.window, f.horizon, origins)
    mean, std = forecaster.predict_distribution(hist)
    return np.asarray(mean), np.asarray(std), fut, last


def fit(args: Args) -> dict[str, Any]:
    from predictors import load_forecaster

    bad = [f for f in args.families if f not in TRAINING]
    if bad:
        raise SystemExit(f"--families: fit only on the training families {TRAINING}, got {bad}")
    f = load_forecaster(args.forecaster)
    errors = []
    start = time.perf_counter()
    for fam in args.families:
        for s in args.sea_states:
            for i in range(args.seas):
                model, seed = sea(fam, "train", s, i)
                mean, std, fut, _ = forecasts(model, seed, f, args.origins)
                errors.append(((fut - mean) / std).reshape(len(mean), -1))
            print(f"{fam} SS{s}: {time.perf_counter() - start:.0f} s", flush=True)
    z = np.concatenate(errors)
    corr = np.corrcoef(z, rowvar=False)
    out = {
        "kind": "window_paths",
        "forecaster": args.forecaster,
        "horizon": int(f.horizon),
        "dt": float(f.dt),
        "correlation": np.round(corr, 6).tolist(),
        "samples": int(len(z)),
        "standardised_error_std": np.round(z.std(axis=0), 4).tolist(),
        "fitted_on": {
            "families": list(args.families),
            "sea_states": list(args.sea_states),
            "seas_per_state": args.seas,
            "origins": args.origins,
            "split": "train",
        },
        "command": "python -m scripts.studies.window_calibration --mode fit",
        "provenance": provenance(),
    }
    path = ROOT / "assets" / "forecaster" / f"window_{args.forecaster}.json"
    path.write_text(json_text(out, indent=1) + "\n")
    print(f"wrote {path} ({len(z)} forecasts)")
    return out


def calibration(prob: NDArray[np.float64], label: NDArray[np.bool_], bins: int = 10) -> dict:
    """Brier score, the base rate's, expected calibration error and the reliability rows."""
    y = label.astype(float)
    base = float(y.mean())
    edges = np.linspace(0.0, 1.0, bins + 1)
    idx = np.clip(np.digitize(prob, edges[1:-1]), 0, bins - 1)
    rows, ece = [], 0.0
    for b in range(bins):
        m = idx == b
        if not m.any():
            continue
        p_mean, y_mean = float(prob[m].mean()), float(y[m].mean())
        ece += m.mean() * abs(p_mean - y_mean)
        rows.append({"bin": b, "count": int(m.sum()), "mean_p": p_mean, "frequency": y_mean})
    return {
        "n": int(len(y)),
        "base_rate": base,
        "brier": float(np.mean((prob - y) ** 2)),
        "brier_base_rate": base * (1.0 - base),
        "ece": float(ece),
        "reliability": rows,
    }


def report(args: Args) -> dict[str, Any]:
    from predictors import load_window_predictor
    from ship_landing_env.deck.rest import RestCriteria, rest_window_ok
    from ship_landing_env.seas.ships import ship_class

    crit = RestCriteria()
    out: dict[str, Any] = {"args": {k: str(v) for k, v in vars(args).items()}, "families": {}}
    start = time.perf_counter()
    for fam in args.families:
        arm = ship_class(FAMILIES[fam]["ship"]).flight_deck_lever_arm_m
        wp = load_window_predictor(args.forecaster, lever_arm=arm)
        scales = [wp.spread_scale, *[k for k in args.spread_scales if k != wp.spread_scale]]
        others = {
            k: load_window_predictor(args.forecaster, lever_arm=arm, spread_scale=k)
            for k in scales[1:]
        }
        extra: dict[float, list[NDArray[np.float64]]] = {k: [] for k in scales[1:]}
        probs, labels, records = [], [], []
        for s in args.sea_states:
            for i in range(args.seas):
                model, seed = sea(fam, args.split, s, i)
                mean, std, _, last = forecasts(model, seed, wp.forecaster, args.origins)
                for lead in args.leads_s:
                    p = np.asarray(wp.probability_from_distribution(mean, std, lead))
                    for k, other in others.items():
                        extra[k].append(
                            np.asarray(other.probability_from_distribution(mean, std, lead))
                        )
                    y = np.array([rest_window_ok(model, t + lead, crit, arm) for t in last])
                    probs.append(p)
                    labels.append(y)
                    records += [
                        {
                            "seed": seed,
                            "sea_state": s,
                            "lead_s": lead,
                            "p": float(a),
                            "rest": bool(b),
                        }
                        for a, b in zip(p, y)
                    ]
            print(f"{fam} SS{s}: {time.perf_counter() - start:.0f} s", flush=True)
        cal = calibration(np.concatenate(probs), np.concatenate(labels))
        cal["spread_scale"] = wp.spread_scale
        cal["other_spread_scales"] = {
            f"{k:g}": {
                key: v
                for key, v in calibration(np.concatenate(extra[k]), np.concatenate(labels)).items()
                if key != "reliability"
            }
            for k in scales[1:]
        }
        for k, row in cal["other_spread_scales"].items():
            print(f"  {fam} spread_scale {k}: Brier {row['brier']:.4f} ECE {row['ece']:.4f}")
        cal["records"] = records
        out["families"][fam] = cal
        print(
            f"{fam}: n {cal['n']} base rate {cal['base_rate']:.3f} Brier {cal['brier']:.4f} "
            f"(base rate {cal['brier_base_rate']:.4f}) ECE {cal['ece']:.4f}"
        )
        _diagram(fam, cal, args.figures / f"reliability_{fam}_{args.split}.png")
    out["provenance"] = provenance()
    path = args.out_json or ROOT / "results" / "window" / (
        f"{args.split}_{'_'.join(args.families)}.json"
    )
    write_text(path, json_text(out, indent=1))
    print(f"wrote {path}")
    return out


def _diagram(family: str, cal: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from agents.figures import save_png

    rows = cal["reliability"]
    fig, ax = plt.subplots(figsize=(4.2, 4.0))
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="calibrated")
    ax.plot([r["mean_p"] for r in rows], [r["frequency"] for r in rows], "o-", label=family)
    ax.set_xlabel("predicted probability of a rest window")
    ax.set_ylabel("observed frequency")
    ax.set_title(f"{family}: ECE {cal['ece']:.3f}, Brier {cal['brier']:.3f} "
                 f"(base {cal['brier_base_rate']:.3f})", fontsize=9)  # fmt: skip
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)


def main(args: Args) -> dict[str, Any]:
    return fit(args) if args.mode == "fit" else report(args)


if __name__ == "__main__":
    main(tyro.cli(Args))
