"""The ``ship-landing`` command line."""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["main"]

DEMO_EPISODES = 3
"""``demo --episodes``: per policy on each v2 id (3-6 s of CPU an episode)."""
DEMO_V0_EPISODES = 10
"""``demo --v0-episodes``: per policy on each v0 id (about 0.5-1.5 s an episode)."""
DEMO_HELP = (
    "The Quickstart main job: the deck models and their rest periods, then the scripted "
    "rules (and the shipped agents trained for the id) on TimingIrregular-v2 and "
    "LandingIrregular-v2, then on the paper's Timing-v0 and Landing-v0, one table per env. "
    "Everything it writes goes into --out: the deck figure and the episodes as JSON, which "
    "ship-landing replay reads."
)


def _cmd_deck(args: argparse.Namespace) -> int:
    from agents.cli._args import check_output
    from agents.cli.deck_report import (
        format_table,
        plot_models,
        summarize_model,
        summarize_random_seas,
    )
    from ship_landing_env.deck import deck_model

    check_output("--plot", args.plot)  # before the seas are summarised
    rows = [summarize_model(deck_model(n)) for n in ("knox", "sea_state_5_paper")]
    rows.append(summarize_random_seas(args.seas, seed=args.seas_seed, progress=not args.quiet))
    print(
        "Deck models under the default rest criteria (|roll| ≤ 3°, |pitch| ≤ 2°, "
        "|pad vertical speed| ≤ 1.0 m/s, securing time 2 s):\n"
    )
    print(format_table(rows))
    if getattr(args, "sea_states", None):
        from agents.cli.deck_report import sea_state_table

        print(
            f"\nIrregular seas at the flight-deck pad (median of {args.irregular_seas} seas "
            "per sea state, one 300-s episode each), beside the sine presets:\n"
        )
        states = tuple(args.sea_states)
        n = args.irregular_seas
        print(sea_state_table(states, n, args.seas_seed, progress=not args.quiet))
    if args.plot:
        print(f"\nplot written: {plot_models(Path(args.plot))}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from agents.cli.evaluate import run_evaluate

    return run_evaluate(args)


def _cmd_envelope(args: argparse.Namespace) -> int:
    from agents.cli.envelope import run_envelope_command

    return run_envelope_command(args)


def _cmd_replay(args: argparse.Namespace) -> int:
    from agents.cli.replay import run_replay

    return run_replay(args)


def _cmd_demo(args: argparse.Namespace) -> int:
    """The main job: the deck models and their rest periods, then the landing
    evaluation of the scripted and shipped policies (:mod:`agents.cli.demo`),
    everything written into ``--out``."""
    from agents.cli._args import check_output, prepare_output

    check_output("--out", args.out, folder=True)
    if args.plot is None:
        args.plot = str(Path(args.out) / "deck_models.png")
    rc = _cmd_deck(args)
    if rc != 0 or args.episodes == args.v0_episodes == 0:
        return rc
    from agents.cli.demo import demo_evaluate

    prepare_output("--out", args.out, folder=True)
    print()
    return demo_evaluate(args)


def _add_deck_and_demo(sub: Any) -> None:
    from agents.cli._args import EPISODES_MAX, SEAS_MAX, WORKERS_MAX, int_in
    from agents.cli.demo import DEMO_SEED

    for name, fn, help_ in (
        ("deck", _cmd_deck, "summarise the deck models and their rest periods"),
        ("demo", _cmd_demo, "the Quickstart main job"),
    ):
        sp = sub.add_parser(name, help=help_, description=DEMO_HELP if name == "demo" else None)
        sp.add_argument(
            "--seas",
            type=int_in(1, SEAS_MAX),
            default=200,
            help=f"random sea_state_5 seas to summarise (1..{SEAS_MAX})",
        )
        if name == "deck":
            sp.add_argument(
                "--seed",
                dest="seas_seed",
                type=int_in(0),
                default=0,
                help="seed of the random seas (>= 0)",
            )
            sp.add_argument(
                "--sea-states",
                type=int_in(2, 8),
                nargs="*",
                default=[],
                help="also summarise irregular seas of these NATO sea states (2..8) at the "
                "flight-deck pad, e.g. --sea-states 3 4 5 6 7 (the README's table)",
            )
            sp.add_argument(
                "--irregular-seas",
                type=int_in(1, SEAS_MAX),
                default=60,
                help=f"irregular seas per sea state (1..{SEAS_MAX}; 60 take ~1.5 min each)",
            )
            sp.add_argument("--plot", default=None, help="write a PNG of the preset decks here")
        else:
            sp.add_argument(
                "--seas-seed",
                type=int_in(0),
                default=0,
                help="seed of the random seas summarised (>= 0; default 0, the README's table)",
            )
            sp.add_argument(
                "--out",
                default="ship-landing-demo",
                help="folder for everything the demo writes: the deck figure and the "
                "episodes as JSON (default ship-landing-demo, in the current folder)",
            )
            sp.add_argument(
                "--plot",
                default=None,
                help="write the PNG of the preset decks here (default OUT/deck_models.png)",
            )
            sp.add_argument(
                "--episodes",
                type=int_in(0, EPISODES_MAX),
                default=DEMO_EPISODES,
                help=f"landing episodes per policy on TimingIrregular-v2 and "
                f"LandingIrregular-v2, 0..{EPISODES_MAX} (default {DEMO_EPISODES}; 0 skips them)",
            )
            sp.add_argument(
                "--v0-episodes",
                type=int_in(0, EPISODES_MAX),
                default=DEMO_V0_EPISODES,
                help=f"landing episodes per policy on Timing-v0 and Landing-v0, "
                f"0..{EPISODES_MAX} (default {DEMO_V0_EPISODES}; 0 skips them)",
            )
            sp.add_argument(
                "--seed",
                type=int_in(0),
                default=DEMO_SEED,
                help=f"seed of the landing episodes (>= 0; default {DEMO_SEED}, the seed of "
                "the README's v0 and v1 tables)",
            )
            sp.add_argument(
                "--workers",
                type=int_in(1, WORKERS_MAX),
                default=2,
                help=f"worker processes (1..{WORKERS_MAX})",
            )
        sp.add_argument("--quiet", action="store_true", help="no progress bars")
        sp.set_defaults(func=fn)


def _build_parser() -> argparse.ArgumentParser:
    from agents.cli._args import CLIParser, plain_text

    p = CLIParser(prog="ship-landing", description=plain_text(__doc__))
    sub = p.add_subparsers(dest="command", required=True)
    _add_deck_and_demo(sub)
    from agents.cli.evaluate import add_evaluate_parser

    add_evaluate_parser(sub, _cmd_evaluate)
    from agents.cli.replay import add_replay_parser

    add_replay_parser(sub, _cmd_replay)
    from agents.cli.envelope import add_envelope_parser

    add_envelope_parser(sub, _cmd_envelope)
    from agents.cli.listing import add_list_parser

    add_list_parser(sub)
    from agents.cli._args import add_trust_flag

    for name in ("evaluate", "envelope", "replay"):  # the subcommands loading saved agents
        add_trust_flag(sub.choices[name])
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ship-landing``: 0 on success, 2 on a bad argument (one line on
    stderr naming the flag), 130 when interrupted by Ctrl-C, 143 by SIGTERM
    (handled as Ctrl-C: partial results are written), 1 when an episode failed."""
    from agents.cli._args import UsageError, trusting_agent_files
    from agents.cli._warnings import one_line_notes, quiet_version_note

    try:
        args = _build_parser().parse_args(argv)
    except UsageError as exc:
        print(f"ship-landing: error: {exc}", file=sys.stderr)
        return 2
    trust = bool(getattr(args, "trust_agent_files", False))
    try:
        with warnings.catch_warnings(), trusting_agent_files(trust):
            quiet_version_note()
            one_line_notes()
            from agents.evaluation.run import sigterm_interrupts  # SIGTERM as Ctrl-C

            with sigterm_interrupts():
                return int(args.func(args))
    except (ValueError, FileNotFoundError) as exc:
        print(f"ship-landing: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        from agents.evaluation.run import SIGINT_STATUS, SIGTERM_STATUS, Terminated

        if isinstance(exc, Terminated):
            print("ship-landing: terminated by SIGTERM", file=sys.stderr)
            return SIGTERM_STATUS
        print("ship-landing: interrupted", file=sys.stderr)
        return SIGINT_STATUS
    except Exception as exc:
        from agents.evaluation.run import EvaluationFailed

        if not isinstance(exc, EvaluationFailed):
            raise
        print(f"ship-landing: error: {exc.message}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
