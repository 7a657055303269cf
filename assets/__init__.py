"""Data files shipped with ship-landing-env (URDFs, parameters, weights, policies)."""

from __future__ import annotations

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent


def asset_path(*parts: str) -> Path:
    """Path of a shipped asset; raises FileNotFoundError naming it when missing."""
    p = ASSETS_DIR.joinpath(*parts)
    if not p.exists():
        raise FileNotFoundError(f"asset not found: {'/'.join(parts)} (looked in {ASSETS_DIR})")
    return p
