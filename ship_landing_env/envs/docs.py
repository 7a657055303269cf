"""The shared parts of the environments' docstrings (filled in at import): the
observation table, the version history and the seas of the sea registry."""

from __future__ import annotations

from ship_landing_env.deck.registry import seas_rst
from ship_landing_env.obs import ObservationLayout

__all__ = ["V2_VERSION_HISTORY", "VERSION_HISTORY", "fill_docstring"]

VERSION_HISTORY = """- v1 (``Landing-v1``, ``Timing-v1``, ``LandingIrregular-v1``,
  ``TimingIrregular-v1``):
  realistic sensing (``sensing="realistic"``: the controller and the
  observation see only sensor signals through Kalman filters; entries 0–11
  are estimates, 12–17 the ship's data-link packets), the priority mixer,
  the pad on the flight deck (``lever_arm=(-55, 0)``), the touchdown flown
  through the securing time (``touchdown="flown"``; outcomes ``bounced`` and
  ``slid_off``); the Irregular ids fly ``sea="irregular"`` sea state 5 in wind.
- v0: initial release (ideal sensing, clip mixer, pad at the centre of
  rotation, the episode ends at first contact)."""


V2_VERSION_HISTORY = (
    """- v2 (``Landing-v2``, ``Timing-v2``, ``LandingIrregular-v2``,
  ``TimingIrregular-v2``; :mod:`ship_landing_env.envs.v2`): an autopilot-class
  vehicle (IMU-aided navigation on delayed RTK fixes, PI velocity loops with
  anti-windup and drag feed-forward), a tilt-rotor wing in and out of the
  rotors' slipstream, a landing gear whose stroke and load factor set the
  hard-landing limit (1.97 m/s, sink measured at the gear), a landing roll limit
  in the last metre; on Timing a built-in descent on a schedule (4.04 s from the
  commit) whose sink relative to the deck is 0.7 m/s, at most 1.0, in the final
  metre, and a wave-off action (``Discrete(3)``); the Irregular ids fly a wind sea from
  the wind's direction plus swell, the ship on a recovery course with sway and
  yaw, the pad on the flight deck, in marine surface-layer turbulence and the
  hangar's airwake.
"""
    + VERSION_HISTORY
)


def fill_docstring(cls: type, layout: ObservationLayout, history: str = VERSION_HISTORY) -> None:
    """Put the observation table of ``layout``, ``history`` (default
    :data:`VERSION_HISTORY`) and the registered seas
    (:func:`~ship_landing_env.deck.registry.seas_rst`, in a nested list) into ``cls``'s
    docstring (a no-op under ``python -OO``, where it is None)."""
    if not cls.__doc__:
        return
    indent = "\n    "
    cls.__doc__ = (
        cls.__doc__.replace("{observation_table}", layout.markdown_table().replace("\n", indent))
        .replace("{version_history}", history.replace("\n", indent))
        .replace("{seas}", seas_rst().replace("\n", indent + "  "))
    )
