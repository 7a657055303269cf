"""How fast a step could be if the env's Python layer cost nothing: the floor that the
physics engine and the sea set under a step of an id.

Steps ``--env-id`` (default the speed issue's ``LandingIrregular-v2``, every part on)
with zero actions for ``--steps`` steps (fewer if an episode ends first), recording
every PyBullet call the steps make (the function and its arguments). It then restores
the world to its state before the first step (PyBullet's ``saveState`` and
``restoreState``) and replays the calls in order, timing only the replay: the engine's
own time for those steps, with nothing between the calls but the replay loop (about
0.1 µs a call, so the floor is if anything high). The replay must end where the env
ended (the UAV's pose compared bit for bit), else the script fails. The sea's part is
timed in the env: the deck kinematics' exact node per control step, one
matrix-vector product over the sea's components (``ShipKinematics._node_array``; the
sine seas have none).

Printed and written (``--json-out``): µs per step of the plain env step, of the
engine's replay and of the sea's node; the steps per second with everything else free;
and, given a peer's rate (``--peer-steps-per-s``, e.g. gym-pybullet-drones' median of
``scripts/benchmark.py``), the best ratio over the peer that a faster Python layer alone
could reach.

Run: ``python -m scripts.studies.step_floor`` (seconds).
"""

from __future__ import annotations

import os

for _k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_k, "1")

import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium as gym  # noqa: E402
import tyro  # noqa: E402

import ship_landing_env  # noqa: E402, F401
from agents.evaluation.provenance import provenance  # noqa: E402
from agents.jsontext import json_text, write_text_replacing  # noqa: E402
from predictors._validation import check_integer, check_number  # noqa: E402
from scripts._benchmark_compare import TARGET_ID  # noqa: E402
from scripts._benchmark_profile import ENGINE_CALLS  # noqa: E402
from scripts.reference_benchmark import timed_steps, zero_action  # noqa: E402
from ship_landing_env.sim.quiet import silenced_fds  # noqa: E402

with silenced_fds():
    import pybullet as pb  # noqa: E402

Call = tuple[Callable[..., Any], tuple[Any, ...], dict[str, Any]]


@dataclass
class Args:
    """The floor of a step: the physics engine's replayed calls and the sea's node."""

    env_id: str = TARGET_ID
    """Environment id (registered defaults)."""
    steps: int = 2000
    """Zero-action steps recorded and replayed (after 300 untimed ones)."""
    seed: int = 0
    """Reset seed."""
    repeats: int = 5
    """Replays timed; the fastest is kept (the engine's uncontended time)."""
    peer_steps_per_s: float = 0.0
    """A peer's step rate to compare the floor with (0: none)."""
    json_out: Path | None = None
    """Optional JSON file for the figures."""


def _record(env: gym.Env, action: Any, steps: int) -> tuple[list[list[Call]], int]:
    """The PyBullet calls of each of up to ``steps`` env steps (the module's functions
    wrapped for the duration), stopping at the first episode end."""
    calls: list[Call] = []
    originals = {name: getattr(pb, name) for name in ENGINE_CALLS}

    def recorder(fn: Callable[..., Any]) -> Callable[..., Any]:
        def call(*a: Any, **kw: Any) -> Any:
            calls.append((fn, a, kw))
            return fn(*a, **kw)

        return call

    per_step: list[list[Call]] = []
    try:
        for name, fn in originals.items():
            setattr(pb, name, recorder(fn))
        for _ in range(steps):
            start = len(calls)
            _, _, term, trunc, _ = env.step(action)
            per_step.append(calls[start:])
            if term or trunc:
                break
    finally:
        for name, fn in originals.items():
            setattr(pb, name, fn)
    return per_step, len(per_step)


def _replay(per_step: list[list[Call]]) -> float:
    """Seconds to make the recorded calls again, in order."""
    t = time.perf_counter()
    for step_calls in per_step:
        for fn, a, kw in step_calls:
            fn(*a, **kw)
    return time.perf_counter() - t


def main(args: Args) -> dict[str, Any]:
    steps = check_integer("steps", args.steps, 1, 10**6)
    repeats = check_integer("repeats", args.repeats, 1, 100)
    peer = check_number("peer_steps_per_s", args.peer_steps_per_s, 0.0, 1e7)
    if args.env_id not in gym.registry:
        raise ValueError(f"env_id: {args.env_id!r} is not registered")
    env = gym.make(args.env_id)
    u: Any = env.unwrapped
    action = zero_action(env.action_space)
    env.reset(seed=args.seed)
    timed_steps(env, [action], 300)
    plain_rate = timed_steps(env, [action], steps)[0]
    env.reset(seed=args.seed)
    timed_steps(env, [action], 300)
    world = u.world
    cid = world.cid
    state = pb.saveState(physicsClientId=cid)
    node = getattr(u.kin, "_node_array", None)
    node_s = [0.0]
    if node is not None:  # the sea's exact node, timed on the instance

        def timed_node(n: int) -> Any:
            t = time.perf_counter()
            try:
                return node(n)
            finally:
                node_s[0] += time.perf_counter() - t

        u.kin._node_array = timed_node
    per_step, done = _record(env, action, steps)
    if node is not None:
        del u.kin._node_array
    end = pb.getBasePositionAndOrientation(world.uav, physicsClientId=cid)
    best = float("inf")
    for _ in range(repeats):
        pb.restoreState(stateId=state, physicsClientId=cid)
        best = min(best, _replay(per_step))
        replayed = pb.getBasePositionAndOrientation(world.uav, physicsClientId=cid)
        if replayed != end:
            raise RuntimeError(f"replay: the UAV ended at {replayed}, the env at {end}")
    env.close()
    engine_us = best / done * 1e6
    sea_us = node_s[0] / done * 1e6
    floor_rate = 1e6 / (engine_us + sea_us)
    res: dict[str, Any] = {
        "env_id": args.env_id,
        "steps": done,
        "seed": args.seed,
        "calls_per_step": sum(len(c) for c in per_step) / done,
        "step_us": 1e6 / plain_rate,
        "engine_us": engine_us,
        "sea_node_us": sea_us,
        "floor_steps_per_s": floor_rate,
        "python_share": 1.0 - (engine_us + sea_us) * plain_rate / 1e6,
        "peer_steps_per_s": peer or None,
        "floor_over_peer": floor_rate / peer if peer else None,
        "provenance": provenance(),
    }
    print(
        f"{args.env_id}, {done} zero-action steps: a step {res['step_us']:.0f} µs, of which "
        f"the engine's replayed calls ({res['calls_per_step']:.0f} a step) {engine_us:.1f} µs "
        f"and the sea's node {sea_us:.1f} µs; with the rest free: {floor_rate:,.0f} steps/s"
        + (f", {floor_rate / peer:.1f}× the peer's {peer:,.0f}" if peer else "")
    )
    if args.json_out is not None:
        write_text_replacing(args.json_out, json_text(res))
    return res


if __name__ == "__main__":
    main(tyro.cli(Args))
