"""``ship-landing envelope``: the operating envelope of landing policies over sea
states and true winds (:mod:`agents.evaluation.envelope`).

Every argument is checked before the first episode runs: the grid (no empty
axis, speeds in [0, 60] kn, directions in [0, 360)), the env id (and that it takes
a ``wind`` keyword when wind axes are given), the policies (each is built on the
first cell), the backend (Ray installed; a given ``--address`` reachable) and the
output paths. Ctrl-C stops the workers; the cells finished so far are printed and
written to ``--json`` with ``"complete": false``, and the command exits with
status 130 (143 after SIGTERM; 1 after a failed episode, which the error names).
``--resume`` then runs only the cell-policy pairs not yet in the JSON; a resume
file is checked field by field (:func:`agents.evaluation.envelope.load_previous`).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any

from agents.cli._args import (
    EPISODE_SECONDS_MAX,
    EPISODES_MAX,
    WORKERS_MAX,
    check_env_id,
    check_int,
    check_output,
    check_unique,
    int_in,
    prepare_output,
    seconds,
)
from agents.jsontext import write_text_replacing
from ship_landing_env.validation import check_number

__all__ = ["DEFAULT_ENV", "add_envelope_parser", "run_envelope_command"]

DEFAULT_ENV = "ShipLanding/TimingIrregular-v1"


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}")
    return value


def _wind_speed(text: str) -> float:
    """A true wind speed in kn, in [0, WIND_SPEED_MAX_KN] (what every id's ``wind`` takes)."""
    from ship_landing_env.sim.wind import WIND_SPEED_MAX_KN

    value = _number(text)
    if not 0.0 <= value <= WIND_SPEED_MAX_KN:
        raise argparse.ArgumentTypeError(
            f"must be a true wind speed in [0, {WIND_SPEED_MAX_KN:g}] kn, got {text!r}"
        )
    return value


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a success rate in (0, 1], got {text!r}")
    return value


def add_envelope_parser(sub: Any, func: Any) -> None:
    """Register the ``envelope`` subcommand on the ``ship-landing`` parser."""
    from agents.cli.evaluate import policy_help
    from agents.evaluation.backends import ADDRESS_HELP, BACKEND_HELP, BACKENDS
    from ship_landing_env.sim.wind import WIND_SPEED_MAX_KN

    sp = sub.add_parser(
        "envelope",
        help="operating envelope of policies over sea states and winds (SHOL-style)",
        description="Run N seeded episodes per policy in every cell of a grid of sea states "
        "× true wind speeds × wind directions (the same seas in a cell for every policy), then "
        "print the sea-state × policy table and draw one polar diagram per policy and sea "
        'state. Ctrl-C keeps the finished cells (written with "complete": false) and exits '
        "with status 130 (SIGTERM: 143; a failed episode: 1, naming it); --resume skips the "
        "cells already in --json.",
    )
    sp.add_argument("--policy", action="append", required=True, help=policy_help())
    sp.add_argument("--env", default=DEFAULT_ENV, help=f"environment id (default {DEFAULT_ENV})")
    sp.add_argument(
        "--sea-states",
        type=int_in(2, 8),
        nargs="+",
        default=[5],
        help="NATO sea states of the irregular seas, 2..8 (default 5)",
    )
    sp.add_argument(
        "--wind-speeds-kn",
        type=_wind_speed,
        nargs="+",
        default=None,
        help=f"true wind speeds in kn, in [0, {WIND_SPEED_MAX_KN:g}] (e.g. 0 10 20 30 40): at "
        "20 ft (6.1 m) on the -v1 ids, sustained at 19.5 m on the -v2 ids; the wind over "
        "the deck adds the ship's own speed. With --wind-directions-deg. Omitted: no wind "
        "axes (the env's own wind)",
    )
    sp.add_argument(
        "--wind-directions-deg",
        type=_number,
        nargs="+",
        default=None,
        help="where the true wind comes from, in degrees relative to the bow, positive to "
        "port, in [0, 360) (e.g. 0 30 60 ... 330); with --wind-speeds-kn",
    )
    sp.add_argument(
        "--episodes",
        type=int_in(1, EPISODES_MAX),
        default=20,
        help=f"episodes per cell and policy, 1..{EPISODES_MAX} (default 20)",
    )
    sp.add_argument(
        "--seed", type=int_in(0), default=0, help="seed of the episode seeds, >= 0 (default 0)"
    )
    sp.add_argument(
        "--threshold",
        type=_fraction,
        default=0.9,
        help="acceptance threshold of a cell's success rate, in (0, 1] (default 0.9)",
    )
    sp.add_argument(
        "--json",
        default=None,
        help="write the envelope to this JSON file (during the run, and on Ctrl-C with "
        '"complete": false)',
    )
    sp.add_argument("--markdown", default=None, help="write the printed table to this file")
    sp.add_argument(
        "--plot", default=None, help="write the polar diagrams and an overview (envelope.png) here"
    )
    sp.add_argument("--backend", choices=BACKENDS, default="local", help=BACKEND_HELP)
    sp.add_argument("--address", default=None, help=ADDRESS_HELP)
    sp.add_argument(
        "--workers",
        type=int_in(1, WORKERS_MAX),
        default=min(2, os.cpu_count() or 1),
        help=f"local worker processes, or the CPUs of a local Ray instance, 1..{WORKERS_MAX} "
        "(default: 2, or 1 on one CPU)",
    )
    sp.add_argument(
        "--resume",
        action="store_true",
        help="keep the complete cells of --json (same --env, --episodes, --seed and "
        "--episode-seconds) and run only the others",
    )
    sp.add_argument(
        "--episode-seconds",
        type=seconds,
        default=None,
        help="simulated time limit in s (env default)",
    )
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=func)


