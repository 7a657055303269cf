"""scripts/studies/policy_difference.py: A − B with Newcombe's interval, per shared env
and seed, from evaluate results files; a file that is not one is refused by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scripts.studies.policy_difference import Args, main


def _file(path: Path, rows: list[tuple[str, str, int, int, int]]) -> Path:
    results = [
        {"policy": p, "env": e, "seed": s, "episodes": n, "outcomes": {"success": k}}
        for p, e, s, n, k in rows
    ]
    path.write_text(json.dumps({"results": results, "episodes": []}))
    return path


def test_the_difference_of_two_files(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    a = _file(tmp_path / "a.json", [("agent", "E", 1, 70, 56), ("agent", "E", 2, 10, 1)])
    b = _file(tmp_path / "b.json", [("rule", "E", 1, 80, 48), ("rule", "F", 1, 80, 48)])
    (out,) = main(Args(json=(a, b), a="agent", b="rule"))
    assert out["env"] == "E" and out["seed"] == 1
    assert [round(x, 4) for x in out["ci95"]] == [0.0524, 0.3339]
    assert "+20.0 points" in capsys.readouterr().out


def test_bad_files_and_no_overlap_are_named(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="bad.json"):
        main(Args(json=(bad,), a="x", b="y"))
    one = _file(tmp_path / "one.json", [("agent", "E", 1, 10, 5)])
    with pytest.raises(ValueError, match="no env where both"):
        main(Args(json=(one,), a="agent", b="rule"))


def test_missing_flags_are_named() -> None:
    with pytest.raises(ValueError, match="--json"):
        main(Args())
    with pytest.raises(ValueError, match="--a"):
        main(Args(json=(Path("x.json"),)))
