"""The classical quiescent-period baseline: an Energy Index of the measured deck motion.

The Landing Period Designator (LPD) recovery aid signals the start of a landing when
an *Energy Index* of the ship's measured motion is low: a quiescent period is a time
when the motion's energy, the sum of its potential and kinetic parts in each channel
that limits a landing, is small against what the aircraft's deck limits allow, and
a low-energy state of a lightly damped ship persists for a while (Ferrier, Ouellette &
Duncan, "The use of manned flight simulation and an active quiescent ship motion
monitor to better define NATOPS/SHOL all weather shipboard helicopter deck safety
limits"; the Energy Index algorithm as the operative element of the LPD, evaluated by
B. W. Sherman, "The examination and evaluation of dynamic ship quiescence prediction
and detection methods for application in the ship-helicopter dynamic interface",
MS thesis, Virginia Tech, 2007). It reads no forecast: only the motion measured now.

Implemented here from that description (not from the LPD's code, which is not
public): for each limiting channel ``c`` with its deck limit ``L_c`` (the env's
:class:`~ship_landing_env.deck.rest.RestCriteria`) and a characteristic frequency
``ω_c``, the channel's normalised energy is

    e_c = (x_c / L_c)² + (ẋ_c / (ω_c L_c))²

— for a motion near ``ω_c`` this is ``(A_c / L_c)²``, its envelope against its limit
(the potential and kinetic energy of an oscillator of that frequency, normalised so
that an envelope at the limit gives 1). The channels are roll and pitch (angle and
rate) and the pad's vertical speed (its speed ``v`` and ``ω z`` from the pad's height
``z`` as the other quadrature). The index is the largest ``e_c``; the rule commits
when it is at most ``threshold``. The periods and the threshold are chosen on
validation seas only (:class:`EnergyIndexParams`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ship_landing_env.deck.rest import (
    RestCriteria,
    pad_height_from_motion,
    pad_vertical_velocity_from_motion,
)

__all__ = ["EnergyIndexParams", "energy_index"]


@dataclass(frozen=True)
class EnergyIndexParams:
    """Characteristic periods of the Energy Index and the commit threshold."""

    roll_period_s: float = 10.5
    """Period whose frequency weighs the roll rate (s): the frigate's roll period."""
    period_s: float = 6.0
    """Period of the pitch and pad channels (s), near the encounter period of the waves."""
    threshold: float = 0.25
    """Largest index at which the rule commits (1: an envelope at the deck limit).

    Chosen on the validation seed (313, ``TimingIrregular-v2``, 40 episodes per
    setting, ``results/eval/v2/validation/lpd.json`` and ``lpd_round2.json``):
    thresholds 0.1 / 0.15 / 0.25 / 0.5 / 0.75 landed 20 / 25 / 30 / 26 / 22 with the
    6-s period and 20 / 28 / 30 / 19 / 23 with 9 s (stricter waits time out, laxer
    ones land outside rest periods); 0.25 is best at both, and 6 s is kept for the
    larger sum over the thresholds (123 against 120)."""

    def __post_init__(self) -> None:
        for name in ("roll_period_s", "period_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 1.0 <= v <= 60.0):
                raise ValueError(f"{name}: a period in [1, 60] s, got {v!r}")
        t = self.threshold
        if not (isinstance(t, (int, float)) and math.isfinite(t) and 0.0 < t <= 4.0):
            raise ValueError(f"threshold: a number in (0, 4], got {t!r}")


def energy_index(
    motion: ArrayLike,
    rates: ArrayLike,
    lever_arm: Sequence[float],
    criteria: RestCriteria,
    params: EnergyIndexParams,
) -> float:
    """The Energy Index of one measured deck state: ``motion`` [heave m, pitch rad,
    roll rad] and ``rates`` (their time derivatives) of the centre of gravity, the pad
    at ``lever_arm`` (see the module docstring)."""
    m = np.asarray(motion, dtype=float)
    r = np.asarray(rates, dtype=float)
    w, w_roll = 2.0 * math.pi / params.period_s, 2.0 * math.pi / params.roll_period_s
    lr, lp, lv = criteria.max_roll_rad, criteria.max_pitch_rad, criteria.max_pad_vertical_speed_mps
    e_roll = (m[2] / lr) ** 2 + (r[2] / (w_roll * lr)) ** 2
    e_pitch = (m[1] / lp) ** 2 + (r[1] / (w * lp)) ** 2
    z = float(pad_height_from_motion(m, lever_arm))
    v = float(pad_vertical_velocity_from_motion(m, r, lever_arm))
    e_pad = (v / lv) ** 2 + (w * z / lv) ** 2
    return float(max(e_roll, e_pitch, e_pad))
