"""Keyword arguments of the ShipLanding environments (defaults and validation), and
the checks of what the environments are handed at run time: actions and forecasts.

Every invalid value raises ``ValueError`` naming the field and its allowed range;
a value of the wrong type (``lever_arm="12"``, ``max_roll_rad=True``,
``render_mode=1``) raises :class:`~ship_landing_env.validation.ArgumentTypeError`,
a ``TypeError`` that is also a ``ValueError``. Numbers follow the one rule of
:mod:`ship_landing_env.validation`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck import (
    SENSOR_NOISE_LEVELS,
    preset_names,
    preset_options,
    seas_taking,
    sensor_noise_std,
)
from ship_landing_env.deck.rest import RestCriteria
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.validation import (
    ArgumentTypeError,
    check_integer,
    check_number,
    check_vector,
    describe,
    did_you_mean,
    join_or,
)

__all__ = [
    "CONTROL_RATES_HZ",
    "DEFAULT_FORECASTER",
    "RENDER_MODES",
    "SENSOR_NOISE_MAX",
    "LandingCriteria",
    "check_choice",
    "check_commit_action",
    "check_control_hz",
    "check_forecast",
    "check_landing_action",
    "check_landing_criteria",
    "check_lever_arm",
    "check_range",
    "check_render_mode",
    "check_rest_criteria",
    "check_sensor_noise",
    "keyword_hint",
    "keyword_parameters",
    "unknown_keyword_error",
]

DEFAULT_FORECASTER = "lstm"
"""The forecaster an environment uses unless told otherwise: the shipped
multi-horizon LSTM (torch-free inference)."""

CONTROL_RATES_HZ: tuple[int, ...] = (10, 12, 15, 16, 20, 24, 30, 40, 48, 60, 80, 120, 240)
"""Divisors of the 240 Hz physics rate accepted as control rates."""

SENSOR_NOISE_MAX: tuple[float, float, float] = (10.0, 0.5, 0.5)
"""Largest sensor noise standard deviations accepted, [heave m, pitch rad, roll rad]."""
_NOISE_CHANNELS = ("heave m", "pitch rad", "roll rad")
_T = TypeVar("_T")


class _RenderModes(list[str]):
    """``metadata["render_modes"]``: a list whose ``in`` raises a clear error for a
    value that is no mode name. ``gym.make`` tests the requested ``render_mode``
    with ``in`` before the constructor runs, and without this fails on
    ``render_mode=1`` with ``'int' object has no attribute 'endswith'``."""

    def __contains__(self, value: object) -> bool:
        if value is not None and not isinstance(value, str):
            raise ArgumentTypeError(
                f"render_mode: must be None, 'human' or 'rgb_array', got {describe(value)}"
            )
        return super().__contains__(value)


RENDER_MODES: list[str] = _RenderModes(["human", "rgb_array"])
"""The render modes (``None`` renders nothing); meant as ``metadata["render_modes"]``."""


def check_range(name: str, value: Any, lo: float, hi: float, lo_open: bool = True) -> float:
    """``value`` as a float inside ``(lo, hi]`` (``[lo, hi]`` with ``lo_open=False``);
    :func:`ship_landing_env.validation.check_number` with this module's defaults."""
    return check_number(name, value, lo, hi, lo_open=lo_open)


def check_choice(name: str, value: Any, allowed: Sequence[str | None]) -> Any:
    """``value`` if it is one of the names (or ``None``) in ``allowed``."""
    if value is not None and not isinstance(value, str):
        raise ArgumentTypeError(f"{name}: must be one of {list(allowed)}, got {describe(value)}")
    if value not in allowed:
        raise ValueError(f"{name}: must be one of {list(allowed)}, got {value!r}")
    return value


def check_render_mode(value: Any) -> str | None:
    """``None``, ``"human"`` or ``"rgb_array"``."""
    return check_choice("render_mode", value, [None, *RENDER_MODES])


def check_control_hz(value: Any) -> int:
    """A control rate in :data:`CONTROL_RATES_HZ` (an integer)."""
    expected = f"a divisor of 240 Hz in {list(CONTROL_RATES_HZ)}"
    try:
        hz = check_integer("control_hz", value, 1, 240)
    except ArgumentTypeError:
        raise ArgumentTypeError(f"control_hz: must be {expected}, got {describe(value)}") from None
    except ValueError:
        hz = 0
    if hz not in CONTROL_RATES_HZ:
        raise ValueError(f"control_hz: must be {expected}, got {value!r}")
    return hz


def check_lever_arm(value: Any) -> tuple[float, float]:
    """Pad position (x fwd, y port) in m: two numbers, x in [-70, 70], y in [-7, 7]."""
    x, y = check_vector("lever_arm", value, (("x fwd", -70.0, 70.0), ("y port", -7.0, 7.0)))
    return x, y


