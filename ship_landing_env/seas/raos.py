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
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DOFS", "HYDRO_ABS_MAX", "RAO_ABS_MAX", "RaoTable", "load_rao_table", "read_rao_table"]

DOFS: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Degrees of freedom of the table, in its axis order."""

RAO_ABS_MAX = 1e3
"""Largest RAO magnitude a table may hold (m/m, rad/m; the frigate's is 1.1)."""
HYDRO_ABS_MAX = 1e15
"""Largest magnitude of every other entry (SI; the frigate's largest, its
hydrostatic stiffness, is 1.1e10 and its excitation 1.8e8 N/m)."""
_ARRAYS = (
    "omega",
    "heading_deg",
    "mass_matrix",
    "hydrostatic_stiffness",
    "viscous_damping",
    "added_mass",
    "radiation_damping",
    "excitation",
    "rao",
)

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


@lru_cache(maxsize=8)
def load_rao_table(ship: str = "frigate") -> RaoTable:
    """The shipped table of a ship class (:data:`~ship_landing_env.seas.ships.SHIP_CLASSES`;
    default the frigate), loaded once; numpy only."""
    from assets import asset_path
    from ship_landing_env.seas.ships import ship_class

    stem = ship_class(ship).name
    return read_rao_table(
        asset_path("ship", f"{stem}_raos.npz"), asset_path("ship", f"{stem}_raos.json")
    )


def _check_table(path: Path, arrays: dict[str, NDArray[Any]]) -> None:
    """Every entry of the table present, shaped alike, finite and within its bound
    (:data:`RAO_ABS_MAX`, :data:`HYDRO_ABS_MAX`); ``ValueError`` naming the file and
    the field otherwise (a damaged asset)."""
    missing = [k for k in _ARRAYS if k not in arrays]
    if missing:
        raise ValueError(f"RAO table {path}: has no {', '.join(missing)}")
    w, h = arrays["omega"].shape, arrays["heading_deg"].shape
    shapes = {"omega": w, "heading_deg": h, "excitation": (*w, *h, 6), "rao": (*w, *h, 6)}
    shapes |= {k: (6, 6) for k in ("mass_matrix", "hydrostatic_stiffness", "viscous_damping")}
    shapes |= {k: (*w, 6, 6) for k in ("added_mass", "radiation_damping")}
    for key in _ARRAYS:
        a = arrays[key]
        if len(w) != 1 or len(h) != 1 or a.shape != shapes[key] or a.dtype.kind not in "iufc":
            raise ValueError(
                f"RAO table {path}: {key} has shape {a.shape} and dtype {a.dtype}; expected "
                f"numbers of shape {shapes[key] if len(w) == len(h) == 1 else '(W,) and (H,)'}"
            )
        limit = RAO_ABS_MAX if key == "rao" else HYDRO_ABS_MAX
        mag = np.abs(a)
        if not np.all(np.isfinite(mag)) or (mag.size and float(mag.max()) > limit):
            what = "NaN or infinite" if not np.all(np.isfinite(mag)) else f"{mag.max():.3g}"
            raise ValueError(
                f"RAO table {path}: {key} holds NaN, infinite or too large values (largest "
                f"magnitude {what}, limit {limit:g}): a damaged asset"
            )


def read_rao_table(npz_path: Path | str, json_path: Path | str) -> RaoTable:
    """A table from its ``.npz`` arrays and ``.json`` record (the layout of
    ``assets/ship/frigate_raos.*``), checked: ``ValueError`` naming the file and the
    field for a missing, misshapen, non-finite or out-of-bound entry. The values of
    a valid table are returned as they are stored."""
    from predictors.limits import check_npz_size

    npz_path, json_path = Path(npz_path), Path(json_path)
    check_npz_size(npz_path)
    try:
        with np.load(npz_path, allow_pickle=False) as d:
            arrays = {k: np.array(d[k]) for k in d.files}
    except (OSError, ValueError, EOFError) as err:
        raise ValueError(f"RAO table {npz_path}: cannot read it ({err})") from None
    try:
        meta = json.loads(json_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"RAO table {json_path}: cannot read it ({err})") from None
    _check_table(npz_path, arrays)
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
