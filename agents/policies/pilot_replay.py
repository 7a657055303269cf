"""A saved agent of a pilot design (:mod:`agents.features.pilot`) flown on the raw env.

:class:`~agents.policies.sb3.SB3Policy` meets the env's raw observation at every control
step; an agent trained through :class:`~agents.features.pilot.VerticalOnly` or
:class:`~agents.features.pilot.ResidualOnRule` decided once per ``decision_hz`` on the
wrapper's observation (with its frame stack) and the wrapper turned its action into the
env's command at every control step. :class:`PilotReplay` keeps one
:class:`~agents.features.pilot.PilotDesign` per batch row and does exactly that, so the
agent flies the raw env as it flew during training (checked against the wrapper in
``tests/agents/test_pilot.py``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts
from agents.features.pilot import PILOT_WRAPPERS, PilotDesign

__all__ = ["PILOT_KEYS", "PilotReplay"]

PILOT_KEYS: dict[str, tuple[str, ...]] = {
    "vertical": ("decision_hz", "stack", "max_sink_mps", "window_leads"),
    "residual": ("decision_hz", "stack", "authority", "rule", "window_leads"),
}
"""The sidecar keys each design reads (the wrapper's arguments but ``time_cost``, which
only shapes training)."""


class PilotReplay:
    """One pilot design per batch row, its agent queried once per decision."""

    def __init__(self, path: Path, facts: EnvFacts, meta: dict[str, Any]) -> None:
        design = str(meta.get("wrapper"))
        if design not in PILOT_WRAPPERS:
            raise ValueError(f"policy {path.name}: wrapper {design!r} is not a pilot design")
        kwargs = {k: meta[k] for k in PILOT_KEYS[design] if k in meta}
        try:
            probe = PilotDesign(facts, design, **kwargs)
        except (TypeError, ValueError) as err:
            raise ValueError(f"policy {path.name}: {err}") from None
        self.facts, self.design, self.kwargs = facts, design, kwargs
        self.size = probe.size
        self.action_size = probe.action_size
        self.steps_per_decision = probe.steps_per_decision
        self.reset()

    def reset(self) -> None:
        """Forget every row's episode (the next call starts them all)."""
        self._designs: list[PilotDesign] = []
        self._count = np.zeros(0, dtype=np.int64)
        self._held = np.zeros((0, self.action_size), dtype=np.float32)

    def actions(
        self,
        rows: NDArray[np.float64],
        episode_start: NDArray[np.bool_] | None,
        predict: Callable[[NDArray[np.float32]], NDArray[Any]],
    ) -> NDArray[np.float32]:
        """The env's actions for raw observations ``rows`` (B, size); ``predict`` maps the
        agents' observations (k, size) to their actions (normalisation included)."""
        n = rows.shape[0]
        if len(self._designs) != n:
            self._designs = [PilotDesign(self.facts, self.design, **self.kwargs) for _ in range(n)]
            self._count = np.zeros(n, dtype=np.int64)
            self._held = np.zeros((n, self.action_size), dtype=np.float32)
        if episode_start is not None:
            self._count[np.asarray(episode_start, dtype=bool).reshape(n)] = 0
        due = np.flatnonzero(self._count % self.steps_per_decision == 0)
        if len(due):
            obs = [
                self._designs[i].reset(rows[i]) if self._count[i] == 0
                else self._designs[i].observe(rows[i])
                for i in due
            ]  # fmt: skip
            act = np.asarray(predict(np.stack(obs)), dtype=np.float32)
            self._held[due] = act.reshape(len(due), self.action_size)
        self._count += 1
        return np.stack([d.command(r, a) for d, r, a in zip(self._designs, rows, self._held)])