def check_sensor_noise(value: Any) -> NDArray[np.float64]:
    """A level name of ``SENSOR_NOISE_LEVELS``, ``None`` (no noise) or three standard
    deviations [heave m, pitch rad, roll rad], each in [0, :data:`SENSOR_NOISE_MAX`]
    (10 m, 0.5 rad, 0.5 rad)."""
    if value is None or isinstance(value, str):
        return sensor_noise_std(value)
    if not isinstance(value, (Sequence, np.ndarray)):
        raise ArgumentTypeError(
            f"sensor_noise: expected a level name ({', '.join(SENSOR_NOISE_LEVELS)}), None or "
            f"three standard deviations [heave m, pitch rad, roll rad], got {describe(value)}"
        )
    bounds = tuple((c, 0.0, hi) for c, hi in zip(_NOISE_CHANNELS, SENSOR_NOISE_MAX))
    return np.array(check_vector("sensor_noise", value, bounds), dtype=np.float64)


def _criteria(name: str, cls: type[_T], value: Any) -> _T:
    """``cls()`` for None, ``value`` itself, or ``cls(**value)`` for a dict of its fields."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    allowed = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    if isinstance(value, Mapping):
        unknown = sorted((k for k in value if k not in allowed), key=str)
        if unknown:
            raise ValueError(f"{name}: unknown field(s) {unknown}; allowed: {', '.join(allowed)}")
        return cls(**value)
    raise ArgumentTypeError(
        f"{name}: expected a {cls.__name__}, a dict of its fields ({', '.join(allowed)}) or "
        f"None, got {describe(value)}"
    )


def check_landing_criteria(value: Any) -> LandingCriteria:
    """A :class:`LandingCriteria`, a dict of its fields or ``None`` (the defaults)."""
    return _criteria("landing_criteria", LandingCriteria, value)


def check_rest_criteria(value: Any) -> RestCriteria:
    """A :class:`~ship_landing_env.deck.rest.RestCriteria`, a dict of its fields or ``None``.
    Ranges: ``max_roll_rad`` and ``max_pitch_rad`` in (0, π/2],
    ``max_pad_vertical_speed_mps`` in (0, 20], ``securing_time_s`` in [0, 60]."""
    return _criteria("rest_criteria", RestCriteria, value)


def check_forecast(forecast: Any, horizon: int, name: str) -> NDArray[np.float64]:
    """A forecaster's output as a float64 array of shape ``(horizon, 3)`` with finite values.

    ``name`` names the forecaster in the error (for example its class name). A
    wrong type raises :class:`~ship_landing_env.validation.ArgumentTypeError`, a
    wrong shape or NaN/infinity ``ValueError``; each message says what ``predict``
    returned. A float64 array of the right shape is returned as it is (no copy).
    """
    expected = f"finite [heave m, pitch rad, roll rad] rows of shape ({horizon}, 3)"
    what = f"forecaster {name}: predict returned"
    try:
        arr = np.asarray(forecast)
    except (TypeError, ValueError):  # e.g. ragged nested lists
        arr = np.asarray(None)
    if arr.dtype.kind not in "iuf":
        raise ArgumentTypeError(f"{what} {describe(forecast)}; expected {expected}")
    if arr.shape != (horizon, 3):
        raise ValueError(f"{what} an array of shape {arr.shape}; expected {expected}")
    out = arr.astype(np.float64, copy=False)
    finite = np.isfinite(out)
    if not finite.all():
        rows = np.flatnonzero(~finite.all(axis=1)).tolist()
        raise ValueError(
            f"{what} {int(out.size - finite.sum())} NaN or infinite values (rows {rows}); "
            f"expected {expected}"
        )
    return out


def check_landing_action(action: Any) -> list[float]:
    """A Landing-v0 action as 4 floats: floating-point numbers of shape ``(4,)`` (list,
    tuple or array), as ``Box(-1, 1, (4,), float32)`` holds.

    NaN entries stay NaN (the env maps them to 0 before clipping); any other
    shape, or entries that are not floating point (bools, integers, strings, None), raise:
    a bool or integer array is not in the Box (Gymnasium's ``Box.contains`` says the same),
    and ``True`` read as full authority is a silent mistake."""
    try:
        a = np.asarray(action)
    except (TypeError, ValueError):  # e.g. ragged nested lists
        a = np.asarray(None)
    if a.shape != (4,) or a.dtype.kind != "f":
        err = ValueError if a.dtype.kind in "iuf" else ArgumentTypeError
        raise err(
            f"action: must be 4 floating-point numbers, Box(-1, 1, (4,)), got {describe(action)}"
        )
    return np.asarray(a, dtype=np.float64).tolist()


def check_reset_options(options: Any, allowed: Sequence[str]) -> dict[str, Any]:
    """``reset(options=...)``: None or a dict whose keys are in ``allowed`` (the id's
    documented keys); anything else raises, naming the key and the allowed ones."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ArgumentTypeError(
            f"options: must be None or a dict with keys {list(allowed)}, got {describe(options)}"
        )
    for key in options:
        if key not in allowed:
            raise ValueError(
                f"options: unknown key {key!r}; allowed: "
                + (", ".join(repr(k) for k in allowed) if allowed else "none on this id")
            )
    return dict(options)


