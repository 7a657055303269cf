"""The simulator's truth of an episode, as the env's physics, judge and sensors
read it: the UAV's state relative to the pad and the deck's pose over time
(a part of :class:`~ship_landing_env.envs.base.ShipLandingBase`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.kinematics import DeckPose, deck_pose
from ship_landing_env.envs.geometry import attitude_from_rotation, near_ship, transpose_times
from ship_landing_env.sim.world import UavState

__all__ = ["DeckState", "TruthMixin"]

DeckState = tuple[float, float, float, float, float, float]
"""``(h, θ, φ, ḣ, θ̇, φ̇)`` of the deck model (m, rad, m/s, rad/s)."""


class TruthMixin:
    """The truth of the UAV (``_rel``, ``_vel``, ``_vel_rel``, ``_att``, ``_rates``,
    ``_vel_body``, ``_cos_tilt``, ``_rotation``, written by :meth:`_read_truth`)
    and of the deck (``deck``, ``_deck_state``, moved by :meth:`_move_deck`)."""

    kin: Any
    deck: DeckPose
    lever_arm: tuple[float, float]
    control_dt: float
    t0: float
    t: float
    _ready: bool
    _deck_state: DeckState

    def _deck_poses(self, ship_times: NDArray[np.float64]) -> list[DeckPose]:
        """The pad frame at each of ``ship_times`` (the substeps of a control period)."""
        return [deck_pose(s, self.lever_arm) for s in self.kin.states(ship_times)]

    def _deck_at(self, ship_time: float) -> tuple[DeckState, DeckPose]:
        """The deck state ``(h, θ, φ, ḣ, θ̇, φ̇)`` and the pad frame at ``ship_time``."""
        state = self.kin.state(ship_time)
        return state, deck_pose(state, self.lever_arm)

    def _move_deck(self) -> None:
        """The deck state and pad frame at the env's current time."""
        self._deck_state, self.deck = self._deck_at(self.t0 + self.t)

    def _near_ship(self) -> bool:
        """Whether contact with the ship is possible within this control period."""
        return near_ship(self.deck.rotation, self._rel, self._vel_rel, self.control_dt)

    def _read_truth(self, s: UavState) -> None:
        """The simulator's truth of the UAV (for physics, judging and sensors)."""
        r, d = s.rotation, self.deck
        self._rel = tuple(s.position[i] - d.position[i] for i in range(3))
        self._vel = s.velocity
        self._vel_rel = tuple(s.velocity[i] - d.velocity[i] for i in range(3))
        self._rotation = r
        self._att = attitude_from_rotation(r)
        self._rates = transpose_times(r, s.angular_velocity)
        self._vel_body = transpose_times(r, s.velocity)
        self._cos_tilt = r[8]

    def _truth_tuple(self) -> tuple[Any, Any, Any, Any]:
        return self._rel, self._vel_rel, self._att, self._rates

    def true_relative_state(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Noise-free ``(position, velocity)`` of the UAV relative to the pad (m, m/s,
        level pad-heading frame, as observation entries 0–5 are meant).

        For evaluation, plots and tests only: no policy or wrapper of this project
        reads it, and a policy that did would be reading the simulator's truth."""
        if not self._ready and not hasattr(self, "_rel"):
            raise RuntimeError("true_relative_state: call reset() first")
        return tuple(self._rel), tuple(self._vel_rel)
