"""Speed of the ShipLanding environments: step rate, reset time, forecaster cost,
throughput of 1, 2 and 4 environments in subprocesses, a side-by-side comparison
with PyFlyt and gym-pybullet-drones, and where one step's time goes.

Run from the repository root: ``python -m scripts.benchmark`` (writes
``results/benchmark.json`` and ``docs/benchmark.md``); ``--help`` lists the options.
With ``--reference-python`` / ``--gpd-python`` (interpreters of the peers' venvs,
see ``scripts/reference_benchmark.py``) the comparison times each env in its own
worker process with one BLAS thread, zero actions, in interleaved rounds, so that
the load of a shared machine falls on every env alike.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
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
from scripts.reference_benchmark import PREFIX, step_rate, timed_steps, zero_action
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
    profile_parts: tuple[str, ...] = (
        "ShipLanding/LandingIrregular-v1",
        "ShipLanding/LandingIrregular-v2",
    )
    """Ids whose zero-action step is split into its parts (physics, controller, sensing, ...)."""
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


BLAS_ENV: dict[str, str] = {
    k: "1"
    for k in (
        "OMP_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "MKL_NUM_THREADS",
        "NUMEXPR_NUM_THREADS",
        "VECLIB_MAXIMUM_THREADS",
    )
}
"""One BLAS / OpenMP thread in every worker process of the comparison."""

TARGET_ID = "ShipLanding/LandingIrregular-v2"
"""The id the speed targets are set for (every part on)."""
TARGET_RATIOS: dict[str, float] = {"pyflyt": 5.0, "gpd": 1.5}
"""Step rate targets of ``TARGET_ID`` over each peer's (medians)."""
TARGET_RESET_MS = 5.0
"""Reset time target of our ids."""
PEER_NAMES: dict[str, str] = {"pyflyt": "PyFlyt", "gpd": "gym-pybullet-drones"}


class WorkerError(RuntimeError):
    """A comparison worker that could not build its env or stopped answering."""


class Worker:
    """One env in its own interpreter (``python -m scripts.reference_benchmark
    --serve``, one BLAS thread), timed on request; ``info`` describes its env."""

    def __init__(self, python: str, suite: str, env_id: str, control_hz: int, seed: int) -> None:
        cmd = [python, "-m", "scripts.reference_benchmark", "--serve", "--suite", suite]
        cmd += ["--control-hz", str(control_hz), "--seed", str(seed)]
        if env_id:
            cmd += ["--env-id", env_id]
        self.label = env_id or suite
        self._stderr = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(
            cmd, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            text=True, env={**os.environ, **BLAS_ENV},
        )  # fmt: skip
        self.info = self._read()

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:  # skip what the simulators print themselves
            if PREFIX in line:
                out: dict[str, Any] = json.loads(line.split(PREFIX, 1)[1])
                if "error" in out:
                    self.close()
                    raise WorkerError(f"{self.label}: {out['error']}")
                return out
        self.proc.wait(timeout=60)
        self._stderr.seek(0)
        tail = self._stderr.read()[-1500:].strip()
        self.close()
        raise WorkerError(
            f"{self.label}: the worker exited with code {self.proc.returncode}: {tail}"
        )

    def ask(self, op: str, n: int) -> dict[str, Any]:
        """Time ``n`` steps (``op="steps"``) or resets (``op="resets"``)."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps({"op": op, "n": n}) + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        """Close the worker's stdin (it then exits) and wait for it."""
        if self.proc.poll() is None:
            try:
                self.proc.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.communicate()
        elif self.proc.stdin is not None and not self.proc.stdin.closed:
            self.proc.stdin.close()
        if self.proc.stdout is not None and not self.proc.stdout.closed:
            self.proc.stdout.close()
        self._stderr.close()


def round_spread(values: list[float]) -> dict[str, Any]:
    """Median, min and max of per-round values (``best`` = max, as the headline's)."""
    return {
        "median": float(np.median(values)),
        "best": float(np.max(values)),
        "min": float(np.min(values)),
        "max": float(np.max(values)),
        "rounds": [float(v) for v in values],
    }


