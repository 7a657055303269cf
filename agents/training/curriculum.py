"""A sea-state curriculum for training: calm versions of the seas first.

:class:`SeaCurriculum` wraps a training env of the sine family (``sea=
"sea_state_5"``, the ``Landing``/``Timing`` ids) and, at every reset, sets the
deck model's ``amplitude_scale`` (:func:`ship_landing_env.deck.deck_model`) from
a schedule over the agent steps this env has taken: ``start_scale`` for
``hold_steps``, then a linear ramp to 1 over ``ramp_steps``, then the env's own
seas. The periods and phases of every sea are the unscaled draw's, so the seeds
pick the same seas at every stage; only their height changes.

It is a training aid for agents that learn from scratch: on a calm deck almost
every soft, level, centred touchdown is inside a rest period, so an agent first
meets the success bonus often enough to learn a clean landing, and timing
starts to matter only as the seas grow. Evaluations (the learning curves, the
README tables) always fly the env's own seas.

:class:`StartCurriculum` is the same schedule over the start state (a reverse
curriculum, after Florensa et al. 2017): at every reset it passes the Landing
ids' ``options={"start_scale": s}``, so the first episodes start centred a few
metres above the pad (only the touchdown is left to learn) and later ones from
the env's own 8–12 m approach.

Both take ``gate`` (default 0: a fixed schedule): the schedule's clock then runs
only while at least that fraction of this env's last ``gate_window`` training
episodes succeeded, so the task grows harder only as fast as the agent keeps
landing (a success-gated curriculum).
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym

from ship_landing_env.deck import random_seas
from ship_landing_env.validation import check_integer, check_number, join_or

__all__ = ["SeaCurriculum", "StartCurriculum", "curriculum_scale"]


def curriculum_scale(steps: int, start_scale: float, ramp_steps: int, hold_steps: int = 0) -> float:
    """The scale after ``steps`` agent steps (1 once the ramp is over); ``start_scale``
    in [0, 1]."""
    check_number("start_scale", start_scale, 0.0, 1.0)
    if ramp_steps < 0 or hold_steps < 0:
        raise ValueError(f"ramp_steps, hold_steps: must be ≥ 0, got {ramp_steps!r}, {hold_steps!r}")
    if steps < hold_steps:
        return float(start_scale)
    if ramp_steps == 0:
        return 1.0
    frac = min((steps - hold_steps) / ramp_steps, 1.0)
    return float(start_scale + (1.0 - start_scale) * frac)


class _Scheduled(gym.Wrapper):
    """A scale set at every reset from a schedule over this env's (gated) agent steps."""

    def __init__(
        self,
        env: gym.Env,
        start_scale: float,
        ramp_steps: int,
        hold_steps: int = 0,
        gate: float = 0.0,
        gate_window: int = 20,
    ) -> None:
        super().__init__(env)
        curriculum_scale(0, start_scale, ramp_steps, hold_steps)  # checks the arguments
        self.start_scale, self.ramp_steps, self.hold_steps = start_scale, ramp_steps, hold_steps
        self.gate = check_number("gate", gate, 0.0, 1.0)
        window = check_integer("gate_window", gate_window, 1, 10_000)
        self._recent: deque[bool] = deque(maxlen=window)
        self.agent_steps = 0
        """Steps of the schedule's clock (all agent steps without a gate)."""
        self.scale = float(start_scale)

    def _open(self) -> bool:
        """Whether the schedule's clock runs (the gate is met)."""
        if self.gate <= 0.0:
            return True
        full = len(self._recent) == self._recent.maxlen
        return full and sum(self._recent) >= self.gate * len(self._recent)

    def _next_scale(self) -> float:
        self.scale = curriculum_scale(
            self.agent_steps, self.start_scale, self.ramp_steps, self.hold_steps
        )
        return self.scale

    def step(self, action: Any) -> Any:
        if self._open():
            self.agent_steps += 1
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            self._recent.append(bool(info.get("is_success", False)))
        return obs, reward, terminated, truncated, info


class SeaCurriculum(_Scheduled):
    """Scale the random seas' amplitudes by a schedule over this env's agent steps."""

    def __init__(self, env: gym.Env, start_scale: float, ramp_steps: int, hold_steps: int = 0,
                 gate: float = 0.0, gate_window: int = 20) -> None:  # fmt: skip
        source = getattr(env.unwrapped, "sea_source", None)
        if source is None or not source.random:
            name = getattr(source, "name", None)
            drawn = join_or([repr(n) for n in random_seas()])
            raise ValueError(f"SeaCurriculum: needs a random sea (sea={drawn}), got {name!r}")
        check_number("start_scale", start_scale, 0.0, 1.0, lo_open=True)
        super().__init__(env, start_scale, ramp_steps, hold_steps, gate, gate_window)
        self._source: Any = source

    def reset(self, **kwargs: Any) -> Any:
        scale = self._next_scale()
        options = self._source.options
        if scale < 1.0:
            options["amplitude_scale"] = scale
        else:
            options.pop("amplitude_scale", None)
        obs, info = self.env.reset(**kwargs)
        return obs, {**info, "amplitude_scale": scale}


class StartCurriculum(_Scheduled):
    """Start a Landing id's episodes nearer the pad by a schedule over this env's
    agent steps (the reset option ``start_scale``; ``start_scale`` may be 0)."""

    def __init__(self, env: gym.Env, start_scale: float, ramp_steps: int, hold_steps: int = 0,
                 gate: float = 0.0, gate_window: int = 20) -> None:  # fmt: skip
        from ship_landing_env.envs.landing import LandingEnv

        if not isinstance(env.unwrapped, LandingEnv):
            raise ValueError("StartCurriculum: wraps the Landing ids only")
        super().__init__(env, start_scale, ramp_steps, hold_steps, gate, gate_window)

    def reset(self, **kwargs: Any) -> Any:
        scale = self._next_scale()
        options = {**(kwargs.pop("options", None) or {}), "start_scale": scale}
        obs, info = self.env.reset(**kwargs, options=options)
        return obs, {**info, "start_scale": scale}
