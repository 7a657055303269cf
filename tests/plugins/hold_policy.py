"""A policy family that a test adds to :mod:`agents.policies.registry`: hold.

On a Timing id it never commits (action 0); on a Landing id it commands zero
velocity relative to the pad. Its episodes end at the time limit.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts, env_facts


class HoldPolicy:
    """Hold: never commit, never move."""

    def __init__(self, facts: EnvFacts) -> None:
        self.facts = facts

    def reset(self) -> None:
        """Nothing to reset."""

    def predict(
        self,
        observation: NDArray[np.floating] | Any,
        state: tuple[NDArray[Any], ...] | None = None,
        episode_start: NDArray[np.bool_] | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], tuple[NDArray[Any], ...] | None]:
        obs = np.asarray(observation)
        rows = obs.shape[:-1]
        if self.facts.timing:
            return np.zeros(rows, dtype=np.int64), state
        return np.zeros((*rows, 4), dtype=np.float32), state


def build(env: Any) -> HoldPolicy:
    """The builder the registry entry names: ``build(env) -> Policy``."""
    return HoldPolicy(env_facts(env))
