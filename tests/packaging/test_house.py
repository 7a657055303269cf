"""House rules of the source tree: no Python or shell file outside ``tests/`` is longer
than 500 lines (``wc -l``), so each module stays one responsibility a reader can hold.

The files are the ones git tracks; without git (or outside a checkout, e.g. an
unpacked sdist) every file of the repository, less the virtual environments, the
build output and the tool caches."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_LINES = 500
SUFFIXES = (".py", ".sh")
SKIPPED_DIRS = frozenset(
    {
        ".git",
        ".venv",
        "venv",
        "env",
        "build",
        "dist",
        "__pycache__",
        ".mypy_cache",
        ".ruff_cache",
        ".pytest_cache",
        ".tox",
        "node_modules",
    }
)
"""Folders the walk without git never enters (and any ``*.egg-info``)."""
BEING_SPLIT: dict[str, str] = {}
"""Files over the limit whose split is under way elsewhere, and why they wait. An entry
must go as soon as its file is within the limit (the test says so)."""


def _git_files() -> list[str] | None:
    """The paths git tracks, or None without git or outside a checkout."""
    if shutil.which("git") is None:
        return None
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, timeout=60
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0 or not out.stdout:
        return None
    return [p for p in out.stdout.split("\0") if p]


def _walked_files() -> list[str]:
    """Every file under the repository root but those in :data:`SKIPPED_DIRS`."""
    found = []
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in SKIPPED_DIRS and not d.endswith(".egg-info")]
        rel = Path(folder).relative_to(ROOT)
        found += [(rel / name).as_posix() for name in files]
    return found


def source_files() -> list[str]:
    """The ``.py`` and ``.sh`` files outside ``tests/``, as paths from the root."""
    paths = _git_files()
    if paths is None:
        paths = _walked_files()
    return sorted(
        p
        for p in paths
        if p.endswith(SUFFIXES) and not p.startswith("tests/") and (ROOT / p).is_file()
    )


def line_count(path: Path) -> int:
    """Lines as ``wc -l`` counts them: the newline characters."""
    return path.read_bytes().count(b"\n")


def test_no_source_file_outside_tests_is_over_500_lines() -> None:
    files = source_files()
    assert any(p.startswith("ship_landing_env/") for p in files)  # the listing found the tree
    long = {p: n for p in files if (n := line_count(ROOT / p)) > MAX_LINES}
    over = [f"{p} ({n} lines)" for p, n in long.items() if p not in BEING_SPLIT]
    assert not over, (
        f"over {MAX_LINES} lines (split them by responsibility; tests/ is exempt): "
        + ", ".join(over)
    )
    done = [p for p in BEING_SPLIT if p not in long]
    assert not done, f"within {MAX_LINES} lines now: remove from BEING_SPLIT: {', '.join(done)}"


def test_the_walk_without_git_finds_the_same_files() -> None:
    """The fallback listing agrees with git on the files the rule checks (less the
    untracked ones a working copy may hold)."""
    tracked = _git_files()
    if tracked is None:
        return  # nothing to compare with; the walk is what the rule uses here
    walked = set(_walked_files())
    wanted = {p for p in tracked if p.endswith(SUFFIXES) and (ROOT / p).is_file()}
    assert wanted <= walked, sorted(wanted - walked)
