"""Irregular seas: a frigate's deck answering a random directional wave spectrum.

The sea is a sum of many wave components with random (Rayleigh) amplitudes;
the ship answers each one linearly through its RAOs at the frequency it meets
the wave with, so the deck motion is again a sum of sinusoids, in *encounter*
frequency. :func:`irregular_deck` therefore returns a
:class:`~ship_landing_env.deck.CompositeSineDeck` (an :class:`IrregularSeaDeck`
that also carries the sea's parameters), which the sensor, the envs, the rest
code and the forecasters take unchanged.

Construction, per episode (all draws from ``rng``, in this order):

1. Hs and Tp from the NATO sea-state table (:func:`~.spectrum.draw_hs_tp`:
   Hs uniform in the band, Tp triangular over the range, mode at the most
   probable period) unless ``hs_m`` / ``tp_s`` are given.
2. Heading μ and speed U, uniform in their ranges when a range or None is given.
3. ``n_components`` (default 200) frequencies, one uniformly at random inside
   each of ``n_components`` bins over [max(0.2, 0.6 ωp), min(2.0, 5 ωp)] rad/s.
   The bins hold equal shares of ``S(ω)/max S + 0.1``, so they are narrow near
   the peak and still cover the tails. The spacing is irregular, with no common
   period, so the motion never repeats: the heave autocorrelation at lags of
   60–300 s stays around 0.2 (sampling noise of a finite sum; ≈ 0.1 with 2,000
   components, the continuous spectrum's own value).
4. Complex Gaussian coefficients ``c = √(S(ω) Δω) (g₁ + i g₂)``: Rayleigh
   amplitudes with E|c|²/2 = S Δω and uniform phases. Fixed amplitudes with
   random phases would distort wave-group statistics, and quiescent periods are
   exactly a wave-group statistic (Tucker, Challenor & Carter 1984, "Numerical
   simulation of a random sea: a common error and its effect upon wave group
   statistics", Appl. Ocean Res. 6(2)).
5. One direction per component, μ + θ with θ from the cos-2s spreading
   function (none when ``spreading_s`` is None: long-crested seas).

The wave at the ship's centre of gravity, moving at U, is
``η(t) = Re Σ c_i e^{−i ω_e,i t}``, ω_e = ω − ω² U cos μ / g (Lewis 1989). A
component with ω_e < 0 (the ship overtakes it) is the conjugate wave at |ω_e|.
Components whose |ω_e| falls below the table's 0.2 rad/s (encounter periods
over 31 s, near surf-riding in following seas) are dropped; their share of the
wave variance is ``sea.dropped_variance_fraction``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ship_landing_env import FLIGHT_DECK_LEVER_ARM
from ship_landing_env.deck.models import CHANNELS, CompositeSineDeck, scaled_amplitudes
from ship_landing_env.seas.options import (
    check_gamma,
    check_int,
    check_real,
    check_sea_state,
    value_or_range,
)
from ship_landing_env.seas.raos import load_rao_table
from ship_landing_env.seas.spectrum import (
    KNOT,
    draw_hs_tp,
    draw_spreading,
    encounter_frequency,
    jonswap,
)
from ship_landing_env.validation import check_number

__all__ = [
    "DEFAULT_HEADING_RANGE_DEG",
    "DEFAULT_N_COMPONENTS",
    "DEFAULT_SPEED_RANGE_KN",
    "DEFAULT_SPREADING_S",
    "FLIGHT_DECK_LEVER_ARM",
    "IRREGULAR_OPTIONS",
    "IrregularSeaDeck",
    "SeaInfo",
    "irregular_deck",
    "scaled_sea",
]

DEFAULT_HEADING_RANGE_DEG: tuple[float, float] = (0.0, 180.0)
"""Heading drawn uniformly from this range when ``heading_deg`` is None."""
DEFAULT_SPEED_RANGE_KN: tuple[float, float] = (0.0, 20.0)
"""Speed drawn uniformly from this range when ``speed_kn`` is None."""
MAX_SPEED_KN = 30.0
"""Highest speed accepted (a Knox-class frigate makes about 27 kn)."""
DEFAULT_N_COMPONENTS = 200
"""Wave components (and so sines per channel, less any dropped) of a sea."""
DEFAULT_SPREADING_S = 10.0
"""cos-2s spreading exponent: s ≈ 10 is a wind sea (Mitsuyasu 1975; Goda 2010)."""

IRREGULAR_OPTIONS: tuple[str, ...] = (
    "sea_state",
    "heading_deg",
    "speed_kn",
    "hs_m",
    "tp_s",
    "spectrum",
    "gamma",
    "spreading_s",
    "n_components",
)
"""Keyword options of :func:`irregular_deck` besides ``rng`` (``sea_options`` keys)."""

BIN_FLOOR = 0.1
"""Uniform part of the density that places the frequency bins (see ``_bin_edges``)."""


@dataclass(frozen=True)
class SeaInfo:
    """Parameters and wave components of one irregular sea.

    ``omega`` (rad/s), ``direction_rad`` (relative to the ship, 0 following, π
    head seas) and ``coefficient`` (complex wave amplitude at G at t = 0, m)
    describe every wave component; ``omega_e`` is its signed encounter frequency
    and ``kept`` marks the components the deck motion contains."""

    sea_state: int | None
    hs_m: float
    tp_s: float
    gamma: float
    heading_deg: float
    speed_kn: float
    spreading_s: float | None
    omega: NDArray[np.float64]
    direction_rad: NDArray[np.float64]
    coefficient: NDArray[np.complex128]
    omega_e: NDArray[np.float64]
    kept: NDArray[np.bool_]
    band_rad_s: tuple[float, float]
    dropped_variance_fraction: float

    def spectrum(self, omega: ArrayLike) -> NDArray[np.float64]:
        """The sea's spectral density S(ω) (m²·s/rad)."""
        return jonswap(omega, self.hs_m, self.tp_s, self.gamma)

    def wave_elevation(self, t: ArrayLike) -> NDArray[np.float64]:
        """Wave elevation (m) at the moving centre of gravity, all components."""
        tt = np.asarray(t, dtype=float)
        phase = np.exp(-1j * np.multiply.outer(tt, self.omega_e))
        return np.real(phase @ self.coefficient)


