"""What ``scripts/studies/forecast_benchmark.py`` makes of its results: the irregular suite's
targets (:func:`real_sea_targets`, which forecaster wins where) and both suites'
Markdown (:func:`to_markdown` for the sine suite, :func:`irregular_markdown`).
Everything here reads a results dict only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "LIMIT_20",
    "PRACTICAL",
    "SEA_LSTMS",
    "TARGET_LEADS",
    "irregular_markdown",
    "real_sea_targets",
    "to_markdown",
    "wins_markdown",
]

_DIST_SUMMARY_LEADS = ("1", "2", "5", "8")


def to_markdown(res: dict[str, Any]) -> str:
    """The benchmark as Markdown tables."""
    a, rows = res["args"], res["forecasters"]
    leads = list(next(iter(rows.values()))["nrmse"])
    lines = [
        "# Forecast benchmark (held-out random sea-state-5 seas)",
        "",
        f"{a['n_seas']} seas × {a['series_s']:g} s, dt = {a['dt']} s, window = {a['window']} "
        f"({a['window'] * a['dt']:g} s), {res['windows']} forecast windows, sensor noise "
        f"{'MRU (heave 5 cm, pitch/roll 0.02°)' if a['noise'] else 'off'}; scored against "
        "the noise-free truth. Command: `python -m scripts.studies.forecast_benchmark`"
        + (f" (commit `{res['commit']}`)." if "commit" in res else "."),
        "",
        "NRMSE (RMSE / channel std) per channel, heave / pitch / roll:",
        "",
        "| forecaster | " + " | ".join(f"{lead} s" for lead in leads) + " |",
        "|---|" + "---|" * len(leads),
    ]
    for name, r in rows.items():
        cells = [" / ".join(f"{v:.3f}" for v in r["nrmse"][lead]) for lead in leads]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f'Rest prediction, "at rest over the next {a["rest_horizon_s"]:g} s" '
        f"(base rate {res['rest_base_rate']:.1%}), and cost per forecast on one BLAS thread:",
        "",
        "| forecaster | rest precision | rest recall | µs, batch 1 | µs/forecast, batch 64 |",
        "|---|---|---|---|---|",
    ]
    for name, r in rows.items():
        t1 = f"{r['us_batch1']:.0f}" if "us_batch1" in r else "—"
        t64 = f"{r['us_per_forecast_batch64']:.1f}" if "us_batch1" in r else "—"
        lines.append(
            f"| {name} | {r['rest_precision']:.3f} | {r['rest_recall']:.3f} | {t1} | {t64} |"
        )
    t = res["targets"]
    lines += ["", "Targets (LSTM against the best AR row, chosen per lead and channel):", ""]
    for key, val in t.items():
        lines.append(f"- `{key}`: {val}")
    lines.append("")
    lines.append(
        "The oracle row scores the true samples at dt: its rest errors come only from "
        "sampling at dt and finite-difference vertical speed."
    )
    if "weight_sha256" in res:
        lines += ["", "Weight files (sha256): " + ", ".join(
            f"`{k}` {v[:12]}…" for k, v in res["weight_sha256"].items()
        ) + "."]  # fmt: skip
    return "\n".join(lines) + "\n"


# --- the irregular suite --------------------------------------------------------


PRACTICAL = ("lstm", "ar", "ar_long", "kalman", "linear_direct", "linear_irregular", "persistence")
"""The forecasters a ship could run (the LSTM for real seas is compared with these)."""
SEA_LSTMS = ("lstm_sea", "lstm_sea_long", "lstm_ar_blend")
"""The LSTM forecasters for real seas (the blend mixes ``lstm_sea_long`` with
``ar_long``): the issue's targets are measured for each."""
LIMIT_20 = "per-sea linear limit, 20 s (unattainable)"
TARGET_LEADS = ("2", "5", "8")


def _set_label(row: dict[str, Any]) -> str:
    return "sine seas" if row["sea_state"] == "sine" else f"sea state {row['sea_state']}"


def _beats(fc: dict[str, Any], model: str, names: tuple[str, ...]) -> dict[str, bool]:
    """Whether ``model`` is below each other forecaster of ``names`` at 2, 5 and 8 s on
    every channel (rows of one set's ``forecasters``)."""
    return {
        other: all(
            bool(np.all(np.array(fc[model]["nrmse"][k]) < np.array(fc[other]["nrmse"][k])))
            for k in TARGET_LEADS
        )
        for other in names
        if other in fc and other != model
    }


