"""Scores of landing episodes: success rates with Wilson intervals, outcome counts,
touchdown statistics, the comparison table and the JSON report.

Everything here works on plain :class:`EpisodeResult` records, so the numbers in
the printed table and in ``--json`` come from one function (:func:`summarize`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.jsontext import json_text, write_text_replacing

# Every ``info["outcome"]`` the environments report (envs.judge.OUTCOMES); re-exported here.
from ship_landing_env.envs.judge import OUTCOMES

__all__ = [
    "OUTCOMES",
    "TOUCHDOWN_STATS",
    "EpisodeResult",
    "PolicySummary",
    "format_legend",
    "format_seas",
    "format_table",
    "seas_report",
    "summarize",
    "newcombe_interval",
    "wilson_interval",
    "write_json",
    "EXTRA_INFO",
]


TOUCHDOWN_STATS: dict[str, str] = {
    # summary name -> key of info["touchdown"] (absolute value taken)
    "sink_rate_mps": "sink_rate_mps",
    "deck_roll_deg": "deck_roll_deg",
    "deck_pitch_deg": "deck_pitch_deg",
    "miss_distance_m": "miss_distance_m",
}
"""Touchdown quantities summarised by median and 95th percentile."""


@dataclass(frozen=True)
class EpisodeResult:
    """What one evaluated episode leaves behind (plain values, picklable)."""

    episode: int
    seed: int
    outcome: str
    is_success: bool
    steps: int
    sim_time_s: float
    touchdown: dict[str, float] = field(default_factory=dict)
    """Absolute touchdown quantities by :data:`TOUCHDOWN_STATS` name, plus ``time_s``;
    empty when the episode ended without touching down."""
    usable_rest: bool = True
    """Whether the episode's sea offered a usable rest period inside its time limit."""
    wall_s: float = field(default=0.0, compare=False)
    """Wall-clock seconds the episode took in its worker (not part of equality)."""
    extra: dict[str, float] = field(default_factory=dict)
    """Numbers of the final ``info`` that only some ids report (:data:`EXTRA_INFO`:
    the Timing-v2 descent's real commit-to-contact time and wave-off count)."""
    sea: str = ""
    """The episode's sea as its deck model names it (an irregular or ship sea gives its
    sea state, Hs, Tp, directions and the ship's speed; a sine preset its name)."""
    commit_time_s: float | None = None
    """Simulated time of the last commit on a Timing id (the one a touchdown follows;
    None when the policy never committed or the id has no commit)."""
    deck_t0_s: float | None = None
    """The sea's phase at the episode's start (s into the deck model): with the seed and
    :attr:`sea`, what says which sea the episode met (None: not known)."""
    deck_start: tuple[float, float, float] | None = None
    """The deck's [heave m, pitch rad, roll rad] at the episode's start (the deck
    model at :attr:`deck_t0_s`): the same for every policy in episode ``i`` of a seed."""

    def record(self) -> dict[str, Any]:
        """The episode as a JSON record (its seed reproduces it; the wall time, which
        does not reproduce, is left out)."""
        d = asdict(self)
        del d["wall_s"]
        if d["deck_start"] is not None:  # a list, as it reads back from JSON
            d["deck_start"] = list(d["deck_start"])
        return d


EXTRA_INFO: tuple[str, ...] = ("descent_s", "wave_offs")
"""Final ``info`` entries kept in :attr:`EpisodeResult.extra` when an env reports them."""


