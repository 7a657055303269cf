"""Forecaster accuracy and interval coverage per sea family: does a forecaster hold on
a hull class or a spectral shape that no model saw?

The seas and the forecast origins are those of ``scripts.studies.window_calibration``
(its ``FAMILIES``, splits and seeds): per family, sea state and sea, ``--origins``
forecasts 15 s apart from the data link's noisy history, each scored against the
noise-free truth. Per family and forecaster, at the leads ``--leads-s``:

* NRMSE per channel [heave, pitch, roll]: the RMS error over every forecast divided by
  the channel's standard deviation over the family's sampled motion;
* the share of true values inside the forecast's central 90 % interval
  (``mean ± 1.645·std`` of ``predict_distribution``).

The training families' validation seas (``--split val``, the default) are for choices;
the held-out families (``--families opv peaked --split report``) are flown once, at the
end. A forecaster is a registered name or ``name:path`` (``load_forecaster(name,
path=path)``, for an export not shipped yet), ``name@window=N`` (the registered one
on an ``N``-row history, ``load_forecaster(name, window=N)``), or ``per_sea_limit``:
the per-sea linear limit of :class:`~scripts.studies.irregular_benchmark.PerSeaLimit`,
a linear direct predictor on 96 s of history fitted on two hours of the very sea it
is scored on, a reference no forecaster can reach (it says how much a forecast could
still gain, and makes no choice).

    python -m scripts.studies.family_forecasters --forecasters ar_long lstm_sea_long
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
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
from scripts.studies.window_calibration import FAMILIES, TRAINING, sea, sea_records  # noqa: E402

LIMIT = "per_sea_limit"
"""The reference name: :class:`~scripts.studies.irregular_benchmark.PerSeaLimit`, 96 s."""
LIMIT_WINDOW = 192
"""The limit's history: 192 rows of 0.5 s (96 s, twice ar_long's AR(96) memory of 48 s)."""
Z90 = 1.6448536269514722
"""Half-width of the central 90 % interval of a unit Gaussian."""
HORIZON = 20
DT = 0.5


@dataclass
class Args:
    """Score forecasters per sea family: NRMSE and 90 % coverage at a few leads."""

    forecasters: tuple[str, ...] = ("ar_long", "lstm_sea_long", "lstm_ar_blend")
    """Registered names, or name:path for an export (load_forecaster(name, path=path))."""
    families: tuple[str, ...] = TRAINING
    """Sea families of window_calibration.FAMILIES."""
    split: Literal["val", "report"] = "val"
    """val: the training families' validation seas (choices); report: held-out, once."""
    sea_states: tuple[int, ...] = (4, 5, 6)
    """Sea states."""
    seas: int = 20
    """Seas per family and sea state."""
    origins: int = 10
    """Forecasts per sea, 15 s apart."""
    leads_s: tuple[float, ...] = (2.0, 5.0, 8.0)
    """Leads scored (multiples of 0.5 s up to 10 s)."""
    out_json: Path | None = None
    """Output JSON (default results/forecasting/families_<split>_<families>.json)."""


def check_args(args: Args) -> None:
    """Refuse unknown families, leads off the forecast grid and empty runs, naming the flag."""
    for fam in args.families:
        if fam not in FAMILIES:
            raise ValueError(f"--families: each must be one of {list(FAMILIES)}, got {fam!r}")
    for lead in args.leads_s:
        k = lead / DT
        if not (1 <= k <= HORIZON and abs(k - round(k)) < 1e-9):
            raise ValueError(
                f"--leads-s: each must be a multiple of {DT} s in [{DT}, {HORIZON * DT}], "
                f"got {lead!r}"
            )
    for name, v in (("--seas", args.seas), ("--origins", args.origins)):
        if v < 1:
            raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
    if not args.forecasters:
        raise ValueError("--forecasters: name at least one forecaster")


def load(spec: str) -> Any:
    """A forecaster from ``name`` or ``name:path``."""
    from predictors import load_forecaster

    if spec == LIMIT:
        from scripts.studies.irregular_benchmark import PerSeaLimit

        return PerSeaLimit(LIMIT_WINDOW, HORIZON, DT)
    if "@" in spec:
        name, _, setting = spec.partition("@")
        key, _, value = setting.partition("=")
        if key != "window" or not value.isdigit():
            raise ValueError(f"--forecasters: NAME@window=N takes a row count, got {spec!r}")
        return load_forecaster(name, window=int(value))
    name, _, path = spec.partition(":")
    return load_forecaster(name, path=path) if path else load_forecaster(name)


