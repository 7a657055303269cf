"""Validation of the irregular-sea options: every error names the field and
its allowed range (``ValueError("field: must be …, got …")``). What counts as a
number is the package's one rule (:mod:`ship_landing_env.validation`); these
checks only word the allowed range for the sea's options."""

from __future__ import annotations

from typing import Any

import numpy as np

from ship_landing_env.seas.spectrum import SEA_STATES
from ship_landing_env.validation import check_integer, check_number

__all__ = ["check_gamma", "check_int", "check_real", "check_sea_state", "fail", "value_or_range"]

SPECTRA = {"jonswap": None, "bretschneider": 1.0, "ittc": 1.0, "pierson_moskowitz": 1.0}
"""Spectrum names and their fixed γ (None: γ from the ``gamma`` option)."""


def fail(name: str, allowed: str, value: Any) -> ValueError:
    return ValueError(f"{name}: must be {allowed}, got {value!r}")


def check_real(name: str, value: Any, lo: float, hi: float, allowed: str) -> float:
    """A finite number in ``[lo, hi]`` (:func:`check_number`), or the error saying ``allowed``."""
    try:
        return check_number(name, value, lo, hi)
    except ValueError:  # ArgumentTypeError too
        raise fail(name, allowed, value) from None


def value_or_range(
    name: str,
    value: Any,
    default: tuple[float, float],
    lo: float,
    hi: float,
    unit: str,
    rng: np.random.Generator,
) -> float:
    """A fixed value, or a draw from ``(lo, hi)`` / the default range when None."""
    allowed = (
        f"a number in [{lo:g}, {hi:g}] {unit}, a (lo, hi) range inside it with lo <= hi, "
        f"or None (drawn from {default[0]:g}-{default[1]:g} {unit})"
    )
    if value is None:
        value = default
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise fail(name, allowed, value)
        a, b = (check_real(name, v, lo, hi, allowed) for v in value)
        if a > b:
            raise fail(name, allowed, value)
        return float(rng.uniform(a, b))
    return check_real(name, value, lo, hi, allowed)


def check_sea_state(sea_state: Any, hs_m: Any, tp_s: Any) -> int | None:
    allowed = f"an integer sea state in {min(SEA_STATES)}-{max(SEA_STATES)}"
    if sea_state is None:
        if hs_m is None or tp_s is None:
            raise fail("sea_state", allowed + " (None only with both hs_m and tp_s)", None)
        return None
    try:
        return check_integer("sea_state", sea_state, min(SEA_STATES), max(SEA_STATES))
    except ValueError:  # ArgumentTypeError too
        raise fail("sea_state", allowed, sea_state) from None


def check_gamma(spectrum: Any, gamma: Any) -> float:
    if not isinstance(spectrum, str) or spectrum not in SPECTRA:
        raise fail("spectrum", f"one of {', '.join(SPECTRA)}", spectrum)
    g = check_real("gamma", gamma, 1.0, 10.0, "a peak enhancement factor in [1, 10]")
    fixed = SPECTRA[spectrum]
    if fixed is not None:
        if g not in (1.0, 3.3):
            raise fail("gamma", f"1 (or left at its default) for spectrum {spectrum!r}", gamma)
        return fixed
    return g


def check_int(name: str, value: Any, lo: int, hi: int) -> int:
    """An integer in ``lo..hi`` (:func:`check_integer`)."""
    return check_integer(name, value, lo, hi)
