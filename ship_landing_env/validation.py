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

from predictors._validation import (
    ArgumentTypeError,
    check_integer,
    check_number,
    check_vector,
    describe,
    did_you_mean,
    integer_range_text,
    join_or,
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
