"""``ship-landing evaluate``: score policies on seeded landing episodes.

Every argument is checked before the first episode runs: the ranges of the
numbers, the env ids and sea, the ``--env-kwargs`` keys (against the env
constructor's signature), the policies (each is loaded once) and the output
paths. Ctrl-C stops the workers at once; the episodes finished so far are
printed and written to ``--json`` / ``--markdown`` with ``"complete": false``,
and the command exits with status 130; SIGTERM does the same with status 143.
An episode that fails (an exception in a worker, a worker that dies, a lost Ray
node) stops the run the same way: what finished is written, the error names the
policy, the episode and its seed, and the status is 1.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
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
    json_object,
    prepare_output,
    seconds,
)
from agents.jsontext import write_text_replacing
from ship_landing_env.deck.registry import DEFAULT_SEA
from ship_landing_env.validation import check_number

__all__ = [
    "DEFAULT_ENV",
    "DEFAULT_SEA",
    "Flight",
    "add_evaluate_parser",
    "fly",
    "run_evaluate",
    "write_flight_json",
]

DEFAULT_ENV = "ShipLanding/TimingIrregular-v2"
"""The newest Timing id: ``evaluate`` flies it unless ``--env`` names others."""


def policy_help() -> str:
    """``--policy``'s help, from the policy registry (:mod:`agents.policies.registry`)."""
    from agents.policies.registry import policy_entries, shipped_policy_names

    registered = policy_entries(shipped=False)
    shipped = shipped_policy_names()
    own = ", ".join(
        f"{e.name}" + (f" (on {', '.join(e.suits)})" if e.suits else "") for e in registered
    )
    return (
        f"a registered policy ({own}), a shipped SB3 policy or ensemble ({', '.join(shipped)}; "
        "ship-landing list shows the id each was trained on), a path to an SB3 .zip or to an "
        "ensemble manifest (NAME.ensemble.json), or a run folder (rl-zoo3's logs/ALGO/ENV_N, "
        "or scripts/train_agent.py's --out); repeat to compare. A saved agent comes with its "
        "VecNormalize statistics (vecnormalize.pkl), which are unpickled: unpickling can run "
        "arbitrary code, so load only agents from sources you trust (as with SB3's load)."
    )


def env_kwargs_help() -> str:
    """``--env-kwargs``'s help, naming the registered forecasters (:mod:`predictors.registry`)."""
    from predictors.registry import forecaster_names

    return (
        "extra keyword arguments of the env constructor, as a JSON object "
        '(e.g. \'{"sensor_noise": null}\' or \'{"forecaster": "ar_long"}\'; forecasters: '
        f'{", ".join(forecaster_names(privileged=True))}); a "sea" here is the same as --sea'
    )


def __getattr__(name: str) -> Any:
    if name == "POLICY_HELP":  # the help of the registry as it is now
        return policy_help()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def sea_help() -> str:
    """The ``--sea`` help: the seas of the registry, and which ids fly which by default."""
    from ship_landing_env.deck.registry import default_env_ids, sea_entries

    entries = sea_entries()
    kinds = (("the same every episode", False), ("random per episode", True))
    seas = "; ".join(
        f"{', '.join(names)} ({kind})"
        for kind, drawn in kinds
        if (names := [e.name for e in entries if e.random is drawn])
    )
    others = []
    for e in entries:
        ids = [i.removeprefix("ShipLanding/") for i in default_env_ids(e.name)]
        if ids and e.name != DEFAULT_SEA:
            others.append(f"{e.name} for {', '.join(ids)}")
    default = "; ".join([DEFAULT_SEA, *others])
    return (
        f"the sea (ship-landing list describes them): {seas}. Default: each env id's own "
        f"sea ({default})"
    )


