"""Speed of the ShipLanding environments: step rate, reset time, forecaster cost,
and throughput of 1, 2 and 4 environments in subprocesses.

Run: ``python scripts/benchmark.py`` (writes ``docs/benchmark.json`` and
``docs/benchmark.md``); ``python scripts/benchmark.py --help`` lists the options.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import ship_landing_env

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Args:
    env_id: str = "ShipLanding/Landing-v0"
    """Environment to time."""
    forecaster: str = "lstm"
    """Forecaster for the headline figures. When the shipped LSTM weights are
    missing, the LSTM runtime is timed with random weights of the same
    architecture, and the output says so."""
    steps: int = 20_000
    """Single-process steps timed (after 500 warm-up steps)."""
    resets: int = 300
    """Resets timed."""
    vec_steps: int = 3_000
    """Vector steps timed per SubprocVecEnv size."""
    vec_envs: tuple[int, ...] = (1, 2, 4)
    """SubprocVecEnv sizes."""
    seed: int = 0
    out_json: Path = field(default_factory=lambda: ROOT / "docs" / "benchmark.json")
    out_md: Path = field(default_factory=lambda: ROOT / "docs" / "benchmark.md")


def make(env_id: str, forecaster: Any) -> gym.Env:
    return gym.make(env_id, forecaster=forecaster)


def step_rate(env: gym.Env, steps: int, seed: int, block: int = 2000) -> dict[str, float]:
    """Env steps per second with random actions, timed in blocks (resets off the
    clock); the median block is the headline, the best block shows the
    uncontended speed on a shared machine."""
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(1000)]
    env.reset(seed=seed)
    for i in range(500):
        if any(env.step(actions[i % 1000])[2:4]):
            env.reset()
    rates = []
    for _ in range(max(1, steps // block)):
        elapsed, t = 0.0, time.perf_counter()
        for i in range(block):
            _, _, term, trunc, _ = env.step(actions[i % 1000])
            if term or trunc:
                elapsed += time.perf_counter() - t
                env.reset()
                t = time.perf_counter()
        elapsed += time.perf_counter() - t
        rates.append(block / elapsed)
    return {"median": float(np.median(rates)), "best": float(np.max(rates))}


def reset_ms(env: gym.Env, resets: int, seed: int) -> float:
    env.reset(seed=seed)
    t = time.perf_counter()
    for _ in range(resets):
        env.reset()
    return (time.perf_counter() - t) / resets * 1e3


def forecaster_cost_us(env: gym.Env, calls: int = 300) -> dict[str, float]:
    """Forecast cost per call and amortised per env step (one call per new sample)."""
    u = env.unwrapped
    f = u.forecaster
    if f is None or f == "oracle":
        return {"per_call_us": 0.0, "per_step_us": 0.0}
    hist = np.array(u.history)
    f.predict(hist)
    t = time.perf_counter()
    for _ in range(calls):
        f.predict(hist)
    per_call = (time.perf_counter() - t) / calls * 1e6
    steps_per_call = u.forecast_dt / u.control_dt
    return {"per_call_us": per_call, "per_step_us": per_call / steps_per_call}


def vec_throughput(env_id: str, forecaster: Any, n_envs: int, steps: int, seed: int) -> float:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    kwargs = {} if env_id == "CartPole-v1" else {"forecaster": forecaster}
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


STAND_IN_LSTM = {"dt": 0.5, "window": 40, "horizon": 20, "hidden": 64, "layers": 1, "chunk": 4,
                 "scale_window": True, "skip": True}  # fmt: skip
"""Architecture of the landing LSTM (scripts/train_forecaster.py defaults)."""


def stand_in_lstm(seed: int) -> Any:
    """The LSTM runtime with random weights of the landing architecture: its cost
    does not depend on the weight values."""
    from predictors.lstm import LSTMForecaster, _expected_shapes, check_config

    rng = np.random.default_rng(seed)
    shapes = _expected_shapes(check_config(STAND_IN_LSTM))
    arrays = {k: 0.1 * rng.standard_normal(s) for k, s in shapes.items()}
    arrays["std"] = np.ones(3)
    return LSTMForecaster(arrays, STAND_IN_LSTM)


def resolve_forecaster(name: str, seed: int) -> tuple[Any, str, str]:
    """(forecaster for gym.make, its label, a note when it had to be replaced)."""
    from predictors import load_forecaster

    try:
        load_forecaster(name)
        return name, name, ""
    except FileNotFoundError as err:
        if name != "lstm":
            raise
        note = f"shipped LSTM weights missing ({err}); timed the LSTM runtime with random weights"
        return stand_in_lstm(seed), "lstm (stand-in weights)", note


def main(args: Args) -> dict[str, Any]:
    load = os.getloadavg()[0]
    fc, fc_label, note = resolve_forecaster(args.forecaster, args.seed)
    env = make(args.env_id, fc)
    res: dict[str, Any] = {
        "env_id": args.env_id,
        "forecaster": fc_label,
        "note": note,
        "control_hz": env.unwrapped.control_hz,
        "physics_substeps": env.unwrapped.substeps,
        "steps_per_s": step_rate(env, args.steps, args.seed),
        "reset_ms": reset_ms(env, args.resets, args.seed),
        "forecaster_cost": forecaster_cost_us(env),
    }
    env.close()
    bare = make(args.env_id, None)
    res["steps_per_s_no_forecaster"] = step_rate(bare, args.steps, args.seed)
    bare.close()
    res["subproc_steps_per_s"] = {
        str(n): vec_throughput(args.env_id, fc, n, args.vec_steps, args.seed) for n in args.vec_envs
    }
    res["subproc_cartpole_steps_per_s"] = vec_throughput("CartPole-v1", None, 1, args.vec_steps, 0)
    res["machine"] = {
        "load_average": load,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "package": ship_landing_env.__version__,
    }
    write(res, args)
    return res


def markdown(res: dict[str, Any]) -> str:
    fc = res["forecaster_cost"]
    rows = [
        (
            "Single-process step rate (median / best block)",
            f"{res['steps_per_s']['median']:,.0f} / {res['steps_per_s']['best']:,.0f} steps/s",
            "≥ 6,000",
        ),
        (
            "… same, forecaster=None",
            f"{res['steps_per_s_no_forecaster']['median']:,.0f} / "
            f"{res['steps_per_s_no_forecaster']['best']:,.0f} steps/s",
            "",
        ),
        ("Reset", f"{res['reset_ms']:.2f} ms", "≤ 5 ms"),
        (
            f"Forecaster `{res['forecaster']}` per env step (amortised)",
            f"{fc['per_step_us']:.1f} µs ({fc['per_call_us']:.0f} µs per forecast)",
            "≤ 20 µs",
        ),
    ]
    rows += [
        (f"SubprocVecEnv, {n} env{'s' if n != '1' else ''}", f"{v:,.0f} steps/s", "")
        for n, v in res["subproc_steps_per_s"].items()
    ]
    rows.append(
        (
            "CartPole-v1, 1 env in SubprocVecEnv (IPC floor)",
            f"{res['subproc_cartpole_steps_per_s']:,.0f} steps/s",
            "",
        )
    )
    lines = [
        f"`{res['env_id']}`, forecaster `{res['forecaster']}`, {res['control_hz']} Hz control, "
        f"{res['physics_substeps']} physics substeps at 240 Hz, no rendering; "
        f"{res['machine']['cpus']} CPU cores, Python {res['machine']['python']}, "
        f"load average {res['machine']['load_average']:.1f} at the start (a shared machine).",
        "",
        "| Measure | Result | Target |",
        "|---|---|---|",
        *[f"| {a} | {b} | {c} |" for a, b, c in rows],
        "",
        "Command: `python scripts/benchmark.py` (writes `docs/benchmark.json` and this file).",
        "For comparison, issue 4 reports on the same machine PyFlyt 0.29 `QuadX-Hover-v4` at "
        "about 1,100–1,300 steps/s (45 ms reset) and gym-pybullet-drones `HoverAviary` at about "
        "5,200 steps/s (21 ms reset); those figures are quoted, not re-measured by this script.",
    ]
    if res["note"]:
        lines += ["", f"Note: {res['note']}."]
    return "\n".join(lines) + "\n"


def write(res: dict[str, Any], args: Args) -> None:
    args.out_json.parent.mkdir(parents=True, exist_ok=True)
    args.out_json.write_text(json.dumps(res, indent=2) + "\n")
    args.out_md.write_text(markdown(res))


def parse_args(argv: list[str] | None = None) -> Args:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Args):
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]
        if isinstance(default, tuple):
            p.add_argument(f"--{f.name.replace('_', '-')}", type=int, nargs="+", default=default)
        else:
            p.add_argument(f"--{f.name.replace('_', '-')}", type=type(default), default=default)
    ns = p.parse_args(argv)
    kw = vars(ns)
    kw["vec_envs"] = tuple(kw["vec_envs"])
    return Args(**kw)


if __name__ == "__main__":
    out = main(parse_args())
    print(markdown(out))
