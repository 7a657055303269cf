"""What a results file was produced with: the code commit and the weight hashes.

Every results JSON of ``ship-landing evaluate`` and ``ship-landing envelope`` carries
:func:`provenance` under ``"provenance"``, so a table can be traced to the exact code
and to the exact forecaster and policy weights behind it.

This is the one place that asks git which code a result came from: the command line
and every script under ``scripts/`` take the commit from :func:`git_commit` (or its
short form, :func:`commit_label`), each naming the tracked paths whose uncommitted
changes matter to its result."""

from __future__ import annotations

import hashlib
import subprocess
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from assets import ASSETS_DIR

__all__ = ["CODE_PATHS", "commit_label", "file_sha256", "git_commit", "provenance"]

_REPO = Path(__file__).resolve().parents[2]
CODE_PATHS = ("ship_landing_env", "predictors", "agents", "assets", "pyproject.toml")
"""What a result depends on: an edit here, not yet committed, marks it ``uncommitted_changes``."""


def file_sha256(path: Path) -> str:
    """The sha256 hex digest of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _git(*args: str) -> str | None:
    """``git ARGS`` in the checkout the package runs from, stripped; None when git is
    missing, fails or takes longer than 10 s."""
    try:
        out = subprocess.run(
            ["git", "-C", str(_REPO), *args], capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_commit(
    paths: Iterable[str] = CODE_PATHS, *, short: bool = False
) -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the checkout the package runs from; ``(None, None)``
    for an installed wheel or without git. ``dirty`` means tracked files under
    ``paths`` (paths from the repository root; by default the code and assets,
    :data:`CODE_PATHS`) differ from the commit; results written into ``results/``
    (or tables and figures into ``docs/``) do not count. ``short``: the abbreviated
    hash (``git rev-parse --short``)."""
    commit = _git("rev-parse", *(["--short"] if short else []), "HEAD")
    if commit is None:
        return None, None
    status = _git("status", "--porcelain", "--untracked-files=no", "--", *paths)
    return commit, bool(status)


def commit_label(paths: Iterable[str] = CODE_PATHS) -> str:
    """The short commit, with ``+changes`` when tracked files under ``paths`` differ
    from it (:func:`git_commit`); ``"unknown"`` without git."""
    commit, dirty = git_commit(paths, short=True)
    if commit is None:
        return "unknown"
    return commit + ("+changes" if dirty else "")


def _policy_files(policies: Iterable[str]) -> list[Path]:
    from agents.policies.ensemble import is_manifest, member_paths
    from agents.policies.registry import resolve_policy_path

    files: list[Path] = []
    zips: list[Path] = []
    for name in policies:
        path = resolve_policy_path(name)
        if path is None:
            continue
        if is_manifest(path):  # the manifest and each member's files
            files.append(path)
            zips.extend(member_paths(path))
        else:
            zips.append(path)
    if zips:  # saved agents need the [agents] extra's SB3 loader; scripted rules do not
        from agents.policies.sb3 import vecnormalize_path
    for zip_path in zips:
        files.append(zip_path)
        norm = vecnormalize_path(zip_path)  # the statistics the agent loads, not a neighbour's
        if norm is not None:
            files.append(norm)
    return files


def provenance(policies: Iterable[str] = ()) -> dict[str, Any]:
    """``commit``, ``uncommitted_changes``, the package ``version``, and the sha256 of
    every shipped forecaster weight file and of the saved agents among ``policies``
    (scripted rules have none)."""
    from ship_landing_env import __version__

    commit, dirty = git_commit()
    weights = {
        f"forecaster/{p.name}": file_sha256(p)
        for p in sorted((ASSETS_DIR / "forecaster").iterdir())
        if p.suffix in (".npz", ".json")
    }
    for p in _policy_files(policies):
        try:
            key = str(p.resolve().relative_to(ASSETS_DIR))
        except ValueError:
            key = str(p)
        weights[key] = file_sha256(p)
    return {
        "commit": commit,
        "uncommitted_changes": dirty,
        "version": __version__,
        "weights_sha256": weights,
    }
