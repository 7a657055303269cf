"""The composite sine deck model: every deck model of the package is one.

:class:`CompositeSineDeck` holds, per channel, a sum of sines
``x(t) = Σ aᵢ sin(ωᵢ t + ψᵢ)``; the irregular and ship seas
(:mod:`ship_landing_env.seas`) build subclasses of it, and the named presets
(:mod:`ship_landing_env.deck.presets`) plain instances. Channels, units and sign
conventions are those of :mod:`ship_landing_env.deck`.

This module imports nothing else of the package but the pad geometry
(:mod:`ship_landing_env.deck.pad`), so the seas can build on it without importing
the sea registry that names them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ship_landing_env.deck.pad import pad_height_from_motion, pad_vertical_velocity_from_motion

__all__ = [
    "CHANNELS",
    "CompositeSineDeck",
    "scaled_amplitudes",
    "scaled_sine_deck",
    "significant_amplitude",
]

CHANNELS: tuple[str, str, str] = ("heave", "pitch", "roll")
"""Channel order of every deck array: heave (m), pitch (rad), roll (rad)."""

MAX_COMPONENTS = 6000
"""Most sines per channel (the largest generator, :func:`~ship_landing_env.seas.ship_sea_deck`,
builds up to 6,000); more is refused, since each one costs memory and time every step."""

MAX_AMPLITUDE: dict[str, float] = {"heave": 20.0, "pitch": 0.8, "roll": 0.8}
"""Largest amplitude of one sine (heave m; pitch, roll rad, 46°): far above any ship's
deck motion (sea state 5: heave 1.2–1.7 m, pitch 1.5–2.5°, roll 3–7°), low enough that the
pad stays where a UAV can fly to it."""


def significant_amplitude(amplitudes: ArrayLike) -> float:
    """Significant single amplitude ``2σ`` of a sum of sines, ``σ² = Σ aᵢ²/2``."""
    a = np.asarray(amplitudes, dtype=float)
    return float(2.0 * np.sqrt(np.sum(a**2) / 2.0))


def _check_finite_times(t: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError("t: times must be finite real numbers (got NaN or infinity)")
    return arr


def _as_components(name: str, comps: Any) -> NDArray[np.float64]:
    """Validate one channel's components into an array of shape (K, 3)."""
    arr = np.asarray(comps, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 2:  # (amplitude, omega) with zero phase
        arr = np.concatenate([arr, np.zeros((arr.shape[0], 1))], axis=1)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(
            f"{name}: components must be a list of (amplitude, angular frequency, phase) "
            f"triples, got shape {arr.shape}"
        )
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: component list must not be empty (allowed: 1 or more)")
    if arr.shape[0] > MAX_COMPONENTS:
        raise ValueError(
            f"{name}: {arr.shape[0]} components; allowed: 1 to {MAX_COMPONENTS} per channel"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: amplitudes, frequencies and phases must be finite")
    if np.any(arr[:, 0] < 0):
        raise ValueError(f"{name}: amplitude must be >= 0, got {arr[:, 0].min()}")
    top = MAX_AMPLITUDE.get(name)
    if top is not None and np.any(arr[:, 0] > top):
        unit = "m" if name == "heave" else "rad"
        raise ValueError(
            f"{name}: amplitude {arr[:, 0].max():g} {unit} out of range; allowed: 0 to {top} {unit}"
        )
    if np.any(arr[:, 1] <= 0):
        raise ValueError(f"{name}: angular frequency must be > 0 rad/s, got {arr[:, 1].min()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class CompositeSineDeck:
    """Deck motion as a sum of sines per channel: ``x(t) = Σ aᵢ sin(ωᵢ t + ψᵢ)``.

    Each channel holds an array of shape ``(K, 3)`` of (amplitude, angular
    frequency rad/s, phase rad); amplitudes in m (heave) or rad (pitch, roll).
    """

    heave: NDArray[np.float64]
    pitch: NDArray[np.float64]
    roll: NDArray[np.float64]
    name: str = "custom"
    _stacked: tuple[NDArray[np.float64], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        chans = []
        for ch in CHANNELS:
            arr = _as_components(ch, getattr(self, ch))
            object.__setattr__(self, ch, arr)
            chans.append(arr)
        object.__setattr__(self, "_stacked", tuple(chans))

    # --- evaluation --------------------------------------------------------
    def _eval(self, t: ArrayLike, derivative: int) -> NDArray[np.float64]:
        tt = _check_finite_times(t)
        out = np.empty(tt.shape + (3,), dtype=float)
        for c, comp in enumerate(self._stacked):
            a, w, p = comp[:, 0], comp[:, 1], comp[:, 2]
            arg = tt[..., None] * w + p
            if derivative == 0:
                out[..., c] = np.sin(arg) @ a
            elif derivative == 1:
                out[..., c] = np.cos(arg) @ (a * w)
            else:
                out[..., c] = -(np.sin(arg) @ (a * w * w))
        return out

    def motion(self, t: ArrayLike) -> NDArray[np.float64]:
        """[heave m, pitch rad, roll rad] at time(s) ``t``; shape ``t.shape + (3,)``."""
        return self._eval(t, 0)

    def rates(self, t: ArrayLike) -> NDArray[np.float64]:
        """Analytic time derivatives [m/s, rad/s, rad/s]; shape ``t.shape + (3,)``."""
        return self._eval(t, 1)

    def accelerations(self, t: ArrayLike) -> NDArray[np.float64]:
        """Analytic second derivatives [m/s², rad/s², rad/s²]."""
        return self._eval(t, 2)

    # --- the pad point -------------------------------------------------------
    def pad_height(self, t: ArrayLike, lever_arm: Sequence[float] = (0.0, 0.0)) -> NDArray:
        """Height (m) of the deck point at ``lever_arm = (x fwd, y port)`` (m)
        (:func:`ship_landing_env.deck.pad.pad_height_from_motion`)."""
        arm = _lever(lever_arm)
        return pad_height_from_motion(self.motion(t), arm)

    def pad_vertical_velocity(
        self, t: ArrayLike, lever_arm: Sequence[float] = (0.0, 0.0)
    ) -> NDArray[np.float64]:
        """Vertical velocity (m/s) of the deck point at ``lever_arm``
        (:func:`ship_landing_env.deck.pad.pad_vertical_velocity_from_motion`)."""
        arm = _lever(lever_arm)
        return pad_vertical_velocity_from_motion(self.motion(t), self.rates(t), arm)

    @property
    def n_components(self) -> tuple[int, int, int]:
        h, p, r = (int(c.shape[0]) for c in self._stacked)
        return h, p, r

    def significant_amplitudes(self) -> NDArray[np.float64]:
        """Significant single amplitude ``2σ`` of each channel, [m, rad, rad]."""
        return np.array([significant_amplitude(c[:, 0]) for c in self._stacked])

    def components(self) -> dict[str, list[tuple[float, float, float]]]:
        """Plain-Python copy of the components (for JSON/logs)."""
        return {
            ch: [(float(a), float(w), float(p)) for a, w, p in c]
            for ch, c in zip(CHANNELS, self._stacked)
        }


def _lever(lever_arm: Sequence[float]) -> tuple[float, float]:
    arm = np.asarray(lever_arm, dtype=float).ravel()
    if arm.shape != (2,) or not np.all(np.isfinite(arm)):
        raise ValueError(
            f"lever_arm: expected two finite numbers (x fwd, y port) in m, got {lever_arm!r}"
        )
    return float(arm[0]), float(arm[1])


def scaled_amplitudes(channels: Mapping[str, ArrayLike], scale: float) -> dict[str, NDArray]:
    """Each channel's ``(amplitude, ω, phase)`` rows with the amplitudes times ``scale``."""
    return {
        ch: np.asarray(comp, dtype=np.float64) * np.array([scale, 1.0, 1.0])
        for ch, comp in channels.items()
    }


def scaled_sine_deck(deck: CompositeSineDeck, scale: float) -> CompositeSineDeck:
    """A plain :class:`CompositeSineDeck` of ``deck``'s channels with every amplitude
    times ``scale`` and the same name: the ``amplitude_scale`` of a sine sea."""
    chans = scaled_amplitudes({ch: getattr(deck, ch) for ch in CHANNELS}, scale)
    return CompositeSineDeck(name=deck.name, **chans)