def check_seed(seed: Any) -> int | None:
    """``reset(seed=...)``: None or a non-negative integer, not a bool (``seed=True`` would
    be episode 1's seed, silently)."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)):
        raise ArgumentTypeError(f"seed: must be None or an integer >= 0, got {describe(seed)}")
    return seed  # Gymnasium checks the rest (a Python integer >= 0)


def check_commit_action(action: Any) -> bool:
    """A Timing-v0 action: True for 1 (commit), False for 0 (hold).

    Accepts what ``Discrete(2)`` contains: Python and numpy integers 0 and 1 and
    0-d integer arrays. Anything else (2, -1, NaN, 1.0, ``"1"``, shape ``(1,)``) raises."""
    if isinstance(action, (int, np.integer)):
        value = int(action)
    elif isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu":
        value = int(action)
    else:
        raise ArgumentTypeError(
            f"action: must be in Discrete(2) (0 hold, 1 commit), got {describe(action)}"
        )
    if value not in (0, 1):
        raise ValueError(f"action: must be in Discrete(2) (0 hold, 1 commit), got {action!r}")
    return value == 1


def _nested_keys(accepted: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """The keys of the dict-valued keyword arguments in ``accepted``: where a key
    given as a keyword of its own belongs."""
    from ship_landing_env.sim.descent import CappedDescentParams
    from ship_landing_env.sim.marine_wind import MarineWindSpec
    from ship_landing_env.sim.wind import WindSpec

    def names(*classes: Any) -> tuple[str, ...]:
        return tuple(dict.fromkeys(f.name for c in classes for f in fields(c)))

    homes = {
        "sea_options": tuple(dict.fromkeys(k for p in preset_names() for k in preset_options(p))),
        "wind": names(WindSpec, MarineWindSpec),
        "landing_criteria": names(LandingCriteria),
        "rest_criteria": names(RestCriteria),
        "descent": names(CappedDescentParams),
    }
    if "gear" in accepted:
        from ship_landing_env.envs.gear import GearDesign

        homes["gear"] = names(GearDesign)
    return {k: v for k, v in homes.items() if k in accepted}


def _home_text(key: str, home: str) -> str:
    if home != "sea_options":
        return home
    seas = [f'"{p}"' for p in seas_taking(key)]
    return f"sea_options, for sea={join_or(seas)}"


def keyword_hint(key: str, accepted: Sequence[str]) -> str:
    """What to say about ``key``, a keyword an environment does not take, given the
    keywords it does: the dict argument it is a key of (``sea_state``: a key of
    ``sea_options``), else the nearest accepted keywords, else ``""``."""
    places = [_home_text(key, home) for home, keys in _nested_keys(accepted).items() if key in keys]
    return f"it is a key of {join_or(places)}" if places else did_you_mean(key, accepted)


def unknown_keyword_error(owner: str, unknown: Sequence[str], accepted: Sequence[str]) -> Exception:
    """The error for keyword arguments an environment does not take, naming each one
    with its :func:`keyword_hint`, and every accepted keyword. An
    :class:`~ship_landing_env.validation.ArgumentTypeError`: a ``TypeError`` as
    Python raises for an unexpected keyword, and a ``ValueError`` as every other
    bad argument of the package."""
    parts = []
    for key in unknown:
        hint = keyword_hint(key, accepted)
        parts.append(f"{key}: not a keyword argument of {owner}" + (f"; {hint}" if hint else ""))
    return ArgumentTypeError(f"{'; '.join(parts)} (accepted keywords: {', '.join(accepted)})")


def keyword_parameters(cls: type, root: type, skipped: tuple[type, ...] = ()) -> tuple[str, ...]:
    """The keyword-only parameters of every ``__init__`` along ``cls``'s MRO that is
    a subclass of ``root`` (``skipped``: bases whose ``__init__`` is not called),
    the subclass's first, each name once."""
    import inspect

    names: list[str] = []
    for k in cls.__mro__:
        if not issubclass(k, root) or k in skipped:
            continue
        init = vars(k).get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        kw = inspect.Parameter.KEYWORD_ONLY
        names += [p.name for p in params if p.kind is kw and p.name not in names]
    return tuple(names)
