"""The waves of the ``-v2`` ship sea: the two-peak spectrum that splits a sea into a
wind sea and a swell (:func:`torsethaugen_partitions`), the cos-2s spreading of their
directions, and the random draw of every partition's components
(:func:`draw_components`).

:mod:`~ship_landing_env.seas.ship_sea` turns the drawn components into deck motion
(through :mod:`~ship_landing_env.seas.ship_response`); its docstring gives the sources
of the spectrum and of the spreading exponents.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ship_landing_env.seas.spectrum import jonswap

__all__ = [
    "SWELL_SPREADING_S",
    "WIND_SPREADING_S",
    "Partition",
    "draw_components",
    "torsethaugen_partitions",
    "torsethaugen_peak",
]

WIND_SPREADING_S = 10.0
"""cos-2s exponent of the wind sea (Mitsuyasu et al. 1975; Goda 2010: s ≈ 10)."""
SWELL_SPREADING_S = 50.0
"""cos-2s exponent of the swell (Goda 2010: 25 short, 75 long decay distance)."""
_BIN_FLOOR = 0.05  # uniform part of the bin-placing density (tails still sampled)
_MIN_PARTITION_COMPONENTS = 32


# --- the two-peak spectrum ---------------------------------------------------------------


@dataclass(frozen=True)
class Partition:
    """One peak of the sea: a spectrum of significant height ``hs_m`` and peak period
    ``tp_s`` with peak enhancement ``gamma``, in the ``"jonswap"`` (ω⁻⁵ tail) or
    ``"torsethaugen"`` (ω⁻⁴ tail) form, coming FROM ``from_deg`` (from the bow, + port)
    with cos-2s exponent ``spreading_s``; ``kind`` is ``"wind"`` or ``"swell"``."""

    kind: str
    hs_m: float
    tp_s: float
    gamma: float
    form: str
    from_deg: float
    spreading_s: float

    def spectrum(self, omega: ArrayLike) -> NDArray[np.float64]:
        """Spectral density S(ω) (m²·s/rad) of this partition."""
        if self.form == "jonswap":
            return jonswap(omega, self.hs_m, self.tp_s, self.gamma)
        return torsethaugen_peak(omega, self.hs_m, self.tp_s, self.gamma)


def torsethaugen_peak(omega: ArrayLike, hs_m: float, tp_s: float, gamma: float) -> NDArray:
    """One peak of the simplified Torsethaugen spectrum (m²·s/rad), DNV-RP-C205 (2021)
    §3.5.7 after Torsethaugen & Haver (2004):
    ``S(ω) = E G₀ A_γ ω̃⁻⁴ exp(−ω̃⁻⁴) γ^r``, ``ω̃ = ω Tp / 2π``, ``E = Hs² Tp / (32π)``,
    ``G₀ = 3.26``, ``A_γ = (1 + 1.1 (ln γ)^1.19) / γ``,
    ``r = exp(−(ω̃ − 1)² / (2σ²))``, σ = 0.07 below the peak and 0.09 above.
    With γ = 1 its variance is exactly Hs²/16 (G₀ = 4/Γ(3/4) to 3 digits)."""
    w = np.asarray(omega, dtype=float)
    pos = w > 0
    every = bool(pos.all())
    wn = (w if every else w[pos]) * tp_s / (2.0 * math.pi)
    sigma = np.where(wn <= 1.0, 0.07, 0.09)
    r = np.exp(-((wn - 1.0) ** 2) / (2.0 * sigma**2))
    a_gamma = (1.0 + 1.1 * math.log(gamma) ** 1.19) / gamma
    e = hs_m**2 * tp_s / (32.0 * math.pi)
    w4 = wn**-4.0
    value = e * 3.26 * a_gamma * w4 * np.exp(-w4) * gamma**r
    if every:
        return np.asarray(value, dtype=float).reshape(w.shape)
    out = np.zeros_like(w)
    out[pos] = value
    return out


def torsethaugen_partitions(
    hs_m: float,
    tp_s: float,
    wind_from_deg: float,
    swell_from_deg: float,
    wind_spreading_s: float = WIND_SPREADING_S,
    swell_spreading_s: float = SWELL_SPREADING_S,
) -> list[Partition]:
    """Wind-sea and swell partitions of a sea of total ``hs_m`` and peak ``tp_s``.

    Torsethaugen & Haver (2004), as in DNV-RP-C205 (2021) §3.5.7: with
    ``T_f = 6.6 Hs^{1/3}`` (the peak period of a fully developed sea),

    * wind-dominated, ``Tp ≤ T_f``: the wind sea ``H₁ = r Hs`` at Tp with
      ``γ = 35 (2π H₁ / g Tp²)^0.857``, ``r = 0.7 + 0.3 exp(−(2 ε_l)²)``,
      ``ε_l = (T_f − Tp) / (T_f − 2√Hs)``; a swell ``√(1 − r²) Hs`` at ``T_f + 2 s``, γ = 1;
    * swell-dominated, ``Tp > T_f``: the primary peak ``H₁ = r Hs`` at Tp with
      ``γ = 35 (2π Hs / g T_f²)^0.857 (1 + 6 ε_u)``, ``r = 0.6 + 0.4 exp(−(ε_u / 0.3)²)``,
      ``ε_u = (Tp − T_f) / (25 − T_f)``; a wind sea ``√(1 − r²) Hs`` at ``6.6 H₂^{1/3}``, γ = 1.

    ε is clamped to [0, 1] and γ to [1, 10]. At ``Tp = T_f`` both regimes give one peak
    holding all the energy: a fully developed wind sea. Its direction must then be the
    wind's, so the swell-dominated primary peak is given two directions, the swell's
    for a share ``w = 1 − exp(−(ε_u / 0.3)²)`` of its variance and the wind's for the
    rest (our choice: the same Gaussian as Torsethaugen's ``r``, so a peak well beyond
    the fully developed period, ε_u ≳ 0.5, is swell). Returns the partitions with
    non-zero height; their variances add up to Hs²/16.
    """
    tf = 6.6 * hs_m ** (1.0 / 3.0)
    wind = dict(kind="wind", form="torsethaugen", from_deg=wind_from_deg,
                spreading_s=wind_spreading_s)  # fmt: skip
    swell = dict(kind="swell", form="torsethaugen", from_deg=swell_from_deg,
                 spreading_s=swell_spreading_s)  # fmt: skip
    g = 9.81
    parts: list[Partition] = []
    if tp_s <= tf:
        tl = 2.0 * math.sqrt(hs_m)
        eps = min(max((tf - tp_s) / max(tf - tl, 1e-9), 0.0), 1.0)
        r = 0.7 + 0.3 * math.exp(-((2.0 * eps) ** 2))
        h1, h2 = r * hs_m, math.sqrt(max(1.0 - r * r, 0.0)) * hs_m
        gam = _clamp_gamma(35.0 * (2.0 * math.pi * h1 / (g * tp_s**2)) ** 0.857)
        parts.append(Partition(hs_m=h1, tp_s=tp_s, gamma=gam, **wind))  # type: ignore[arg-type]
        parts.append(Partition(hs_m=h2, tp_s=tf + 2.0, gamma=1.0, **swell))  # type: ignore[arg-type]
    else:
        eps = min(max((tp_s - tf) / (25.0 - tf), 0.0), 1.0)
        r = 0.6 + 0.4 * math.exp(-((eps / 0.3) ** 2))
        h1, h2 = r * hs_m, math.sqrt(max(1.0 - r * r, 0.0)) * hs_m
        gam = _clamp_gamma(35.0 * (2.0 * math.pi * hs_m / (g * tf**2)) ** 0.857 * (1 + 6 * eps))
        share = 1.0 - math.exp(-((eps / 0.3) ** 2))
        # the primary peak keeps its spectrum; its variance is shared by two directions
        for kind, frac in ((swell, share), (wind, 1.0 - share)):
            parts.append(Partition(hs_m=h1 * math.sqrt(frac), tp_s=tp_s, gamma=gam, **kind))  # type: ignore[arg-type]
        tp2 = 6.6 * h2 ** (1.0 / 3.0)
        if h2 > 0 and tp2 >= 1.0:
            parts.append(Partition(hs_m=h2, tp_s=tp2, gamma=1.0, **wind))  # type: ignore[arg-type]
    return [p for p in parts if p.hs_m > 1e-6 * hs_m]


def _clamp_gamma(gamma: float) -> float:
    return min(max(gamma, 1.0), 10.0)


# --- the components ----------------------------------------------------------------------


def _bin_edges(lo: float, hi: float, n: int, part: Partition) -> NDArray[np.float64]:
    """``n`` bins over [lo, hi] holding equal shares of ``S/max S + 0.05``: equal energy
    where the partition has it, and a few components in the tails."""
    grid = np.linspace(lo, hi, 201)
    dens = part.spectrum(grid)
    dens = dens / max(float(dens.max()), 1e-300) + _BIN_FLOOR
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(grid))])
    return np.interp(np.linspace(0.0, cdf[-1], n + 1), cdf, grid)


@lru_cache(maxsize=16)
def _spreading_cdf(s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tabulated CDF of ``D(θ) ∝ cos^{2s}(θ/2)`` on (−π, π] (2,001 points)."""
    theta = np.linspace(-math.pi, math.pi, 2001)
    dens = np.cos(theta / 2.0) ** (2.0 * s)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]))])
    return cdf / cdf[-1], theta


