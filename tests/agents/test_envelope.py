"""``ship-landing envelope``: the grid, its seeds, resume, the acceptance boundary,
Wilson intervals per cell, the plots and Ctrl-C. Episodes are a few simulated
seconds of ``TimingIrregular-v1`` (``naive`` commits at once, so it touches down)."""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _subprocess_watch import EPISODES
from _subprocess_watch import Progress as _Progress

import agents.evaluation.envelope as envelope_module
from agents.cli import main
from agents.evaluation.backends import LocalBackend
from agents.evaluation.envelope import (
    Cell,
    Envelope,
    EnvelopeConfig,
    Grid,
    accepted,
    boundary_edges,
    cell_env_kwargs,
    cell_seed,
    check_wind_supported,
    envelope_episode_seed,
    load_previous,
    plot_files,
    run_envelope,
)
from agents.evaluation.run import EvaluationInterrupted, env_kwarg_names, episode_seed
from agents.evaluation.scoring import wilson_interval

ROOT = Path(__file__).resolve().parents[2]
ENV = "ShipLanding/TimingIrregular-v1"
SECONDS = 6.0  # a 4-s descent and the 2-s securing time: naive lands, forecast mostly waits
HAS_WIND = "wind" in env_kwarg_names(ENV)


def _config(states: tuple[int, ...] = (4, 5), episodes: int = 2, **kw: Any) -> EnvelopeConfig:
    policies = kw.pop("policies", ("naive", "forecast"))
    return EnvelopeConfig(ENV, policies, Grid(states), episodes, kw.pop("seed", 3),
                          episode_seconds=SECONDS, **kw)  # fmt: skip


class RecordingBackend(LocalBackend):
    """One local worker that records the jobs it was given."""

    def __init__(self, workers: int = 1) -> None:
        super().__init__(1)
        self.jobs: list[Any] = []

    def run(self, fn: Any, jobs: Any, take: Any) -> None:
        self.jobs += list(jobs)
        super().run(fn, jobs, take)


# --- the grid and its seeds ------------------------------------------------------------