@dataclass(frozen=True)
class IrregularSeaDeck(CompositeSineDeck):
    """A :class:`CompositeSineDeck` built from an irregular sea; ``sea`` holds its
    parameters and wave components. Channels refer to the centre of gravity."""

    sea: SeaInfo | None = field(default=None, compare=False, repr=False)


def irregular_deck(
    sea_state: int | None = 5,
    *,
    heading_deg: float | tuple[float, float] | None = None,
    speed_kn: float | tuple[float, float] | None = None,
    rng: np.random.Generator | int | None = None,
    hs_m: float | None = None,
    tp_s: float | None = None,
    spectrum: str = "jonswap",
    gamma: float = 3.3,
    spreading_s: float | None = DEFAULT_SPREADING_S,
    n_components: int = DEFAULT_N_COMPONENTS,
) -> IrregularSeaDeck:
    """Deck motion of the frigate in a random irregular sea.

    Parameters
    ----------
    sea_state : int or None
        NATO sea state 2–8; Hs and Tp are drawn from its row of the table.
        None is allowed when both ``hs_m`` and ``tp_s`` are given.
    heading_deg : float, (lo, hi) or None
        Wave heading relative to the ship, 0° following … 90° beam (waves from
        starboard) … 180° head seas; a range or None (0–180°) draws it.
    speed_kn : float, (lo, hi) or None
        Ship speed, 0–30 kn; a range or None (0–20 kn) draws it.
    rng : Generator, int or None
        Source of every random draw; an int seeds a new generator.
    hs_m, tp_s : float, optional
        Override the drawn significant wave height (0.05–20 m) and peak period (3–25 s).
    spectrum : str
        ``"jonswap"`` (γ = ``gamma``) or ``"bretschneider"`` / ``"ittc"`` /
        ``"pierson_moskowitz"`` (γ = 1).
    gamma : float
        JONSWAP peak enhancement, 1–10 (default 3.3).
    spreading_s : float or None
        cos-2s spreading exponent (0.5–100); None gives long-crested waves.
    n_components : int
        Wave components, 16–2000 (default 200).

    Returns
    -------
    IrregularSeaDeck
        Channels [heave m, pitch rad, roll rad] of the centre of gravity; use
        :data:`FLIGHT_DECK_LEVER_ARM` for the pad.

    Raises
    ------
    ValueError
        Naming the field and its allowed range, for any bad option.
    """
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    state = check_sea_state(sea_state, hs_m, tp_s)
    g = check_gamma(spectrum, gamma)
    n = check_int("n_components", n_components, 16, 2000)
    if spreading_s is not None:
        spreading_s = check_real("spreading_s", spreading_s, 0.5, 100.0, "in [0.5, 100] or None")
    hs_fix = None if hs_m is None else check_real("hs_m", hs_m, 0.05, 20.0, "in [0.05, 20] m")
    tp_fix = None if tp_s is None else check_real("tp_s", tp_s, 3.0, 25.0, "in [3, 25] s")
    hs, tp = draw_hs_tp(state, gen) if state is not None else (0.0, 0.0)
    hs = hs if hs_fix is None else hs_fix
    tp = tp if tp_fix is None else tp_fix
    heading = value_or_range(
        "heading_deg", heading_deg, DEFAULT_HEADING_RANGE_DEG, 0.0, 180.0, "deg", gen
    )
    speed = value_or_range(
        "speed_kn", speed_kn, DEFAULT_SPEED_RANGE_KN, 0.0, MAX_SPEED_KN, "kn", gen
    )
    return _build(state, hs, tp, g, heading, speed, spreading_s, n, gen)