def _spreading_offsets(s: float, u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Direction offsets (rad) of the cos-2s function (Mitsuyasu et al. 1975) by
    inverting its tabulated CDF at the uniform draws ``u``."""
    cdf, theta = _spreading_cdf(float(s))
    return np.asarray(np.interp(u, cdf, theta))


def draw_components(
    parts: list[Partition], n: int, w_min: float, w_max: float, gen: np.random.Generator
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Frequencies, travel headings, coefficients and partition index of every component."""
    var = np.array([p.hs_m**2 / 16.0 for p in parts])
    counts = np.maximum(np.round(n * var / var.sum()).astype(int), _MIN_PARTITION_COMPONENTS)
    if any(p.form != "torsethaugen" for p in parts):
        return _draw_each(parts, counts, w_min, w_max, gen)
    bands = []
    for part in parts:
        wp = 2.0 * math.pi / part.tp_s
        bands.append((max(w_min, 0.6 * wp), min(w_max, 5.0 * wp)))
    lo, hi = np.array(bands).T
    grid = np.linspace(lo, hi, 201, axis=1)
    dens = _torsethaugen_rows(grid, parts)
    dens = dens / np.maximum(dens.max(axis=1), 1e-300)[:, None] + _BIN_FLOOR
    cdf = np.zeros_like(grid)
    np.cumsum(0.5 * (dens[:, 1:] + dens[:, :-1]) * np.diff(grid, axis=1), axis=1, out=cdf[:, 1:])
    left, width, u_bin, u_dir, normal = [], [], [], [], []
    for k, cnt in enumerate(counts):  # the draws in the order of _draw_each
        edges = np.interp(np.linspace(0.0, cdf[k, -1], cnt + 1), cdf[k], grid[k])
        left.append(edges[:-1])
        width.append(np.diff(edges))
        u_bin.append(gen.uniform(size=cnt))
        normal.append(gen.normal(size=(2, cnt)))
        u_dir.append(gen.uniform(size=cnt))
    dw, noise = np.concatenate(width), np.concatenate(normal, axis=1)
    w = np.concatenate(left) + np.concatenate(u_bin) * dw
    c = np.sqrt(_torsethaugen_rows(w, parts, counts) * dw) * (noise[0] + 1j * noise[1])
    dirs = np.concatenate([
        math.radians(p.from_deg) + math.pi + _spreading_offsets(p.spreading_s, u)
        for p, u in zip(parts, u_dir)
    ])  # fmt: skip
    return w, dirs, c, np.repeat(np.arange(len(parts)), counts)


def _torsethaugen_rows(
    w: NDArray[np.float64], parts: list[Partition], counts: NDArray[np.int64] | None = None
) -> NDArray[np.float64]:
    """:func:`torsethaugen_peak` of every partition at once, each element through the
    same operations as in a call per partition: ``w`` (frequencies > 0) holds one row
    per partition, or (with ``counts``) ``counts[k]`` frequencies of partition ``k``
    after each other."""
    tp, gamma, scale = np.array([
        (p.tp_s, p.gamma,
         p.hs_m**2 * p.tp_s / (32.0 * math.pi) * 3.26
         * ((1.0 + 1.1 * math.log(p.gamma) ** 1.19) / p.gamma))
        for p in parts
    ]).T  # fmt: skip
    if counts is None:
        tp, gamma, scale = tp[:, None], gamma[:, None], scale[:, None]
    else:
        tp, gamma, scale = (np.repeat(x, counts) for x in (tp, gamma, scale))
    wn = w * tp / (2.0 * math.pi)
    sigma = np.where(wn <= 1.0, 0.07, 0.09)
    r = np.exp(-((wn - 1.0) ** 2) / (2.0 * sigma**2))
    w4 = wn**-4.0
    return np.asarray(scale * w4 * np.exp(-w4) * gamma**r)


def _draw_each(
    parts: list[Partition],
    counts: NDArray[np.int64],
    w_min: float,
    w_max: float,
    gen: np.random.Generator,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """:func:`draw_components` one partition after the other (any spectral form)."""
    om, dirs, coef, idx = [], [], [], []
    for k, (part, cnt) in enumerate(zip(parts, counts)):
        wp = 2.0 * math.pi / part.tp_s
        lo, hi = max(w_min, 0.6 * wp), min(w_max, 5.0 * wp)
        edges = _bin_edges(lo, hi, int(cnt), part)
        dw = np.diff(edges)
        w = edges[:-1] + gen.uniform(size=cnt) * dw
        s = part.spectrum(w)
        c = np.sqrt(s * dw) * (gen.normal(size=cnt) + 1j * gen.normal(size=cnt))
        mu = math.radians(part.from_deg) + math.pi  # travel = from + 180°
        om.append(w)
        dirs.append(mu + _spreading_offsets(part.spreading_s, gen.uniform(size=cnt)))
        coef.append(c)
        idx.append(np.full(cnt, k))
    return np.concatenate(om), np.concatenate(dirs), np.concatenate(coef), np.concatenate(idx)
