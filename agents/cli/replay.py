"""``ship-landing replay``: fly one episode of an ``evaluate --json`` file again.

The file holds, per policy and env, the record of every episode (its index,
seed, outcome, steps, touchdown) and, under ``provenance.arguments``, the
arguments it was run with. Replay rebuilds the same env (id, sea and env
keyword arguments), resets it with the recorded seed, flies the same policy and
prints the replayed outcome beside the recorded one: exit status 0 when the
outcome and the step count agree, 1 when they do not, 2 on a bad argument.
"""

from __future__ import annotations

import argparse
import ast
import json
from pathlib import Path
from typing import Any

from agents.cli._args import check_output, int_in, prepare_output

__all__ = ["add_replay_parser", "load_results", "run_replay", "select_record"]


def add_replay_parser(sub: Any, func: Any) -> None:
    """Register the ``replay`` subcommand on the ``ship-landing`` parser."""
    sp = sub.add_parser(
        "replay",
        help="fly one recorded episode of an evaluate --json file again",
        description="Fly one episode recorded by ship-landing evaluate --json again: the same "
        "env id, sea and env keyword arguments, the same seed and the same policy. Prints the "
        "replayed outcome beside the recorded one; exits 0 if the outcome and the step count "
        "agree, 1 if they do not.",
    )
    sp.add_argument("--json", required=True, help="a results file of ship-landing evaluate --json")
    sp.add_argument(
        "--episode",
        type=int_in(0),
        required=True,
        help="index of the episode to fly (0..N-1 for a run of N episodes)",
    )
    sp.add_argument(
        "--policy", default=None, help="the policy to replay (needed if the file holds several)"
    )
    sp.add_argument(
        "--env", default=None, help="the env id to replay on (needed if the file holds several)"
    )
    sp.add_argument("--plot", default=None, help="write a PNG of the replayed episode here")
    sp.set_defaults(func=func)


def load_results(path: str) -> dict[str, Any]:
    """The results document at ``path``; ``ValueError`` naming ``--json`` if it is
    missing, unreadable, not JSON or without per-episode records."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"--json: {p} is a folder; give a results file of ship-landing evaluate")
    if not p.exists():
        raise ValueError(f"--json: no such file: {p}")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ValueError(
            f"--json: {p} is not valid JSON ({err.msg} at line {err.lineno}, column {err.colno})"
        ) from None
    except UnicodeDecodeError:
        raise ValueError(f"--json: {p} is not valid JSON (not UTF-8 text)") from None
    except OSError as err:
        raise ValueError(f"--json: cannot read {p}: {err.strerror}") from None
    runs = doc.get("episodes") if isinstance(doc, dict) else None
    if not isinstance(runs, list) or not all(
        isinstance(r, dict) and {"policy", "env", "records"} <= r.keys() for r in runs
    ):
        raise ValueError(
            f'--json: {p} has no per-episode records ("episodes"); replay reads the file '
            "that ship-landing evaluate --json writes"
        )
    return doc


def _choose(
    runs: list[dict[str, Any]], key: str, flag: str, value: str | None, path: str
) -> list[dict[str, Any]]:
    held = list(dict.fromkeys(str(r[key]) for r in runs))
    if value is None:
        if len(held) > 1:
            raise ValueError(f"{flag}: {path} holds several ({', '.join(held)}); choose one")
        return runs
    if value not in held:
        raise ValueError(f"{flag}: {value!r} is not in {path}; it holds: {', '.join(held)}")
    return [r for r in runs if r[key] == value]


def select_record(
    doc: dict[str, Any], path: str, episode: int, policy: str | None, env: str | None
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The run (``policy``, ``env``, ``records``) and the record of ``episode``."""
    runs = _choose(doc["episodes"], "policy", "--policy", policy, path)
    (run, *more) = _choose(runs, "env", "--env", env, path)
    if more:  # the same policy and env twice: not written by evaluate
        raise ValueError(f"--json: {path} holds {run['policy']} on {run['env']} twice")
    if not all(isinstance(r, dict) and {"episode", "seed"} <= r.keys() for r in run["records"]):
        raise ValueError(f"--json: {path}: a record of {run['policy']} has no episode or seed")
    records = {int(r["episode"]): r for r in run["records"]}
    if episode not in records:
        n = len(records)
        if not records:
            raise ValueError(f"--episode: {run['policy']} on {run['env']} has no episodes")
        where = f"the {n} episodes of {run['policy']} on {run['env']} in {path}"
        if sorted(records) != list(range(n)):
            where += f", an interrupted run: {', '.join(map(str, sorted(records)))}"
        raise ValueError(
            f"--episode: must be an integer in 0..{max(records)} ({where}), got {episode}"
        )
    return run, records[episode]


