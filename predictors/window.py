"""Landing-window probability: will the deck be at rest at the pad through a window?

:class:`PathWindowPredictor` turns a forecaster's predictive distribution into the
probability that the deck is at rest at the flight-deck pad throughout
``[lead_s, lead_s + securing_time_s]`` after the last history sample, by the rest
criteria of the environment's judge (|roll| ≤ 3°, |pitch| ≤ 2°, the pad's vertical
speed ≤ 1 m/s, for the 2-s securing time, by default).

How: the forecast errors of the three channels at the ``horizon`` leads are taken as
one Gaussian vector, ``e = σ ⊙ (L z)``, where ``σ`` is the forecaster's spread
(``predict_distribution``), ``z`` standard normal and ``L`` the Cholesky factor of the
*correlation* of the standardised errors across leads and channels (a ``3·horizon``
square matrix). That correlation is not assumed but measured: the empirical
correlation of ``(truth − mean) / σ`` over forecasts on fitting seas of the
training families (``scripts/studies/window_calibration.py``), so neighbouring leads
move together as they do in a real error, and heave and pitch errors at the pad
combine with their real correlation. ``paths`` joint paths ``mean + e`` (the same
standard normal draws every call: common random numbers, so the probability is a
smooth function of the forecast) each get a natural cubic spline through their rows,
read every 0.05 s for the angles and differentiated for the pad's vertical speed, as
the scripted ``forecast`` rule reads a forecast; the probability is the share of paths
at rest through the window.

The module imports nothing of the environment (``predictors`` is the lowest layer):
the criteria and the pad come as :class:`WindowLimits`, whose defaults are the
environment's ``RestCriteria()`` and flight-deck pad, and the pad's height is the
judge's ``h − x·sin θ + y·cos θ·sin φ`` (``ship_landing_env.deck.pad.pad_height``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from math import ceil, floor, isfinite
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from predictors._validation import check_integer, check_number
from predictors.base import check_history

__all__ = [
    "DEFAULT_WINDOW_PREDICTOR",
    "PathWindowPredictor",
    "WindowLimits",
    "load_window_predictor",
    "spline_operators",
    "window_predictor_names",
]


@dataclass(frozen=True)
class WindowLimits:
    """The rest criteria and the pad a window is judged by (SI; the environment's
    ``RestCriteria()`` and flight-deck pad (−55, 0) m by default)."""

    max_roll_rad: float = math.radians(3.0)
    max_pitch_rad: float = math.radians(2.0)
    max_pad_vertical_speed_mps: float = 1.0
    securing_time_s: float = 2.0
    lever_arm: tuple[float, float] = (-55.0, 0.0)

    def __post_init__(self) -> None:
        check_number("max_roll_rad", self.max_roll_rad, 0.0, 1.0, lo_open=True)
        check_number("max_pitch_rad", self.max_pitch_rad, 0.0, 1.0, lo_open=True)
        check_number(
            "max_pad_vertical_speed_mps", self.max_pad_vertical_speed_mps, 0.0, 20.0, lo_open=True
        )
        check_number("securing_time_s", self.securing_time_s, 0.0, 30.0)
        if len(self.lever_arm) != 2:
            raise ValueError(f"lever_arm: expected (x fwd, y port) in m, got {self.lever_arm!r}")
        for k, v in enumerate(self.lever_arm):
            check_number(f"lever_arm[{k}]", v, -200.0, 200.0)


def spline_operators(
    n: int, dt: float, step: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """A natural cubic spline through ``n`` values ``dt`` apart as linear maps: the
    times ``tau`` (every ``step`` from the first value to the last), and matrices
    ``V`` and ``S`` (len(tau), n) with the spline's values ``V @ y`` and slopes
    ``S @ y`` there. The second derivatives ``c`` at the knots solve the spline's
    tridiagonal system (natural ends ``c_0 = c_{n−1} = 0``); on each interval the
    spline is the linear interpolant plus the cubic terms of its two ``c``."""
    if n < 3:
        raise ValueError(f"n: a spline needs at least 3 values, got {n}")
    system = np.eye(n)
    rhs = np.zeros((n, n))
    for i in range(1, n - 1):
        system[i, i - 1 : i + 2] = (dt / 6.0, 2.0 * dt / 3.0, dt / 6.0)
        rhs[i, i - 1 : i + 2] = (1.0 / dt, -2.0 / dt, 1.0 / dt)
    curv = np.linalg.solve(system, rhs)  # c = curv @ y
    tau = step * np.arange(int(round((n - 1) * dt / step)) + 1)
    seg = np.minimum((tau // dt).astype(np.int64), n - 2)
    u = tau - seg * dt  # time into the interval
    w = dt - u
    rows = np.arange(len(tau))
    val = np.zeros((len(tau), n))
    slope = np.zeros((len(tau), n))
    val[rows, seg] = w / dt
    val[rows, seg + 1] = u / dt
    slope[rows, seg] = -1.0 / dt
    slope[rows, seg + 1] = 1.0 / dt
    a_i, a_j = (w**3 / dt - dt * w) / 6.0, (u**3 / dt - dt * u) / 6.0
    b_i, b_j = (dt - 3.0 * w**2 / dt) / 6.0, (3.0 * u**2 / dt - dt) / 6.0
    val += a_i[:, None] * curv[seg] + a_j[:, None] * curv[seg + 1]
    slope += b_i[:, None] * curv[seg] + b_j[:, None] * curv[seg + 1]
    return np.asarray(tau, dtype=np.float64), val, slope


_STEP_S = 0.05
"""Spacing of the spline times the window is read at (s), as the forecast rule reads."""


_FLOAT64 = np.dtype(np.float64)

_LEADS_KEPT = 4096
"""Leads whose spline-time range :meth:`PathWindowPredictor._columns` remembers."""


_AHEAD_S = 0.6
"""Window starts tabulated past the one asked (s): a forecast's age grows by up to
its ``dt`` (0.5 s) before the next one arrives."""


class _Paths:
    """One forecast's paths, as later calls with the same forecast read them: the
    forecast's bytes (the key), the paths' errors ``scale·std ⊙ unit`` (kept for the
    next forecast with the same spread), their normalised channels, and the tabulated
    windows (width → shares at rest for the starts ``first``, ``first + 1``, …)."""

    __slots__ = ("mean_key", "std_key", "scale", "errors", "chans", "at_rest", "first", "tables")

    def __init__(
        self,
        mean_key: bytes,
        std_key: bytes,
        scale: float,
        errors: NDArray[np.float64],
        chans: tuple[NDArray[np.float64], ...],
    ) -> None:
        self.mean_key, self.std_key, self.scale = mean_key, std_key, scale
        self.errors, self.chans = errors, chans
        self.at_rest: NDArray[np.bool_] | None = None  # (times from first, paths)
        self.first = 0
        self.tables: dict[int, list[float]] = {}


class PathWindowPredictor:
    """Probability of a landing window from joint paths of a forecaster's distribution.

    Parameters
    ----------
    forecaster
        Any forecaster with ``dt``, ``window``, ``horizon`` and ``predict_distribution``.
    correlation : array (3·horizon, 3·horizon)
        Correlation of the standardised errors, ordered lead-major (lead 0's heave,
        pitch, roll, then lead 1's, ...); symmetric with a unit diagonal.
    limits : WindowLimits
        The rest criteria and the pad.
    paths : int
        Joint paths per probability, 16–4,096 (default 128).
    seed : int
        Seed of the paths' standard normal draws (fixed: common random numbers).
    spread_scale : float
        Factor on the forecaster's spread for the paths, 0.2–3 (default 1; the shipped
        file's value, chosen on validation seas, by :func:`load_window_predictor`).
    """

    def __init__(
        self,
        forecaster: Any,
        correlation: ArrayLike,
        limits: WindowLimits | None = None,
        paths: int = 128,
        seed: int = 0,
        spread_scale: float = 1.0,
    ) -> None:
        self.forecaster = forecaster
        self.spread_scale = check_number("spread_scale", spread_scale, 0.2, 3.0)
        self.dt = float(forecaster.dt)
        self.window = int(forecaster.window)
        self.horizon = int(forecaster.horizon)
        self.limits = limits or WindowLimits()
        self.paths = check_integer("paths", paths, 16, 4096)
        size = 3 * self.horizon
        c = np.asarray(correlation, dtype=np.float64)
        if c.shape != (size, size) or not np.all(np.isfinite(c)):
            raise ValueError(
                f"correlation: expected finite numbers of shape ({size}, {size}) for a "
                f"horizon of {self.horizon}, got shape {c.shape}"
            )
        if not np.allclose(c, c.T, atol=1e-9) or not np.allclose(np.diag(c), 1.0, atol=1e-6):
            raise ValueError("correlation: must be symmetric with a unit diagonal")
        try:
            chol = np.linalg.cholesky(c + 1e-9 * np.eye(size))
        except np.linalg.LinAlgError:
            raise ValueError("correlation: must be positive definite") from None
        self.correlation = c
        z = np.random.default_rng(seed).standard_normal((self.paths, size))
        self._unit = (z @ chol.T).reshape(self.paths, self.horizon, 3)
        tau, val, slope = spline_operators(self.horizon, self.dt, _STEP_S)
        self._tau = tau + self.dt  # the first forecast row is dt after the last sample
        self._val_t, self._slope_t = np.ascontiguousarray(val.T), np.ascontiguousarray(slope.T)
        self._span = min(int(round(self.limits.securing_time_s / _STEP_S)) + 1, len(self._tau))
        """Spline times in a window of the securing time (both ends)."""
        self._ahead = int(round(_AHEAD_S / _STEP_S))
        self._shape = (self.horizon, 3)
        self._n = len(self._tau)
        self._first_s = float(self._tau[0])
        self._earliest_s = float(self._tau[0] - 1e-9)
        self._latest_s = float(self._tau[-1] + 1e-9)
        self._last: _Paths | None = None  # the last forecast's paths (a cache)
        self._windows: tuple[WindowLimits, dict[float, tuple[int, int] | None]] = (self.limits, {})

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_last"] = None  # caches, not the model
        state["_windows"] = (self.limits, {})
        return state

    @property
    def securing_time_s(self) -> float:
        return self.limits.securing_time_s

    # --- the window ----------------------------------------------------------------
    def _columns(self, lead_s: float) -> tuple[int, int] | None:
        """The spline times inside ``[lead, lead + securing]`` as an index range
        ``[lo, hi)``, or None when the window reaches outside the forecast (its
        probability is then 0: nothing is known there). Remembered per lead (the
        rule's leads repeat: the observation's forecast age steps with the env)."""
        limits, seen = self._windows
        if limits is not self.limits or len(seen) >= _LEADS_KEPT:
            limits, seen = self._windows = (self.limits, {})
        try:
            return seen[lead_s]
        except KeyError:
            cols = seen[lead_s] = self._find_columns(lead_s)
            return cols

    def _find_columns(self, lead_s: float) -> tuple[int, int] | None:
        """:meth:`_columns`, computed."""
        hi_t = lead_s + self.limits.securing_time_s
        if type(hi_t) is float:  # plain floats: the same arithmetic as numpy's float64
            first, earliest, latest = self._first_s, self._earliest_s, self._latest_s
        else:  # a numpy securing time: it meets the times' float64 as it always has
            first = self._tau[0]
            earliest, latest = first - 1e-9, self._tau[-1] + 1e-9
        if lead_s < earliest or hi_t > latest:
            return None
        n = self._n
        lo = ceil((lead_s - first) / _STEP_S - 1e-6)
        hi = floor((hi_t - first) / _STEP_S + 1e-6) + 1
        if lo < 0:
            lo = 0
        if hi > n:
            hi = n
        if hi <= lo:  # a window shorter than the spline's step: its nearest time
            lo = min(max(round((lead_s - first) / _STEP_S), 0), n - 1)
            hi = lo + 1
        return lo, hi

    def probability_from_distribution(
        self, mean: ArrayLike, std: ArrayLike, lead_s: float
    ) -> float | NDArray[np.float64]:
        """The probability from a forecast ``mean`` and ``std`` ((horizon, 3) or
        (B, horizon, 3), rows ``dt`` apart from ``dt`` after the last sample)."""
        lead = float(lead_s)
        if not isfinite(lead):
            raise ValueError(f"lead_s: must be a finite number of seconds, got {lead_s!r}")
        m = np.asarray(mean, dtype=_FLOAT64)
        s = np.asarray(std, dtype=_FLOAT64)
        if m.shape == self._shape == s.shape:
            cols = self._columns(lead)  # one forecast: the rule's call, every env step
            return 0.0 if cols is None else self._one(m, s, cols)
        if m.shape[-2:] != self._shape or s.shape != m.shape or m.ndim != 3:
            raise ValueError(
                f"mean/std: expected (horizon, 3) or (B, horizon, 3) with horizon "
                f"{self.horizon}, got {m.shape} and {s.shape}"
            )
        cols = self._columns(lead)
        if cols is None:
            return np.zeros(len(m))
        return np.array([self._one(m[b], s[b], cols) for b in range(len(m))])

    def _one(
        self, mean: NDArray[np.float64], std: NDArray[np.float64], cols: tuple[int, int]
    ) -> float:
        """The probability of one forecast over the spline times ``[lo, hi)``.

        Per forecast the paths are drawn once (the last forecast's are kept, known by
        its bytes); whether each path is at rest (roll, pitch and pad speed inside
        their limits) is decided at the window's spline times and those of the next
        :data:`_AHEAD_S` (the env's forecast stays the same for a few steps while the
        lead moves on), and the share of paths at rest through a window of the asked
        length is tabulated for every start there, so a later call with the same
        forecast is a look-up."""
        last = self._last
        if last is None or last.mean_key != mean.tobytes() or last.std_key != std.tobytes():
            std_key, scale = std.tobytes(), self.spread_scale
            if last is not None and last.std_key == std_key and last.scale == scale:
                errors = last.errors  # a new mean with the same spread, as mostly
            else:
                errors = (scale * std) * self._unit
            chans = self._channels(mean, errors)
            last = self._last = _Paths(mean.tobytes(), std_key, scale, errors, chans)
        lo, hi = cols
        width = hi - lo
        k = lo - last.first
        table = last.tables.get(width)
        if table is not None and 0 <= k < len(table):
            return table[k]
        span = self._span
        if width != span and width != span - 1:  # a short window at the horizon's end
            at_rest = self._at_rest(last.chans, lo, hi)
            return float(np.count_nonzero(at_rest.all(axis=0)) / self.paths)
        if last.at_rest is None or k < 0 or width > len(last.at_rest) - k:
            # the windows of both lengths a window of the securing time covers (its
            # ends on the 0.05-s grid or between two of its times) for every start from
            # lo on; each length's shares are counted when first asked
            end = min(hi + self._ahead, len(self._tau))
            last.at_rest, last.first, last.tables, k = self._at_rest(last.chans, lo, end), lo, {}, 0
        table = last.tables[width] = self._shares(last.at_rest, width)
        return table[k]

    def _channels(
        self, mean: NDArray[np.float64], errors: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The paths' roll, pitch and pad height at the forecast's rows, each divided
        by its limit ((paths, horizon) each), from the forecast's ``mean`` and the
        paths' ``errors`` (``spread_scale·std ⊙ unit``)."""
        lim = self.limits
        x, y = lim.lever_arm
        path = mean + errors  # (P, H, 3)
        pitch, roll = path[..., 1], path[..., 2]
        z = path[..., 0] - x * np.sin(pitch)
        if y != 0.0 or not isinstance(y, (int, float)):
            # with a plain y = 0 the term is ±0, or NaN where a roll is not finite (and
            # that path is then outside the roll limit at every time): no answer changes
            z = z + y * np.cos(pitch) * np.sin(roll)
        speed = 1.0 / lim.max_pad_vertical_speed_mps
        if speed != 1.0 or not isinstance(speed, float):  # z · 1.0 is z, bit for bit
            z = z * speed
        return roll * (1.0 / lim.max_roll_rad), pitch * (1.0 / lim.max_pitch_rad), z

    def _at_rest(
        self, chans: tuple[NDArray[np.float64], ...], lo: int, end: int
    ) -> NDArray[np.bool_]:
        """``out[t, p]``: path ``p`` at rest at spline time ``lo + t`` (``t < end − lo``):
        its roll, pitch and pad speed, each divided by its limit, at most 1 in
        magnitude."""
        val, slope = self._val_t[:, lo:end], self._slope_t[:, lo:end]
        worst = np.abs(chans[0] @ val)
        part = np.empty_like(worst)
        np.matmul(chans[1], val, out=part)
        np.maximum(worst, np.abs(part, out=part), out=worst)
        np.matmul(chans[2], slope, out=part)
        np.maximum(worst, np.abs(part, out=part), out=worst)
        return np.ascontiguousarray((worst <= 1.0).T)

    def _shares(self, at_rest: NDArray[np.bool_], width: int) -> list[float]:
        """The share of paths at rest through ``width`` spline times from each start
        ``0, 1, …, len(at_rest) − width``: "at rest through" tables of 1, 2, 4, …
        times, and a window as the two tables of the largest power of two in it,
        from its two ends."""
        through, size = at_rest, 1
        while 2 * size <= width:
            through = through[:-size] & through[size:]
            size *= 2
        n = len(at_rest) - width + 1
        window = through[:n] & through[width - size : width - size + n]
        return [count / self.paths for count in window.sum(axis=1).tolist()]

    def probability(self, history: ArrayLike, lead_s: float) -> float | NDArray[np.float64]:
        """The probability that the deck is at rest at the pad throughout
        ``[lead_s, lead_s + securing_time_s]`` after the last sample of ``history``
        ((window, 3) or (B, window, 3), as the forecaster's ``predict``)."""
        h, batched = check_history(history, self.window)
        mean, std = self.forecaster.predict_distribution(h if batched else h[0])
        return self.probability_from_distribution(mean, std, lead_s)


DEFAULT_WINDOW_PREDICTOR = "ar_long"
"""The window predictor of :func:`load_window_predictor` with no name: the paths of
``ar_long``'s distribution (the forecaster that refits to each sea)."""


def window_predictor_names() -> tuple[str, ...]:
    """Names :func:`load_window_predictor` takes: the forecasters with a shipped error
    correlation (``assets/forecaster/window_<name>.json``)."""
    from assets import asset_path

    folder = asset_path("forecaster")
    return tuple(sorted(p.stem[len("window_") :] for p in folder.glob("window_*.json")))


def load_window_predictor(
    name: str | None = None,
    *,
    lever_arm: tuple[float, float] | None = None,
    paths: int = 128,
    seed: int = 0,
    spread_scale: float | None = None,
    **limits: float,
) -> PathWindowPredictor:
    """The landing-window probability of a forecaster (default
    :data:`DEFAULT_WINDOW_PREDICTOR`): the forecaster with its shipped settings and the
    error correlation fitted for it on the training families' fitting seas
    (``python -m scripts.studies.window_calibration --mode fit``). ``lever_arm`` (default the
    frigate's flight deck) and the keywords of :class:`WindowLimits` set the pad and
    the rest criteria; ``paths`` and ``seed`` the joint paths; ``spread_scale`` (default
    the file's, chosen on validation seas) the factor on the forecaster's spread."""
    import json

    from assets import asset_path
    from predictors.registry import load_forecaster

    name = DEFAULT_WINDOW_PREDICTOR if name is None else name
    known = window_predictor_names()
    if name not in known:
        raise ValueError(f"name: no window predictor {name!r}; allowed: {', '.join(known)}")
    path = asset_path("forecaster", f"window_{name}.json")
    data = json.loads(path.read_text())
    if data.get("kind") != "window_paths" or "correlation" not in data:
        raise ValueError(f"{path}: not a window predictor file (kind window_paths)")
    forecaster = load_forecaster(str(data["forecaster"]))
    bad = sorted(set(limits) - (set(WindowLimits.__dataclass_fields__) - {"lever_arm"}))
    if bad:
        raise ValueError(f"load_window_predictor: unknown keyword(s) {bad}")
    lim = replace(WindowLimits(), **dict[str, Any](limits))
    if lever_arm is not None:
        lim = replace(lim, lever_arm=(float(lever_arm[0]), float(lever_arm[1])))
    scale = float(data.get("spread_scale", 1.0)) if spread_scale is None else spread_scale
    return PathWindowPredictor(forecaster, data["correlation"], lim, paths, seed, scale)
