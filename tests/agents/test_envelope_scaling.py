"""scripts/studies/envelope_scaling.py on a tiny budget: one local worker, calm sea state 4
(``forecast`` lands within seconds), its JSON and Markdown record."""

from __future__ import annotations

import json
from pathlib import Path

from scripts._cli import parse
from scripts.studies.envelope_scaling import Args, main


def test_envelope_scaling_tiny(tmp_path: Path) -> None:
    args = parse(
        Args,
        ["--sea-state", "4", "--wind-speeds-kn", "0", "--wind-directions-deg", "0",
         "--episodes", "2", "--overhead-tasks", "6", "--batch", "3", "--backends", "local1",
         "--rounds", "1",
         "--out-json", str(tmp_path / "s.json"), "--out-md", str(tmp_path / "s.md")],
    )  # fmt: skip
    doc = main(args)
    assert doc == json.loads((tmp_path / "s.json").read_text())
    (row,) = doc["backends"]
    assert row["backend"] == "local1" and row["workers"] == 1 and row["round"] == 1
    assert row["throughput"]["episodes"] == 2 and row["throughput"]["tasks"] == 2
    assert row["overhead"]["tasks"] == 6 and row["batched"]["tasks"] == 2
    assert row["overhead"]["steady_tasks"] == 5  # the worker's first task left out
    assert row["overhead"]["overhead_per_task_s"] > 0.0
    assert doc["identical_episodes"] is True and len(doc["load_before"]) == 3
    assert doc["cpu_count"] and doc["commit"] and isinstance(doc["other_processes_after"], list)
    md = (tmp_path / "s.md").read_text()
    assert "| `--workers 1` (in process) |" in md and "shared" in md
