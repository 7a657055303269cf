"""Speed of the ShipLanding environments: step rate, reset time, forecaster cost,
throughput of 1, 2 and 4 environments in subprocesses, a side-by-side comparison
with PyFlyt and gym-pybullet-drones, and where one step's time goes.

Run from the repository root: ``python -m scripts.benchmark`` (writes
``results/benchmark.json`` and ``docs/benchmark.md``); ``--help`` lists the options.
With ``--reference-python`` / ``--gpd-python`` (interpreters of the peers' venvs,
see ``scripts/reference_benchmark.py``) the comparison times each env in its own
worker process with one BLAS thread, zero actions, in interleaved rounds, so that
the load of a shared machine falls on every env alike.

The comparison's workers are in ``scripts/_benchmark_compare.py``, the per-part
breakdown in ``scripts/_benchmark_profile.py`` and the Markdown in
``scripts/_benchmark_report.py``; every name of theirs is importable from here.
"""

from __future__ import annotations

import os
import platform
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import tyro

import ship_landing_env
from agents.evaluation.provenance import provenance
from agents.jsontext import json_text
from predictors._validation import check_integer
from scripts._benchmark_compare import (
    BLAS_ENV,
    PEER_NAMES,
    TARGET_ID,
    TARGET_RATIOS,
    TARGET_RESET_MS,
    Worker,
    WorkerError,
    compare_entries,
    round_order,
    round_spread,
)
from scripts._benchmark_profile import PART_LABELS, PARTS, PartTimer, profile_all, profile_parts
from scripts._benchmark_report import (
    HEADLINE_COMMAND,
    comparison_notes,
    comparison_rows,
    markdown,
    parts_table,
)
from scripts.reference_benchmark import step_rate, zero_action
from ship_landing_env import ENV_IDS
from ship_landing_env.envs.base import ShipLandingBase

__all__ = [
    "BLAS_ENV",
    "HEADLINE_COMMAND",
    "PARTS",
    "PART_LABELS",
    "PEER_NAMES",
    "TARGET_ID",
    "TARGET_RATIOS",
    "TARGET_RESET_MS",
    "Args",
    "PartTimer",
    "Worker",
    "WorkerError",
    "base",
    "compare",
    "comparison_notes",
    "comparison_rows",
    "forecaster_cost_us",
    "in_process_rates",
    "invoked_command",
    "main",
    "make",
    "markdown",
    "parts_table",
    "profile_all",
    "profile_parts",
    "reset_ms",
    "round_order",
    "round_spread",
    "vec_throughput",
    "write",
]

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Args:
    """Time the ShipLanding environments and write the speed table."""

    env_id: str = "ShipLanding/Landing-v0"
    """Environment to time."""
    forecaster: str = "lstm"
    """Forecaster for the headline figures (the envs' default)."""
    forecast_spread: bool = False
    """Build the timed envs with forecast_spread=True (forecasts by predict_distribution)."""
    steps: int = 20_000
    """Single-process steps timed (after 500 warm-up steps)."""
    resets: int = 300
    """Resets timed."""
    vec_steps: int = 3_000
    """Vector steps timed per SubprocVecEnv size."""
    vec_envs: tuple[int, ...] = (1, 2, 4)
    """SubprocVecEnv sizes."""
    seed: int = 0
    """Seed of the envs and of the random actions."""
    extra_env_ids: tuple[str, ...] = ("ShipLanding/Landing-v1", "ShipLanding/LandingIrregular-v1")
    """Further ids timed single-process with the same forecaster (v1 sensing, irregular sea)."""
    reference_python: str = ""
    """Python of a venv with PyFlyt 0.29 and tyro: its QuadX-Hover-v4 joins the comparison."""
    gpd_python: str = ""
    """Python of a venv with gym-pybullet-drones 2.1 and tyro: its HoverAviary is compared too."""
    compare_ids: tuple[str, ...] = (
        "ShipLanding/Landing-v0",
        "ShipLanding/LandingIrregular-v1",
        "ShipLanding/LandingIrregular-v2",
    )
    """Our ids in the comparison, with their registered defaults (unregistered ids: skipped)."""
    rounds: int = 3
    """Comparison rounds; each round times every env once, in an order rotated by one per round."""
    compare_steps: int = 3_000
    """Zero-action steps timed per env and round (after 500 untimed warm-up steps)."""
    compare_resets: int = 10
    """Resets timed per env and round."""
    peer_control_hz: int = 30
    """Peers' control Hz at 240 Hz physics (PyFlyt agent_hz, HoverAviary ctrl_freq; 0: default)."""
    batch_envs: tuple[int, ...] = (1, 8, 32)
    """Sizes N of the in-process yardstick: N separate envs of the target id in one process."""
    batch_steps: int = 100
    """Vector steps timed per size (after 20 untimed ones)."""
    profile_parts: tuple[str, ...] = ENV_IDS
    """Ids whose zero-action step is split into its parts (default every id)."""
    profile_steps: int = 3_000
    """Steps timed per id for the per-part breakdown."""
    out_json: Path = ROOT / "results" / "benchmark.json"
    """JSON output."""
    out_md: Path = ROOT / "docs" / "benchmark.md"
    """Markdown output (the table of the README's Speed section)."""