def test_grid_expands_sea_state_then_speed_then_direction() -> None:
    g = Grid((5, 4), (20.0, 0.0), (330.0, 0.0, 30.0))
    assert g.sea_states == (4, 5) and g.wind_speeds_kn == (0.0, 20.0)
    assert g.wind_directions_deg == (0.0, 30.0, 330.0)
    cells = g.cells()
    assert len(cells) == 2 * 2 * 3
    assert [c.index for c in cells] == list(range(12))
    assert [c.key for c in cells[:4]] == [(4, 0.0, 0.0), (4, 0.0, 30.0), (4, 0.0, 330.0),
                                          (4, 20.0, 0.0)]  # fmt: skip
    assert cells[-1].key == (5, 20.0, 330.0)
    calm = Grid((3, 6)).cells()
    assert [c.key for c in calm] == [(3, None, None), (6, None, None)]
    assert not Grid((3,)).has_wind and g.has_wind


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (((), (), ()), "--sea-states: empty"),
        (((9,), (), ()), "--sea-states: must be an integer in 2..8, got 9"),
        (((4, 4), (), ()), "--sea-states: each sea state once"),
        (((4,), (-5.0,), (0.0,)), "--wind-speeds-kn: must be >= 0 kn, got -5"),
        (((4,), (10.0,), (360.0,)), "--wind-directions-deg: must be in [0, 360)"),
        (((4,), (10.0,), (-30.0,)), "--wind-directions-deg: must be in [0, 360)"),
        (((4,), (10.0,), ()), "give both"),
        (((4,), (), (30.0,)), "give both"),
        (((4,), (math.nan,), (0.0,)), "--wind-speeds-kn: must be a finite number, got nan"),
        (((4,), (10.0, 10.0), (0.0,)), "--wind-speeds-kn: each value once"),
    ],
)
def test_bad_grids_name_the_flag(grid: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        Grid(*grid)


def test_seeds_depend_on_the_cell_and_episode_not_on_the_policy_or_grid() -> None:
    a = Grid((4, 5), (0.0, 20.0), (0.0, 90.0)).cells()
    b = Grid((5,), (20.0,), (90.0,)).cells()  # the same cell at another index
    assert a[-1].key == b[0].key and a[-1].index != b[0].index
    assert cell_seed(7, a[-1]) == cell_seed(7, b[0])
    seeds = {cell_seed(7, c) for c in a}
    assert len(seeds) == len(a)  # every cell its own seas
    assert cell_seed(8, a[0]) != cell_seed(7, a[0])
    assert cell_seed(7, Cell(0, 4)) != cell_seed(7, Cell(0, 4, 0.0, 0.0))
    c = a[3]
    assert envelope_episode_seed(7, c, 2) == episode_seed(cell_seed(7, c), 2)
    assert envelope_episode_seed(7, c, 2) != envelope_episode_seed(7, c, 3)
    # the specs of every policy carry the same seed for the same cell
    cfg = _config(policies=("naive", "forecast", "oracle"))
    env = Envelope(cfg, cfg.grid.cells())
    keys, specs, seeds = envelope_module._pending(cfg, env, {})
    assert [k[1] for k in keys] == list(cfg.policies) * 2
    by_cell: dict[int, set[int]] = {}
    for (cell, _policy), seed in zip(keys, seeds):
        by_cell.setdefault(cell, set()).add(seed)
    assert by_cell == {c.index: {cell_seed(cfg.seed, c)} for c in cfg.grid.cells()}
    assert all(s.env_kwargs["sea_options"]["sea_state"] == cfg.grid.sea_states[k[0]]
               for k, s in zip(keys, specs))  # fmt: skip


def test_cell_env_kwargs_merge_the_registered_options(monkeypatch: pytest.MonkeyPatch) -> None:
    kw = cell_env_kwargs(ENV, Cell(0, 3), episode_seconds=30.0)
    assert kw == {"sea": "irregular", "sea_options": {"sea_state": 3}, "episode_seconds": 30.0}
    assert "wind" not in kw  # no wind axes: the env's own wind

    import gymnasium as gym

    class Spec:
        kwargs = {
            "sea": "irregular",
            "sea_options": {"sea_state": 5, "speed_kn": (5.0, 15.0)},
            "wind": {"speed_kn": (0.0, 30.0), "direction_deg": (-30, 30), "turbulence": "light"},
        }

    monkeypatch.setattr(gym, "spec", lambda env_id: Spec)
    kw = cell_env_kwargs(ENV, Cell(0, 6, 20.0, 90.0))
    assert kw["sea_options"] == {"sea_state": 6, "speed_kn": (5.0, 15.0)}
    assert kw["wind"] == {"speed_kn": 20.0, "direction_deg": 90.0, "turbulence": "light"}


def test_wind_axes_need_an_env_with_a_wind_keyword(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    import agents.evaluation.run as run_module

    monkeypatch.setattr(run_module, "env_kwarg_names", lambda env_id: ("sea", "sea_options"))
    with pytest.raises(ValueError, match="takes no 'wind' keyword"):
        check_wind_supported(ENV)
    argv = ["envelope", "--policy", "naive", "--sea-states", "4", "--wind-speeds-kn", "10",
            "--wind-directions-deg", "0", "--quiet"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error: --wind-speeds-kn/--wind-directions-deg:")
    assert "omit the wind axes" in err and "\n" not in err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--wind-speeds-kn", "-5", "--wind-directions-deg", "0"], "--wind-speeds-kn: must be"),
        (["--wind-speeds-kn", "5", "--wind-directions-deg", "400"], "--wind-directions-deg:"),
        (["--wind-speeds-kn", "5"], "give both"),
        (["--sea-states"], "--sea-states: expected at least one argument"),
        (["--sea-states", "1"], "--sea-states: must be an integer in 2..8, got 1"),
        (["--threshold", "1.5"], "--threshold: must be a success rate in (0, 1]"),
        (["--resume"], "--resume: needs --json"),
        (["--address", "auto"], "--address: only with --backend ray"),
        (["--policy", "naive"], "--policy: each policy once"),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(
    extra: list[str], message: str, capsys: pytest.CaptureFixture
) -> None:
    assert main(["envelope", "--policy", "naive", "--quiet", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err
    assert message in err


# --- acceptance and its boundary ---------------------------------------------------------


def test_a_rate_equal_to_the_threshold_is_accepted() -> None:
    assert accepted({"success_rate": 9 / 10}, 0.9)
    assert accepted({"success_rate": 27 / 30}, 0.9)
    assert not accepted({"success_rate": 26 / 30}, 0.9)


def test_boundary_of_a_synthetic_envelope() -> None:
    # 4 directions × 3 speeds: accepted up to ring 1, except direction 2 (ring 0 only)
    ok = np.array([[1, 1, 0], [1, 1, 0], [1, 0, 0], [1, 1, 0]], dtype=bool)
    edges = boundary_edges(ok)
    assert edges == {
        ("arc", 0, 2), ("arc", 1, 2), ("arc", 3, 2),  # outer edge of ring 1
        ("arc", 2, 1),  # outer edge of ring 0 at direction 2
        ("radial", 1, 1), ("radial", 2, 1),  # the notch's two sides
    }  # fmt: skip
    assert boundary_edges(np.ones((4, 3), bool)) == {("arc", i, 3) for i in range(4)}
    assert boundary_edges(np.zeros((4, 3), bool)) == set()
    # a grid not starting at 0 kn is closed on its inner rim; directions wrap around
    ring = np.array([[1], [0], [0], [1]], dtype=bool)
    assert boundary_edges(ring, inner_radius=5.0) == {
        ("arc", 0, 0), ("arc", 3, 0), ("arc", 0, 1), ("arc", 3, 1),
        ("radial", 0, 0), ("radial", 2, 0),
    }  # fmt: skip
    assert boundary_edges(np.ones((1, 1), bool)) == {("arc", 0, 1)}  # one calm cell


def _synthetic(threshold: float = 0.9) -> Envelope:
    g = Grid((4, 5), (0.0, 10.0, 20.0), (0.0, 90.0, 180.0, 270.0))
    cfg = EnvelopeConfig(ENV, ("forecast", "naive"), g, 10, 0, threshold=threshold)
    env = Envelope(cfg, g.cells())
    for c in env.cells:
        for p in cfg.policies:
            assert c.wind_speed_kn is not None
            wins = 10 if c.wind_speed_kn <= (10 if p == "forecast" else 0) else 5
            if c.sea_state == 5 and c.wind_direction_deg == 90.0:
                wins = 9  # exactly at the threshold
            env.scores[c.index, p] = {
                "success_rate": wins / 10, "success_ci95": list(wilson_interval(wins, 10)),
                "episodes": 10, "complete": True,
            }  # fmt: skip
    return env


def test_table_counts_cells_at_or_above_the_threshold() -> None:
    env = _synthetic()
    rows = {(r["sea_state"], r["policy"]): r for r in env.table_rows()}
    assert rows[4, "forecast"]["cells_accepted"] == 8 and rows[4, "forecast"]["cells"] == 12
    assert rows[4, "naive"]["cells_accepted"] == 4
    assert rows[5, "naive"]["cells_accepted"] == 6  # + the two 9/10 cells above 0 kn
    assert rows[4, "forecast"]["cells_cleared_95"] == 0  # 10/10: Wilson lower bound 72 %
    assert rows[4, "naive"]["mean_success"] == pytest.approx((4 * 1.0 + 8 * 0.5) / 12)
    table = env.format_table()
    assert "| 4 | forecast | 12 | 8 (67 %) | 0 (0 %) | 83.3 % |" in table
    rates = env.rates("naive", 5)
    assert rates.shape == (4, 3) and rates[0, 0] == 1.0 and rates[0, 2] == 0.5
    assert rates[1, 0] == rates[1, 2] == 0.9


def test_plot_files_are_written(tmp_path: Path) -> None:
    files = plot_files(_synthetic(), tmp_path)
    names = sorted(p.name for p in files)
    assert names == ["envelope.png", "envelope_forecast_ss4.png", "envelope_forecast_ss5.png",
                     "envelope_naive_ss4.png", "envelope_naive_ss5.png"]  # fmt: skip
    assert all(p.stat().st_size > 10_000 for p in files)


# --- runs ----------------------------------------------------------------------------------


def test_cli_envelope_json_table_wilson_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    path, plots = tmp_path / "env.json", tmp_path / "plots"
    argv = ["envelope", "--policy", "naive", "--policy", "forecast", "--env", ENV,
            "--sea-states", "4", "5", "--episodes", "3", "--seed", "3", "--episode-seconds",
            str(SECONDS), "--workers", "1", "--json", str(path), "--plot", str(plots),
            "--markdown", str(tmp_path / "t.md"), "--quiet"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    doc = json.loads(path.read_text())
    assert doc["complete"] is True and doc["episodes"] == 3 and doc["seed"] == 3
    assert [c["sea_state"] for c in doc["cells"]] == [4, 5]
    for c in doc["cells"]:
        assert c["seed"] == cell_seed(3, Cell(0, c["sea_state"]))
        for p in ("naive", "forecast"):
            r = c["results"][p]
            wins = r["outcomes"]["success"]
            assert sum(r["outcomes"].values()) == r["episodes"] == 3
            assert r["success_rate"] == wins / 3
            assert r["success_ci95"] == list(wilson_interval(wins, 3))
            assert set(r["touchdown"]) >= {"sink_rate_mps", "deck_roll_deg", "time_to_land_s"}
            recs = r["records"]  # one per episode, in order, each reproducible by its seed
            assert [x["episode"] for x in recs] == [0, 1, 2]
            assert sum(x["outcome"] == "success" for x in recs) == wins
            assert all(x["sea"].startswith(f"irregular SS{c['sea_state']} ") for x in recs)
    naive = [c["results"]["naive"] for c in doc["cells"]]
    assert all(r["outcomes"]["timeout"] < 3 for r in naive)  # it touched down
    assert "| 4 | naive | 1 |" in out and "| 5 | forecast | 1 |" in out
    assert (tmp_path / "t.md").read_text().startswith("| sea state | policy |")
    assert (plots / "envelope.png").stat().st_size > 0
    assert (plots / "envelope_forecast_ss5.png").stat().st_size > 0


def test_resume_runs_only_the_missing_cells_and_matches_a_fresh_run(tmp_path: Path) -> None:
    part = tmp_path / "part.json"
    first = run_envelope(_config(states=(4,)), RecordingBackend(), progress=False)
    first.write_json(part)
    cfg = _config(states=(4, 5))
    backend = RecordingBackend()
    resumed = run_envelope(cfg, backend, load_previous(part, cfg), progress=False)
    ran = {(spec.env_kwargs["sea_options"]["sea_state"], spec.policy)
           for _, (spec, *_) in backend.jobs}  # fmt: skip
    assert ran == {(5, "naive"), (5, "forecast")}  # sea state 4 was kept
    assert len(backend.jobs) == 2 * cfg.episodes
    fresh = run_envelope(cfg, RecordingBackend(), progress=False)
    assert resumed.to_json() == fresh.to_json()  # the seeds follow the cell, not its index
    # a pair left incomplete by Ctrl-C is run again; other settings are refused
    doc = json.loads(part.read_text())
    doc["cells"][0]["results"]["naive"]["complete"] = False
    part.write_text(json.dumps(doc))
    assert set(load_previous(part, cfg)) == {(4, None, None, "forecast")}
    with pytest.raises(ValueError, match=r"--resume: .* --seed 3, not 4"):
        load_previous(part, _config(states=(4, 5), seed=4))
    with pytest.raises(ValueError, match=r"--resume: .* --episodes 2, not 5"):
        load_previous(part, _config(states=(4, 5), episodes=5))


def test_ctrl_c_keeps_the_finished_cells(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    """Ctrl-C after 5 episodes (in process): JSON with "complete": false, exit 130,
    then --resume runs the rest."""

    class Interrupting(LocalBackend):
        def run(self, fn: Any, jobs: Any, take: Any) -> None:
            for n, (key, args) in enumerate(jobs):
                if n == 5:
                    raise KeyboardInterrupt
                take(key, fn(*args))

    import agents.evaluation.backends as backends

    monkeypatch.setattr(backends, "LocalBackend", Interrupting)
    path = tmp_path / "env.json"
    argv = ["envelope", "--policy", "naive", "--policy", "forecast", "--sea-states", "4", "5",
            "--episodes", "2", "--seed", "3", "--episode-seconds", str(SECONDS), "--workers",
            "1", "--json", str(path), "--plot", str(tmp_path / "plots"), "--quiet"]  # fmt: skip
    assert main(argv) == 130
    captured = capsys.readouterr()
    assert "Interrupted after 5 episodes" in captured.out
    assert "plots skipped" in captured.out and "interrupted" in captured.err
    doc = json.loads(path.read_text())
    assert doc["complete"] is False
    first, second = doc["cells"]
    assert first["results"]["naive"]["complete"] and first["results"]["forecast"]["complete"]
    assert second["results"]["naive"]["episodes"] == 1
    assert not second["results"]["naive"]["complete"] and "forecast" not in second["results"]
    monkeypatch.setattr(backends, "LocalBackend", RecordingBackend)
    assert main([*argv, "--resume"]) == 0
    assert "2 of 4 cell-policy pairs already in" in capsys.readouterr().out
    done = json.loads(path.read_text())
    assert done["complete"] is True and done["cells"][0] == first
    fresh = run_envelope(_config(), RecordingBackend(), progress=False).to_json()
    assert done["cells"] == fresh["cells"]


def test_an_interrupted_run_returns_the_partial_envelope() -> None:
    class Stop(LocalBackend):
        def run(self, fn: Any, jobs: Any, take: Any) -> None:
            key, args = jobs[0]
            take(key, fn(*args))
            raise KeyboardInterrupt

    with pytest.raises(EvaluationInterrupted) as info:
        run_envelope(_config(), Stop(1), progress=False)
    env = info.value.partial
    assert not env.complete and env.episodes_run == 1
    assert env.scores[0, "naive"]["episodes"] == 1 and not env.scores[0, "naive"]["complete"]
    assert env.table_rows()[0]["cells_scored"] == 0  # incomplete pairs are not in the table


@pytest.mark.skipif(not HAS_WIND, reason="the env has no wind keyword yet (issue 13)")
def test_a_tiny_wind_envelope_runs(tmp_path: Path) -> None:
    g = Grid((4,), (0.0, 20.0), (0.0, 90.0))
    cfg = EnvelopeConfig(ENV, ("naive",), g, 1, 0, episode_seconds=SECONDS)
    env = run_envelope(cfg, RecordingBackend(), progress=False)
    assert env.complete and len(env.scores) == 4
    assert plot_files(env, tmp_path)[-1].stat().st_size > 0


# --- Ctrl-C of the real command ----------------------------------------------------------


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process groups")
def test_ctrl_c_of_the_command_writes_the_partial_json(
    tmp_path: Path, popen_interruptible: Callable[..., subprocess.Popen[bytes]]
) -> None:
    out = tmp_path / "partial.json"
    cmd = [
        sys.executable, "-m", "agents.cli", "envelope", "--policy", "naive", "--sea-states",
        "4", "--episodes", str(EPISODES), "--episode-seconds", str(SECONDS), "--workers", "2",
        "--json", str(out),
    ]  # fmt: skip
    proc = popen_interruptible(cmd, ROOT)
    progress = _Progress(proc)
    try:
        assert progress.first.wait(120), "no episode finished"
        seen = progress.done
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C: the whole group
        stdout = progress.wait(60)
        exit_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    stderr = progress.stderr()
    assert proc.returncode == 130, stderr
    assert exit_s < 5.0, f"exited {exit_s:.2f} s after SIGINT"
    assert "Traceback" not in stderr
    doc = json.loads(out.read_text())
    assert doc["complete"] is False
    entry = doc["cells"][0]["results"]["naive"]
    assert seen <= entry["episodes"] < EPISODES and entry["complete"] is False
    assert sum(entry["outcomes"].values()) == entry["episodes"]
    assert "Interrupted after" in stdout.decode()
