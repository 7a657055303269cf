"""Documented bounds of forecaster files and of the forecasters an environment takes.

A forecaster file (``ar_long.json``, ``kalman.json``, a linear ``.npz``, an LSTM
export) sets sizes that decide how much memory and time a forecast takes, so each
size has an upper bound, checked when the file is read: an ``ar_long.json`` with a
window of ``1e7`` fails at once, naming the file, the field and the range, instead
of allocating gigabytes. Weights are finite and at most :data:`WEIGHT_ABS_MAX` in
magnitude (a forecast from larger weights overflows the float32 observation), and
an ``.npz`` may inflate to at most :data:`NPZ_INFLATED_MAX_BYTES`.

The environments check any forecaster they are given (a name or an instance) the
same way at ``gym.make``: ``dt`` in [:data:`DT_MIN_S`, :data:`DT_MAX_S`],
``window`` in 1..:data:`WINDOW_MAX`, ``horizon`` in 1..:data:`HORIZON_MAX`
(``ship_landing_env.envs.deck_observer.resolve_forecaster``).

=======================  ===================  ====================================
field                    allowed              why
=======================  ===================  ====================================
``dt``                   0.01 … 10 s          samples per control step, rest time
``window``               1 … 100,000          history rows kept and fitted
``horizon``              1 … 10,000           forecast rows in the observation
``order`` (AR)           1 … 1,000            the Gram matrix is (order + 1)²
``nfft`` (Kalman)        window … 1,048,576   the periodogram's length
``hidden``, ``embed``    1 … 4,096            LSTM weights grow with the square
``layers``               1 … 16               LSTM layers
``bands``                2 … 4,096            spectral summary bands
``experts``              1 … 64               highway heads
``context``              window … 100,000     rows of the long-history summary
``context_every``        1 … 100,000          histories one summary is reused for
weights                  finite, ≤ 1e6        float32 observation
``.npz`` inflated size   ≤ 256 MiB            read before anything is unpacked
=======================  ===================  ====================================

The shipped files are far inside these bounds (largest window 600, order 96,
weight 113).
"""

from __future__ import annotations

import math
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "AR_ORDER_MAX",
    "DT_MAX_S",
    "DT_MIN_S",
    "FILE_INTEGER_FIELDS",
    "HORIZON_MAX",
    "LSTM_LAYERS_MAX",
    "LSTM_WIDTH_MAX",
    "NFFT_MAX",
    "NPZ_INFLATED_MAX_BYTES",
    "WEIGHT_ABS_MAX",
    "WINDOW_MAX",
    "check_file_fields",
    "check_file_weights",
    "check_npz_size",
]

DT_MIN_S = 0.01
"""Shortest forecaster sample interval (s): below it a control step reads dozens of
samples and runs the forecaster for each."""
DT_MAX_S = 10.0
"""Longest forecaster sample interval (s)."""
WINDOW_MAX = 100_000
"""Most history rows a forecaster may read."""
HORIZON_MAX = 10_000
"""Most forecast rows a forecaster may produce."""
AR_ORDER_MAX = 1_000
"""Highest AR order (the fit solves an ``order × order`` system per channel)."""
NFFT_MAX = 2**20
"""Longest Kalman periodogram (``nfft``)."""
LSTM_WIDTH_MAX = 4_096
"""Largest LSTM ``hidden``, ``embed`` and ``bands``."""
LSTM_LAYERS_MAX = 16
"""Most LSTM layers."""
LSTM_EXPERTS_MAX = 64
"""Most highway heads of an LSTM export."""
WEIGHT_ABS_MAX = 1e6
"""Largest weight magnitude in a forecaster file (the shipped ones stay below 120)."""
NPZ_INFLATED_MAX_BYTES = 256 * 2**20
"""Largest total size an ``.npz`` forecaster file may inflate to (256 MiB)."""

