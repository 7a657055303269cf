"""The former path of :mod:`ship_landing_env.deck.kinematics` (the pad frame's pose
and velocity from a deck model), kept so that
``from ship_landing_env.sim.deck_kinematics import ...`` goes on working."""

from __future__ import annotations

from ship_landing_env.deck.kinematics import (
    GRID_DT,
    SMALL_MODEL_COMPONENTS,
    DeckKinematics,
    DeckPose,
    deck_pose,
)

__all__ = ["GRID_DT", "SMALL_MODEL_COMPONENTS", "DeckKinematics", "DeckPose", "deck_pose"]
