"""A ship's six-degree-of-freedom motion per wave component, with the heading
autopilot of the ``-v2`` sea (:mod:`~ship_landing_env.seas.ship_sea`).

Each component's motion solves the six coupled equations of the capytaine table
(:mod:`~ship_landing_env.seas.raos`) at the encounter frequency, with the autopilot
added to the yaw row (:func:`wave_response`).

Heading autopilot
-----------------
Yaw has no hydrostatic restoring; a ship on a recovery course holds it with a PD
autopilot, which acts on the yaw motion as a spring ``K_p`` and a damper ``K_d``. By pole
placement on ``(I_zz + A_66) ψ̈ + K_d ψ̇ + K_p ψ = N`` (Fossen 2011, "Handbook of Marine
Craft Hydrodynamics and Motion Control", Wiley, §15.3 (PID pole placement):
``K_p = m ω_n²``, ``K_d = 2ζω_n m − d``), with the closed-loop natural period
``T_n = 30 s`` and damping ratio ``ζ = 0.7``: a course-keeping autopilot whose bandwidth
(0.21 rad/s) lies below the wave band, so it leaves the wave-frequency yaw to the waves
and removes the unbounded low-frequency drift. The rudder's sway force is neglected.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ship_landing_env.seas.raos import RaoTable, _bracket, load_rao_table

__all__ = [
    "AUTOPILOT_DAMPING_RATIO",
    "AUTOPILOT_PERIOD_S",
    "autopilot_gains",
    "block_columns",
    "table_gains",
    "wave_response",
]

AUTOPILOT_PERIOD_S = 30.0
"""Closed-loop natural period of the yaw autopilot (s); see the module docstring."""
AUTOPILOT_DAMPING_RATIO = 0.7
"""Closed-loop damping ratio of the yaw autopilot."""
_YAW = 5  # index of yaw in the table's dofs (surge, sway, heave, roll, pitch, yaw)
_DOF_OF = {"surge": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5}


def autopilot_gains(
    period_s: float = AUTOPILOT_PERIOD_S,
    damping_ratio: float = AUTOPILOT_DAMPING_RATIO,
    table: RaoTable | None = None,
) -> tuple[float, float]:
    """``(K_p N·m/rad, K_d N·m·s/rad)`` of the yaw autopilot by pole placement
    (Fossen 2011, §15.3): ``K_p = (I_zz + A₆₆) ω_n²``, ``K_d = 2ζω_n (I_zz + A₆₆) − B₆₆``
    with the added mass and radiation damping at ω_n (clamped to the table's range)."""
    tab = load_rao_table() if table is None else table
    wn = 2.0 * math.pi / period_s
    i = int(np.clip(np.searchsorted(tab.omega, wn), 0, len(tab.omega) - 1))
    inertia = float(tab.mass_matrix[_YAW, _YAW] + tab.added_mass[i, _YAW, _YAW])
    kp = inertia * wn * wn
    kd = max(2.0 * damping_ratio * wn * inertia - float(tab.radiation_damping[i, _YAW, _YAW]), 0.0)
    return kp, kd


@lru_cache(maxsize=16)
def table_gains(
    period_s: float, damping_ratio: float, ship: str = "frigate"
) -> tuple[float, float]:
    """:func:`autopilot_gains` of a shipped ship class's table (default the frigate),
    computed once per ship and gain choice."""
    return autopilot_gains(period_s, damping_ratio, load_rao_table(ship))


_BLOCKS = ((0, 2, 4), (1, 3, 5))
"""The table's symmetric (surge, heave, pitch) and antisymmetric (sway, roll, yaw) dofs:
the hull is port/starboard symmetric, so the table has no coupling between them and
the six equations are two independent 3 × 3 systems."""


_FINE_DW = 0.002
"""Spacing (rad/s) of the encounter-frequency grid of the inverse impedance."""
_FINE_MAX = 9.0
"""Top of that grid: 2 rad/s waves met head on at 30 kn are met at 8.3 rad/s."""


@lru_cache(maxsize=8)
def _inverse_impedance(
    gains: tuple[float, float], ship: str = "frigate"
) -> tuple[NDArray[np.complex128], ...]:
    """``H(ω)⁻¹`` per block, (G, 9) row-major, on the grid ``0.2 + k·_FINE_DW`` rad/s.

    ``H = C − ω²(M + A(ω)) − iω(B(ω) + B_visc)`` with A and B linear between the table's
    frequencies (clamped above 2 rad/s) and the autopilot's ``K_p``, ``K_d`` in the yaw
    row: exactly the equations of :meth:`RaoTable.response`, inverted once per gain
    pair. Between grid points the inverse is interpolated linearly: the narrowest
    feature, the roll resonance (half-width ζω ≈ 0.04 rad/s), spans 40 grid steps, so
    the interpolation is within 0.1 % of the exact solve (the frigate; every shipped
    class's roll damping is 7 % of critical, so its resonance is as wide)."""
    tab = load_rao_table(ship)
    w = tab.omega[0] + _FINE_DW * np.arange(int(round((_FINE_MAX - tab.omega[0]) / _FINE_DW)) + 1)
    wc = np.clip(w, tab.omega[0], tab.omega[-1])
    i = np.clip(np.searchsorted(tab.omega, wc, side="right") - 1, 0, len(tab.omega) - 2)
    fr = ((wc - tab.omega[i]) / (tab.omega[i + 1] - tab.omega[i]))[:, None, None]
    added = (1.0 - fr) * tab.added_mass[i] + fr * tab.added_mass[i + 1]
    rad = (1.0 - fr) * tab.radiation_damping[i] + fr * tab.radiation_damping[i + 1]
    out = []
    for dofs in _BLOCKS:
        ix = np.ix_(dofs, dofs)
        c = np.array(tab.stiffness[ix], dtype=float)
        b0 = np.array(tab.viscous_damping[ix], dtype=float)
        if _YAW in dofs:
            k = dofs.index(_YAW)
            c[k, k] += gains[0]
            b0[k, k] += gains[1]
        m = tab.mass_matrix[ix][None] + added[:, dofs][:, :, dofs]
        b = rad[:, dofs][:, :, dofs] + b0[None]
        h = c[None] - (w * w)[:, None, None] * m - 1j * w[:, None, None] * b
        inv = np.linalg.inv(h).reshape(-1, 9)
        inv.setflags(write=False)
        out.append(inv)
    return tuple(out)


_BLOCK_ORDER = _BLOCKS[0] + _BLOCKS[1]
"""The table's dofs in block order (surge, heave, pitch, sway, roll, yaw)."""


def block_columns(dofs: Sequence[str]) -> list[int]:
    """Columns of a :func:`wave_response` (dofs in block order) holding the named dofs
    (``"surge"``, ``"sway"``, ``"heave"``, ``"roll"``, ``"pitch"``, ``"yaw"``), in the
    order of ``dofs``."""
    return [_BLOCK_ORDER.index(_DOF_OF[name]) for name in dofs]


@lru_cache(maxsize=4)
def _excitation_corners(ship: str = "frigate") -> tuple[NDArray[np.float64], ...]:
    """The table's excitation at the four corners of every (frequency, heading) cell,
    (ω_i, μ_j), (ω_{i+1}, μ_j), (ω_i, μ_{j+1}), (ω_{i+1}, μ_{j+1}): four arrays of
    ``(4·C, 12)`` rows (the real and imaginary parts of the six dofs in block order) for
    the ``C = (W − 1)(H − 1)`` cells as tabulated, mirrored (sway, roll and yaw negated:
    waves from the other side), conjugated (met with ω_e < 0) and both: one gather per
    corner and component gives the interpolation's ends with the signs already applied."""
    f = load_rao_table(ship).excitation[:, :, list(_BLOCK_ORDER)]
    sign = np.array([1.0, 1.0, 1.0, -1.0, -1.0, -1.0])
    out = []
    for corner in (f[:-1, :-1], f[1:, :-1], f[:-1, 1:], f[1:, 1:]):
        c = corner.reshape(-1, 6)
        rows = np.concatenate([c, c * sign, np.conj(c), np.conj(c * sign)])
        arr = np.ascontiguousarray(rows).view(np.float64)
        arr.setflags(write=False)
        out.append(arr)
    return tuple(out)


@lru_cache(maxsize=8)
def _inverse_ends(
    gains: tuple[float, float], ship: str = "frigate"
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Both blocks' inverses of :func:`_inverse_impedance` as (G − 1, 36) real rows at grid
    points ``g`` and at ``g + 1``: the two ends of an interpolation, one gather each."""
    inv = np.concatenate(_inverse_impedance(gains, ship), axis=1).view(np.float64)  # (G, 36)
    lo, hi = np.ascontiguousarray(inv[:-1]), np.ascontiguousarray(inv[1:])
    lo.setflags(write=False)
    hi.setflags(write=False)
    return lo, hi


def wave_response(
    table: RaoTable,
    omega: NDArray[np.float64],
    heading: NDArray[np.float64],
    omega_e: NDArray[np.float64],
    gains: tuple[float, float],
    ship: str = "frigate",
) -> NDArray[np.complex128]:
    """Six-dof motion (N, 6) per metre of wave amplitude at |ω_e|, dofs in block order
    (:data:`_BLOCK_ORDER`): the equations of :meth:`RaoTable.response` (the excitation
    bilinear in (ω, μ) exactly as :meth:`RaoTable.excitation_at` gives it, conjugated
    where ω_e < 0; the radiation coefficients at |ω_e|) with the autopilot in the yaw
    row, through the tabulated inverse of :func:`_inverse_impedance`. ``table`` is
    ``load_rao_table(ship)``: ``ship`` keys the tabulated corners and inverses."""
    n, n_cells = len(omega), (len(table.omega) - 1) * (len(table.heading_deg) - 1)
    mu = np.mod(heading, 2.0 * np.pi)
    mirrored = mu > np.pi
    mu_deg = np.degrees(np.where(mirrored, 2.0 * np.pi - mu, mu))
    iw, fw = _bracket(table.omega, omega)
    ih, fh = _bracket(table.heading_deg, mu_deg)
    cell = iw * (len(table.heading_deg) - 1) + ih
    cell += n_cells * (mirrored + 2 * (omega_e < 0))
    gw, gh = (1 - fw)[:, None], (1 - fh)[:, None]
    fw, fh = fw[:, None], fh[:, None]
    c00, c10, c01, c11 = (c.take(cell, axis=0) for c in _excitation_corners(ship))
    c00 *= gw * gh
    c10 *= fw * gh
    c01 *= gw * fh
    c11 *= fw * fh
    c00 += c10
    c00 += c01
    c00 += c11
    force = c00.view(np.complex128).reshape(n, 2, 3)
    pos = (np.abs(omega_e) - table.omega[0]) / _FINE_DW
    lo, hi = _inverse_ends(gains, ship)
    i = np.clip(pos.astype(np.int64), 0, len(lo) - 1)
    fr = np.clip(pos - i, 0.0, 1.0)[:, None]
    inv = lo.take(i, axis=0)
    inv *= 1.0 - fr
    top = hi.take(i, axis=0)
    top *= fr
    inv += top
    h = inv.view(np.complex128).reshape(n, 2, 3, 3)
    return np.einsum("nbij,nbj->nbi", h, force).reshape(n, 6)