def real_sea_targets(res: dict[str, Any], model: str = "lstm_sea") -> dict[str, Any]:
    """The issue's targets for ``model``, measured on these seas (``None`` where a row is missing):

    * sea state 5: NRMSE within 1.2× the 20-s per-sea linear limit at 2, 5 and 8 s on every
      channel, and below every practical forecaster at those leads on every channel
      (``beats_every_practical``; ``beats_every_other`` also counts the other LSTMs);
    * sine seas: below ``ar_long`` at 5 s on every channel;
    * 90 % interval coverage in [0.85, 0.95] at every lead and channel, per set.
    """
    out: dict[str, Any] = {}
    for row in res["sea_states"]:
        fc = row["forecasters"]
        if model not in fc:
            continue
        m = fc[model]
        label = _set_label(row)
        t: dict[str, Any] = {}
        if LIMIT_20 in fc:
            ratio = {k: (np.array(m["nrmse"][k]) / np.array(fc[LIMIT_20]["nrmse"][k])).round(3)
                     for k in TARGET_LEADS}  # fmt: skip
            t["over_limit_20s"] = {k: v.tolist() for k, v in ratio.items()}
            t["within_1.2x_limit"] = bool(all(np.all(v <= 1.2) for v in ratio.values()))

        beaten = _beats(fc, model, PRACTICAL)
        t["beats_at_2_5_8s_every_channel"] = beaten
        t["beats_every_practical"] = bool(beaten) and all(beaten.values())
        others = _beats(fc, model, SEA_LSTMS)
        t["beats_the_other_sea_lstms"] = others
        t["beats_every_other"] = t["beats_every_practical"] and all(others.values())
        if "ar_long" in fc:
            t["beats_ar_long_at_5s"] = bool(
                np.all(np.array(m["nrmse"]["5"]) < np.array(fc["ar_long"]["nrmse"]["5"]))
            )
        if "coverage_all_leads" in m:
            cov = np.array(m["coverage_all_leads"]["1.64sigma"])
            t["coverage90_range"] = [round(float(cov.min()), 3), round(float(cov.max()), 3)]
            t["coverage90_in_85_95"] = bool(np.all((cov >= 0.85) & (cov <= 0.95)))
        out[label] = t
    return out


def _best_practical(fc: dict[str, Any], lead: str) -> list[str]:
    names = [n for n in (*PRACTICAL, *SEA_LSTMS) if n in fc]
    return [min(names, key=lambda n: fc[n]["nrmse"][lead][c]) for c in range(3)]


def wins_markdown(res: dict[str, Any]) -> list[str]:
    """Which practical forecaster is best, per set, lead and channel."""
    lines = [
        "## Where each forecaster wins",
        "",
        "Lowest NRMSE among the practical forecasters (the per-sea limits and the oracle left "
        "out), heave / pitch / roll:",
        "",
        "| seas | 1 s | 2 s | 5 s | 8 s |",
        "|---|---|---|---|---|",
    ]
    for row in res["sea_states"]:
        fc = row["forecasters"]
        cells = [" / ".join(_best_practical(fc, lead)) for lead in ("1", "2", "5", "8")
                 if lead in next(iter(fc.values()))["nrmse"]]  # fmt: skip
        lines.append(f"| {_set_label(row)} | " + " | ".join(cells) + " |")
    for model, tg in res.get("targets", {}).items():
        lines += ["", f"Targets of `{model}` (issue 12), measured here:", ""]
        for label, t in tg.items():
            parts = []
            if "over_limit_20s" in t:
                parts.append("NRMSE / 20-s per-sea limit at 2/5/8 s: " + "; ".join(
                    _triple(v, ".2f") for v in t["over_limit_20s"].values())
                    + f" (within 1.2×: {'yes' if t['within_1.2x_limit'] else 'no'})")  # fmt: skip
            lost = [k for k, v in t["beats_at_2_5_8s_every_channel"].items() if not v]
            parts.append("beats every practical forecaster at 2, 5, 8 s on every channel: "
                         + ("yes" if not lost else "no (not " + ", ".join(lost) + ")"))  # fmt: skip
            others = t.get("beats_the_other_sea_lstms", {})
            if others:
                lost = [k for k, v in others.items() if not v]
                verdict = "yes" if not lost else "no (not " + ", ".join(lost) + ")"
                parts.append("and the other LSTMs for real seas: " + verdict)
            if "beats_ar_long_at_5s" in t:
                yes = "yes" if t["beats_ar_long_at_5s"] else "no"
                parts.append(f"beats ar_long at 5 s: {yes}")
            if "coverage90_range" in t:
                lo, hi = t["coverage90_range"]
                yes = "yes" if t["coverage90_in_85_95"] else "no"
                parts.append(
                    f"90 % coverage {lo:.2f}–{hi:.2f} over leads and channels (in 0.85–0.95: {yes})"
                )
            lines.append(f"- **{label}**: " + "; ".join(parts) + ".")
    return lines


def _triple(values: Any, fmt: str = ".3f") -> str:
    return " / ".join(format(v, fmt) for v in values)


