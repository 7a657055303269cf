"""The Markdown of ``scripts/benchmark.py`` (``docs/benchmark.md``, the table of the
README's Speed section) from its results: the measures against their targets, the
comparison with the peers, the per-part breakdown of a step, and the command.
"""

from __future__ import annotations

from typing import Any

from scripts._benchmark_compare import (
    PEER_NAMES,
    TARGET_BATCH_RATIO,
    TARGET_ENGINE_SHARE,
    TARGET_ID,
    TARGET_RATIOS,
    TARGET_RESET_MS,
)
from scripts._benchmark_profile import PART_LABELS

__all__ = [
    "HEADLINE_COMMAND",
    "comparison_notes",
    "comparison_rows",
    "in_process_rows",
    "markdown",
    "parts_table",
]


def markdown(res: dict[str, Any]) -> str:
    fc = res["forecaster_cost"]
    rows = [
        (
            "Single-process step rate (median / best block)",
            f"{res['steps_per_s']['median']:,.0f} / {res['steps_per_s']['best']:,.0f} steps/s",
            "≥ 6,000",
        ),
        (
            "… same, forecaster=None",
            f"{res['steps_per_s_no_forecaster']['median']:,.0f} / "
            f"{res['steps_per_s_no_forecaster']['best']:,.0f} steps/s",
            "",
        ),
        ("Reset", f"{res['reset_ms']:.2f} ms", "≤ 5 ms"),
        (
            f"Forecaster `{res['forecaster']}` per env step (amortised)",
            f"{fc['per_step_us']:.1f} µs ({fc['per_call_us']:.0f} µs per forecast)",
            "≤ 20 µs",
        ),
    ]
    for env_id, ex in res.get("extra", {}).items():
        rows.append(
            (
                f"`{env_id}` step rate (median / best block), reset",
                f"{ex['steps_per_s']['median']:,.0f} / {ex['steps_per_s']['best']:,.0f} steps/s, "
                f"{ex['reset_ms']:.2f} ms",
                "",
            )
        )
    rows += [
        (f"SubprocVecEnv, {n} env{'s' if n != '1' else ''}", f"{v:,.0f} steps/s", "")
        for n, v in res["subproc_steps_per_s"].items()
    ]
    rows.append(
        (
            "CartPole-v1, 1 env in SubprocVecEnv (IPC floor)",
            f"{res['subproc_cartpole_steps_per_s']:,.0f} steps/s",
            "",
        )
    )
    rows += comparison_rows(res)
    rows += in_process_rows(res.get("in_process"))
    lines = [
        f"`{res['env_id']}`, forecaster `{res['forecaster']}`"
        f"{' with forecast_spread=True' if res.get('forecast_spread') else ''}, "
        f"{res['control_hz']} Hz control, "
        f"{res['physics_substeps']} physics substeps at 240 Hz, no rendering; "
        f"{res['machine']['cpus']} CPU cores, Python {res['machine']['python']}, "
        f"load average {res['machine']['load_average']:.1f} at the start"
        + (
            f", {res['machine']['load_average_end']:.1f} at the end"
            if "load_average_end" in res["machine"]
            else ""
        )
        + " (a shared machine).",
        "",
        "| Measure | Result | Target |",
        "|---|---|---|",
        *[f"| {a} | {b} | {c} |" for a, b, c in rows],
        "",
        *comparison_notes(res),
        *parts_table(res.get("profile_parts") or {}),
        _command_line(res.get("command")),
    ]
    return "\n".join(lines) + "\n"


def in_process_rows(inproc: dict[str, Any] | None) -> list[tuple[str, str, str]]:
    """The yardstick of a vectorised batch: N separate envs of the target id in one
    process, as Gymnasium's SyncVectorEnv and as a plain loop (env steps per second)."""
    if not inproc:
        return []
    rows = []
    for n, sync in inproc["sync"].items():
        loop = inproc["loop"][n]
        target = f"a batch of 32: ≥ {TARGET_BATCH_RATIO:g}× this" if n == "32" else ""
        rows.append(
            (
                f"`{inproc['env_id']}`, {n} separate env{'s' if n != '1' else ''} in one "
                "process, zero actions: SyncVectorEnv / a plain loop",
                f"{sync:,.0f} / {loop:,.0f} env steps/s "
                f"({1e6 / sync:.0f} / {1e6 / loop:.0f} µs per env step)",
                target,
            )
        )
    return rows


def _rate(f: dict[str, Any], reset_digits: int) -> str:
    r = f["steps_per_s"]
    return (
        f"{r['median']:,.0f} ({r['min']:,.0f}–{r['max']:,.0f}) steps/s, "
        f"reset {f['reset_ms']:.{reset_digits}f} ms"
    )


