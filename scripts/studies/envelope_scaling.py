"""Episodes per second of ``ship-landing envelope``'s backends, and their cost per task.

Three measurements, on each backend (the local backend with 1 and with 2 worker
processes, and a private local Ray instance of 2 CPUs, as ``--backend ray``
without ``--address`` starts):

* **throughput**: one fixed, seeded envelope workload (by default ``forecast`` on
  ``ShipLanding/TimingIrregular-v1``, sea state 5, true wind 0 and 20 kn from 0°
  and 90°, 10 episodes per cell: 40 full-length episodes), one episode per task
  as the envelope sends them (:func:`agents.evaluation.run.run_chunk`
  one env per cell and policy, reused). Episodes per second = episodes / the run's wall
  time, from the first submit to the last result (a local pool's process start-up
  included, Ray's start-up not: it is timed apart). Every backend must give the
  same episodes, which the script checks.
* **per-task overhead**: ``overhead_tasks`` tasks of one trivially short episode
  (``overhead_episode_seconds`` of simulated time). The worker-time per task is
  ``workers × (t_last − t_first) / (tasks − 1)``, between the first and the last
  result (so start-up is left out); minus the in-worker episode time
  (``EpisodeResult.wall_s``, from reset to the last step) it is the overhead of a
  task: building its env and policy lookup (timed inside the task), plus the
  dispatch (pickling, queueing, the result's way back: the rest).
* **batching**: the same short episodes, ``batch`` per task.

The machine this ran on was shared with other jobs: every step records the load
average before and after. Run from the repository root::

    OMP_NUM_THREADS=1 python -m scripts.studies.envelope_scaling

which writes ``results/envelope/scaling.json`` and ``docs/envelope/scaling.md``
(about 5 minutes on 2 shared cores); ``--help`` lists the options.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # as scripts/test.sh: one BLAS thread per process
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

BACKEND_CHOICES = ("local1", "local2", "ray2")
"""``local1``: one local worker (this process); ``local2``: two worker processes;
``ray2``: a private local Ray instance of 2 CPUs."""


@dataclass
class Args:
    """Episodes per second and per-task overhead of the envelope's backends."""

    env_id: str = "ShipLanding/TimingIrregular-v1"
    """Environment id of the workload."""
    policy: str = "forecast"
    """Policy of the workload."""
    sea_state: int = 5
    """Sea state of the workload's cells."""
    wind_speeds_kn: tuple[float, ...] = (0.0, 20.0)
    """True wind speeds of the workload's cells (kn)."""
    wind_directions_deg: tuple[float, ...] = (0.0, 90.0)
    """Wind directions of the workload's cells (° off the bow)."""
    episodes: int = 10
    """Episodes per cell of the throughput workload (4 cells by default: 40 episodes)."""
    seed: int = 2026
    """Envelope seed of the workload (the cells' seeds derive from it)."""
    overhead_tasks: int = 200
    """Tasks of one short episode each, for the per-task overhead."""
    overhead_episode_seconds: float = 0.5
    """Simulated seconds of the short episodes (a timeout: the policy has no time to land)."""
    batch: int = 10
    """Short episodes per task in the batching run."""
    backends: tuple[str, ...] = BACKEND_CHOICES
    """Backends to measure, of local1, local2, ray2."""
    rounds: int = 2
    """Times every backend is measured, in turn (local1, local2, ray2, local1, ...)."""
    out_json: Path = field(default_factory=lambda: ROOT / "results" / "envelope" / "scaling.json")
    """JSON record to write."""
    out_md: Path = field(default_factory=lambda: ROOT / "docs" / "envelope" / "scaling.md")
    """Markdown table to write."""
    md_only: bool = False
    """Measure nothing: rewrite ``out_md`` from the record in ``out_json``."""


def timed_chunk(spec: Any, episodes: Sequence[int], seed: int) -> tuple[list[Any], float, int]:
    """What every task runs: the runner's own job (:func:`run_chunk`, the envelope's
    and evaluate's); with the seconds it took inside the worker, and the worker's
    process id."""
    from agents.evaluation.run import run_chunk

    t0 = time.perf_counter()
    out = [r for r, _ in run_chunk(spec, episodes, seed)]
    return out, time.perf_counter() - t0, os.getpid()


def _plain(value: Any) -> Any:
    """An argument as JSON holds it."""
    if isinstance(value, Path):
        return str(value)
    return list(value) if isinstance(value, tuple) else value


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def _cells(args: Args) -> list[Any]:
    from agents.evaluation.envelope import Grid

    cells = Grid((args.sea_state,), args.wind_speeds_kn, args.wind_directions_deg).cells()
    return cells


