"""``ship-landing replay``: one recorded episode of ``evaluate --json`` flown again."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from agents.cli import main

ENV = "ShipLanding/Timing-v0"


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small real run: forecast and naive, 4 episodes each, 30-s episodes."""
    path = tmp_path_factory.mktemp("replay") / "scores.json"
    argv = ["evaluate", "--env", ENV, "--policy", "forecast", "--policy", "naive"]
    argv += ["--episodes", "4", "--workers", "1", "--episode-seconds", "30", "--quiet"]
    assert main([*argv, "--json", str(path)]) == 0
    return path


def _worst(doc: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """The policy and record of the worst episode: a failure if there is one
    (the longest), else the touchdown with the largest sink rate."""
    flown = [(run["policy"], rec) for run in doc["episodes"] for rec in run["records"]]
    failed = [(p, r) for p, r in flown if r["outcome"] != "success"]
    if failed:
        return max(failed, key=lambda pr: pr[1]["steps"])
    return max(flown, key=lambda pr: pr[1]["touchdown"]["sink_rate_mps"])


def _cells(out: str) -> dict[str, list[str]]:
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| ") and len(cells) == 3:
            rows[cells[0]] = cells[1:]
    return rows


def test_the_worst_episode_replays_with_its_outcome_and_steps(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    policy, record = _worst(json.loads(results.read_text()))
    plot = tmp_path / "plots" / "worst.png"
    argv = ["replay", "--json", str(results), "--episode", str(record["episode"])]
    assert main([*argv, "--policy", policy, "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    cells = _cells(out)
    assert cells["outcome"] == [record["outcome"], record["outcome"]]
    assert cells["steps"] == [str(record["steps"]), str(record["steps"])]
    assert f"seed {record['seed']}" in out and "agrees with the record" in out
    assert plot.stat().st_size > 0


def test_a_record_that_does_not_reproduce_exits_1(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    doc = json.loads(results.read_text())
    record = doc["episodes"][1]["records"][0]  # naive, episode 0
    record["steps"] += 1
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    argv = ["replay", "--json", str(edited), "--episode", "0", "--policy", "naive"]
    assert main(argv) == 1
    out = capsys.readouterr().out
    assert "differs from the record: steps" in out
    assert _cells(out)["steps"] == [str(record["steps"]), str(record["steps"] - 1)]


def test_an_older_file_with_its_env_kwargs_as_text_replays(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """Files written before the arguments kept their dicts (results/eval/...) hold
    ``env_kwargs`` as its Python text; the 30-s limit is read back from it."""
    doc = json.loads(results.read_text())
    args = doc["provenance"]["arguments"]
    args["env_kwargs"], args["episode_seconds"] = "{'episode_seconds': 30.0}", None
    older = tmp_path / "older.json"
    older.write_text(json.dumps(doc))
    assert main(["replay", "--json", str(older), "--episode", "3", "--policy", "naive"]) == 0
    assert "agrees with the record" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        (["--episode", "4", "--policy", "naive"], "--episode: must be an integer in 0..3 (the 4 "),
        (["--episode", "-1", "--policy", "naive"], "--episode: must be an integer >= 0, got -1"),
        (["--episode", "0", "--policy", "oracle"], "--policy: 'oracle' is not in "),
        (["--episode", "0"], "holds several (forecast, naive); choose one"),
        (["--episode", "0", "--policy", "naive", "--env", "ShipLanding/Landing-v0"], "--env: "),
    ],
)
def test_bad_choices_name_the_flag(
    extra: list[str], expected: str, results: Path, capsys: pytest.CaptureFixture
) -> None:
    assert main(["replay", "--json", str(results), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err
    assert expected in err


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (None, "--json: no such file: "),
        ('{"complete": true, "results": [', "is not valid JSON (Expecting value at line 1"),
        ('{"complete": true, "results": []}', 'has no per-episode records ("episodes")'),
        ("[1, 2]", 'has no per-episode records ("episodes")'),
    ],
)
def test_a_bad_file_names_the_flag(
    content: str | None, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    path = tmp_path / "scores.json"
    if content is not None:
        path.write_text(content)
    assert main(["replay", "--json", str(path), "--episode", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error: --json: ") and expected in err
    assert str(path) in err and "\n" not in err


def test_each_record_names_its_sea_and_the_commit_time(results: Path) -> None:
    doc = json.loads(results.read_text())
    for run in doc["episodes"]:
        for rec in run["records"]:
            assert rec["sea"] == "sea_state_5"
            if rec["touchdown"]:  # a Timing id touches down only after a commit
                descent = rec["touchdown"]["time_s"] - rec["commit_time_s"]
                assert 3.0 < descent < 6.0, rec
            else:
                assert rec["outcome"] == "timeout"
