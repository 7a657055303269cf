"""Where one step of a ShipLanding env goes (``scripts/benchmark.py
--profile-parts``): the exclusive wall time of each part of ``step`` (the physics
engine, the substep loop, controller, sensors, estimation, forecaster, wind,
aerodynamics, deck, observation, ...), timed by wrapping the unwrapped env's bound
methods on the instance and PyBullet's functions on its module for the duration, so
the env code is unchanged.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym

from predictors._validation import check_integer
from scripts.reference_benchmark import timed_steps, zero_action
from ship_landing_env.sim.quiet import silenced_fds

with silenced_fds():  # importing pybullet prints its build-time banner (fd 2)
    import pybullet as pb

__all__ = [
    "ENGINE_CALLS",
    "PARTS",
    "PART_LABELS",
    "PartTimer",
    "owner_of",
    "profile_all",
    "profile_parts",
]


PARTS: tuple[tuple[str, str, str], ...] = (
    ("physics", "world", "step"),
    ("controller", "", "_controller_command"),
    ("sensing", "", "_sense"),
    ("estimation", "sensing.nav_filter", "propagate"),
    ("estimation", "sensing.nav_filter", "update"),
    ("estimation", "sensing.nav_filter", "estimate"),
    ("estimation", "sensing.rel_filter", "update"),
    ("estimation", "sensing.rel_filter", "estimate"),
    ("estimation", "sensing.pad_filter", "update"),
    ("estimation", "sensing.pad_filter", "estimate"),
    ("forecaster", "observer", "_forecast"),
    ("air force", "", "_air_force"),
    ("wind", "wind", "velocity_at"),
    ("wind", "wind", "anemometer"),
    ("deck", "", "_move_deck"),
    ("deck", "", "_deck_poses"),
    ("observation", "", "_observe"),
    ("command", "", "_command"),
    ("truth", "", "_read_truth"),
    ("episode end", "", "_episode_end"),
    ("reward", "", "_shaped_terms"),
    ("reward", "", "_terminal_reward"),
)
"""``(part, owner, method)``: the bound methods timed by ``profile_parts``; owner ""
is the unwrapped env, else the env's attribute of that dotted name (``world.step``
is ``World.step``, ``observer._forecast`` the forecaster's call inside ``_sense``,
``sensing.nav_filter`` the v2 navigation filter); an id without the attribute has
no such part."""

ENGINE_CALLS: tuple[str, ...] = (
    "stepSimulation",
    "applyExternalForce",
    "applyExternalTorque",
    "resetBasePositionAndOrientation",
    "resetBaseVelocity",
    "getBasePositionAndOrientation",
    "getBaseVelocity",
    "getContactPoints",
)
"""The PyBullet functions a step calls, timed together as the "engine" part: the
physics engine's own time, wherever in the step the call is made (``World.step``'s
substeps, the deck's pose, the truth's read of the UAV state)."""

PART_LABELS: dict[str, str] = {
    "engine": "physics engine (the step's PyBullet calls, wherever made)",
    "physics": "physics substep loop (`World.step`, less its PyBullet calls)",
    "controller": "controller (`_controller_command`)",
    "sensing": "sensors (`_sense`, less the estimation and the forecaster)",
    "estimation": "estimation (the navigation and pad filters, called by `_sense`)",
    "forecaster": "forecaster (`DeckObserver._forecast`, called by `_sense`)",
    "air force": "aerodynamics (`_air_force`, less the wind)",
    "wind": "wind (`wind.velocity_at`, `wind.anemometer`)",
    "deck": "deck (`_move_deck`, `_deck_poses`)",
    "observation": "observation (`_observe`)",
    "command": "command (`_command`: the action checked and scaled)",
    "truth": "truth (`_read_truth`: the scene from the physics)",
    "episode end": "episode end (`_episode_end`: touchdown judge, gates, securing)",
    "reward": "reward (`_shaped_terms`, `_terminal_reward`)",
    "rest": "rest of `step` (Gymnasium's wrappers, the reward sum, the info dict)",
}


_MISSING = object()


class PartTimer:
    """Exclusive wall time of wrapped bound methods: a call's time less that of the
    wrapped calls it makes (so nested parts are not counted twice)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.on = True
        self._inner: list[float] = []
        self._replaced: list[tuple[Any, str, Any]] = []

    def wrap(self, owner: Any, name: str, part: str) -> bool:
        """Replace ``owner.name`` by a timed call to it (on ``owner``: an instance, a
        class or a module); False when ``owner`` has no such method."""
        method = getattr(owner, name, None)
        if not callable(method):
            return False
        self._replaced.append((owner, name, getattr(owner, "__dict__", {}).get(name, _MISSING)))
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

    def restore(self) -> None:
        """Undo every :meth:`wrap`, the last first: each owner gets back what it held
        (an instance its class's method again)."""
        while self._replaced:
            owner, name, prior = self._replaced.pop()
            if prior is _MISSING:
                delattr(owner, name)
            else:
                setattr(owner, name, prior)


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
        target = owner_of(u, owner)
        if target is not None:
            timer.wrap(target, name, part)
    for name in ENGINE_CALLS:  # the module's functions: World reads them at every call
        timer.wrap(pb, name, "engine")
    reset: Callable[..., Any] = env.reset
    total, t_step = 0.0, time.perf_counter
    try:
        for _ in range(steps):
            t = t_step()
            _, _, term, trunc, _ = env.step(action[0])
            total += t_step() - t
            if term or trunc:
                timer.on = False
                reset()
                timer.on = True
    finally:
        timer.restore()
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


def owner_of(obj: Any, dotted: str) -> Any:
    """``obj.a.b`` for ``dotted`` ``"a.b"`` (``obj`` for ""), or None where one is missing."""
    for name in dotted.split(".") if dotted else ():
        obj = getattr(obj, name, None)
        if obj is None:
            return None
    return obj


def profile_all(env_ids: tuple[str, ...], steps: int, seed: int) -> dict[str, Any]:
    """``profile_parts`` of each id that can be built; the others are skipped with a note."""
    out: dict[str, Any] = {}
    for env_id in env_ids:
        try:
            out[env_id] = profile_parts(env_id, steps, seed)
        except Exception as exc:  # an id being built elsewhere: note it and go on
            print(f"profile-parts: skipping {env_id}: {type(exc).__name__}: {exc}", file=sys.stderr)
    return out