def workload_jobs(
    args: Args, per_cell: int, per_task: int, episode_seconds: float | None
) -> list[tuple[Any, tuple[Any, ...]]]:
    """The envelope's jobs for the workload's cells: ``per_cell`` episodes of every
    cell, ``per_task`` of them per job (the envelope sends 1)."""
    from agents.evaluation.envelope import cell_seed, cell_spec

    jobs: list[tuple[Any, tuple[Any, ...]]] = []
    for c in _cells(args):
        spec = cell_spec(args.env_id, args.policy, c, episode_seconds)
        seed = cell_seed(args.seed, c)
        for i in range(0, per_cell, per_task):
            chunk = list(range(i, min(per_cell, i + per_task)))
            jobs.append(((c.index, i), (spec, chunk, seed)))
    return jobs


def run_jobs(backend: Any, jobs: list[tuple[Any, tuple[Any, ...]]], workers: int) -> dict:
    """Run ``jobs`` of :func:`timed_chunk` on ``backend``; the timings and results.

    The steady-state figures leave out each worker process's first task (its
    start-up: imports, the policy's construction) and everything before the last
    worker's first result: worker time per task = ``workers`` × (last result − that
    moment) / the tasks finished in between."""
    t0 = time.perf_counter()
    tasks: list[dict[str, Any]] = []
    results: dict[tuple[int, int], dict[str, Any]] = {}
    seen: set[int] = set()

    def take(key: Any, out: tuple[list[Any], float, int]) -> None:
        episodes, seconds, pid = out
        tasks.append(
            {
                "at_s": time.perf_counter() - t0,
                "task_s": seconds,
                "episode_s": sum(r.wall_s for r in episodes),
                "episodes": len(episodes),
                "first_of_worker": pid not in seen,
            }
        )
        seen.add(pid)
        for r in episodes:
            results[key[0], r.episode] = dataclasses.asdict(r)

    load_before = _load()
    backend.run(timed_chunk, jobs, take)
    wall = time.perf_counter() - t0
    n = len(results)
    last_first = max(i for i, t in enumerate(tasks) if t["first_of_worker"])
    steady = [t for t in tasks[last_first + 1 :] if not t["first_of_worker"]]
    out: dict[str, Any] = {
        "tasks": len(jobs),
        "episodes": n,
        "wall_s": wall,
        "episodes_per_s": n / wall,
        "first_result_s": tasks[0]["at_s"],
        "worker_processes": len(seen),
        "mean_episode_s": sum(t["episode_s"] for t in tasks) / n,
        "steady_tasks": len(steady),
        "load_before": load_before,
        "load_after": _load(),
        "_results": results,
    }
    if steady:
        span = tasks[-1]["at_s"] - tasks[last_first]["at_s"]
        per_task = workers * span / len(steady)
        mean_task = sum(t["task_s"] for t in steady) / len(steady)
        episode = sum(t["episode_s"] for t in steady) / len(steady)
        out.update(
            steady_worker_s_per_task=per_task,
            steady_worker_s_per_episode=per_task * len(steady) / sum(t["episodes"] for t in steady),
            mean_in_task_s=mean_task,
            mean_episode_s_per_task=episode,
            in_task_overhead_s=mean_task - episode,
            dispatch_overhead_s=per_task - mean_task,
            overhead_per_task_s=per_task - episode,
        )
    return out


def _same(a: dict, b: dict) -> bool:
    """The same episodes, wall time aside."""
    strip = lambda d: {k: {**v, "wall_s": None} for k, v in d.items()}  # noqa: E731
    return strip(a) == strip(b)


