"""What a task adds to the shared env machinery: the hooks a ShipLanding task
(:mod:`~ship_landing_env.envs.landing`, :mod:`~ship_landing_env.envs.timing`)
implements, called by :class:`~ship_landing_env.envs.base.ShipLandingBase`."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["TaskHooks"]


class TaskHooks:
    """The task's part of a reset, a step and the reward."""

    def _start_offset(self, rng: np.random.Generator) -> tuple[tuple[float, float, float], float]:
        raise NotImplementedError

    def _reset_task(self) -> None:
        """Reset task state (before the first observation)."""

    def _observe_task(self) -> None:
        """Write task entries after the forecast block."""

    def _command(self, action: Any) -> tuple[tuple[float, float, float], float]:
        raise NotImplementedError

    def _shaped_terms(self) -> dict[str, float]:
        return {}
