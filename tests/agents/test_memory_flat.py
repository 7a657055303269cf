"""scripts/studies/memory_flat.py on a tiny budget: an evaluate run started with a
million episodes, stopped after a few, its RSS samples and summary."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from scripts._cli import parse
from scripts.studies.memory_flat import Args, main

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def test_memory_flat_tiny(tmp_path: Path) -> None:
    out = tmp_path / "memory.json"
    args = parse(
        Args,
        ["--episodes-measured", "30", "--sample-every", "10", "--episode-seconds", "0.5",
         "--out-json", str(out)],
    )  # fmt: skip
    assert args.episodes == 1_000_000 and args.workers == 2
    doc = main(args)
    assert doc == json.loads(out.read_text())
    assert doc["episodes_finished"] == 30
    assert [s["episodes"] for s in doc["samples"]] == [1, 10, 20, 30]
    assert all(len(s["children_rss_mb"]) == 2 for s in doc["samples"][1:])  # the 2 workers
    # a million episodes queued cost nothing up front (they cost 2.4 GB before)
    assert doc["parent_growth_mb"] < 50.0 and doc["within_limit"] is True
    assert 100 < doc["record_pickle_bytes_mean"] < 2000
