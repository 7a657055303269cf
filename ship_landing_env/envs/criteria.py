"""The touchdown limits of a successful landing (:class:`LandingCriteria`).

A module of its own, below everything that reads them: :mod:`~ship_landing_env.envs.config`
checks the ``landing_criteria`` keyword against them, and
:mod:`~ship_landing_env.envs.securing` and :mod:`~ship_landing_env.envs.gear` (whose
presets are limits of this kind) judge with them, while ``config`` itself asks ``gear``
for the fields of its design. Kept apart, these imports run one way only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ship_landing_env.validation import check_number

__all__ = ["LandingCriteria"]


@dataclass(frozen=True)
class LandingCriteria:
    """Touchdown limits of a successful landing (the defaults of ``docs/design.md``).

    Fields are numbers (numpy scalars are stored as ``float``) in the ranges below."""

    max_sink_rate_mps: float = 1.5
    """Sink rate relative to the deck at touchdown, m/s, in (0, 20]."""
    max_miss_distance_m: float = 1.0
    """Distance of the touchdown point from the pad centre, in the deck plane, m, in (0, 20]."""
    max_tilt_rad: float = math.radians(10.0)
    """Tilt of the UAV relative to the deck normal, rad, in (0, π/2]."""

    def __post_init__(self) -> None:
        for name, hi in (
            ("max_sink_rate_mps", 20.0),
            ("max_miss_distance_m", 20.0),
            ("max_tilt_rad", math.pi / 2),
        ):
            v = check_number(f"landing_criteria.{name}", getattr(self, name), 0.0, hi, lo_open=True)
            object.__setattr__(self, name, v)