FILE_INTEGER_FIELDS: Mapping[str, tuple[int, int]] = {
    "window": (1, WINDOW_MAX),
    "horizon": (1, HORIZON_MAX),
    "order": (1, AR_ORDER_MAX),
    "nfft": (1, NFFT_MAX),
    "hidden": (1, LSTM_WIDTH_MAX),
    "embed": (1, LSTM_WIDTH_MAX),
    "bands": (2, LSTM_WIDTH_MAX),
    "layers": (1, LSTM_LAYERS_MAX),
    "experts": (1, LSTM_EXPERTS_MAX),
    "chunk": (1, WINDOW_MAX),
    "context": (1, WINDOW_MAX),
    "refit_every": (1, WINDOW_MAX),
}
"""Integer fields of forecaster files and their ranges (checked where present)."""


def _is_integer(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_file_fields(path: Path | str, fields: Mapping[str, Any], prefix: str = "") -> None:
    """Check the size fields of a forecaster file that ``fields`` holds (its config):
    each of :data:`FILE_INTEGER_FIELDS` present must be an integer in its range
    (an integral float such as ``1e7`` is judged by its value) and ``dt`` a number in
    [:data:`DT_MIN_S`, :data:`DT_MAX_S`]. ``ValueError`` naming the file, the field
    and the range otherwise. Other fields are left to the forecaster's own checks."""
    for key, (lo, hi) in FILE_INTEGER_FIELDS.items():
        if key not in fields or fields[key] is None:
            continue
        value = fields[key]
        number = isinstance(value, (int, float, np.integer, np.floating))
        if isinstance(value, (bool, np.bool_)) or not number:
            bad = True
        else:
            v = float(value)
            bad = not math.isfinite(v) or v != math.floor(v) or not lo <= v <= hi
        if bad:
            raise ValueError(
                f"path: {path}: {prefix}{key} must be an integer in {lo}..{hi}, got {value!r}"
            )
    if "dt" in fields and fields["dt"] is not None:
        dt = fields["dt"]
        ok = isinstance(dt, (int, float, np.integer, np.floating)) and not isinstance(
            dt, (bool, np.bool_)
        )
        if not ok or not DT_MIN_S <= float(dt) <= DT_MAX_S:
            raise ValueError(
                f"path: {path}: {prefix}dt must be a number of seconds in "
                f"[{DT_MIN_S:g}, {DT_MAX_S:g}], got {dt!r}"
            )


def check_file_weights(path: Path | str, arrays: Mapping[str, Any]) -> None:
    """Every numeric array of ``arrays`` finite and at most :data:`WEIGHT_ABS_MAX` in
    magnitude; ``ValueError`` naming the file, the entry and its largest magnitude."""
    for key, value in arrays.items():
        a = np.asarray(value)
        if a.dtype.kind not in "iufc" or a.size == 0:
            continue
        mag = np.abs(a)
        if not np.all(np.isfinite(mag)):
            raise ValueError(f"path: {path}: entry {key!r} holds NaN or infinite values")
        top = float(mag.max())
        if top > WEIGHT_ABS_MAX:
            raise ValueError(
                f"path: {path}: entry {key!r} holds a value of magnitude {top:.3g}, more than "
                f"the limit of {WEIGHT_ABS_MAX:g} (a damaged file?)"
            )


def check_npz_size(path: Path | str) -> None:
    """Check, from the archive's directory, that the ``.npz`` at ``path`` inflates to
    at most :data:`NPZ_INFLATED_MAX_BYTES`; ``ValueError`` naming the file, the limit
    and the measured size otherwise. A file that is not a zip is left to ``np.load``."""
    try:
        with zipfile.ZipFile(path) as zf:
            total = sum(info.file_size for info in zf.infolist())
    except (zipfile.BadZipFile, OSError, EOFError):
        return  # np.load gives its own error, which the loaders turn into one naming the file
    if total > NPZ_INFLATED_MAX_BYTES:
        raise ValueError(
            f"path: {path}: its entries inflate to {total} bytes, more than the limit of "
            f"{NPZ_INFLATED_MAX_BYTES} bytes ({NPZ_INFLATED_MAX_BYTES // 2**20} MiB)"
        )