def comparison_rows(res: dict[str, Any]) -> list[tuple[str, str, str]]:
    """The comparison's rows: our ids, the peers, and our medians over theirs."""
    comp = res.get("comparison")
    if not comp:
        return []
    n = comp["rounds"]
    rows = [
        (
            f"`{env_id}`, zero actions, {n} interleaved rounds: median (min–max), reset",
            _rate(f, 2),
            f"reset ≤ {TARGET_RESET_MS:g} ms",
        )
        for env_id, f in comp["ours"].items()
    ]
    peers = {k: res[key] for k, key in (("pyflyt", "reference"), ("gpd", "reference_gpd"))}
    peers = {k: v for k, v in peers.items() if v}
    for f in peers.values():
        rows.append(
            (
                f"{f['package']} `{f['env_id']}` ({f['control_hz']} Hz control), same rounds",
                _rate(f, 1),
                "",
            )
        )
    if peers:
        names = " / ".join(PEER_NAMES[k] for k in peers)
        for env_id, ratio in comp["ratios"].items():
            target = ""
            if env_id == TARGET_ID:
                target = " / ".join(f"≥ {TARGET_RATIOS[k]:g}×" for k in peers)
            rows.append(
                (
                    f"`{env_id}` over {names} (medians)",
                    " / ".join(f"{ratio[k]:.1f}×" for k in peers),
                    target,
                )
            )
    return rows


def comparison_notes(res: dict[str, Any]) -> list[str]:
    """How the comparison was timed, and what it skipped (a paragraph, or nothing)."""
    comp = res.get("comparison")
    if not comp:
        return []
    text = (
        f"Comparison: each env in its own worker process with one BLAS thread "
        f"(`OMP_NUM_THREADS=1` and the like), built by `gym.make` with its registered "
        f"defaults, zero actions, {comp['rounds']} rounds of {comp['steps_per_round']:,} "
        f"timed steps and {comp['resets_per_round']} reset(s) per env, the order rotated "
        "by one env per round; episode ends reset off the clock. "
    )
    hz = comp.get("peer_control_hz")
    if hz and (res.get("reference") or res.get("reference_gpd")):
        text += f"The peers step at {hz} Hz on 240 Hz physics, as ours. "
    py = res.get("reference")
    if py:
        text += (
            f"PyFlyt's zero action is zero thrust: its quad falls, "
            f"{py['episode_ends']} episode ends in its timed steps. "
        )
    out = [text.rstrip()]
    if comp["skipped"]:
        out.append("Not timed: " + "; ".join(f"`{k}` ({v})" for k, v in comp["skipped"].items()))
    return [*out, ""]


def parts_table(profiles: dict[str, Any]) -> list[str]:
    """Per-part breakdown of one step of each profiled id (µs and share)."""
    if not profiles:
        return []
    ids = list(profiles)
    parts = [p for p in PART_LABELS if any(p in profiles[i]["parts_us"] for i in ids)]
    steps = ", ".join(f"{profiles[i]['steps']:,}" for i in ids)
    head = (
        f"Where one zero-action step goes (`--profile-parts`, {steps} steps): the exclusive "
        "time of each method, wrapped with a timer on the unwrapped env's instance, and of "
        "PyBullet's functions, wrapped on its module (a call's time less that of the "
        "wrapped calls it makes); the last row is the whole `env.step` with the timers, and "
        "in brackets without them (measured first)."
    )
    lines = [
        head,
        "",
        "| Part | " + " | ".join(f"`{i}` µs/step (share)" for i in ids) + " |",
        "|---|" + "---|" * len(ids),
    ]
    for p in parts:
        cells = []
        for i in ids:
            pr = profiles[i]
            us = pr["parts_us"].get(p)
            cells.append("" if us is None else f"{us:.1f} ({us / pr['step_us']:.0%})")
        lines.append(f"| {PART_LABELS[p]} | " + " | ".join(cells) + " |")
    total = " | ".join(
        f"{profiles[i]['step_us']:.1f} ({profiles[i]['step_us_unwrapped']:.1f})" for i in ids
    )
    lines += [f"| whole step (without the timers) | {total} |", ""]
    target = profiles.get(TARGET_ID)
    if target is not None and "engine" in target["parts_us"]:
        engine, plain = target["parts_us"]["engine"], target["step_us_unwrapped"]
        lines += [
            f"The physics engine's share of a `{TARGET_ID}` step: {engine / plain:.0%} of the "
            f"step without the timers ({engine:.1f} of {plain:.1f} µs; target ≥ "
            f"{TARGET_ENGINE_SHARE:.0%}). Each timed call's own overhead lands in its caller, "
            "so the substep loop's row is high by about a microsecond per PyBullet call.",
            "",
        ]
    return lines


HEADLINE_COMMAND = (
    "python -m scripts.benchmark --reference-python /tmp/pyflyt-venv/bin/python "
    "--gpd-python /tmp/gpd-venv/bin/python"
)
"""The command of the README's headline table (``docs/benchmark.md``)."""


def _command_line(command: str | None) -> str:
    """The Markdown's last line: the command that made it (the headline one by default)."""
    if command is None or command == HEADLINE_COMMAND:
        return (
            f"Command: `{HEADLINE_COMMAND}` (writes `results/benchmark.json` and this file; the "
            "PyFlyt and gym-pybullet-drones rows need those venvs, see "
            "`scripts/reference_benchmark.py`)."
        )
    return f"Command: `{command}`."