def add_evaluate_parser(sub: Any, func: Any) -> None:
    """Register the ``evaluate`` subcommand on the ``ship-landing`` parser."""
    sp = sub.add_parser(
        "evaluate",
        help="score landing policies on seeded episodes",
        description="Run N seeded episodes per policy (episode i of seed S faces the same sea "
        "for every policy) in worker processes and print one comparison table. Ctrl-C stops "
        'the run, keeps the finished episodes (written with "complete": false) and exits '
        "with status 130 (SIGTERM: 143; a failed episode: 1, naming it).",
    )
    sp.add_argument("--policy", action="append", required=True, help=policy_help())
    sp.add_argument(
        "--env",
        action="append",
        default=None,
        help=f"environment id (default {DEFAULT_ENV}, the newest Timing id); repeat for "
        "several. A saved agent flies only the id it was trained on, so give that id here",
    )
    sp.add_argument("--sea", default=None, help=sea_help())
    sp.add_argument(
        "--episodes",
        type=int_in(1, EPISODES_MAX),
        default=100,
        help=f"episodes per policy, 1..{EPISODES_MAX} (default 100)",
    )
    sp.add_argument(
        "--seed", type=int_in(0), default=0, help="seed of the episode seeds, >= 0 (default 0)"
    )
    sp.add_argument(
        "--workers",
        type=int_in(1, WORKERS_MAX),
        default=min(2, os.cpu_count() or 1),
        help=f"worker processes, 1..{WORKERS_MAX} (default: 2, or 1 on one CPU)",
    )
    sp.add_argument(
        "--json",
        default=None,
        help='write the scores to this JSON file (also on Ctrl-C, with "complete": false)',
    )
    sp.add_argument("--markdown", default=None, help="write the printed table to this file")
    sp.add_argument("--plot", default=None, help="write episode plots and a summary chart here")
    sp.add_argument(
        "--plot-episodes",
        type=int_in(0, EPISODES_MAX),
        default=2,
        help="episodes plotted per policy with --plot",
    )
    sp.add_argument(
        "--episode-seconds",
        type=seconds,
        default=None,
        help="simulated time limit in s (env default)",
    )
    sp.add_argument(
        "--env-kwargs",
        type=json_object,
        default={},
        help=env_kwargs_help(),
    )
    from agents.evaluation.backends import ADDRESS_HELP, BACKEND_HELP, BACKENDS

    sp.add_argument("--backend", choices=BACKENDS, default="local", help=BACKEND_HELP)
    sp.add_argument("--address", default=None, help=ADDRESS_HELP)
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=func)


def _resolve_duplicates(args: argparse.Namespace) -> dict[str, Any]:
    """The env kwargs of every spec. ``sea`` and ``episode_seconds`` may be given
    by their flag or inside ``--env-kwargs``, but not as two different values;
    ``sea`` moves to ``args.sea`` so that the recorded label is the sea that ran."""
    kwargs = dict(args.env_kwargs)
    if "sea" in kwargs:
        sea = kwargs.pop("sea")
        if args.sea is not None and sea != args.sea:
            raise ValueError(
                f'--env-kwargs: "sea" is {sea!r} but --sea is {args.sea!r}; give the sea once'
            )
        if not isinstance(sea, str):
            raise ValueError(f'--env-kwargs: "sea" must be a deck preset name, got {sea!r}')
        args.sea = sea
    # args.sea stays None for "each env id's own sea" (its registered one)
    if args.episode_seconds is not None:
        given = kwargs.setdefault("episode_seconds", args.episode_seconds)
        if given != args.episode_seconds:
            raise ValueError(
                f'--env-kwargs: "episode_seconds" is {given!r} but --episode-seconds is '
                f"{args.episode_seconds!r}; give it once"
            )
    return kwargs


def _check_args(args: argparse.Namespace) -> dict[str, Any]:
    """Check everything that needs no env or policy; the env kwargs to use."""
    from agents.evaluation.run import env_kwarg_names
    from ship_landing_env.deck import preset_names, unknown_sea_error
    from ship_landing_env.envs.config import keyword_hint

    args.episodes = check_int("--episodes", args.episodes, 1, EPISODES_MAX)
    args.workers = check_int("--workers", args.workers, 1, WORKERS_MAX)
    args.seed = check_int("--seed", args.seed, 0)
    args.plot_episodes = check_int("--plot-episodes", args.plot_episodes, 0, EPISODES_MAX)
    if args.episode_seconds is not None:
        args.episode_seconds = check_number(
            "--episode-seconds", args.episode_seconds, 0.0, EPISODE_SECONDS_MAX, lo_open=True
        )
    check_unique("--policy", args.policy, "policy")
    check_unique("--env", args.env, "env id")
    if not isinstance(args.env_kwargs, dict):
        raise ValueError("--env-kwargs: must be a JSON object")
    for env_id in args.env:
        check_env_id("--env", env_id)
    flag = "--env-kwargs" if "sea" in args.env_kwargs else "--sea"
    kwargs = _resolve_duplicates(args)
    if args.sea is not None and args.sea not in preset_names():
        raise unknown_sea_error(flag, args.sea)
    for env_id in args.env:
        allowed = env_kwarg_names(env_id)
        unknown = [k for k in kwargs if k not in allowed]
        if unknown:
            hints = "; ".join(f"{k!r}: {h}" for k in unknown if (h := keyword_hint(k, allowed)))
            raise ValueError(
                f"--env-kwargs: unknown key {', '.join(map(repr, unknown))} for {env_id}"
                f"{f' ({hints})' if hints else ''}; allowed: {', '.join(allowed)}"
            )
    check_output("--json", args.json)
    check_output("--markdown", args.markdown)
    check_output("--plot", args.plot, folder=True)
    if args.json and args.markdown and Path(args.json).resolve() == Path(args.markdown).resolve():
        raise ValueError("--json and --markdown: the same file; give two paths")
    return kwargs