def round_order(keys: list[str], r: int) -> list[str]:
    """The order of round ``r``: ``keys`` rotated left by ``r``, so each env leads
    once every ``len(keys)`` rounds (a slow start of the machine's other load
    falls on each in turn)."""
    if not keys:
        return []
    k = r % len(keys)
    return keys[k:] + keys[:k]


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
    workers: dict[str, Worker] = {}
    rates: dict[str, list[float]] = {}
    resets_ms: dict[str, list[float]] = {}
    ends: dict[str, int] = {}
    try:
        for key, python, suite, env_id in entries:
            try:
                workers[key] = Worker(python, suite, env_id, hz, args.seed)
            except WorkerError as exc:
                skipped[key] = str(exc)
        for k in skipped:
            print(f"comparison: skipping {k}: {skipped[k]}", file=sys.stderr)
        keys = list(workers)
        for k in keys:
            rates[k], resets_ms[k], ends[k] = [], [], 0
        for r in range(rounds):
            for k in round_order(keys, r):
                out = workers[k].ask("steps", steps)
                rates[k].append(out["steps_per_s"])
                ends[k] += int(out["episode_ends"])
                resets_ms[k].append(workers[k].ask("resets", resets)["reset_ms"])
                print(
                    f"comparison round {r + 1}/{rounds}: {k}: {rates[k][-1]:,.0f} steps/s, "
                    f"reset {resets_ms[k][-1]:.2f} ms",
                    file=sys.stderr,
                )
    finally:
        for w in workers.values():
            w.close()
    figures = {
        k: {
            **workers[k].info,
            "steps_per_s": round_spread(rates[k]),
            "reset_ms": float(np.median(resets_ms[k])),
            "episode_ends": ends[k],
        }
        for k in workers
    }
    peers = {k: figures.pop(k) for k in PEER_NAMES if k in figures}
    ratios = {
        env_id: {p: f["steps_per_s"]["median"] / peers[p]["steps_per_s"]["median"] for p in peers}
        for env_id, f in figures.items()
        if peers
    }
    comparison = {
        "actions": "zero",
        "rounds": rounds,
        "steps_per_round": steps,
        "resets_per_round": resets,
        "blas_threads": 1,
        "peer_control_hz": hz,
        "ours": figures,
        "ratios": ratios,
        "targets": {"env_id": TARGET_ID, "ratios": TARGET_RATIOS, "reset_ms": TARGET_RESET_MS},
        "skipped": skipped,
    }
    return comparison, peers


PARTS: tuple[tuple[str, str, str], ...] = (
    ("physics", "world", "step"),
    ("controller", "", "_controller_command"),
    ("sensing", "", "_sense"),
    ("forecaster", "observer", "_forecast"),
    ("air force", "", "_air_force"),
    ("deck", "", "_move_deck"),
    ("deck", "", "_deck_poses"),
    ("observation", "", "_observe"),
)
"""``(part, owner, method)``: the bound methods timed by ``profile_parts``; owner ""
is the unwrapped env, else the env's attribute of that name (``world.step`` is
``World.step``, ``observer._forecast`` the forecaster's call inside ``_sense``)."""

PART_LABELS: dict[str, str] = {
    "physics": "physics (`World.step`)",
    "controller": "controller (`_controller_command`)",
    "sensing": "sensing (`_sense`, less the forecaster)",
    "forecaster": "forecaster (`DeckObserver._forecast`, called by `_sense`)",
    "air force": "air force (`_air_force`)",
    "deck": "deck (`_move_deck`, `_deck_poses`)",
    "observation": "observation (`_observe`)",
    "rest": "rest of `step` (wrappers, truth, reward, episode end)",
}


