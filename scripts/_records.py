"""What the scripts' result files share: the commit they ran at, and writing them."""

from __future__ import annotations

import subprocess
from pathlib import Path

__all__ = ["commit_label", "git", "write_text"]

REPO = Path(__file__).resolve().parents[1]


def git(*cmd: str) -> str:
    """``git CMD`` in the repository, stripped; ``"unknown"`` when git fails or is missing."""
    try:
        out = subprocess.run(["git", *cmd], cwd=REPO, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return out.stdout.strip()


def commit_label(paths: tuple[str, ...]) -> str:
    """``git rev-parse --short HEAD``, with ``+changes`` when tracked files under
    ``paths`` differ from it; ``"unknown"`` without git."""
    head = git("rev-parse", "--short", "HEAD")
    if head == "unknown":
        return head
    dirty = git("status", "--porcelain", "--untracked-files=no", "--", *paths)
    return head + ("+changes" if dirty else "")


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path``, making its folder; an empty ``path`` ("") writes nothing."""
    if not str(path):
        return
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text)
