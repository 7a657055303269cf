"""Argument checks shared by the environments, the deck models and the forecasters.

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

The implementation is in ``predictors._validation``: the forecasters use the
same checks, and ``predictors`` never imports ``ship_landing_env``.
:func:`did_you_mean` words the suggestion of an error about an unknown name.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from predictors._validation import (
    ArgumentTypeError,
    check_integer,
    check_number,
    check_vector,
    describe,
    integer_range_text,
)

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