def suited_envs(policy: str, envs: list[str], where: str = "in --env") -> list[str]:
    """The ids of ``envs`` that ``policy`` flies on (the registry's ``suits``; a
    saved agent: the id it was trained on). ``ValueError`` if none, and for an
    unknown name or a missing file."""
    from agents.policies.registry import policy_env_ids, resolve_policy_path

    suits = policy_env_ids(policy, "--policy")
    fit = [e for e in envs if not suits or e in suits]
    if not fit:
        saved = resolve_policy_path(policy, "--policy") is not None
        what = f"trained on {suits[0]}" if saved else f"flies only on {', '.join(suits)}"
        raise ValueError(f"--policy {policy}: {what}, not {where} {envs}")
    return fit


def _specs(args: argparse.Namespace, kwargs: dict[str, Any]) -> list[Any]:
    """Every (policy, env) pair that fits: a saved policy runs on its training env,
    a registered one on the ids it suits."""
    from agents.evaluation.run import EvalSpec, make_eval_env
    from agents.policies.registry import make_policy

    specs = []
    for policy in args.policy:
        for env_id in suited_envs(policy, args.env):
            spec = EvalSpec(policy, env_id, args.sea, kwargs)  # None: the id's own sea
            env = make_eval_env(spec)  # fail here, in one line, not in a worker
            try:
                make_policy(policy, env)
            finally:
                env.close()
            specs.append(spec)
    return specs


@dataclass
class Flight:
    """What one evaluation flew: per spec its results and traces, and the summaries."""

    specs: list[Any]
    runs: list[Any]
    summaries: list[Any]
    complete: bool
    wall_s: float
    exit_status: int = 0
    """0, 130 after Ctrl-C, 143 after SIGTERM, 1 after a failed episode."""
    failure: str | None = None
    """What failed (one line naming the policy, episode and seed), or None."""

    @property
    def done(self) -> int:
        """Episodes finished (all of them unless the run was interrupted)."""
        return sum(len(res) for res, _ in self.runs)


def fly(args: argparse.Namespace) -> Flight:
    """Check ``args`` (an ``evaluate`` namespace), create the output folders and
    run the episodes; Ctrl-C, SIGTERM or a failed episode end the run early with
    ``complete`` false (and the :attr:`Flight.exit_status` to return)."""
    from agents.cli._warnings import quiet_version_note
    from agents.evaluation.backends import make_backend
    from agents.evaluation.run import (
        EvaluationFailed,
        EvaluationInterrupted,
        evaluate_policy_episodes,
    )
    from agents.evaluation.scoring import summarize

    kwargs = _check_args(args)
    backend = make_backend(
        getattr(args, "backend", "local"), getattr(args, "address", None), args.workers
    )
    specs = _specs(args, kwargs)
    prepare_output("--json", args.json)
    prepare_output("--markdown", args.markdown)
    prepare_output("--plot", args.plot, folder=True)
    n_plot = args.plot_episodes if args.plot else 0
    t0 = time.time()
    try:
        runs = evaluate_policy_episodes(
            specs,
            args.episodes,
            args.seed,
            workers=args.workers,
            trace_episodes=range(min(n_plot, args.episodes)),
            progress=not args.quiet,
            backend=backend,
            worker_setup=quiet_version_note,
        )
        complete, status, failure = True, 0, None
    except EvaluationInterrupted as stop:
        runs, complete, status, failure = stop.partial, False, stop.exit_status, None
    except EvaluationFailed as failed:
        runs, complete, status, failure = failed.partial, False, 1, failed.message
    finally:
        backend.close()
    wall = time.time() - t0
    summaries = [
        summarize(res, s.policy, s.env_id, s.sea, args.seed) for s, (res, _) in zip(specs, runs)
    ]
    return Flight(specs, runs, summaries, complete, wall, status, failure)


