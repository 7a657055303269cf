"""Writing the scripts' result files. The commit they ran at comes from
:mod:`agents.evaluation.provenance` (``git_commit``, ``commit_label``)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_text"]


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path``, making its folder; an empty ``path`` ("") writes nothing."""
    if not str(path):
        return
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text)
