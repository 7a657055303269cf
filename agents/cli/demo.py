"""``ship-landing demo``'s landing evaluation: the scripted rules, and the shipped
agents trained for the id, on the newest ids first, one table per env.

The demo writes only into its ``--out`` folder: one ``evaluate``-style JSON per
group of ids (``demo_v2.json``, ``demo_v0.json``), which ``ship-landing replay``
reads back, next to the deck figure.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["DEMO_GROUPS", "DEMO_SEED", "demo_evaluate"]

DEMO_SEED = 2026
"""The demo's episode seed: the seed of the README's v0 and v1 tables (episode i of
the demo is episode i of those 500-episode runs). Never the v2 reporting seed."""

DEMO_GROUPS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    (
        "v2",
        "episodes",
        (
            (
                "ShipLanding/TimingIrregular-v2",
                "commit, hold or wave off; irregular sea state 5 with 22-27 kn of wind, "
                "turbulence and airwake",
            ),
            ("ShipLanding/LandingIrregular-v2", "fly the whole descent; the same sea and wind"),
        ),
    ),
    (
        "v0",
        "v0_episodes",
        (
            ("ShipLanding/Timing-v0", "the paper's task: when to commit; random sine seas"),
            ("ShipLanding/Landing-v0", "fly the whole descent; random sine seas"),
        ),
    ),
)
"""(name, episodes attribute of the demo's arguments, ((env id, what it is), ...)):
the newest ids first. Each group runs as one evaluation."""


def _demo_ids() -> list[str]:
    return [env for _, _, envs in DEMO_GROUPS for env, _ in envs]


def _skip_line(elsewhere: list[tuple[str, str]]) -> str:
    """One line: how many shipped agents are left out, why, and how to run one."""
    by_env: dict[str, int] = {}
    for _, trained in elsewhere:
        by_env[trained] = by_env.get(trained, 0) + 1
    counts = ", ".join(f"{env.split('/')[-1]}: {n}" for env, n in by_env.items())
    name, trained = elsewhere[0]
    return (
        f"skipped: {len(elsewhere)} shipped agents trained on other ids ({counts}); "
        f"run one on its own id, e.g. ship-landing evaluate --policy {name} --env {trained}"
    )


def _namespace(
    args: argparse.Namespace, policies: list[str], envs: list[str], n: int, json: Path
) -> argparse.Namespace:
    """The ``evaluate`` arguments of one group (each id's own sea)."""
    return argparse.Namespace(
        policy=policies,
        sea=None,
        env=envs,
        episodes=n,
        seed=args.seed,
        workers=args.workers,
        json=str(json),
        markdown=None,
        plot=None,
        plot_episodes=0,
        episode_seconds=None,
        env_kwargs={},
        quiet=args.quiet,
    )


def demo_evaluate(args: argparse.Namespace) -> int:
    """Fly the groups of :data:`DEMO_GROUPS` (a group with 0 episodes is left
    out) and print one table per env; 130 if Ctrl-C cut a group short (143:
    SIGTERM, 1: a failed episode)."""
    from agents.cli.evaluate import fly, stop_words, write_flight_json
    from agents.evaluation.scoring import format_legend, format_seas, format_table
    from agents.policies.registry import policy_entries

    out = Path(args.out)
    ids = _demo_ids()
    entries = policy_entries()
    suits = {e.name: e.suits for e in entries}  # empty: every id
    elsewhere = [  # the shipped agents trained on ids the demo does not fly
        (e.name, e.suits[0]) for e in entries if e.path and e.suits and not set(e.suits) & set(ids)
    ]
    print(
        f"Landing evaluation, seed {args.seed}: the scripted rules, and the shipped agents "
        "trained for each id."
    )
    if elsewhere:
        print(_skip_line(elsewhere))
    summaries: list[Any] = []
    written: list[tuple[str, Path]] = []
    total, wall = 0, 0.0
    for group, attr, envs in DEMO_GROUPS:
        n = int(getattr(args, attr))
        if n == 0:
            continue
        env_ids = [env for env, _ in envs]
        policies = [p for p, t in suits.items() if not t or set(t) & set(env_ids)]
        ns = _namespace(args, policies, env_ids, n, out / f"demo_{group}.json")
        flight = fly(ns)
        for env, what in envs:
            rows = [s for s in flight.summaries if s.env == env]
            print(f"\n{env} ({what}), {n} episodes per policy:\n")
            print(format_table(rows, legend=False))
            print(format_seas(rows))
        summaries += flight.summaries
        total, wall = total + flight.done, wall + flight.wall_s
        written.append((env_ids[0], write_flight_json(ns, flight)))
        if not flight.complete:
            title, verb = stop_words(flight)
            print(
                f"\n{title}: {flight.done} of {n * len(flight.specs)} episodes of this "
                'group finished (written with "complete": false); the groups after it did not run.'
            )
            if flight.failure is not None:
                print(f"ship-landing: error: {flight.failure}", file=sys.stderr)
            print(f"ship-landing: {verb} after {total} episodes", file=sys.stderr)
            return flight.exit_status or 130
    if not summaries:
        return 0
    print(f"\n{format_legend(summaries)}")
    workers = f"{args.workers} worker{'s' if args.workers != 1 else ''}"
    print(f"{total} episodes on {workers}: {wall:.0f} s wall")
    print("episodes written: " + ", ".join(str(path) for _, path in written))
    env, path = written[0]
    print(
        f"replay one: ship-landing replay --json {path} --policy forecast --env {env} "
        f"--episode 0 --plot {out / 'replay.png'}"
    )
    return 0