def other_processes(limit: int = 5) -> list[str]:
    """The busiest other processes (``ps``: %CPU over each one's lifetime, elapsed
    time, command line cut to 100 characters); ended ones (``<defunct>``, such as
    the just-stopped workers of this script's Ray instance) left out."""
    import subprocess

    try:
        ps = subprocess.run(
            ["ps", "-eo", "pid,pcpu,etime,args", "--sort=-pcpu", "--no-headers"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return []
    out = []
    for line in ps.splitlines():
        pid, pcpu, etime, cmd = (line.split(None, 3) + ["", "", "", ""])[:4]
        mine = not pid.isdigit() or int(pid) == os.getpid()
        if not mine and "<defunct>" not in cmd and float(pcpu or 0) >= 5.0:
            out.append(f"{pcpu} %CPU, up {etime}: {cmd[:100]}")
    return out[:limit]


def measure(args: Args, name: str, round_: int = 1) -> dict[str, Any]:
    """Every measurement on one backend (one Ray instance for all of Ray's)."""
    from agents.evaluation.backends import LocalBackend, RayBackend

    workers = 1 if name == "local1" else 2
    out: dict[str, Any] = {"backend": name, "round": round_, "workers": workers}
    t0 = time.perf_counter()
    backend: Any = RayBackend(None, num_cpus=2) if name == "ray2" else LocalBackend(workers)
    if name == "ray2":
        logging.getLogger("ray").setLevel(logging.WARNING)
    backend.start()
    out["start_s"] = time.perf_counter() - t0
    try:
        full = workload_jobs(args, args.episodes, 1, None)
        print(f"round {round_}, {name}: throughput, {len(full)} episodes ...", flush=True)
        out["throughput"] = run_jobs(backend, full, workers)
        short = args.overhead_episode_seconds
        cells = len(_cells(args))
        per_cell = -(-args.overhead_tasks // cells)
        one = workload_jobs(args, per_cell, 1, short)
        print(f"{name}: overhead, {len(one)} tasks of 1 short episode ...", flush=True)
        out["overhead"] = run_jobs(backend, one, workers)
        batched = workload_jobs(args, per_cell, args.batch, short)
        print(f"{name}: batching, {len(batched)} tasks of {args.batch} ...", flush=True)
        out["batched"] = run_jobs(backend, batched, workers)
    finally:
        t1 = time.perf_counter()
        backend.close()
        out["stop_s"] = time.perf_counter() - t1
    for part in ("throughput", "overhead", "batched"):
        r = out[part]
        print(
            f"  {part}: {r['episodes']} episodes in {r['wall_s']:.1f} s "
            f"({r['episodes_per_s']:.2f} episodes/s), overhead per task "
            f"{1000 * r.get('overhead_per_task_s', math.nan):.1f} ms, load {r['load_before']} -> "
            f"{r['load_after']}",
            flush=True,
        )
    return out


def _ms(x: float | None) -> str:
    return "–" if x is None else f"{1000 * x:.0f}"


def _processes(doc: dict[str, Any]) -> list[str]:
    out = []
    for when in ("before", "after"):
        procs = doc.get(f"other_processes_{when}")
        if procs is not None:
            out += [f"The busiest other processes {when} the measurement (`ps`):", ""]
            out += [f"- {p}" for p in procs] or ["- none above 5 % CPU"]
            out.append("")
    return out


def format_md(doc: dict[str, Any]) -> str:
    """The Markdown record of :func:`main`'s JSON."""
    a = doc["args"]
    rows = doc["backends"]
    names = {
        "local1": "`--workers 1` (in process)",
        "local2": "`--workers 2` (local processes)",
        "ray2": "`--backend ray --workers 2` (local Ray instance, 2 CPUs)",
    }
    wl = doc["workload"]
    lines = [
        "# Envelope backends: episodes per second and overhead per task",
        "",
        f"Commit {doc['commit'][:7]}{' (with uncommitted changes)' if doc['dirty'] else ''}, "
        f"{doc['cpu_count']} CPUs, {doc['started_utc']} UTC. Command: `{doc['command']}`.",
        "",
        f"**The machine was shared.** Other jobs ran on the same {doc['cpu_count']} cores "
        f"during the measurement: the load average was {doc['load_before'][0]:.2f} before the "
        f"measurement and {doc['load_after'][0]:.2f} after it (1-minute averages; each "
        "step's load is in the table). Every figure below is contended: two workers cannot "
        "double the rate of one when the cores are already busy, and the rates move with "
        "the other jobs from one step to the next.",
        "",
        *_processes(doc),
        f"**Throughput**: {wl['episodes']} full-length episodes of `{a['policy']}` on "
        f"`{a['env_id']}` (sea state {a['sea_state']}, true wind "
        f"{'/'.join(f'{v:g}' for v in a['wind_speeds_kn'])} kn from "
        f"{'/'.join(f'{d:g}' for d in a['wind_directions_deg'])}°, {a['episodes']} episodes "
        f"per cell, seed {a['seed']}), one episode per task, as `ship-landing envelope` "
        "sends them. Run: first submit to last result; a local pool's process start-up is "
        "inside it (its first result waits for the worker processes to start and import "
        "torch), Ray's start is timed apart.",
        "",
        "| round | backend | run | episodes/s | mean episode (in worker) | first result "
        "| Ray start / stop | load before → after |",
        "|---:|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        t = r["throughput"]
        ray = f"{r['start_s']:.1f} s / {r['stop_s']:.1f} s" if r["backend"] == "ray2" else "–"
        lines.append(
            f"| {r.get('round', 1)} | {names[r['backend']]} | {t['wall_s']:.1f} s "
            f"| {t['episodes_per_s']:.2f} | {t['mean_episode_s']:.2f} s "
            f"| {t['first_result_s']:.1f} s "
            f"| {ray} | {t['load_before'][0]:.2f} → "
            f"{t['load_after'][0]:.2f} |"
        )
    ov = rows[0]["overhead"]
    lines += [
        "",
        f"Every backend gave the same {wl['episodes']} episodes (outcomes, steps, touchdown "
        f"statistics; wall time aside): {'yes' if doc['identical_episodes'] else 'NO'}.",
        "",
        f"**Per-task overhead**: {ov['tasks']} tasks of one "
        f"{a['overhead_episode_seconds']:g}-s episode (a timeout). Worker time per task = "
        "workers × (last result − the last worker's first result) / the tasks finished in "
        "between: each worker process's first task (imports, the policy's construction) "
        "is left out. The overhead is that minus the in-worker episode time (reset to the "
        "last step). "
        "In-task: the env's construction and the policy lookup, timed inside the task; "
        "dispatch: the rest (pickling, queueing, the result's way back). In ms:",
        "",
        "| round | backend | worker time per task | episode | overhead per task "
        "| of which in-task | of which dispatch | batched: worker time per episode "
        "| load before → after |",
        "|---:|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        o, b = r["overhead"], r["batched"]
        lines.append(
            f"| {r.get('round', 1)} | {names[r['backend']]} "
            f"| {_ms(o.get('steady_worker_s_per_task'))} "
            f"| {_ms(o.get('mean_episode_s_per_task'))} | {_ms(o.get('overhead_per_task_s'))} "
            f"| {_ms(o.get('in_task_overhead_s'))} | {_ms(o.get('dispatch_overhead_s'))} "
            f"| {_ms(b.get('steady_worker_s_per_episode'))} ({b['tasks']} tasks of {a['batch']}) "
            f"| {o['load_before'][0]:.2f} → {b['load_after'][0]:.2f} |"
        )
    lines += [
        "",
        "The envelope sends one episode per task (`agents/evaluation/envelope.py`, "
        "`_jobs`), and every episode builds its own env inside the task; batching "
        f"{a['batch']} episodes per task saves only the dispatch part, not the env's "
        "construction. The last column is the worker time per short episode with batching, "
        "against the first column without.",
        "",
    ]
    return "\n".join(lines)


def main(args: Args) -> dict[str, Any]:
    from agents.evaluation.provenance import git_commit

    unknown = [b for b in args.backends if b not in BACKEND_CHOICES]
    if unknown:
        raise SystemExit(f"--backends: unknown {unknown}; allowed: {', '.join(BACKEND_CHOICES)}")
    if args.md_only:
        record: dict[str, Any] = json.loads(args.out_json.read_text())
        args.out_md.write_text(format_md(record))
        print(f"written: {args.out_md} (from {args.out_json})")
        return record
    commit, dirty = git_commit()
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    doc: dict[str, Any] = {
        "kind": "ship-landing envelope scaling",
        "command": " ".join(["python -m scripts.studies.envelope_scaling", *sys.argv[1:]]),
        "commit": commit,
        "dirty": dirty,
        "started_utc": started,
        "cpu_count": os.cpu_count(),
        "cpu_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "python": platform.python_version(),
        "args": {k: _plain(v) for k, v in vars(args).items()},
        "load_before": _load(),
        "shared_machine": "other jobs ran on the same cores during the measurement",
    }
    t0 = time.perf_counter()
    doc["other_processes_before"] = other_processes()
    rows = [measure(args, name, k + 1) for k in range(args.rounds) for name in args.backends]
    doc["load_after"] = _load()
    doc["other_processes_after"] = other_processes()
    doc["total_s"] = time.perf_counter() - t0
    first = rows[0]["throughput"]["_results"]
    doc["identical_episodes"] = all(_same(first, r["throughput"]["_results"]) for r in rows)
    for part in ("overhead", "batched"):
        ref = rows[0][part]["_results"]
        doc["identical_episodes"] &= all(_same(ref, r[part]["_results"]) for r in rows)
    doc["workload"] = {"episodes": rows[0]["throughput"]["episodes"]}
    for r in rows:
        for part in ("throughput", "overhead", "batched"):
            r[part].pop("_results")
    doc["backends"] = rows
    args.out_json.parent.mkdir(parents=True, exist_ok=True)
    from agents.jsontext import json_text

    args.out_json.write_text(json_text(doc))
    text = format_md(doc)
    args.out_md.write_text(text)
    print(text)
    print(f"written: {args.out_json}, {args.out_md} ({doc['total_s']:.0f} s)")
    return doc


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