class PartTimer:
    """Exclusive wall time of wrapped bound methods: a call's time less that of the
    wrapped calls it makes (so nested parts are not counted twice)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.on = True
        self._inner: list[float] = []

    def wrap(self, owner: Any, name: str, part: str) -> bool:
        """Replace ``owner.name`` by a timed call to it (on the instance); False
        when ``owner`` has no such method."""
        method = getattr(owner, name, None)
        if not callable(method):
            return False
        self.seconds.setdefault(part, 0.0)
        self.calls.setdefault(part, 0)
        inner, clock = self._inner, time.perf_counter

        def timed(*a: Any, **kw: Any) -> Any:
            inner.append(0.0)
            t = clock()
            try:
                return method(*a, **kw)
            finally:
                dt = clock() - t
                nested = inner.pop()
                if inner:
                    inner[-1] += dt
                if self.on:
                    self.seconds[part] += dt - nested
                    self.calls[part] += 1

        setattr(owner, name, timed)
        return True


def profile_parts(env_id: str, steps: int, seed: int) -> dict[str, Any]:
    """Where one zero-action step of ``env_id`` goes: the exclusive time of each
    of :data:`PARTS` in µs per step, and the rest of ``env.step``. The methods of
    the unwrapped env are wrapped on the instance (the env code is unchanged); the
    plain step time is measured first, without the wrappers, on the same env."""
    steps = check_integer("profile_steps", steps, 1)
    env = gym.make(env_id)
    u = env.unwrapped
    action = [zero_action(env.action_space)]
    env.reset(seed=seed)
    timed_steps(env, action, 500)
    plain = timed_steps(env, action, steps)[0]
    timer = PartTimer()
    for part, owner, name in PARTS:
        timer.wrap(getattr(u, owner) if owner else u, name, part)
    reset: Callable[..., Any] = env.reset
    total, t_step = 0.0, time.perf_counter
    for _ in range(steps):
        t = t_step()
        _, _, term, trunc, _ = env.step(action[0])
        total += t_step() - t
        if term or trunc:
            timer.on = False
            reset()
            timer.on = True
    env.close()
    per_step = {k: v / steps * 1e6 for k, v in timer.seconds.items()}
    step_us = total / steps * 1e6
    per_step["rest"] = step_us - sum(per_step.values())
    return {
        "steps": steps,
        "step_us": step_us,
        "step_us_unwrapped": 1e6 / plain,
        "parts_us": per_step,
        "calls_per_step": {k: v / steps for k, v in timer.calls.items()},
    }


def profile_all(env_ids: tuple[str, ...], steps: int, seed: int) -> dict[str, Any]:
    """``profile_parts`` of each id that can be built; the others are skipped with a note."""
    out: dict[str, Any] = {}
    for env_id in env_ids:
        try:
            out[env_id] = profile_parts(env_id, steps, seed)
        except Exception as exc:  # an id being built elsewhere: note it and go on
            print(f"profile-parts: skipping {env_id}: {type(exc).__name__}: {exc}", file=sys.stderr)
    return out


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
    for env_id, ex in res.get("extra", {}).items():
        rows.append(
            (
                f"`{env_id}` step rate (median / best block), reset",
                f"{ex['steps_per_s']['median']:,.0f} / {ex['steps_per_s']['best']:,.0f} steps/s, "
                f"{ex['reset_ms']:.2f} ms",
                "",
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
    rows += comparison_rows(res)
    lines = [
        f"`{res['env_id']}`, forecaster `{res['forecaster']}`"
        f"{' with forecast_spread=True' if res.get('forecast_spread') else ''}, "
        f"{res['control_hz']} Hz control, "
        f"{res['physics_substeps']} physics substeps at 240 Hz, no rendering; "
        f"{res['machine']['cpus']} CPU cores, Python {res['machine']['python']}, "
        f"load average {res['machine']['load_average']:.1f} at the start"
        + (
            f", {res['machine']['load_average_end']:.1f} at the end"
            if "load_average_end" in res["machine"]
            else ""
        )
        + " (a shared machine).",
        "",
        "| Measure | Result | Target |",
        "|---|---|---|",
        *[f"| {a} | {b} | {c} |" for a, b, c in rows],
        "",
        *comparison_notes(res),
        *parts_table(res.get("profile_parts") or {}),
        _command_line(res.get("command")),
    ]
    return "\n".join(lines) + "\n"


def _rate(f: dict[str, Any], reset_digits: int) -> str:
    r = f["steps_per_s"]
    return (
        f"{r['median']:,.0f} ({r['min']:,.0f}–{r['max']:,.0f}) steps/s, "
        f"reset {f['reset_ms']:.{reset_digits}f} ms"
    )


def comparison_rows(res: dict[str, Any]) -> list[tuple[str, str, str]]:
    """The comparison's rows: our ids, the peers, and our medians over theirs."""
    comp = res.get("comparison")
    if not comp:
        return []
    n = comp["rounds"]
    rows = [
        (
            f"`{env_id}`, zero actions, {n} interleaved rounds: median (min–max), reset",
            _rate(f, 2),
            f"reset ≤ {TARGET_RESET_MS:g} ms",
        )
        for env_id, f in comp["ours"].items()
    ]
    peers = {k: res[key] for k, key in (("pyflyt", "reference"), ("gpd", "reference_gpd"))}
    peers = {k: v for k, v in peers.items() if v}
    for f in peers.values():
        rows.append(
            (
                f"{f['package']} `{f['env_id']}` ({f['control_hz']} Hz control), same rounds",
                _rate(f, 1),
                "",
            )
        )
    if peers:
        names = " / ".join(PEER_NAMES[k] for k in peers)
        for env_id, ratio in comp["ratios"].items():
            target = ""
            if env_id == TARGET_ID:
                target = " / ".join(f"≥ {TARGET_RATIOS[k]:g}×" for k in peers)
            rows.append(
                (
                    f"`{env_id}` over {names} (medians)",
                    " / ".join(f"{ratio[k]:.1f}×" for k in peers),
                    target,
                )
            )
    return rows


