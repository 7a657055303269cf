"""Speed of the ShipLanding environments: step rate, reset time, forecaster cost,
and throughput of 1, 2 and 4 environments in subprocesses.

Run from the repository root: ``python -m scripts.benchmark`` (writes
``docs/benchmark.json`` and ``docs/benchmark.md``); ``--help`` lists the options.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import tyro

import ship_landing_env
from scripts.reference_benchmark import step_rate
from ship_landing_env.envs.base import ShipLandingBase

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
    """Python of a venv with PyFlyt 0.29 and tyro: times its QuadX-Hover-v4 the same way."""
    out_json: Path = ROOT / "docs" / "benchmark.json"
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


def reference(python: str, steps: int, resets: int) -> dict[str, Any] | None:
    """PyFlyt's QuadX-Hover-v4 timed by the same loop (``step_rate``), in its own
    interpreter (``scripts/reference_benchmark.py``); None when no interpreter is given."""
    if not python:
        return None
    cmd = [python, "-m", "scripts.reference_benchmark", "--steps", str(steps)]
    cmd += ["--resets", str(resets)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT).stdout
    return json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])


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
    res["reference"] = reference(args.reference_python, args.steps // 2, 50)
    res["machine"] = {
        "load_average": load,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "package": ship_landing_env.__version__,
    }
    write(res, args)
    print(markdown(res))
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
    ref = res.get("reference")
    for env_id, ex in res.get("extra", {}).items():
        ratio_txt = ""
        if ref:
            ratio_txt = (
                f", {ex['steps_per_s']['median'] / ref['steps_per_s']['median']:.1f}× PyFlyt"
            )
        rows.append(
            (
                f"`{env_id}` step rate (median / best block), reset",
                f"{ex['steps_per_s']['median']:,.0f} / {ex['steps_per_s']['best']:,.0f} steps/s, "
                f"{ex['reset_ms']:.2f} ms{ratio_txt}",
                "≥ 5× PyFlyt",
            )
        )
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
    if ref:
        ratio = res["steps_per_s"]["median"] / ref["steps_per_s"]["median"]
        rows.append(
            (
                f"{ref['package']} `{ref['env_id']}`, same timing (median / best block)",
                f"{ref['steps_per_s']['median']:,.0f} / {ref['steps_per_s']['best']:,.0f} steps/s, "
                f"reset {ref['reset_ms']:.1f} ms",
                "",
            )
        )
        rows.append(("Our step rate over PyFlyt's (medians)", f"{ratio:.1f}×", "≥ 5×"))
    lines = [
        f"`{res['env_id']}`, forecaster `{res['forecaster']}`"
        f"{' with forecast_spread=True' if res.get('forecast_spread') else ''}, "
        f"{res['control_hz']} Hz control, "
        f"{res['physics_substeps']} physics substeps at 240 Hz, no rendering; "
        f"{res['machine']['cpus']} CPU cores, Python {res['machine']['python']}, "
        f"load average {res['machine']['load_average']:.1f} at the start (a shared machine).",
        "",
        "| Measure | Result | Target |",
        "|---|---|---|",
        *[f"| {a} | {b} | {c} |" for a, b, c in rows],
        "",
        _command_line(res.get("command")),
    ]
    return "\n".join(lines) + "\n"


HEADLINE_COMMAND = "python -m scripts.benchmark --reference-python /tmp/pyflyt-venv/bin/python"
"""The command of the README's headline table (``docs/benchmark.md``)."""


def _command_line(command: str | None) -> str:
    """The Markdown's last line: the command that made it (the headline one by default)."""
    if command is None or command == HEADLINE_COMMAND:
        return (
            f"Command: `{HEADLINE_COMMAND}` (writes `docs/benchmark.json` and this file; the "
            "PyFlyt row needs that venv, see `scripts/reference_benchmark.py`)."
        )
    return f"Command: `{command}`."


def invoked_command() -> str | None:
    """``python -m scripts.benchmark ARGS`` when run from the command line, else None."""
    if Path(sys.argv[0]).stem != "benchmark":
        return None
    return " ".join(["python -m scripts.benchmark", *map(shlex.quote, sys.argv[1:])])


def write(res: dict[str, Any], args: Args) -> None:
    args.out_json.parent.mkdir(parents=True, exist_ok=True)
    args.out_json.write_text(json.dumps(res, indent=2) + "\n")
    args.out_md.write_text(markdown(res))


if __name__ == "__main__":
    main(tyro.cli(Args))
