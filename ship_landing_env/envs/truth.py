"""The simulator's truth of an episode, as the env's physics, judge and sensors
read it: the :class:`Scene` of an instant (the UAV's state relative to the pad,
the deck's pose and state, the time), and the deck's pose over time (a part of
:class:`~ship_landing_env.envs.base.ShipLandingBase`). Components read the scene
they are handed; nothing writes into it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.kinematics import DeckPose, deck_pose
from ship_landing_env.envs.geometry import attitude_from_rotation, near_ship, transpose_times
from ship_landing_env.sim.world import UavState

__all__ = ["DeckState", "Scene", "TruthMixin", "read_scene"]

DeckState = tuple[float, float, float, float, float, float]
"""``(h, θ, φ, ḣ, θ̇, φ̇)`` of the deck model (m, rad, m/s, rad/s)."""


Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Scene:
    """The truth at one instant, read from the simulator after the physics moved:
    what the judge, the reward, the wind and the sensors are handed."""

    ship_time: float
    """Time on the ship's clock (s): the episode's phase ``t0`` plus its time."""
    rel: Vec3
    """UAV position relative to the pad point (m, world axes)."""
    vel: Vec3
    """UAV velocity (m/s, world)."""
    vel_rel: Vec3
    """UAV velocity relative to the pad point (m/s)."""
    rotation: tuple[float, ...]
    """Body-to-world rotation, row-major 3 × 3."""
    att: Vec3
    """Roll, pitch, yaw (rad)."""
    rates: Vec3
    """Body rates (rad/s)."""
    vel_body: Vec3
    """UAV velocity in body axes (m/s)."""
    deck: DeckPose
    """The pad frame the UAV is measured against."""
    deck_state: DeckState
    """The deck model's ``(h, θ, φ, ḣ, θ̇, φ̇)``."""

    @property
    def cos_tilt(self) -> float:
        """Cosine of the UAV's tilt from the vertical."""
        return self.rotation[8]

    @property
    def uav(self) -> tuple[Vec3, Vec3, Vec3, Vec3]:
        """(relative position, relative velocity, attitude, body rates), the truth the
        sensors measure."""
        return self.rel, self.vel_rel, self.att, self.rates


def read_scene(s: UavState, deck: DeckPose, deck_state: DeckState, ship_time: float) -> Scene:
    """The scene of the UAV state ``s`` over the pad frame ``deck``."""
    r = s.rotation
    return Scene(
        ship_time,
        tuple(s.position[i] - deck.position[i] for i in range(3)),  # type: ignore[arg-type]
        s.velocity,
        tuple(s.velocity[i] - deck.velocity[i] for i in range(3)),  # type: ignore[arg-type]
        r,
        attitude_from_rotation(r),
        transpose_times(r, s.angular_velocity),
        transpose_times(r, s.velocity),
        deck,
        deck_state,
    )


class TruthMixin:
    """The env's truth: :attr:`scene` (written by :meth:`_read_truth`) and the deck
    (``deck``, ``_deck_state``, moved by :meth:`_move_deck`)."""

    scene: Scene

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
        sc = self.scene
        return near_ship(self.deck.rotation, sc.rel, sc.vel_rel, self.control_dt)

    def _read_truth(self, s: UavState) -> None:
        """The scene now: the simulator's UAV state ``s`` over the current deck."""
        self.scene = read_scene(s, self.deck, self._deck_state, self.t0 + self.t)

    def true_relative_state(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Noise-free ``(position, velocity)`` of the UAV relative to the pad (m, m/s,
        level pad-heading frame, as observation entries 0–5 are meant).

        For evaluation, plots and tests only: no policy or wrapper of this project
        reads it, and a policy that did would be reading the simulator's truth."""
        if not self._ready and not hasattr(self, "scene"):
            raise RuntimeError("true_relative_state: call reset() first")
        return tuple(self.scene.rel), tuple(self.scene.vel_rel)