@dataclass(frozen=True)
class PolicySummary:
    policy: str
    env: str
    sea: str
    episodes: int
    seed: int
    success_rate: float
    success_ci95: tuple[float, float]
    outcomes: dict[str, int]
    touchdown: dict[str, dict[str, float | None]]
    median_time_to_land_s: float | None
    """Median episode time at touchdown, over the episodes that touched down."""
    seas_without_usable_rest: int

    def to_json(self) -> dict[str, Any]:
        """The evaluate command's JSON entry: exactly ``policy, env, sea, episodes,
        seed, success_rate, success_ci95, outcomes, touchdown``; the median time to
        land sits in ``touchdown["time_to_land_s"]``."""
        d = asdict(self)
        d["success_ci95"] = list(self.success_ci95)
        d["touchdown"]["time_to_land_s"] = {"median": d.pop("median_time_to_land_s")}
        d.pop("seas_without_usable_rest")
        return d


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default).

    The bounds are clamped so that ``0 <= lo <= successes / n <= hi <= 1`` holds
    exactly: at 0 % (and 100 %) the formula's bound equals the rate only up to
    rounding (``6.9e-18`` above 0 %), which would give a negative error bar."""
    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"successes/n: need 0 <= successes <= n, got {successes}/{n}")
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def newcombe_interval(
    successes_a: int, n_a: int, successes_b: int, n_b: int, z: float = 1.959963984540054
) -> tuple[float, float, float]:
    """The difference of two success rates ``p_a − p_b`` and its 95 % interval by
    Newcombe's hybrid score method (Newcombe, *Statistics in Medicine* 17:873–890,
    1998, method 10: the two Wilson intervals combined; for 56/70 against 48/80 it gives
    0.0524 to 0.3339, the paper's example). The samples are taken as independent, which
    is conservative for two policies flown on the same seas."""
    pa, pb = successes_a / max(n_a, 1), successes_b / max(n_b, 1)
    la, ua = wilson_interval(successes_a, n_a, z)
    lb, ub = wilson_interval(successes_b, n_b, z)
    d = pa - pb
    lo = d - math.sqrt((pa - la) ** 2 + (ub - pb) ** 2)
    hi = d + math.sqrt((ua - pa) ** 2 + (pb - lb) ** 2)
    return d, max(lo, -1.0), min(hi, 1.0)


def _quantiles(values: Sequence[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p95": None}
    return {"median": float(np.median(values)), "p95": float(np.percentile(values, 95))}


def summarize(
    results: Sequence[EpisodeResult], policy: str, env: str, sea: str, seed: int
) -> PolicySummary:
    """Aggregate one policy's episodes (order does not matter)."""
    n = len(results)
    wins = sum(1 for r in results if r.is_success)
    outcomes = {o: 0 for o in OUTCOMES}
    for r in results:
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    landed = [r for r in results if r.touchdown]
    touchdown = {
        name: _quantiles([r.touchdown[name] for r in landed if name in r.touchdown])
        for name in TOUCHDOWN_STATS
    }
    times = [r.touchdown["time_s"] for r in landed if "time_s" in r.touchdown]
    return PolicySummary(
        policy=policy,
        env=env,
        sea=sea,
        episodes=n,
        seed=seed,
        success_rate=wins / n if n else 0.0,
        success_ci95=wilson_interval(wins, n),
        outcomes=outcomes,
        touchdown=touchdown,
        median_time_to_land_s=float(np.median(times)) if times else None,
        seas_without_usable_rest=sum(1 for r in results if not r.usable_rest),
    )


def _fmt(v: float | None, digits: int = 2) -> str:
    return "–" if v is None else f"{v:.{digits}f}"


_OUTCOME_ABBR = {
    "success": "ok",
    "outside_rest_period": "rest",
    "hard_landing": "hard",
    "off_pad": "pad",
    "tipped": "tip",
    "bounced": "bounce",
    "slid_off": "slid",
    "crash": "crash",
    "out_of_bounds": "oob",
    "timeout": "time",
}


def format_legend(summaries: Sequence[PolicySummary]) -> str:
    """The line naming the outcome abbreviations of :func:`format_table`."""
    legend = (
        "outcomes: ok success, rest outside_rest_period, hard hard_landing, pad off_pad, "
        "tip tipped, crash crash, oob out_of_bounds, time timeout"
    )
    for extra in ("bounced", "slid_off"):  # the -v1 securing outcomes, when they occur
        if any(s.outcomes.get(extra) for s in summaries):
            legend += f", {_OUTCOME_ABBR[extra]} {extra}"
    return legend