def _env_setup(doc: dict[str, Any], run: dict[str, Any], path: str) -> tuple[str | None, dict]:
    """The sea and env keyword arguments the run flew with, read as evaluate reads
    its flags (``--sea``, ``--episode-seconds``, ``--env-kwargs``)."""
    from agents.cli.evaluate import _resolve_duplicates

    arguments = (doc.get("provenance") or {}).get("arguments") or {}
    kwargs = arguments.get("env_kwargs") or {}
    if isinstance(kwargs, str):  # files written before the arguments kept their dicts
        try:
            kwargs = ast.literal_eval(kwargs)
        except (ValueError, SyntaxError):
            kwargs = None
    if not isinstance(kwargs, dict):
        raise ValueError(f"--json: {path}: its env_kwargs argument is not an object")
    ns = argparse.Namespace(
        env_kwargs=kwargs,
        sea=arguments.get("sea"),
        episode_seconds=arguments.get("episode_seconds"),
    )
    kwargs = _resolve_duplicates(ns)
    for result in doc.get("results") or []:  # the sea that ran, as recorded
        if result.get("policy") == run["policy"] and result.get("env") == run["env"]:
            return result.get("sea") or ns.sea, kwargs
    return ns.sea, kwargs


def _fmt(value: Any) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)


def _comparison(recorded: dict[str, Any], replayed: dict[str, Any]) -> str:
    rows = [("outcome", "outcome"), ("steps", "steps"), ("sim_time_s", "sim time s")]
    lines = ["| | recorded | replayed |", "|---|---|---|"]
    for k, label in rows:
        lines.append(f"| {label} | {_fmt(recorded.get(k))} | {_fmt(replayed.get(k))} |")
    for part in ("touchdown", "extra"):
        old, new = recorded.get(part) or {}, replayed.get(part) or {}
        for k in dict.fromkeys([*old, *new]):
            lines.append(f"| {part} {k} | {_fmt(old.get(k))} | {_fmt(new.get(k))} |")
    return "\n".join(lines)


def run_replay(args: argparse.Namespace) -> int:
    """Replay the chosen episode; 0 if it agrees with its record, 1 if not."""
    import ship_landing_env
    from agents.evaluation.provenance import git_commit
    from agents.evaluation.run import EpisodeTrace, EvalSpec, make_eval_env, run_episode
    from agents.evaluation.workers import worker_init
    from agents.policies.registry import make_policy

    doc = load_results(args.json)
    run, recorded = select_record(doc, args.json, args.episode, args.policy, args.env)
    policy, env_id = str(run["policy"]), str(run["env"])
    if env_id not in ship_landing_env.ENV_IDS:
        raise ValueError(f"--json: {args.json}: unknown env id {env_id!r}")
    sea, kwargs = _env_setup(doc, run, args.json)
    check_output("--plot", args.plot)
    spec = EvalSpec(policy, env_id, sea, kwargs)
    seed = int(recorded["seed"])
    print(
        f"Replaying episode {args.episode} of {policy} on {env_id} "
        f"(seed {seed}, sea {spec.sea}) from {args.json}"
    )
    commit = (doc.get("provenance") or {}).get("commit")
    now, _ = git_commit()
    if commit and now and commit != now:
        print(f"recorded at commit {commit[:10]}, replayed at {now[:10]}")
    worker_init()  # one torch thread, as in the evaluation's workers
    env = make_eval_env(spec)
    try:
        trace = EpisodeTrace() if args.plot else None
        result = run_episode(env, make_policy(policy, env), args.episode, seed, trace)
    finally:
        env.close()
    replayed = result.record()
    print()
    print(_comparison(recorded, replayed))
    differ = [k for k in ("outcome", "steps") if recorded.get(k) != replayed[k]]
    print()
    if differ:
        print(f"differs from the record: {' and '.join(differ)}")
    else:
        print("agrees with the record: the same outcome after the same number of steps")
    if args.plot and trace is not None:
        from agents.evaluation.plots import plot_episode

        prepare_output("--plot", args.plot)
        title = f"{policy} on {env_id.split('/')[-1]}, episode {args.episode} (replayed)"
        print(f"plot written: {plot_episode(trace, title, Path(args.plot))}")
    return 1 if differ else 0
