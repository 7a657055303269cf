"""Ctrl-C during a real ``ship-landing evaluate --workers 2`` run (a subprocess).

A terminal's Ctrl-C sends SIGINT to the whole foreground process group (the
command and its workers); ``kill -INT`` reaches the command alone. Both must
stop the workers within 2 s, exit with status 130 and keep the finished
episodes in ``--json`` with ``"complete": false``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from _subprocess_watch import EPISODES
from _subprocess_watch import Progress as _Progress
from _subprocess_watch import children as _children
from _subprocess_watch import running as _running

ROOT = Path(__file__).resolve().parents[2]

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc"),
]


@pytest.mark.parametrize("target", ["process group", "command only"])
def test_ctrl_c_stops_the_workers_and_keeps_the_finished_episodes(
    target: str, tmp_path: Path, popen_interruptible: Callable[..., subprocess.Popen[bytes]]
) -> None:
    out = tmp_path / "partial.json"
    cmd = [
        sys.executable, "-m", "agents.cli", "evaluate", "--policy", "forecast",
        "--env", "ShipLanding/Timing-v0", "--episodes", str(EPISODES), "--workers", "2",
        "--seed", "5", "--json", str(out),
    ]  # fmt: skip
    proc = popen_interruptible(cmd, ROOT)
    progress = _Progress(proc)
    try:
        assert progress.first.wait(180), "no episode finished"
        workers = [pid for pid, cmdline in _children(proc.pid).items() if "spawn_main" in cmdline]
        assert len(workers) == 2
        seen = progress.done
        t0 = time.monotonic()
        if target == "process group":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGINT)
        stdout = progress.wait(60)
        exit_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    stderr = progress.stderr()
    assert proc.returncode == 130, stderr
    assert exit_s < 2.0, f"exited {exit_s:.2f} s after SIGINT"
    assert not [pid for pid in workers if _running(pid)], "a worker survived"
    assert "Traceback" not in stderr
    doc = json.loads(out.read_text())
    assert doc["complete"] is False
    (entry,) = doc["results"]
    assert entry["policy"] == "forecast" and seen <= entry["episodes"] < EPISODES
    assert sum(entry["outcomes"].values()) == entry["episodes"]
    assert f"Interrupted: {entry['episodes']} of {EPISODES} episodes finished" in stdout.decode()
