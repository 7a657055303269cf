"""Judging a touchdown: the numbers at first gear contact and the outcome.

The simulator is the judge, so it may use the true deck model (including its
future, for the securing time of the rest period). The rest rules (at rest,
inside a rest period, the pad point's vertical speed) are those of
:mod:`ship_landing_env.deck.rest`, through the deck model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, TypedDict

from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.deck.rest import RestCriteria, rest_window_ok
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.sim.world import UavState

__all__ = ["OUTCOMES", "TouchdownRecord", "judge_touchdown", "touchdown_record"]

OUTCOMES: tuple[str, ...] = (
    "success",
    "outside_rest_period",
    "hard_landing",
    "off_pad",
    "tipped",
    "crash",
    "out_of_bounds",
    "timeout",
    "bounced",
    "slid_off",
)


class TouchdownRecord(TypedDict):
    """``info["touchdown"]``: the numbers at the first contact with the ship.

    Plain Python floats and a bool; SI units except the ``_deg`` keys. Frames:
    the deck frame is the pad frame of :mod:`ship_landing_env.deck.kinematics`
    (origin at the pad centre, axes of the tilted deck)."""

    deck_roll_deg: float
    """Deck roll at touchdown (°, positive starboard down), from the deck model."""
    deck_pitch_deg: float
    """Deck pitch at touchdown (°, positive bow down), from the deck model."""
    pad_vertical_speed_mps: float
    """Vertical velocity of the pad point at touchdown (m/s, positive up; signed)."""
    sink_rate_mps: float
    """UAV velocity relative to the deck point under it, along the deck normal,
    at the start of the contact substep (m/s, positive down: towards the deck)."""
    miss_distance_m: float
    """Distance of the UAV's body origin from the pad centre in the deck plane (m)."""
    tilt_rel_deck_deg: float
    """Angle between the UAV's body z axis and the deck normal (°, 0 to 180)."""
    time_s: float
    """Episode time of the touchdown (s since reset)."""
    in_rest_period: bool
    """Whether the deck is at rest at touchdown and through the securing time
    (:func:`ship_landing_env.deck.rest.rest_window_ok` on the true model)."""


def touchdown_record(
    uav: UavState,
    velocity_before: tuple[float, float, float],
    deck: DeckPose,
    model: CompositeSineDeck,
    ship_time_s: float,
    episode_time_s: float,
    lever_arm: tuple[float, float],
    rest: RestCriteria,
) -> TouchdownRecord:
    """The :class:`TouchdownRecord` of a contact: ``uav`` is the state after the
    contact substep, ``velocity_before`` its world velocity before it, ``deck``
    the pad frame at touchdown, ``ship_time_s`` the model's time of it."""
    r = deck.rotation
    n = (r[2], r[5], r[8])  # deck normal, world
    d = tuple(uav.position[i] - deck.position[i] for i in range(3))
    # UAV position in the deck frame: Rᵀ·d
    lx = r[0] * d[0] + r[3] * d[1] + r[6] * d[2]
    ly = r[1] * d[0] + r[4] * d[1] + r[7] * d[2]
    w = deck.angular_velocity
    deck_point_vel = (
        deck.velocity[0] + w[1] * d[2] - w[2] * d[1],
        deck.velocity[1] + w[2] * d[0] - w[0] * d[2],
        deck.velocity[2] + w[0] * d[1] - w[1] * d[0],
    )
    sink = -sum((velocity_before[i] - deck_point_vel[i]) * n[i] for i in range(3))
    u = uav.rotation
    cos_tilt = u[2] * n[0] + u[5] * n[1] + u[8] * n[2]
    motion = model.motion(ship_time_s)
    return TouchdownRecord(
        deck_roll_deg=math.degrees(float(motion[2])),
        deck_pitch_deg=math.degrees(float(motion[1])),
        pad_vertical_speed_mps=float(model.pad_vertical_velocity(ship_time_s, lever_arm)),
        sink_rate_mps=float(sink),
        miss_distance_m=float(math.hypot(lx, ly)),
        tilt_rel_deck_deg=math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt)))),
        time_s=float(episode_time_s),
        in_rest_period=bool(rest_window_ok(model, ship_time_s, rest, lever_arm)),
    )


def judge_touchdown(
    record: TouchdownRecord | Mapping[str, Any], gear_only: bool, limits: LandingCriteria
) -> str:
    """Outcome of a touchdown, first failing check wins: ``crash`` (something
    besides the gear touched), ``hard_landing``, ``tipped``, ``off_pad``,
    ``outside_rest_period``, else ``success``."""
    if not gear_only:
        return "crash"
    if record["sink_rate_mps"] > limits.max_sink_rate_mps:
        return "hard_landing"
    if math.radians(record["tilt_rel_deck_deg"]) > limits.max_tilt_rad:
        return "tipped"
    if record["miss_distance_m"] > limits.max_miss_distance_m:
        return "off_pad"
    if not record["in_rest_period"]:
        return "outside_rest_period"
    return "success"
