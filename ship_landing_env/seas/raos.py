"""The frigate's response to waves, from the shipped capytaine table.

``assets/ship/frigate_raos.npz`` holds, on a grid of wave frequencies ω and
headings μ (0 following … 180° head seas, port/starboard symmetric), the
zero-speed hydrodynamics of a Knox-like frigate computed offline by
``scripts/studies/compute_raos.py`` (capytaine 3.0, linear potential flow): the mass and
hydrostatic matrices, the added mass A(ω) and radiation damping B(ω), the wave
excitation F(ω, μ) per metre of wave amplitude, a linear viscous roll damping,
and the zero-speed RAOs. ``assets/ship/frigate_raos.json`` documents the hull,
mesh, natural periods and damping choices.

At speed the ship meets each wave at the encounter frequency ω_e (Lewis 1989,
PNA Vol. III, ch. 8). We solve the six coupled rigid-body equations at |ω_e|,

    [−ω_e² (M + A(|ω_e|)) − i|ω_e| (B(|ω_e|) + B_visc) + C] X = F(ω, μ),

with the excitation taken at the wave frequency and heading (it depends on the
wave length along the hull) and the radiation coefficients at the encounter
frequency: the usual zero-speed-coefficient approximation of strip and panel
codes without forward-speed terms. At U = 0 this is exactly the table's RAO.
Complex amplitudes follow capytaine: a quantity is ``Re(X e^{−iωt})``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DOFS", "RaoTable", "load_rao_table"]

DOFS: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Degrees of freedom of the table, in its axis order."""

_MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
"""Sign of each dof's excitation when waves come from the other side."""


@dataclass(frozen=True)
class RaoTable:
    """Zero-speed hydrodynamic table of the frigate (SI units, dofs of :data:`DOFS`)."""

    omega: NDArray[np.float64]  # (W,) rad/s
    heading_deg: NDArray[np.float64]  # (H,) 0 … 180
    mass_matrix: NDArray[np.float64]  # (6, 6)
    stiffness: NDArray[np.float64]  # (6, 6)
    viscous_damping: NDArray[np.float64]  # (6, 6)
    added_mass: NDArray[np.float64]  # (W, 6, 6)
    radiation_damping: NDArray[np.float64]  # (W, 6, 6)
    excitation: NDArray[np.complex128]  # (W, H, 6) per m of wave amplitude
    rao: NDArray[np.complex128]  # (W, H, 6) zero-speed RAO, m/m and rad/m
    meta: dict[str, Any]

    def excitation_at(self, omega: ArrayLike, heading_rad: ArrayLike) -> NDArray[np.complex128]:
        """Excitation ``F`` (N, 6) at wave frequencies and headings (any angle, rad).

        Bilinear in (ω, μ) on the real and imaginary parts, clamped to the
        table's frequency range. Headings outside 0–180° use port/starboard
        symmetry (sway, roll and yaw change sign)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        mu = np.mod(np.atleast_1d(np.asarray(heading_rad, dtype=float)), 2.0 * np.pi)
        mirrored = mu > np.pi
        mu_deg = np.degrees(np.where(mirrored, 2.0 * np.pi - mu, mu))
        iw, fw = _bracket(self.omega, w)
        ih, fh = _bracket(self.heading_deg, mu_deg)
        f = self.excitation
        fw_, fh_ = fw[:, None], fh[:, None]
        out = (
            (1 - fw_) * (1 - fh_) * f[iw, ih]
            + fw_ * (1 - fh_) * f[iw + 1, ih]
            + (1 - fw_) * fh_ * f[iw, ih + 1]
            + fw_ * fh_ * f[iw + 1, ih + 1]
        )
        return np.asarray(np.where(mirrored[:, None], out * _MIRROR, out), dtype=np.complex128)

    def impedance(self, omega_e: ArrayLike) -> NDArray[np.complex128]:
        """Equation-of-motion matrix ``H(ω)`` (N, 6, 6) at encounter frequencies ω > 0."""
        w = np.atleast_1d(np.asarray(omega_e, dtype=float))
        i, f = _bracket(self.omega, w)
        f3 = f[:, None, None]
        a = (1 - f3) * self.added_mass[i] + f3 * self.added_mass[i + 1]
        b = (1 - f3) * self.radiation_damping[i] + f3 * self.radiation_damping[i + 1]
        w3 = w[:, None, None]
        return (
            -(w3**2) * (self.mass_matrix + a)
            - 1j * w3 * (b + self.viscous_damping)
            + self.stiffness
        )

    def response(
        self, omega: ArrayLike, heading_rad: ArrayLike, omega_e: ArrayLike
    ) -> NDArray[np.complex128]:
        """Motion (N, 6) per metre of wave amplitude, as complex amplitudes at |ω_e|.

        For ω_e < 0 the wave is seen with time running backwards
        (``e^{−iω_e t} = conj(e^{−i|ω_e| t})``): the force amplitude at |ω_e| is
        the complex conjugate of F. The caller conjugates the wave coefficient
        the same way (see :mod:`ship_landing_env.seas.irregular`)."""
        we = np.atleast_1d(np.asarray(omega_e, dtype=float))
        force = self.excitation_at(omega, heading_rad)
        force = np.where((we < 0)[:, None], np.conj(force), force)
        h = self.impedance(np.abs(we))
        return np.asarray(np.linalg.solve(h, force[..., None])[..., 0], dtype=np.complex128)


def _bracket(grid: NDArray[np.float64], x: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Left index and fraction of ``x`` in a sorted grid (clamped to its ends)."""
    xc = np.clip(x, grid[0], grid[-1])
    i = np.clip(np.searchsorted(grid, xc, side="right") - 1, 0, len(grid) - 2)
    frac = (xc - grid[i]) / (grid[i + 1] - grid[i])
    return i, frac


@lru_cache(maxsize=1)
def load_rao_table() -> RaoTable:
    """The shipped frigate table (loaded once; numpy only)."""
    from assets import asset_path

    with np.load(asset_path("ship", "frigate_raos.npz")) as d:
        arrays = {k: np.array(d[k]) for k in d.files}
    meta = json.loads(asset_path("ship", "frigate_raos.json").read_text())
    for v in arrays.values():
        v.setflags(write=False)
    return RaoTable(
        omega=arrays["omega"],
        heading_deg=arrays["heading_deg"],
        mass_matrix=arrays["mass_matrix"],
        stiffness=arrays["hydrostatic_stiffness"],
        viscous_damping=arrays["viscous_damping"],
        added_mass=arrays["added_mass"],
        radiation_damping=arrays["radiation_damping"],
        excitation=arrays["excitation"],
        rao=arrays["rao"],
        meta=meta,
    )