def format_table(summaries: Sequence[PolicySummary], legend: bool = True) -> str:
    """One Markdown comparison table (success, outcomes, touchdown statistics),
    followed by a blank line and :func:`format_legend` unless ``legend`` is false."""
    head = (
        "| policy | env | episodes | success | 95 % CI | outcomes | sink rate m/s med / p95 "
        "| deck roll ° med / p95 | deck pitch ° med / p95 | miss m med / p95 "
        "| median time to land s |\n"
        "|---|---|---:|---:|---|---|---|---|---|---|---:|\n"
    )
    lines = []
    for s in summaries:
        lo, hi = s.success_ci95
        outs = " ".join(f"{_OUTCOME_ABBR.get(k, k)} {v}" for k, v in s.outcomes.items() if v)
        td = [
            f"{_fmt(s.touchdown[k]['median'])} / {_fmt(s.touchdown[k]['p95'])}"
            for k in TOUCHDOWN_STATS
        ]
        lines.append(
            f"| {s.policy} | {s.env} | {s.episodes} | {100 * s.success_rate:.1f} % "
            f"| {100 * lo:.1f}–{100 * hi:.1f} % | {outs} | "
            + " | ".join(td)
            + f" | {_fmt(s.median_time_to_land_s, 1)} |"
        )
    table = head + "\n".join(lines)
    return table + "\n\n" + format_legend(summaries) if legend else table


def seas_report(summaries: Sequence[PolicySummary]) -> list[dict[str, Any]]:
    """Per (env, sea, episodes, seed): how many seas offered no usable rest period."""
    out: dict[tuple[str, str, int, int], int] = {}
    for s in summaries:
        out.setdefault((s.env, s.sea, s.episodes, s.seed), s.seas_without_usable_rest)
    return [
        {"env": e, "sea": sea, "episodes": n, "seed": seed, "without_usable_rest": k}
        for (e, sea, n, seed), k in out.items()
    ]


def format_seas(summaries: Sequence[PolicySummary]) -> str:
    """One line per environment: seas without a usable rest period in the time limit."""
    return "\n".join(
        f"{r['env']} / {r['sea']}: {r['without_usable_rest']} of {r['episodes']} seas "
        "offered no usable rest period inside the time limit"
        for r in seas_report(summaries)
    )


def write_json(
    summaries: Sequence[PolicySummary],
    path: Path,
    complete: bool = True,
    provenance: Mapping[str, Any] | None = None,
    episodes: Sequence[Sequence[EpisodeResult]] | None = None,
) -> Path:
    """Write ``{"complete": ..., "results": [...], "seas_without_usable_rest": [...]}``,
    and ``"provenance"`` (:func:`agents.evaluation.provenance.provenance`: commit and
    weight hashes) when given, and with ``episodes`` (one list per summary) the
    per-episode records ``"episodes": [{"policy", "env", "records": [...]}]``
    (:meth:`EpisodeResult.record`: seed, outcome, touchdown, steps, ...).

    ``complete`` is false when the run was interrupted: each result then counts
    only the episodes that finished (``episodes`` says how many). The file is
    written to a temporary name first and renamed, so it is never half-written; only a
    regular file is replaced (:func:`agents.jsontext.write_text_replacing`)."""
    path = Path(path)
    doc = {
        "complete": bool(complete),
        "results": [s.to_json() for s in summaries],
        "seas_without_usable_rest": seas_report(summaries),
    }
    if provenance is not None:
        doc["provenance"] = dict(provenance)
    if episodes is not None:
        doc["episodes"] = [
            {"policy": s.policy, "env": s.env, "records": [r.record() for r in res]}
            for s, res in zip(summaries, episodes)
        ]
    return write_text_replacing(path, json_text(doc))
