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
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

__all__ = ["SeaCurriculum", "StartCurriculum", "curriculum_scale"]


def curriculum_scale(steps: int, start_scale: float, ramp_steps: int, hold_steps: int = 0) -> float:
    """The amplitude scale after ``steps`` agent steps (1 once the ramp is over)."""
    if not 0.0 < start_scale <= 1.0:
        raise ValueError(f"start_scale: must be in (0, 1], got {start_scale!r}")
    if ramp_steps < 0 or hold_steps < 0:
        raise ValueError(f"ramp_steps, hold_steps: must be ≥ 0, got {ramp_steps!r}, {hold_steps!r}")
    if steps < hold_steps:
        return float(start_scale)
    if ramp_steps == 0:
        return 1.0
    frac = min((steps - hold_steps) / ramp_steps, 1.0)
    return float(start_scale + (1.0 - start_scale) * frac)


class SeaCurriculum(gym.Wrapper):
    """Scale the sine seas' amplitudes by a schedule over this env's agent steps."""

    def __init__(
        self, env: gym.Env, start_scale: float, ramp_steps: int, hold_steps: int = 0
    ) -> None:
        super().__init__(env)
        source = getattr(env.unwrapped, "sea_source", None)
        if source is None or not source.random or source.name == "irregular":
            name = getattr(source, "name", None)
            raise ValueError(
                f"SeaCurriculum: needs a random sine sea (sea='sea_state_5'), got {name!r}"
            )
        curriculum_scale(0, start_scale, ramp_steps, hold_steps)  # checks the arguments
        self._source: Any = source
        self.start_scale, self.ramp_steps, self.hold_steps = start_scale, ramp_steps, hold_steps
        self.agent_steps = 0
        self.scale = float(start_scale)

    def reset(self, **kwargs: Any) -> Any:
        self.scale = curriculum_scale(
            self.agent_steps, self.start_scale, self.ramp_steps, self.hold_steps
        )
        options = self._source.options
        if self.scale < 1.0:
            options["amplitude_scale"] = self.scale
        else:
            options.pop("amplitude_scale", None)
        obs, info = self.env.reset(**kwargs)
        return obs, {**info, "amplitude_scale": self.scale}

    def step(self, action: Any) -> Any:
        self.agent_steps += 1
        return self.env.step(action)


class StartCurriculum(gym.Wrapper):
    """Start a Landing id's episodes nearer the pad by a schedule over this env's
    agent steps (the reset option ``start_scale``; ``start_scale`` may be 0)."""

    def __init__(
        self, env: gym.Env, start_scale: float, ramp_steps: int, hold_steps: int = 0
    ) -> None:
        super().__init__(env)
        from ship_landing_env.envs.landing import LandingEnv

        if not isinstance(env.unwrapped, LandingEnv):
            raise ValueError("StartCurriculum: wraps the Landing ids only")
        if not 0.0 <= start_scale <= 1.0:
            raise ValueError(f"start_scale: must be in [0, 1], got {start_scale!r}")
        # the schedule's checks (its start must be > 0; the ramp is linear either way)
        curriculum_scale(0, max(start_scale, 1e-9), ramp_steps, hold_steps)
        self.start_scale, self.ramp_steps, self.hold_steps = start_scale, ramp_steps, hold_steps
        self.agent_steps = 0
        self.scale = float(start_scale)

    def reset(self, **kwargs: Any) -> Any:
        s = curriculum_scale(
            self.agent_steps, max(self.start_scale, 1e-9), self.ramp_steps, self.hold_steps
        )
        self.scale = 0.0 if s <= 1e-9 else s
        options = {**(kwargs.pop("options", None) or {}), "start_scale": self.scale}
        obs, info = self.env.reset(**kwargs, options=options)
        return obs, {**info, "start_scale": self.scale}

    def step(self, action: Any) -> Any:
        self.agent_steps += 1
        return self.env.step(action)