def make(env_id: str, forecaster: Any, **kwargs: Any) -> gym.Env:
    return gym.make(env_id, forecaster=forecaster, **kwargs)


def base(env: gym.Env) -> ShipLandingBase:
    """The ShipLanding env under the wrappers of ``gym.make``."""
    u = env.unwrapped
    if not isinstance(u, ShipLandingBase):
        raise TypeError(f"env_id: not a ShipLanding environment ({type(u).__name__})")
    return u


def reset_ms(env: gym.Env, resets: int, seed: int) -> float:
    env.reset(seed=seed)
    t = time.perf_counter()
    for _ in range(resets):
        env.reset()
    return (time.perf_counter() - t) / resets * 1e3


def forecaster_cost_us(env: gym.Env, calls: int = 300) -> dict[str, float]:
    """Forecast cost per call and amortised per env step (one call per new sample):
    ``predict``, or ``predict_distribution`` when the env passes the spread on.

    The calls see what the env gives them: each window is the last one moved on by
    one sample (here the env's own history rotated, so the new sample is one of its
    samples). A forecaster may reuse work between such windows (``ar_long`` updates
    its Gram matrix), so timing one window over and over would flatter it."""
    u = base(env)
    f = u.forecaster
    if f is None or f == "oracle":
        return {"per_call_us": 0.0, "per_step_us": 0.0}
    hist = np.array(u.history)
    windows = [np.roll(hist, -k, axis=0) for k in range(calls + 1)]
    call = f.predict_distribution if u.observer.spread else f.predict
    call(windows[0])
    t = time.perf_counter()
    for w in windows[1:]:
        call(w)
    per_call = (time.perf_counter() - t) / calls * 1e6
    steps_per_call = u.forecast_dt / u.control_dt
    return {"per_call_us": per_call, "per_step_us": per_call / steps_per_call}


def vec_throughput(
    env_id: str, forecaster: Any, n_envs: int, steps: int, seed: int, spread: bool = False
) -> float:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    kwargs: dict[str, Any] = {} if env_id == "CartPole-v1" else {"forecaster": forecaster}
    if spread:
        kwargs["forecast_spread"] = True
    full_id = env_id if env_id == "CartPole-v1" else f"ship_landing_env:{env_id}"
    venv = make_vec_env(
        full_id, n_envs=n_envs, seed=seed, vec_env_cls=SubprocVecEnv, env_kwargs=kwargs
    )
    try:
        venv.reset()
        acts = np.array([[venv.action_space.sample() for _ in range(n_envs)] for _ in range(100)])
        for i in range(200):
            venv.step(acts[i % 100])
        t = time.perf_counter()
        for i in range(steps):
            venv.step(acts[i % 100])
        return n_envs * steps / (time.perf_counter() - t)
    finally:
        venv.close()


def in_process_rates(env_id: str, sizes: tuple[int, ...], steps: int, seed: int) -> dict[str, Any]:
    """Env steps per second of N separate envs of ``env_id`` in one process, for each N
    of ``sizes``: Gymnasium's ``SyncVectorEnv`` (``gym.make_vec`` with
    ``vectorization_mode="sync"``, its autoreset) and a plain loop over N ``gym.make``
    envs (reset on episode end), zero actions. The yardstick of a vectorised batch."""
    steps = check_integer("batch_steps", steps, 1)
    out: dict[str, Any] = {"env_id": env_id, "steps": steps, "sync": {}, "loop": {}}
    for n in sizes:
        n = check_integer("batch_envs", n, 1, 256)
        venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync")
        try:
            venv.reset(seed=seed)
            zero = zero_action(venv.action_space)
            for _ in range(20):
                venv.step(zero)
            t = time.perf_counter()
            for _ in range(steps):
                venv.step(zero)
            out["sync"][str(n)] = n * steps / (time.perf_counter() - t)
        finally:
            venv.close()
        envs = [gym.make(env_id) for _ in range(n)]
        try:
            one = zero_action(envs[0].action_space)
            for k, e in enumerate(envs):
                e.reset(seed=seed + k)
            elapsed = 0.0
            for i in range(20 + steps):
                t = time.perf_counter()
                for e in envs:
                    _, _, term, trunc, _ = e.step(one)
                    if term or trunc:
                        e.reset()
                if i >= 20:
                    elapsed += time.perf_counter() - t
            out["loop"][str(n)] = n * steps / elapsed
        finally:
            for e in envs:
                e.close()
    return out


