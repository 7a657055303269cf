"""The choices of the ``-v2`` ids, made on the validation seed (313) only.

Each variant is a setting of one ``-v2`` design constant (the landing roll limit,
the descent's catch-up, the rules' wave-off); the script flies the ``oracle`` (and
optionally the ``forecast`` rule) over the same validation episodes for each and
writes one JSON with per-episode records and provenance. The episodes of episode
index i use :func:`agents.evaluation.run.episode_seed` of the validation seed, as
``ship-landing evaluate --seed 313`` does, so a variant's row is what ``evaluate``
would print for it. Example::

    python -m scripts.studies.v2_validation --variant roll_5 roll_8 roll_none --episodes 60 \\
        --json results/eval/v2/validation/roll_limit.json
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import tyro

from agents.evaluation.provenance import provenance
from agents.jsontext import json_text
from scripts._records import write_text

VALIDATION_SEED = 313


def _roll(deg: float | None) -> Callable[[], None]:
    def apply() -> None:
        from ship_landing_env.envs import v2

        v2.LANDING_ROLL_LIMIT_RAD = None if deg is None else math.radians(deg)  # type: ignore[assignment]

    return apply


def _no_wave_off() -> None:
    from agents.policies import scripted

    scripted.ScriptedPolicy._waves_off = lambda self, o: False  # type: ignore[method-assign]


VARIANTS: dict[str, Callable[[], None]] = {
    "baseline": lambda: None,
    "roll_5": _roll(5.0),
    "roll_8": _roll(8.0),
    "roll_none": _roll(None),
    "no_wave_off": _no_wave_off,
}
"""Variant name → what it changes (applied in the worker before the env is built)."""


@dataclass
class Args:
    """Fly the v2 design variants on the validation seed."""

    variant: tuple[str, ...] = ("baseline",)
    """Variants to fly (see VARIANTS)."""
    env: str = "ShipLanding/TimingIrregular-v2"
    """Env id."""
    policy: tuple[str, ...] = ("oracle",)
    """Policies (scripted rules)."""
    episodes: int = 60
    """Episodes per variant and policy."""
    seed: int = VALIDATION_SEED
    """The validation seed; never the reporting seed."""
    workers: int = 2
    """Processes."""
    env_kwargs: str = "{}"
    """JSON of further ``gym.make`` keywords (for example a forecaster)."""
    json: str | None = None
    """Write the records here."""


def _job(job: tuple[str, str, str, int, int, str]) -> dict[str, Any]:
    variant, env_id, policy, seed, episode, extra = job
    import gymnasium as gym

    import ship_landing_env  # noqa: F401
    from agents.evaluation.run import episode_seed, run_episode
    from agents.policies import make_policy

    VARIANTS[variant]()
    kwargs = json.loads(extra)
    if policy == "oracle":
        kwargs["forecaster"] = "oracle"
    env = gym.make(env_id, **kwargs)
    pol = make_policy(policy, env)
    res = run_episode(env, pol, episode, episode_seed(seed, episode))
    env.close()
    return {"variant": variant, "policy": policy, **res.record()}


REPORTING_SEEDS = (4099, 6151, 8513, 9371, 2719)
"""The v2 reporting seed and the held-out families' (README): never a choice's."""


def fly(
    job: Callable[[Any], dict[str, Any]], jobs: list[Any], workers: int
) -> list[dict[str, Any]]:
    """``job`` of every entry of ``jobs`` in ``workers`` spawned processes, in order
    (a worker is replaced every 20 jobs), printing the count every 20."""
    ctx = mp.get_context("spawn")
    with ctx.Pool(workers, maxtasksperchild=20) as pool:
        records = []
        for k, rec in enumerate(pool.imap(job, jobs)):
            records.append(rec)
            if (k + 1) % 20 == 0:
                print(f"[{k + 1}/{len(jobs)}]", flush=True)
    return records


def main(args: Args) -> dict[str, Any]:
    if args.seed in REPORTING_SEEDS:
        raise ValueError(
            f"--seed: {args.seed} is a reporting seed {REPORTING_SEEDS}; "
            "choose on the validation seed"
        )
    for v in args.variant:
        if v not in VARIANTS:
            raise ValueError(f"--variant: unknown {v!r}; allowed: {', '.join(VARIANTS)}")
    jobs = [
        (v, args.env, p, args.seed, i, args.env_kwargs)
        for v in args.variant
        for p in args.policy
        for i in range(args.episodes)
    ]
    records = fly(_job, jobs, args.workers)
    summary = {}
    for v in args.variant:
        for p in args.policy:
            row = summary[f"{v}/{p}"] = outcome_row(
                [r for r in records if r["variant"] == v and r["policy"] == p]
            )
            print(f"{v:12s} {p:9s} {row['line']}")
    return write_records(args, summary, records)


def outcome_row(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Episodes, success rate and outcome counts of some episode records (and a ``line``
    saying them: successes of episodes, then the counts)."""
    counts = Counter(r["outcome"] for r in rows)
    return {
        "episodes": len(rows),
        "success_rate": counts["success"] / len(rows) if rows else None,
        "outcomes": dict(counts),
        "line": f"{counts['success']}/{len(rows)} {dict(counts)}",
    }


def write_records(args: Any, summary: dict[str, Any], records: list[Any]) -> dict[str, Any]:
    """The study's JSON (its arguments, summary, per-episode records and provenance),
    written to ``args.json`` when that is set."""
    out = {"args": vars(args), "summary": summary, "records": records, "provenance": provenance()}
    if args.json:
        write_text(args.json, json_text(out, indent=1))
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