def stop_words(flight: Flight) -> tuple[str, str]:
    """How the run ended, for the notes: (``"Interrupted"``, ``"interrupted"``),
    the SIGTERM or the failure equivalents."""
    if flight.failure is not None:
        return "Stopped by a failed episode", "stopped by a failed episode"
    if flight.exit_status == 143:
        return "Terminated (SIGTERM)", "terminated by SIGTERM"
    return "Interrupted", "interrupted"


def write_flight_json(args: argparse.Namespace, flight: Flight) -> Path:
    """Write ``args.json``: the summaries, the per-episode records and the
    provenance with the arguments (``ship-landing replay`` reads them back)."""
    from agents.evaluation.provenance import provenance
    from agents.evaluation.scoring import write_json

    plain = (bool, int, float, str, list, dict, type(None))  # dict: --env-kwargs, from JSON
    prov = {
        **provenance(args.policy),
        "arguments": {
            k: v if isinstance(v, plain) else str(v)
            for k, v in vars(args).items()
            if not callable(v)
        },
        "wall_s": round(flight.wall_s, 1),
    }
    path: Path = _write(
        "--json",
        lambda: write_json(
            flight.summaries,
            Path(args.json),
            complete=flight.complete,
            provenance=prov,
            episodes=[res for res, _ in flight.runs],
        ),
    )
    return path


def run_evaluate(args: argparse.Namespace) -> int:
    """Run the evaluation described by ``args``; print the table; write outputs.

    Returns 0, or 130 when Ctrl-C cut the run short, 143 for SIGTERM, 1 when an
    episode failed (the finished episodes are still printed and written, marked
    ``"complete": false``)."""
    from agents.evaluation.scoring import format_seas, format_table

    args.env = args.env or [DEFAULT_ENV]
    flight = fly(args)
    specs, runs, summaries, complete = flight.specs, flight.runs, flight.summaries, flight.complete
    table = format_table(summaries)
    seas = format_seas(summaries)
    done = flight.done
    title, verb = stop_words(flight)
    note = (
        ""
        if complete
        else f"\n\n{title}: {done} of {args.episodes * len(specs)} episodes finished; "
        "each row counts only its finished episodes."
    )
    print(table)
    print(seas + note)
    print(
        f"{args.episodes} episodes × {len(specs)} runs, seed {args.seed}, "
        f"{args.workers} workers: {flight.wall_s:.0f} s wall in all"
    )
    for s, (res, _) in zip(specs, runs):
        busy = sum(r.wall_s for r in res)
        print(
            f"  {s.policy} on {s.env_id}: {busy:.0f} s of worker time "
            f"(≈ {busy / args.workers:.0f} s wall on {args.workers} workers)"
        )
    if args.markdown:
        _write(
            "--markdown",
            lambda: write_text_replacing(args.markdown, table + "\n\n" + seas + note + "\n"),
        )
    if args.json:
        path = write_flight_json(args, flight)
        print(f"json written: {path}" + ("" if complete else ' ("complete": false)'))
    if args.plot and complete:
        _write_plots(Path(args.plot), specs, runs, summaries)
    elif args.plot:
        print(f"plots skipped: the run was {verb}")
    if flight.failure is not None:
        print(f"ship-landing: error: {flight.failure}", file=sys.stderr)
    if not complete:
        print(f"ship-landing: {verb} after {done} episodes", file=sys.stderr)
        return flight.exit_status or 130
    return 0


def _write(flag: str, write: Any) -> Any:
    """Run one output writer; an ``OSError`` becomes a one-line error naming ``flag``."""
    try:
        return write()
    except OSError as err:
        raise ValueError(f"{flag}: cannot write {err.filename or ''}: {err.strerror}") from None


def _write_plots(out: Path, specs: list[Any], runs: list[Any], summaries: list[Any]) -> None:
    from agents.evaluation.plots import plot_episode, plot_summary

    for spec, (_, traces) in zip(specs, runs):
        env_name = spec.env_id.split("/")[-1]
        for i, trace in sorted(traces.items()):
            name = f"{env_name}_{Path(spec.policy).stem}_ep{i:03d}.png"
            plot_episode(trace, f"{spec.policy} on {env_name}, episode {i}", out / name)
    print(f"plots written: {out}/ (summary: {plot_summary(summaries, out / 'summary.png')})")