def compare(args: Args) -> tuple[dict[str, Any] | None, dict[str, dict[str, Any]]]:
    """Our ``compare_ids`` and the peers, each in its own worker, timed with zero
    actions in ``rounds`` interleaved rounds (the order rotated by one per round).

    Returns ``(comparison, peers)``: the settings, our ids' figures, the ratios of
    our medians over each peer's, and what was skipped; and the peers' figures by
    suite (``pyflyt``, ``gpd``). None and {} when nothing is to be compared."""
    rounds = check_integer("rounds", args.rounds, 1)
    steps = check_integer("compare_steps", args.compare_steps, 1)
    resets = check_integer("compare_resets", args.compare_resets, 1)
    hz = check_integer("peer_control_hz", args.peer_control_hz, 0, 240)
    entries: list[tuple[str, str, str, str]] = []  # key, python, suite, env id
    skipped: dict[str, str] = {}
    for env_id in args.compare_ids:
        if env_id in gym.registry:
            entries.append((env_id, sys.executable, "ours", env_id))
        else:
            skipped[env_id] = "not registered"
    for suite, python in (("pyflyt", args.reference_python), ("gpd", args.gpd_python)):
        if python:
            entries.append((suite, python, suite, ""))
    if not entries:
        return None, {}
    return compare_entries(entries, skipped, rounds, steps, resets, hz, args.seed)


def main(args: Args) -> dict[str, Any]:
    load = os.getloadavg()[0]
    fc = args.forecaster
    spread = {"forecast_spread": True} if args.forecast_spread else {}
    env = make(args.env_id, fc, **spread)
    res: dict[str, Any] = {
        "env_id": args.env_id,
        "command": invoked_command(),
        "forecaster": fc,
        "forecast_spread": args.forecast_spread,
        "control_hz": base(env).control_hz,
        "physics_substeps": base(env).substeps,
        "steps_per_s": step_rate(env, args.steps, args.seed),
        "reset_ms": reset_ms(env, args.resets, args.seed),
        "forecaster_cost": forecaster_cost_us(env),
    }
    env.close()
    bare = make(args.env_id, None)
    res["steps_per_s_no_forecaster"] = step_rate(bare, args.steps, args.seed)
    bare.close()
    res["extra"] = {}
    for env_id in args.extra_env_ids:
        variants: dict[str, dict[str, Any]] = {env_id: {}}
        if gym.spec(env_id).kwargs.get("wind") is not None:  # the same id in still air
            variants[f"{env_id} (wind=None)"] = {"wind": None}
        for label, kwargs in variants.items():
            extra = gym.make(env_id, forecaster=fc, **spread, **kwargs)
            res["extra"][label] = {
                "steps_per_s": step_rate(extra, args.steps, args.seed),
                "reset_ms": reset_ms(extra, args.resets, args.seed),
            }
            extra.close()
    res["subproc_steps_per_s"] = {
        str(n): vec_throughput(args.env_id, fc, n, args.vec_steps, args.seed, args.forecast_spread)
        for n in args.vec_envs
    }
    res["subproc_cartpole_steps_per_s"] = vec_throughput("CartPole-v1", None, 1, args.vec_steps, 0)
    res["comparison"], peers = compare(args)
    res["reference"] = peers.get("pyflyt")
    res["reference_gpd"] = peers.get("gpd")
    res["in_process"] = (
        in_process_rates(TARGET_ID, args.batch_envs, args.batch_steps, args.seed)
        if args.batch_envs
        else None
    )
    res["profile_parts"] = profile_all(args.profile_parts, args.profile_steps, args.seed)
    res["provenance"] = provenance()
    res["machine"] = {
        "load_average": load,
        "load_average_end": os.getloadavg()[0],
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "package": ship_landing_env.__version__,
    }
    write(res, args)
    print(markdown(res))
    return res


def invoked_command() -> str | None:
    """``python -m scripts.benchmark ARGS`` when run from the command line, else None."""
    if Path(sys.argv[0]).stem != "benchmark":
        return None
    return " ".join(["python -m scripts.benchmark", *map(shlex.quote, sys.argv[1:])])


def write(res: dict[str, Any], args: Args) -> None:
    args.out_json.parent.mkdir(parents=True, exist_ok=True)
    args.out_json.write_text(json_text(res))
    args.out_md.write_text(markdown(res))


if __name__ == "__main__":
    main(tyro.cli(Args))
