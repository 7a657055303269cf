"""Memory of a long evaluation: RSS growth over the first episodes of
``ship-landing evaluate --episodes 1000000`` (issue 40: under 100 MB over the first
10,000 episodes).

It runs what ``evaluate`` runs (:func:`agents.evaluation.run.evaluate_policy_episodes`
on the local backend, ``--workers`` processes) for ``--episodes`` episodes of a
cheap id (``naive`` on ``ShipLanding/Timing-v0``, 1 s of simulated time each),
and stops it, as Ctrl-C would, once ``--episodes-measured`` have finished. Every
``--sample-every`` episodes it reads the resident memory (``VmRSS`` of
``/proc``) of this process and of each worker. The growth is counted from just
before the run (the parent has built its env and policy, as ``evaluate`` does to
check them), so memory spent on jobs submitted up front shows in it; the
per-episode records the run keeps (its output) are part of the growth too, and
their size is reported beside it.

Run from the repository root (Linux; about 3-5 minutes on 2 shared cores)::

    OMP_NUM_THREADS=1 python -m scripts.studies.memory_flat

``--out-json`` writes the samples; ``--help`` lists the options.
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # as scripts/test.sh: one BLAS thread per process

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import tyro  # noqa: E402


@dataclass
class Args:
    """RSS growth of an evaluate run of many episodes, over its first ones."""

    env_id: str = "ShipLanding/Timing-v0"
    """Environment id (a cheap one: the point is the runner, not the episodes)."""
    policy: str = "naive"
    """Policy flown."""
    episodes: int = 1_000_000
    """Episodes the run is started with (evaluate's --episodes; the documented maximum)."""
    episodes_measured: int = 10_000
    """Episodes after which the run is stopped and the growth reported."""
    episode_seconds: float = 1.0
    """Simulated seconds per episode."""
    workers: int = 2
    """Local worker processes (evaluate's default: 2)."""
    seed: int = 0
    """Seed of the episode seeds."""
    sample_every: int = 500
    """Episodes between two RSS samples."""
    limit_mb: float = 100.0
    """The target: RSS growth of this process over the measured episodes, in MB."""
    out_json: str = ""
    """Write the samples and the summary to this JSON file (empty: only print)."""


def _rss_mb(pid: int | str = "self") -> float:
    """Resident set size of ``pid`` in MB (0 if it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (FileNotFoundError, ProcessLookupError):
        pass
    return 0.0


def _workers() -> list[int]:
    """This process's worker processes (``spawn``-ed; not the resource tracker)."""
    kids: list[int] = []
    for task in Path("/proc/self/task").iterdir():
        try:
            kids += [int(c) for c in (task / "children").read_text().split()]
        except FileNotFoundError:
            continue
    out = []
    for pid in kids:
        try:
            if b"spawn_main" in Path(f"/proc/{pid}/cmdline").read_bytes():
                out.append(pid)
        except FileNotFoundError:
            continue
    return out


class _Measured(KeyboardInterrupt):
    """Raised from the result callback: enough episodes (stops the run as Ctrl-C does)."""


def main(args: Args) -> dict[str, Any]:
    if not Path("/proc/self/status").exists():
        raise SystemExit("memory_flat: needs Linux (/proc)")
    if not 0 < args.episodes_measured <= args.episodes:
        raise SystemExit("--episodes-measured: must be in 1..--episodes")
    from agents.cli._warnings import quiet_version_note
    from agents.evaluation.run import (
        EvalSpec,
        EvaluationInterrupted,
        evaluate_policy_episodes,
        make_eval_env,
    )
    from agents.policies.registry import make_policy

    quiet_version_note()
    spec = EvalSpec(args.policy, args.env_id, env_kwargs={"episode_seconds": args.episode_seconds})
    env = make_eval_env(spec)  # as evaluate checks every policy before the run
    make_policy(args.policy, env)
    env.close()
    before = _rss_mb()
    samples: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    done = 0

    def sample() -> None:
        workers = {str(pid): round(_rss_mb(pid), 1) for pid in _workers()}
        samples.append(
            {
                "episodes": done,
                "wall_s": round(time.perf_counter() - t0, 1),
                "parent_rss_mb": round(_rss_mb(), 1),
                "children_rss_mb": workers,
            }
        )

    def on_result(_: Any, res: Any) -> None:
        nonlocal done
        done += 1
        if done == 1 or done % args.sample_every == 0 or done == args.episodes_measured:
            sample()
        if done >= args.episodes_measured:
            raise _Measured

    runs: Any = None
    try:
        evaluate_policy_episodes(
            [spec], args.episodes, args.seed, workers=args.workers, progress=False,
            on_result=on_result, worker_setup=quiet_version_note,
        )  # fmt: skip
    except EvaluationInterrupted as stop:
        runs = stop.partial
    ((results, _),) = runs
    record_bytes = [len(pickle.dumps(r)) for r in results[:100]]
    last = samples[-1]
    first = samples[0]
    settled = samples[1] if len(samples) > 2 else first  # the workers have warmed up
    growth = last["parent_rss_mb"] - before
    worker_growth = {
        pid: round(mb - settled["children_rss_mb"][pid], 1)
        for pid, mb in last["children_rss_mb"].items()
        if pid in settled["children_rss_mb"]
    }
    summary = {
        "args": asdict(args),
        "episodes_finished": len(results),
        "parent_rss_before_mb": round(before, 1),
        "parent_rss_after_first_mb": first["parent_rss_mb"],
        "parent_rss_end_mb": last["parent_rss_mb"],
        "parent_growth_mb": round(growth, 1),
        "parent_growth_after_first_mb": round(last["parent_rss_mb"] - first["parent_rss_mb"], 1),
        "worker_growth_mb": worker_growth,
        "worker_growth_since_episodes": settled["episodes"],
        "record_pickle_bytes_mean": round(sum(record_bytes) / max(1, len(record_bytes))),
        "within_limit": growth < args.limit_mb,
        "wall_s": last["wall_s"],
        "samples": samples,
    }
    print(
        f"{len(results)} of {args.episodes} episodes ({args.policy} on {args.env_id}, "
        f"{args.workers} workers, {last['wall_s']:.0f} s): parent RSS {before:.1f} MB before "
        f"the run, {first['parent_rss_mb']:.1f} MB after the first episode, "
        f"{last['parent_rss_mb']:.1f} MB at the end: +{growth:.1f} MB "
        f"({'within' if growth < args.limit_mb else 'OVER'} the {args.limit_mb:g} MB target); "
        f"workers +{', +'.join(f'{v:.1f}' for v in worker_growth.values()) or '-'} MB since "
        f"episode {settled['episodes']}; a record pickles to "
        f"~{summary['record_pickle_bytes_mean']} bytes"
    )
    if args.out_json:
        out = Path(args.out_json)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


if __name__ == "__main__":
    main(tyro.cli(Args))
