"""Writing the scripts' result files, and where they go: records under ``results/``,
pages, tables and figures under ``docs/``. The commit they ran at comes from
:mod:`agents.evaluation.provenance` (``git_commit``, ``commit_label``)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["results_twin", "write_text"]

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
RESULTS = REPO / "results"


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


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path``, making its folder; an empty ``path`` ("") writes nothing."""
    if not str(path):
        return
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text)
