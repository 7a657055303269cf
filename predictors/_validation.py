"""Argument checks shared by the environments, the deck models and the forecasters.

Import them from :mod:`ship_landing_env.validation`. They live here, in the
forecaster package, because ``predictors`` never imports ``ship_landing_env``
(which registers the environments) while the environments import ``predictors``.

One rule for what counts as a number, everywhere in the package:

* accepted: ``int``, ``float``, numpy integer and floating scalars
  (``np.float32(0.05)``) and 0-d numeric arrays; the checks return a plain
  ``float`` (or ``int``);
* rejected: ``bool`` and ``np.bool_`` (``True`` is not 1 here), strings
  (``"12"``), ``None``, arrays with one or more dimensions (they name their
  shape) and anything else.

Every error names the field and its allowed range. A value of the wrong type
raises :class:`ArgumentTypeError`, which is both a ``TypeError`` and a
``ValueError``, so code that catches the package's ``ValueError`` for a bad
argument sees it too.
"""

from __future__ import annotations

import difflib
import math
import reprlib
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "ArgumentTypeError",
    "check_integer",
    "check_number",
    "check_vector",
    "describe",
    "did_you_mean",
    "integer_range_text",
    "join_or",
]

_NUMBER_TYPES = (int, float, np.integer, np.floating)
_INTEGER_TYPES = (int, np.integer)
_repr = reprlib.Repr()
_repr.maxstring = 40
_repr.maxother = 60


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (a ``TypeError`` that is also a ``ValueError``)."""


def describe(value: Any) -> str:
    """A short description of ``value`` for an error message: an array by its
    shape and dtype, anything else by a shortened repr and its type."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    return f"{_repr.repr(value)} ({type(value).__name__})"


def join_or(words: list[str]) -> str:
    """``"a"``, ``"a or b"``, ``"a, b or c"``."""
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} or {words[-1]}"


def did_you_mean(word: object, choices: Iterable[str], n: int = 3) -> str:
    """``"did you mean 'forecaster'?"`` for the names of ``choices`` nearest to
    ``word`` (:func:`difflib.get_close_matches`, up to ``n``), ``""`` when none is
    near or ``word`` is not a string."""
    if not isinstance(word, str):
        return ""
    near = difflib.get_close_matches(word, list(choices), n=n, cutoff=0.6)
    if not near:
        return ""
    return f"did you mean {join_or([repr(c) for c in near])}?"


def _scalar(value: Any) -> Any:
    """A 0-d numeric array as its numpy scalar; anything else unchanged."""
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf":
        return value[()]
    return value


def _interval(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    lo_part = f"{'>' if lo_open else '>='} {lo}"
    hi_part = f"{'<' if hi_open else '<='} {hi}"
    if math.isinf(hi) and math.isinf(lo):
        return "a finite number"
    if math.isinf(hi):
        return f"a finite number {lo_part}"
    if math.isinf(lo):
        return f"a finite number {hi_part}"
    return f"a number in {'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"


def check_number(
    name: str,
    value: Any,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """``value`` as a finite ``float`` inside ``[lo, hi]`` (open ends on request).

    Raises :class:`ArgumentTypeError` for a bool, a string, an array of one or
    more dimensions or any other non-number, ``ValueError`` for NaN, infinity or
    a value outside the range; both messages name ``name`` and the range.
    """
    v = _scalar(value)
    expected = _interval(lo, hi, lo_open, hi_open)
    if not isinstance(v, _NUMBER_TYPES) or isinstance(v, bool):
        raise ArgumentTypeError(f"{name}: must be {expected}, got {describe(value)}")
    try:
        x = float(v)
    except OverflowError:  # an int beyond the float range
        x = math.inf
    inside = (x > lo if lo_open else x >= lo) and (x < hi if hi_open else x <= hi)
    if not (math.isfinite(x) and inside):
        raise ValueError(f"{name}: must be {expected}, got {_repr.repr(value)}")
    return x


def integer_range_text(lo: int, hi: int | None = None) -> str:
    """How every error names an integer range: ``an integer >= 1``, ``an integer in 2..8``."""
    return f"an integer >= {lo}" if hi is None else f"an integer in {lo}..{hi}"


def check_integer(name: str, value: Any, lo: int = 1, hi: int | None = None) -> int:
    """``value`` as an ``int`` in ``[lo, hi]`` (no upper bound when ``hi`` is None).

    Integers (Python or numpy, or 0-d integer arrays) and floats with an integral
    value (``20.0``) are accepted; bools, strings, fractional numbers and arrays
    are not.
    """
    v = _scalar(value)
    expected = integer_range_text(lo, hi)
    if isinstance(v, bool) or not isinstance(v, _NUMBER_TYPES):
        raise ArgumentTypeError(f"{name}: must be {expected}, got {describe(value)}")
    if not isinstance(v, _INTEGER_TYPES) and not float(v).is_integer():
        raise ValueError(f"{name}: must be {expected}, got {_repr.repr(value)}")
    n = int(v)
    if n < lo or (hi is not None and n > hi):
        raise ValueError(f"{name}: must be {expected}, got {_repr.repr(value)}")
    return n


def check_vector(
    name: str, value: Any, entries: Sequence[tuple[str, float, float]]
) -> tuple[float, ...]:
    """A fixed-length list, tuple or 1-D array of numbers, one per ``(label, lo, hi)``
    of ``entries``; entry ``i`` is checked with :func:`check_number` against the
    closed range ``[lo, hi]`` and named ``name[i] (label)``."""
    labels = ", ".join(label for label, _, _ in entries)
    expected = f"{len(entries)} numbers ({labels})"
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise ValueError(f"{name}: expected {expected}, got {describe(value)}")
    elif isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ArgumentTypeError(f"{name}: expected {expected}, got {describe(value)}")
    if len(value) != len(entries):
        got = f"{len(value)} entries: {_repr.repr(value)}"
        raise ValueError(f"{name}: expected {expected}, got {got}")
    return tuple(
        check_number(f"{name}[{i}] ({label})", v, lo, hi)
        for i, (v, (label, lo, hi)) in enumerate(zip(value, entries))
    )