def _config(args: argparse.Namespace) -> Any:
    """The envelope's configuration; ``ValueError`` naming the flag for anything bad."""
    from agents.evaluation.envelope import EnvelopeConfig, Grid, check_wind_supported

    args.episodes = check_int("--episodes", args.episodes, 1, EPISODES_MAX)
    args.workers = check_int("--workers", args.workers, 1, WORKERS_MAX)
    args.seed = check_int("--seed", args.seed, 0)
    if args.episode_seconds is not None:
        args.episode_seconds = check_number(
            "--episode-seconds", args.episode_seconds, 0.0, EPISODE_SECONDS_MAX, lo_open=True
        )
    check_unique("--policy", args.policy, "policy")
    check_env_id("--env", args.env)
    for flag, given in (
        ("--wind-speeds-kn", args.wind_speeds_kn),
        ("--wind-directions-deg", args.wind_directions_deg),
    ):
        if given is not None and len(given) == 0:
            raise ValueError(f"{flag}: empty; give at least one value, or omit the flag")
    grid = Grid(
        tuple(args.sea_states or ()),
        tuple(args.wind_speeds_kn or ()),
        tuple(args.wind_directions_deg or ()),
    )
    if grid.has_wind:
        check_wind_supported(args.env)
    cfg = EnvelopeConfig(
        env_id=args.env,
        policies=tuple(args.policy),
        grid=grid,
        episodes=args.episodes,
        seed=args.seed,
        threshold=check_number("--threshold", args.threshold, 0.0, 1.0, lo_open=True),
        episode_seconds=args.episode_seconds,
    )
    if args.resume and not args.json:
        raise ValueError("--resume: needs --json, the envelope to resume")
    check_output("--json", args.json)
    check_output("--markdown", args.markdown)
    check_output("--plot", args.plot, folder=True)
    if args.json and args.markdown and Path(args.json).resolve() == Path(args.markdown).resolve():
        raise ValueError("--json and --markdown: the same file; give two paths")
    return cfg


def _check_policies(cfg: Any) -> None:
    """Build every policy on the envs of the first and the last cell (the lowest and
    the highest values of every axis): a bad policy or a value the env rejects
    fails here, in one line, not in a worker. A saved agent runs on the id it was
    trained on only, as in ``ship-landing evaluate``."""
    from agents.evaluation.envelope import cell_spec
    from agents.evaluation.run import make_eval_env
    from agents.policies.registry import make_policy, policy_env_ids, resolve_policy_path

    for policy in cfg.policies:
        suits = policy_env_ids(policy, "--policy")  # raises for unknown names / missing files
        if suits and cfg.env_id not in suits:
            if resolve_policy_path(policy, "--policy") is None:  # a registered policy
                raise ValueError(
                    f"--policy {policy}: flies only on {', '.join(suits)}, not on --env "
                    f"{cfg.env_id}"
                )
            raise ValueError(
                f"--policy {policy}: trained on {suits[0]}, not on --env {cfg.env_id}; a saved "
                "agent's envelope runs on the id it was trained on"
            )
    cells = cfg.grid.cells()
    for cell in dict.fromkeys([cells[0], cells[-1]]):
        for policy in cfg.policies:
            env = make_eval_env(cell_spec(cfg.env_id, policy, cell, cfg.episode_seconds))
            try:
                make_policy(policy, env)
            finally:
                env.close()