def irregular_markdown(res: dict[str, Any]) -> str:
    """The irregular suite as Markdown tables."""
    a = res["args"]
    head = res["sea_states"][0]
    rows = head["forecasters"]
    leads = list(next(iter(rows.values()))["nrmse"])
    win = res["windows_rows"]
    split = "reporting" if a["split"] == "bench" else "VALIDATION (not a report)"
    lines = [
        "# Forecast benchmark on irregular seas",
        "",
        f"Irregular seas ({split} seeds), random heading 0–180° and speed 0–20 kn, JONSWAP "
        "waves × the frigate's RAOs; data-link MRU noise on the inputs (heave max(5 cm, 5 %), "
        "pitch and roll 0.02°); every forecaster with its own history, scored on the same "
        f"origins (every {a['irr_stride'] * a['dt']:g} s, {a['irr_max_history_s']:g} s of history "
        "available) against the noise-free truth. Channels at the centre of gravity; `pad` is "
        "the flight-deck pad height (lever arm (−55, 0) m) from the forecast channels. "
        f"Commit `{res['commit']}`"
        + (
            " (with uncommitted forecaster changes)"
            if res["uncommitted_changes_in_forecaster_code"]
            else ""
        )
        + ". Command: `python -m scripts.studies.forecast_benchmark --suite irregular`.",
        "",
        f"## Sea state {head['sea_state']} ({head['n_seas']} seas, seeds {head['seeds'][0]}…"
        f"{head['seeds'][1]}, {head['windows']} origins)",
        "",
        "NRMSE (RMSE / channel std), heave / pitch / roll:",
        "",
        "| forecaster | history | " + " | ".join(f"{lead} s" for lead in leads) + " |",
        "|---|---|" + "---|" * len(leads),
    ]
    for name, r in rows.items():
        hist = f"{win[name] * a['dt']:g} s" if name in win else "—"
        cells = [_triple(r["nrmse"][lead]) for lead in leads]
        lines.append(f"| {name} | {hist} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f'Pad height NRMSE and rest prediction at the pad ("at rest over the next '
        f'{a["rest_horizon_s"]:g} s", base rate {head["rest_base_rate"]:.1%}); cost per '
        "forecast on one BLAS thread (best of 7 runs on a shared 2-core machine; batch 1 on "
        "successive windows, as the env calls it):",
        "",
        "| forecaster | pad 2 s | pad 5 s | rest precision | rest recall | µs, batch 1 "
        "| µs/forecast, batch 64 |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in rows.items():
        c = res["cost"].get(name)
        t1 = f"{c['us_batch1']:.0f}" if c else "—"
        t64 = f"{c['us_per_forecast_batch64']:.1f}" if c else "—"
        lines.append(
            f"| {name} | {r['pad_nrmse']['2']:.3f} | {r['pad_nrmse']['5']:.3f} | "
            f"{r['rest_precision']:.3f} | {r['rest_recall']:.3f} | {t1} | {t64} |"
        )
    dist = {n: r for n, r in rows.items() if "coverage" in r}
    if dist:
        lines += [
            "",
            "Calibration of `predict_distribution` (Gaussian intervals): coverage of ±1σ "
            "(nominal 68.3 %), the 90 % interval ±1.645σ and ±2σ (95.4 %), heave / pitch / roll, "
            "and CRPS / channel std:",
            "",
            "| forecaster | lead | ±1σ | 90 % | ±2σ | CRPS |",
            "|---|---|---|---|---|---|",
        ]
        for name, r in dist.items():
            for lead in _DIST_SUMMARY_LEADS:
                if lead not in r["crps_normalised"]:
                    continue
                cov = r["coverage"]
                lines.append(
                    f"| {name} | {lead} s | {_triple(cov['1sigma'][lead], '.2f')} | "
                    f"{_triple(cov['1.64sigma'][lead], '.2f')} | "
                    f"{_triple(cov['2sigma'][lead], '.2f')} | "
                    f"{_triple(r['crps_normalised'][lead])} |"
                )
    for other in res["sea_states"][1:]:
        title = (
            "Sine seas (Table 1, link noise, same long histories)"
            if other["sea_state"] == "sine"
            else f"Sea state {other['sea_state']}"
        )
        lines += [
            "",
            f"## {title} ({other['n_seas']} seas, {other['windows']} origins)",
            "",
            "| forecaster | 2 s | 5 s | 8 s | rest precision | rest recall "
            "| 90 % coverage at 5 s |",
            "|---|---|---|---|---|---|---|",
        ]
        for name, r in other["forecasters"].items():
            cov = _triple(r["coverage"]["1.64sigma"]["5"], ".2f") if "coverage" in r else "—"
            lines.append(
                f"| {name} | {_triple(r['nrmse']['2'])} | {_triple(r['nrmse']['5'])} | "
                f"{_triple(r['nrmse']['8'])} | {r['rest_precision']:.3f} | "
                f"{r['rest_recall']:.3f} | {cov} |"
            )
    lines += ["", *wins_markdown(res)]
    lines += [
        "",
        "The oracle row scores the true samples at dt: its rest errors come only from sampling at "
        "dt and finite-difference vertical speed. The per-sea linear limit rows are fitted on a "
        f"{a['limit_record_s'] / 3600:g}-h record of the very sea they are scored on: a reference "
        "line that no forecaster can reach in practice.",
        "",
        "Weight and choice files (sha256): "
        + ", ".join(f"`{k}` {v[:12]}…" for k, v in res["weight_sha256"].items())
        + ".",
    ]
    return "\n".join(lines) + "\n"