def sea_record(
    family: str, split: str, sea_state: int, i: int, window: int, origins: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Histories ``(origins, window, 3)``, true futures ``(origins, HORIZON, 3)`` and
    the sea's sampled true motion, as ``window_calibration.forecasts`` builds them."""
    model, seed = sea(family, split, sea_state, i)
    hist, fut, truth, _ = sea_records(model, seed, DT, window, HORIZON, origins)
    return hist, fut, truth


def score(args: Args) -> dict[str, Any]:
    """Per family and forecaster: NRMSE and 90 % coverage at each lead."""
    from tqdm import tqdm

    check_args(args)
    models = {spec: load(spec) for spec in args.forecasters}
    window = max(int(m.window) for m in models.values())
    keys = [(f, s, i) for f in args.families for s in args.sea_states for i in range(args.seas)]
    err: dict[tuple[str, str], list[NDArray[np.float64]]] = {}
    inside: dict[tuple[str, str], list[NDArray[np.bool_]]] = {}
    motion: dict[str, list[NDArray[np.float64]]] = {f: [] for f in args.families}
    spread: dict[str, bool] = {}
    for fam, s, i in tqdm(keys, desc=f"{args.split} seas"):
        hist, fut, truth = sea_record(fam, args.split, s, i, window, args.origins)
        motion[fam].append(truth)
        for spec, m in models.items():
            if spec == LIMIT:  # fitted on this very sea
                m = m.for_sea(sea(fam, args.split, s, i)[0])
            h = hist[:, window - int(m.window) :]
            if hasattr(m, "predict_distribution") and spec != LIMIT:
                mean, std = m.predict_distribution(h)
            else:  # a point forecaster: no interval to score
                mean, std = m.predict(h), np.full(fut.shape, np.nan)
            e = np.asarray(fut) - np.asarray(mean)
            err.setdefault((fam, spec), []).append(e)
            inside.setdefault((fam, spec), []).append(np.abs(e) <= Z90 * np.asarray(std))
            spread[spec] = bool(np.isfinite(std).all())
    ks = [int(round(lead / DT)) - 1 for lead in args.leads_s]
    out: dict[str, Any] = {}
    for fam in args.families:
        sd = np.concatenate(motion[fam]).std(axis=0)
        out[fam] = {"channel_std": sd.round(6).tolist()}
        for spec in args.forecasters:
            e = np.concatenate(err[(fam, spec)])
            cov = np.concatenate(inside[(fam, spec)])
            out[fam][spec] = {
                f"{lead:g}s": {
                    "nrmse": (np.sqrt(np.mean(e[:, k] ** 2, axis=0)) / sd).round(4).tolist(),
                    "coverage90": cov[:, k].mean(axis=0).round(3).tolist()
                    if spread[spec]
                    else None,
                }
                for lead, k in zip(args.leads_s, ks)
            }
    return out


def markdown(result: dict[str, Any], args: Args) -> str:
    """One table: family, forecaster, NRMSE heave/pitch/roll and coverage per lead."""
    head = "| family | forecaster | " + " | ".join(
        f"{lead:g} s NRMSE h / θ / φ | {lead:g} s 90 % cover" for lead in args.leads_s
    )
    lines = [head + " |", "|---|---|" + "---|---|" * len(args.leads_s)]
    for fam in args.families:
        for spec in args.forecasters:
            cells = []
            for lead in args.leads_s:
                r = result[fam][spec][f"{lead:g}s"]
                cells.append(" / ".join(f"{v:.3f}" for v in r["nrmse"]))
                cov = r["coverage90"]
                cells.append("–" if cov is None else " / ".join(f"{100 * v:.0f}" for v in cov))
            lines.append(f"| {fam} | {spec.partition(':')[0]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(args: Args) -> dict[str, Any]:
    result = score(args)
    cmd = "python -m scripts.studies.family_forecasters " + " ".join(sys.argv[1:])
    from agents.evaluation.provenance import file_sha256

    doc = {
        "command": cmd.strip(),
        "provenance": provenance(),
        "exports": {
            spec: file_sha256(Path(spec.partition(":")[2]))
            for spec in args.forecasters
            if spec.partition(":")[2] and spec != LIMIT
        },
        "settings": {
            "families": list(args.families),
            "split": args.split,
            "sea_states": list(args.sea_states),
            "seas": args.seas,
            "origins": args.origins,
            "forecasters": list(args.forecasters),
        },
        "families": result,
    }
    out = args.out_json or (
        ROOT / "results" / "forecasting" / f"families_{args.split}_{'_'.join(args.families)}.json"
    )
    write_text(out, json_text(doc))
    print(markdown(result, args))
    print(f"wrote {out}")
    return doc


if __name__ == "__main__":
    main(tyro.cli(Args))