def comparison_notes(res: dict[str, Any]) -> list[str]:
    """How the comparison was timed, and what it skipped (a paragraph, or nothing)."""
    comp = res.get("comparison")
    if not comp:
        return []
    text = (
        f"Comparison: each env in its own worker process with one BLAS thread "
        f"(`OMP_NUM_THREADS=1` and the like), built by `gym.make` with its registered "
        f"defaults, zero actions, {comp['rounds']} rounds of {comp['steps_per_round']:,} "
        f"timed steps and {comp['resets_per_round']} reset(s) per env, the order rotated "
        "by one env per round; episode ends reset off the clock. "
    )
    hz = comp.get("peer_control_hz")
    if hz and (res.get("reference") or res.get("reference_gpd")):
        text += f"The peers step at {hz} Hz on 240 Hz physics, as ours. "
    py = res.get("reference")
    if py:
        text += (
            f"PyFlyt's zero action is zero thrust: its quad falls, "
            f"{py['episode_ends']} episode ends in its timed steps. "
        )
    out = [text.rstrip()]
    if comp["skipped"]:
        out.append("Not timed: " + "; ".join(f"`{k}` ({v})" for k, v in comp["skipped"].items()))
    return [*out, ""]


def parts_table(profiles: dict[str, Any]) -> list[str]:
    """Per-part breakdown of one step of each profiled id (µs and share)."""
    if not profiles:
        return []
    ids = list(profiles)
    parts = [p for p in PART_LABELS if any(p in profiles[i]["parts_us"] for i in ids)]
    steps = ", ".join(f"{profiles[i]['steps']:,}" for i in ids)
    head = (
        f"Where one zero-action step goes (`--profile-parts`, {steps} steps): the exclusive "
        "time of each method, wrapped with a timer on the unwrapped env's instance (a "
        "method's time less that of the wrapped methods it calls); the last row is the "
        "whole `env.step` with the timers, and in brackets without them (measured first)."
    )
    lines = [
        head,
        "",
        "| Part | " + " | ".join(f"`{i}` µs/step (share)" for i in ids) + " |",
        "|---|" + "---|" * len(ids),
    ]
    for p in parts:
        cells = []
        for i in ids:
            pr = profiles[i]
            us = pr["parts_us"].get(p)
            cells.append("" if us is None else f"{us:.1f} ({us / pr['step_us']:.0%})")
        lines.append(f"| {PART_LABELS[p]} | " + " | ".join(cells) + " |")
    total = " | ".join(
        f"{profiles[i]['step_us']:.1f} ({profiles[i]['step_us_unwrapped']:.1f})" for i in ids
    )
    lines += [f"| whole step (without the timers) | {total} |", ""]
    return lines


HEADLINE_COMMAND = (
    "python -m scripts.benchmark --reference-python /tmp/pyflyt-venv/bin/python "
    "--gpd-python /tmp/gpd-venv/bin/python"
)
"""The command of the README's headline table (``docs/benchmark.md``)."""


def _command_line(command: str | None) -> str:
    """The Markdown's last line: the command that made it (the headline one by default)."""
    if command is None or command == HEADLINE_COMMAND:
        return (
            f"Command: `{HEADLINE_COMMAND}` (writes `results/benchmark.json` and this file; the "
            "PyFlyt and gym-pybullet-drones rows need those venvs, see "
            "`scripts/reference_benchmark.py`)."
        )
    return f"Command: `{command}`."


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