def scaled_sea(deck: IrregularSeaDeck, scale: float) -> IrregularSeaDeck:
    """The same sea with every wave component's amplitude times ``scale`` (in (0, 2]):
    Hs × scale, the periods, directions and phases of the draw unchanged, and so
    the deck motion (linear in the waves) scaled by the same factor. A calm
    version of a sea for training curricula."""
    scale = check_number("amplitude_scale", scale, 0.0, 2.0, lo_open=True)
    chans = scaled_amplitudes({ch: getattr(deck, ch) for ch in CHANNELS}, scale)
    info = deck.sea
    if info is not None:
        info = replace(info, hs_m=info.hs_m * scale, coefficient=info.coefficient * scale)
    return IrregularSeaDeck(name=f"{deck.name} x{scale:g}", sea=info, **chans)


def _bin_edges(lo: float, hi: float, n: int, spectrum: Any) -> NDArray[np.float64]:
    """Edges of ``n`` frequency bins over [lo, hi], each holding an equal share of
    the density ``S(ω)/max S + BIN_FLOOR``: narrow bins where the sea has its
    energy, and still a fair number in the tails (where roll resonance may sit)."""
    grid = np.linspace(lo, hi, 4001)
    dens = spectrum(grid)
    dens = dens / max(float(dens.max()), 1e-300) + BIN_FLOOR
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(grid))])
    return np.interp(np.linspace(0.0, cdf[-1], n + 1), cdf, grid)


def _build(
    state: int | None,
    hs: float,
    tp: float,
    gamma: float,
    heading: float,
    speed: float,
    spreading_s: float | None,
    n: int,
    gen: np.random.Generator,
) -> IrregularSeaDeck:
    table = load_rao_table()
    w_min, w_max = float(table.omega[0]), float(table.omega[-1])
    wp = 2.0 * math.pi / tp
    lo, hi = max(w_min, 0.6 * wp), min(w_max, 5.0 * wp)
    edges = _bin_edges(lo, hi, n, lambda w: jonswap(w, hs, tp, gamma))
    dw = np.diff(edges)
    omega = edges[:-1] + gen.uniform(size=n) * dw
    s = jonswap(omega, hs, tp, gamma)
    coef = np.sqrt(s * dw) * (gen.normal(size=n) + 1j * gen.normal(size=n))
    mu = math.radians(heading)
    offsets = draw_spreading(spreading_s, n, gen) if spreading_s is not None else np.zeros(n)
    direction = mu + offsets
    omega_e = encounter_frequency(omega, direction, speed * KNOT)
    kept = np.abs(omega_e) >= w_min
    variance = np.abs(coef) ** 2
    dropped = float(variance[~kept].sum() / max(variance.sum(), 1e-300))

    x = table.response(omega[kept], direction[kept], omega_e[kept])  # (K, 6)
    wave = np.where(omega_e[kept] < 0, np.conj(coef[kept]), coef[kept])
    motion = x * wave[:, None]
    freq = np.abs(omega_e[kept])
    chans = {}
    for name, dof in (("heave", 2), ("pitch", 4), ("roll", 3)):
        z = motion[:, dof]
        chans[name] = np.stack([np.abs(z), freq, np.mod(0.5 * np.pi - np.angle(z), 2 * np.pi)], 1)
    info = SeaInfo(
        sea_state=state,
        hs_m=hs,
        tp_s=tp,
        gamma=gamma,
        heading_deg=heading,
        speed_kn=speed,
        spreading_s=spreading_s,
        omega=omega,
        direction_rad=direction,
        coefficient=coef,
        omega_e=omega_e,
        kept=kept,
        band_rad_s=(lo, hi),
        dropped_variance_fraction=dropped,
    )
    label = f"irregular SS{state}" if state is not None else "irregular"
    name = f"{label} Hs {hs:.2f} m Tp {tp:.1f} s mu {heading:.0f} deg U {speed:.1f} kn"
    return IrregularSeaDeck(name=name, sea=info, **chans)