def _write(flag: str, write: Any) -> Any:
    try:
        return write()
    except OSError as err:
        raise ValueError(f"{flag}: cannot write {err.filename or ''}: {err.strerror}") from None


def run_envelope_command(args: argparse.Namespace) -> int:
    """Run the envelope described by ``args``; 0, or 130 when Ctrl-C cut it short,
    143 for SIGTERM, 1 when an episode failed (what finished is written)."""
    from agents.evaluation.backends import make_backend
    from agents.evaluation.envelope import load_previous, run_envelope
    from agents.evaluation.run import EvaluationFailed, EvaluationInterrupted

    cfg = _config(args)
    backend = make_backend(args.backend, args.address, args.workers)
    previous: dict = {}
    if args.resume and Path(args.json).exists():
        previous = load_previous(args.json, cfg)
    elif args.resume:
        print(f"--resume: {args.json} does not exist yet; starting a new envelope")
    _check_policies(cfg)
    prepare_output("--json", args.json)
    prepare_output("--markdown", args.markdown)
    prepare_output("--plot", args.plot, folder=True)
    cells = cfg.grid.cells()
    pairs = len(cells) * len(cfg.policies)
    kept = sum(1 for c in cells for p in cfg.policies if (*c.key, p) in previous)
    print(
        f"{len(cells)} cells × {len(cfg.policies)} policies × {cfg.episodes} episodes = "
        f"{pairs * cfg.episodes} episodes"
        + (f"; {kept} of {pairs} cell-policy pairs already in {args.json}" if args.resume else "")
    )

    def checkpoint(envelope: Any) -> None:
        if args.json:
            _write("--json", lambda: envelope.write_json(args.json))

    try:
        try:
            backend.start()
            envelope = run_envelope(
                cfg, backend, previous, progress=not args.quiet, checkpoint=checkpoint
            )
        finally:
            backend.close()
        status, failure = 0, None
    except EvaluationInterrupted as stop:
        envelope, status, failure = stop.partial, stop.exit_status, None
    except EvaluationFailed as failed:
        envelope, status, failure = failed.partial, 1, failed.message
    return _report(args, cfg, envelope, backend, status, failure)


def _report(
    args: argparse.Namespace,
    cfg: Any,
    envelope: Any,
    backend: Any,
    status: int = 0,
    failure: str | None = None,
) -> int:
    from agents.evaluation.envelope import plot_files

    if failure is not None:
        title, verb = "Stopped by a failed episode", "stopped by a failed episode"
    elif status == 143:
        title, verb = "Terminated (SIGTERM)", "terminated by SIGTERM"
    else:
        title, verb = "Interrupted", "interrupted"

    table = envelope.format_table()
    run = envelope.episodes_run
    rate = run / envelope.wall_s if envelope.wall_s > 0 else 0.0
    note = (
        ""
        if envelope.complete
        else f"\n\n{title} after {run} episodes: the table counts only the finished "
        "cells; rerun with --resume to run the others."
    )
    print(table + note)
    print(
        f"{run} episodes run in {envelope.wall_s:.0f} s on {backend.describe()} "
        f"({rate:.2f} episodes/s)"
    )
    if args.markdown:
        _write("--markdown", lambda: write_text_replacing(args.markdown, table + note + "\n"))
    if args.json:
        path = _write("--json", lambda: envelope.write_json(args.json))
        print(f"json written: {path}" + ("" if envelope.complete else ' ("complete": false)'))
    if args.plot and envelope.complete:
        files = _write("--plot", lambda: plot_files(envelope, Path(args.plot)))
        print(f"plots written: {args.plot}/ ({len(files)} files, overview: {files[-1]})")
    elif args.plot:
        print(f"plots skipped: the run was {verb}")
    if failure is not None:
        print(f"ship-landing: error: {failure}", file=sys.stderr)
    if not envelope.complete:
        print(f"ship-landing: {verb} after {run} episodes", file=sys.stderr)
        return status or 130
    return 0
