"""What the scripts' result files share: the commit they ran at, where they go, and
writing them."""

from __future__ import annotations

import subprocess
from pathlib import Path

__all__ = ["commit_label", "git", "results_twin", "write_text"]

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
RESULTS = REPO / "results"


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


def results_twin(path: str | Path) -> Path:
    """Where the data behind a figure or table written to ``path`` goes: the same place
    under ``results/`` for a ``path`` under ``docs/`` (``docs/rl/x`` gives
    ``results/rl/x``; an absolute path under the repository's ``docs/`` its absolute
    twin), and ``path`` itself anywhere else. ``docs/`` keeps the pages and figures,
    ``results/`` the records they are made from."""
    p = Path(path)
    if p.is_absolute():
        try:
            return RESULTS / p.relative_to(DOCS)
        except ValueError:
            return p
    if p.parts[:1] == ("docs",):
        return Path("results", *p.parts[1:])
    return p
