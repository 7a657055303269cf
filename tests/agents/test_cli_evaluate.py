"""``ship-landing evaluate``: table, JSON, workers, plots and errors."""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import pytest

import agents.evaluation.run as run_module
from agents.cli import main
from agents.evaluation.run import (
    EvalSpec,
    EvaluationInterrupted,
    episode_seed,
    evaluate_policy_episodes,
)

V0 = ["--env", "ShipLanding/Timing-v0"]
"""The paper's Timing id (fast episodes); evaluate's default is TimingIrregular-v2."""
SHORT = [*V0, "--episode-seconds", "25", "--quiet"]


def _rows(out: str) -> dict[str, list[str]]:
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 11 and cells[1].startswith("ShipLanding/"):
            rows[cells[0]] = cells
    return rows


def test_json_matches_the_printed_table(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "scores.json"
    argv = ["evaluate", "--policy", "naive", "--policy", "oracle", "--episodes", "4"]
    rc = main([*argv, "--workers", "1", "--json", str(path), "--plot", str(tmp_path), *SHORT])
    assert rc == 0
    rows = _rows(capsys.readouterr().out)
    doc = json.loads(path.read_text())
    assert doc["complete"] is True
    assert [r["policy"] for r in doc["results"]] == ["naive", "oracle"]
    for r in doc["results"]:
        cells = rows[r["policy"]]
        assert cells[1] == r["env"] and int(cells[2]) == r["episodes"] == 4
        assert cells[3] == f"{100 * r['success_rate']:.1f} %"
        lo, hi = r["success_ci95"]
        assert cells[4] == f"{100 * lo:.1f}–{100 * hi:.1f} %"
        assert sum(r["outcomes"].values()) == 4
        if r["outcomes"]["success"]:
            assert f"ok {r['outcomes']['success']}" in cells[5]
        sink = r["touchdown"]["sink_rate_mps"]
        if sink["median"] is not None:
            assert cells[6] == f"{sink['median']:.2f} / {sink['p95']:.2f}"
    assert (tmp_path / "summary.png").stat().st_size > 0
    assert len(list(tmp_path.glob("Timing-v0_*_ep*.png"))) == 4
    prov = doc["provenance"]
    assert re.fullmatch(r"[0-9a-f]{40}", prov["commit"])
    assert prov["arguments"]["policy"] == ["naive", "oracle"] and prov["arguments"]["episodes"] == 4
    lstm = resources.files("assets.forecaster").joinpath("lstm_ss5.npz").read_bytes()
    assert prov["weights_sha256"]["forecaster/lstm_ss5.npz"] == hashlib.sha256(lstm).hexdigest()


def test_json_records_the_hash_of_a_saved_agent(tmp_path: Path) -> None:
    path = tmp_path / "scores.json"
    argv = ["evaluate", "--policy", "ppo_timing", "--episodes", "1", "--workers", "1"]
    assert main([*argv, "--json", str(path), *SHORT]) == 0
    weights = json.loads(path.read_text())["provenance"]["weights_sha256"]
    for name in ("ppo_timing.zip", "ppo_timing_vecnormalize.pkl"):
        data = resources.files("assets.policies").joinpath(name).read_bytes()
        assert weights[f"policies/{name}"] == hashlib.sha256(data).hexdigest()


def test_two_workers_give_the_same_results_as_one() -> None:
    specs = [EvalSpec("forecast", "ShipLanding/Timing-v0", env_kwargs={"episode_seconds": 30.0})]
    one = evaluate_policy_episodes(specs, 6, seed=11, workers=1, progress=False)
    two = evaluate_policy_episodes(specs, 6, seed=11, workers=2, progress=False)
    assert one[0][0] == two[0][0]
    assert [r.seed for r in one[0][0]] == [episode_seed(11, i) for i in range(6)]


def test_episode_seeds_do_not_depend_on_the_policy() -> None:
    assert episode_seed(0, 3) == episode_seed(0, 3) != episode_seed(1, 3)


@pytest.mark.parametrize(
    "argv",
    [
        ["--policy", "nope"],
        ["--policy", "missing/model.zip"],
        ["--policy", "naive", "--episodes", "0"],
        ["--policy", "naive", "--workers", "0"],
        ["--policy", "naive", "--env", "ShipLanding/Nope-v0"],
        ["--policy", "naive", "--sea", "calm"],
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(
    argv: list[str], capsys: pytest.CaptureFixture
) -> None:
    assert main(["evaluate", *argv, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err


EV = "evaluate --policy naive"


@pytest.mark.parametrize(
    ("command", "expected"),
    [
        (f"{EV} --episodes 0", "--episodes: must be an integer in 1..1000000, got 0"),
        (f"{EV} --episodes ten", "--episodes: must be an integer in 1..1000000, got 'ten'"),
        (f"{EV} --workers 0", "--workers: must be an integer in 1..64, got 0"),
        (f"{EV} --workers 65", "--workers: must be an integer in 1..64, got 65"),
        (f"{EV} --seed -1", "--seed: must be an integer >= 0, got -1"),
        (f"{EV} --plot-episodes -1", "--plot-episodes: must be an integer in 0..1000000"),
        (
            f"{EV} --episode-seconds 0",
            "--episode-seconds: must be a number of seconds in (0, 86400]",
        ),
        (f"{EV} --env-kwargs [1]", "--env-kwargs: must be a JSON object"),
        (f"{EV} --env-kwargs {{oops", "--env-kwargs: not valid JSON"),
        ("demo --episodes -1", "--episodes: must be an integer in 0..1000000, got -1"),
        ("demo --workers 0", "--workers: must be an integer in 1..64, got 0"),
        ("demo --seas 0", "--seas: must be an integer in 1..100000, got 0"),
        ("deck --seas many", "--seas: must be an integer in 1..100000, got 'many'"),
        ("deck --seed -3", "--seed: must be an integer >= 0, got -3"),
    ],
)
def test_bad_numbers_name_the_flag_and_the_allowed_range(
    command: str, expected: str, capsys: pytest.CaptureFixture
) -> None:
    assert main(command.split()) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err
    assert expected in err


def test_namespace_checks_name_the_flag_and_range() -> None:
    """run_evaluate called with a namespace built in code gets the same checks."""
    import argparse

    from agents.cli.evaluate import run_evaluate

    ns = argparse.Namespace(
        policy=["naive"], env=None, sea=None, episodes=5, seed=0, workers=0, json=None,
        markdown=None, plot=None, plot_episodes=0, episode_seconds=None, env_kwargs={},
        quiet=True,
    )  # fmt: skip
    with pytest.raises(ValueError, match=r"--workers: must be an integer in 1\.\.64, got 0"):
        run_evaluate(ns)


@pytest.fixture
def no_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if any episode is run."""

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an episode ran")

    monkeypatch.setattr(run_module, "evaluate_policy_episodes", refuse)
    monkeypatch.setattr(run_module, "run_episode", refuse)


@pytest.mark.parametrize(
    ("flag", "target", "message"),
    [
        ("--json", "afile/scores.json", "afile is a file, not a folder"),
        ("--json", "afile/deeper/scores.json", "afile is a file, not a folder"),
        ("--json", "adir", "adir is a folder; give a file path"),
        ("--markdown", "afile/table.md", "afile is a file, not a folder"),
        ("--markdown", "adir", "adir is a folder; give a file path"),
        ("--plot", "afile", "afile is a file; give a folder path"),
        ("--plot", "afile/plots", "afile is a file, not a folder"),
    ],
)
def test_bad_output_paths_fail_before_any_episode(
    flag: str, target: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture,
    no_episodes: None,
) -> None:  # fmt: skip
    (tmp_path / "afile").write_text("a regular file\n")
    (tmp_path / "adir").mkdir()
    argv = ["evaluate", "--policy", "naive", "--episodes", "2", "--workers", "1", "--quiet"]
    assert main([*argv, flag, str(tmp_path / target)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"ship-landing: error: {flag}: ") and message in err
    assert "\n" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir", "afile"]  # nothing created
    assert (tmp_path / "afile").read_text() == "a regular file\n"


@pytest.mark.parametrize("command", ["deck", "demo"])
def test_deck_plot_path_is_checked_first(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    (tmp_path / "afile").write_text("")
    assert main([command, "--seas", "1", "--plot", str(tmp_path / "afile/decks.png")]) == 2
    assert "ship-landing: error: --plot: cannot create" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write to read-only folders")
def test_an_unwritable_folder_fails_before_any_episode(
    tmp_path: Path, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    try:
        argv = ["evaluate", "--policy", "naive", "--quiet", "--json", str(locked / "x/s.json")]
        assert main(argv) == 2
        assert "--json: cannot create" in capsys.readouterr().err
    finally:
        locked.chmod(0o700)


def test_unknown_env_kwargs_name_the_key_and_the_allowed_ones(
    capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    argv = ["evaluate", "--policy", "naive", "--quiet", "--env-kwargs", '{"episode_secs": 5}']
    assert main([*argv, *V0]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert (
        "--env-kwargs: unknown key 'episode_secs' for ShipLanding/Timing-v0 ('episode_secs': "
        "did you mean 'episode_seconds'?); allowed: "
    ) in err
    # read from the constructors: TimingEnv's own and the base env's keyword arguments
    for key in ("hold_height_m", "descent_duration_s", "sea", "episode_seconds", "sensor_noise"):
        assert key in err.split("allowed: ")[1].split(", ")
    argv = ["evaluate", "--policy", "naive", "--env", "ShipLanding/Landing-v0", "--quiet"]
    assert main([*argv, "--env-kwargs", '{"hold_height_m": 5}']) == 2  # a Timing-v0 key
    assert "unknown key 'hold_height_m' for ShipLanding/Landing-v0" in capsys.readouterr().err


def test_sea_in_env_kwargs_is_the_sea_recorded(tmp_path: Path) -> None:
    base = ["evaluate", "--policy", "naive", "--episodes", "2", "--workers", "1", *SHORT]
    via_kwargs, via_flag = tmp_path / "kwargs.json", tmp_path / "flag.json"
    assert main([*base, "--env-kwargs", '{"sea": "knox"}', "--json", str(via_kwargs)]) == 0
    assert main([*base, "--sea", "knox", "--json", str(via_flag)]) == 0
    doc = json.loads(via_kwargs.read_text())
    assert (
        doc["results"][0]["sea"] == "knox" and doc["seas_without_usable_rest"][0]["sea"] == "knox"
    )
    flag = json.loads(via_flag.read_text())
    assert doc.pop("provenance")["commit"] == flag.pop("provenance")["commit"]
    assert doc == flag  # the same episodes ran


def test_conflicting_seas_are_refused(capsys: pytest.CaptureFixture, no_episodes: None) -> None:
    argv = ["evaluate", "--policy", "naive", "--sea", "sea_state_5", "--quiet"]
    assert main([*argv, "--env-kwargs", '{"sea": "knox"}']) == 2
    err = capsys.readouterr().err
    assert "--env-kwargs" in err and "--sea" in err and "'knox'" in err
    argv = ["evaluate", "--policy", "naive", "--episode-seconds", "20", "--quiet"]
    assert main([*argv, "--env-kwargs", '{"episode_seconds": 30}']) == 2
    assert "--episode-seconds" in capsys.readouterr().err


def test_plot_of_a_policy_that_never_lands(tmp_path: Path) -> None:
    """0 % success (naive cannot land in 2 s): the Wilson interval's lower bound is
    exactly 0, and the summary chart is drawn (it crashed on a negative error bar)."""
    path = tmp_path / "scores.json"
    argv = ["evaluate", "--policy", "naive", "--episodes", "3", "--workers", "1", "--quiet", *V0]
    argv += ["--episode-seconds", "2", "--plot", str(tmp_path / "plots"), "--plot-episodes", "0"]
    assert main([*argv, "--json", str(path)]) == 0
    (entry,) = json.loads(path.read_text())["results"]
    assert entry["success_rate"] == 0.0 and entry["success_ci95"][0] == 0.0
    assert (tmp_path / "plots" / "summary.png").stat().st_size > 0


def test_policy_help_warns_that_loading_unpickles(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["evaluate", "--help"])
    assert exit_.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "vecnormalize.pkl), which are unpickled: unpickling can run arbitrary code" in text
    assert "load only agents from sources you trust" in text


@pytest.mark.parametrize("workers", [1, 2])
def test_an_interrupt_keeps_the_finished_episodes(workers: int) -> None:
    """A KeyboardInterrupt in the parent (here raised once 3 results are in) stops
    the run and hands back exactly the episodes that finished."""
    seen: list[int] = []

    def on_result(spec: EvalSpec, res: Any) -> None:
        seen.append(res.episode)
        if len(seen) == 3:
            raise KeyboardInterrupt

    specs = [EvalSpec("naive", "ShipLanding/Timing-v0", env_kwargs={"episode_seconds": 10.0})]
    with pytest.raises(EvaluationInterrupted) as stop:
        evaluate_policy_episodes(specs, 40, 0, workers=workers, progress=False, on_result=on_result)
    ((results, _),) = stop.value.partial
    assert sorted(r.episode for r in results) == sorted(seen)
    assert isinstance(stop.value, KeyboardInterrupt)


def test_an_interrupted_run_writes_partial_results_and_exits_130(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    from agents.evaluation.scoring import EpisodeResult

    def interrupted(specs: Any, *args: Any, **kwargs: Any) -> Any:
        done = [EpisodeResult(i, episode_seed(0, i), "timeout", False, 10, 1.0) for i in (0, 2)]
        raise EvaluationInterrupted([(done, {}) for _ in specs])

    monkeypatch.setattr(run_module, "evaluate_policy_episodes", interrupted)
    path, md = tmp_path / "partial.json", tmp_path / "partial.md"
    argv = ["evaluate", "--policy", "naive", "--episodes", "10", "--quiet", *V0]
    assert main([*argv, "--json", str(path), "--markdown", str(md), "--plot", str(tmp_path)]) == 130
    doc = json.loads(path.read_text())
    assert doc["complete"] is False and doc["results"][0]["episodes"] == 2
    out, err = capsys.readouterr()
    assert "Interrupted: 2 of 10 episodes finished" in out and "Interrupted" in md.read_text()
    assert "interrupted after 2 episodes" in err and "plots skipped" in out


ROOT = Path(__file__).resolve().parents[2]
DEMO_ORDER = [
    "ShipLanding/TimingIrregular-v2",
    "ShipLanding/LandingIrregular-v2",
    "ShipLanding/Timing-v0",
    "ShipLanding/Landing-v0",
]


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    """``ship-landing demo`` with tiny counts, run as a user runs it: a separate
    process with two workers, in an empty folder, on its default ``--out``."""
    cwd = tmp_path_factory.mktemp("demo")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    argv = ["demo", "--seas", "2", "--episodes", "1", "--v0-episodes", "1", "--workers", "2"]
    cmd = [sys.executable, "-m", "agents.cli", *argv, "--quiet"]
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    return cwd, run.stdout, run.stderr


def _tables(out: str) -> list[list[list[str]]]:
    """The policy tables of ``out`` in order, each as its rows of cells."""
    tables: list[list[list[str]]] = []
    rows: list[list[str]] | None = None
    for line in out.splitlines():
        if line.startswith("| policy |"):
            rows = []
            tables.append(rows)
        elif rows is not None and line.startswith("| ") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif not line.startswith("|"):
            rows = None
    return tables


def test_demo_prints_one_table_per_env_newest_ids_first(demo_run: tuple[Path, str, str]) -> None:
    _, out, _ = demo_run
    tables = _tables(out)
    assert [{row[1] for row in t} for t in tables] == [{e} for e in DEMO_ORDER]
    scripted = [
        *("naive", "reactive", "forecast", "oracle", "lpd"),
        *("window", "window_margin", "window_confirm", "window_20min"),
    ]
    assert [[row[0] for row in t] for t in tables[:2]] == [scripted, scripted]
    # the shipped agents trained for a v0 id fly in its table, and only there
    assert [row[0] for row in tables[2]] == [*scripted, "ppo_timing"]
    assert [row[0] for row in tables[3]] == [*scripted, "ppo_landing"]
    assert all(row[2] == "1" for t in tables for row in t)  # --episodes / --v0-episodes
    assert "seed 2026" in out


def test_demo_says_in_one_line_what_it_skips(demo_run: tuple[Path, str, str]) -> None:
    _, out, _ = demo_run
    (line,) = [ln for ln in out.splitlines() if "skipped" in ln or "not evaluated" in ln]
    assert line.startswith("skipped: 12 shipped agents trained on other ids (")
    assert "ship-landing evaluate --policy e2e_" in line and "--env ShipLanding/" in line
    assert out.index(line) < out.index("| policy |")


def test_demo_shows_no_version_notes(demo_run: tuple[Path, str, str]) -> None:
    _, out, err = demo_run
    for text in ("out of date", "upgrading to version", "DeprecationWarning", "Traceback"):
        assert text not in out + err


def test_demo_writes_only_into_its_out_folder(demo_run: tuple[Path, str, str]) -> None:
    cwd, out, _ = demo_run
    assert [p.name for p in cwd.iterdir()] == ["ship-landing-demo"]
    folder = cwd / "ship-landing-demo"
    assert sorted(p.name for p in folder.iterdir()) == [
        "deck_models.png",
        "demo_v0.json",
        "demo_v2.json",
    ]
    assert (folder / "deck_models.png").stat().st_size > 0
    doc = json.loads((folder / "demo_v2.json").read_text())
    assert doc["complete"] and [r["env"] for r in doc["results"]][:1] == DEMO_ORDER[:1]
    assert doc["provenance"]["arguments"]["seed"] == 2026
    assert "ship-landing replay --json ship-landing-demo/demo_v2.json" in out


def test_a_demo_episode_replays(
    demo_run: tuple[Path, str, str], capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The demo's replay hint works on a v2 id (its sea, wind and forecaster)."""
    cwd, _, _ = demo_run
    monkeypatch.chdir(cwd)
    argv = ["replay", "--json", "ship-landing-demo/demo_v2.json", "--episode", "0"]
    assert main([*argv, "--policy", "forecast", "--env", DEMO_ORDER[0]]) == 0
    assert "agrees with the record" in capsys.readouterr().out


def test_demo_checks_its_out_folder_first(
    tmp_path: Path, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    (tmp_path / "afile").write_text("")
    assert main(["demo", "--seas", "1", "--out", str(tmp_path / "afile")]) == 2
    assert "ship-landing: error: --out: " in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["afile"]


def test_evaluate_defaults_to_the_newest_timing_id(
    capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    argv = ["evaluate", "--policy", "naive", "--quiet", "--env-kwargs", '{"episode_secs": 5}']
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "unknown key 'episode_secs' for ShipLanding/TimingIrregular-v2" in err
    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    assert "default ShipLanding/TimingIrregular-v2" in " ".join(capsys.readouterr().out.split())
