"""The securing time flown to the end (``touchdown="flown"``, the ``-v1`` ids).

In ``-v0`` the episode ends at the first contact with the ship, and whether the
UAV would have stayed on the deck is not asked. With ``touchdown="flown"`` a
touchdown that passes the first checks of :func:`~ship_landing_env.envs.judge.judge_touchdown`
(no crash, no hard landing, not tipped, on the pad) is followed by the securing
time (2 s by default) of physics with the vehicle on the moving deck: rotors
commanded to zero (motors cut at touchdown; the rotor speeds decay with the
motor time constant), nacelles held, the deck moving every substep, the landing
gear compliant (:class:`GearParams`). The UAV must stay on the pad:

* ``crash``: anything but the landing gear touched the ship;
* ``bounced``: the gear left the deck for longer than :data:`BOUNCE_AIRBORNE_S`;
* ``slid_off``: at the end the UAV's origin is farther from the pad centre, in
  the deck plane, than the miss-distance limit (1.0 m);
* ``tipped``: at the end the UAV's tilt relative to the deck exceeds its limit (10°).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.sim.world import PHYSICS_HZ, UavState, World

__all__ = [
    "BOUNCE_AIRBORNE_S",
    "GearParams",
    "SecuringReport",
    "fly",
    "judge_securing",
    "report",
]

BOUNCE_AIRBORNE_S = 0.25
"""Longest time the gear may be off the deck during the securing time (s)."""


@dataclass(frozen=True)
class GearParams:
    """Landing-gear compliance, as the contact stiffness and damping of the gear
    (PyBullet's soft-contact model: a spring-damper in series with each contact).

    A strut spring-damper (Currey, *Aircraft Landing Gear Design: Principles and
    Practices*, AIAA 1988, ch. 5): the stiffness gives a static deflection of
    ``m·g/k`` ≈ 1.5 cm for the 7-kg vehicle (skid and strut gear of small VTOL
    UAVs deflect 1–3 cm), and the damping is about half of critical,
    ``c = 2·0.5·√(k·m)``, so a touchdown at 1 m/s does not rebound."""

    stiffness_npm: float = 4600.0
    """Contact stiffness, all gear legs together (N/m)."""
    damping_nspm: float = 180.0
    """Contact damping, all gear legs together (N·s/m)."""
    legs: int = 4
    """Gear contacts sharing the load. PyBullet applies its contact stiffness and
    damping per contact point, so each leg gets ``1/legs`` of the totals."""

    def per_leg(self) -> tuple[float, float]:
        """(stiffness N/m, damping N·s/m) of one leg's contact."""
        return self.stiffness_npm / self.legs, self.damping_nspm / self.legs


@dataclass(frozen=True)
class SecuringReport:
    """What happened during the securing time."""

    longest_airborne_s: float
    """Longest run of substeps without any contact (s)."""
    other_contact: bool
    """Whether anything but the landing gear touched the ship."""
    final_miss_m: float
    """UAV origin's distance from the pad centre in the deck plane at the end (m)."""
    final_tilt_rel_deck_deg: float
    """Angle between the UAV's body z axis and the deck normal at the end (°)."""


def report(contact_log: list[int], uav: UavState, deck: DeckPose) -> SecuringReport:
    """The :class:`SecuringReport` from the world's per-substep contact log and
    the final UAV state and deck pose."""
    longest = run = 0
    for c in contact_log:
        run = run + 1 if c == 0 else 0
        longest = max(longest, run)
    d = tuple(uav.position[i] - deck.position[i] for i in range(3))
    r, u = deck.rotation, uav.rotation
    lx = r[0] * d[0] + r[3] * d[1] + r[6] * d[2]
    ly = r[1] * d[0] + r[4] * d[1] + r[7] * d[2]
    cos_tilt = u[2] * r[2] + u[5] * r[5] + u[8] * r[8]
    return SecuringReport(
        longest_airborne_s=longest / PHYSICS_HZ,
        other_contact=2 in contact_log,
        final_miss_m=math.hypot(lx, ly),
        final_tilt_rel_deck_deg=math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt)))),
    )


def judge_securing(rep: SecuringReport, limits: LandingCriteria) -> str | None:
    """The first failing securing check (``crash``, ``bounced``, ``slid_off``,
    ``tipped``), or ``None`` when the UAV stayed on the pad."""
    if rep.other_contact:
        return "crash"
    if rep.longest_airborne_s > BOUNCE_AIRBORNE_S:
        return "bounced"
    if rep.final_miss_m > limits.max_miss_distance_m:
        return "slid_off"
    if math.radians(rep.final_tilt_rel_deck_deg) > limits.max_tilt_rad:
        return "tipped"
    return None


def fly(
    world: World,
    t_start: float,
    duration_s: float,
    substeps: int,
    on_period: Callable[[float], None],
    air_force: Callable[[], tuple[float, float, float]],
    poses: Callable[[NDArray[np.float64]], list[DeckPose]],
    final_pose: Callable[[float], DeckPose],
) -> tuple[SecuringReport, float]:
    """Fly ``duration_s`` of physics from deck time ``t_start`` with the motors cut,
    the nacelles held and the deck driven every substep; returns the report and
    the time flown (s). ``on_period(elapsed_s)`` is called at the end of every
    control period but the last (the caller observes the end itself), so that the
    sensors keep sampling while the UAV sits on the deck. ``air_force()`` gives the
    body-frame air force for each period (drag, and wind on a light UAV sitting on
    an unlashed deck). ``poses(ship_times)`` gives the pad frame at each substep's
    deck time, ``final_pose(ship_time)`` the pose the deck is left in."""
    n = total = int(round(duration_s * PHYSICS_HZ))
    world.contact_log = []
    cut = [0.0] * len(world.rotor_speeds)
    offsets = np.arange(substeps) / PHYSICS_HZ
    t = t_start
    while n > 0:
        k = min(substeps, n)
        world.step(cut, world.tilt, air_force(), k, poses(t + offsets[:k]), stop_on_contact=False)
        n -= k
        t += k / PHYSICS_HZ
        if n > 0:
            on_period((total - n) / PHYSICS_HZ)
    final = final_pose(t)
    world.set_deck(final)
    return report(world.contact_log, world.uav_state(), final), total / PHYSICS_HZ
