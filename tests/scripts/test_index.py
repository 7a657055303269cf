"""scripts/README.md is the index of the scripts: one row per file, and the top level
holds only the entry points, the shared helpers and the product's commands."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts"
TOP_LEVEL_COMMANDS = {"benchmark.py", "reference_benchmark.py", "train_agent.py", "train_rllib.py"}
"""The commands a user of the product runs (scripts/README.md, Layout); every other
script is a study in scripts/studies/."""


def _rows() -> list[str]:
    """The first cell's link target of every table row of scripts/README.md."""
    text = (SCRIPTS / "README.md").read_text(encoding="utf-8")
    return re.findall(r"^\| \[[^\]]+\]\(([^)]+)\) \|", text, re.M)


def test_every_script_has_one_row() -> None:
    files = sorted(
        str(p.relative_to(SCRIPTS))
        for p in [*SCRIPTS.glob("*.py"), *SCRIPTS.glob("*.sh"), *SCRIPTS.glob("studies/*.py")]
        if p.name != "__init__.py"
    )
    rows = _rows()
    assert sorted(r for r in rows if not r.endswith("/")) == files
    assert "hyperparams/" in rows


def test_the_top_level_holds_entry_points_helpers_and_commands() -> None:
    others = sorted(
        p.name
        for p in SCRIPTS.glob("*.py")
        if not p.name.startswith("_") and p.name not in TOP_LEVEL_COMMANDS
    )
    assert not others, f"studies belong in scripts/studies/: {others}"
