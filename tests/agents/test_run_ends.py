"""Every way a run ends (issue 40, item 6): SIGTERM like Ctrl-C (exit 143), no
worker or resource tracker left 5 s after SIGTERM or SIGKILL of the parent, an
exception in a worker or a dead worker ending the run with what finished and the
episode named, a lost Ray node as a one-line message; and the jobs streamed
through a bounded window (item 5)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from _subprocess_watch import EPISODES
from _subprocess_watch import Progress as _Progress
from _subprocess_watch import children as _children
from _subprocess_watch import running as _running

import agents.evaluation.run as run_module
from agents.cli import main
from agents.evaluation.backends import (
    BackendLost,
    JobFailed,
    LocalBackend,
    RayBackend,
    ray_available,
    ray_failure,
)
from agents.evaluation.run import (
    CHUNK_EPISODES,
    EvalSpec,
    EvaluationFailed,
    Jobs,
    episode_seed,
    evaluate_policy_episodes,
    run_specs,
)

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
V0 = "ShipLanding/Timing-v0"
SPEC = EvalSpec("naive", V0, env_kwargs={"episode_seconds": 5.0})

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


# --- the jobs: lazy, and streamed through a bounded window ------------------------------


def test_the_jobs_are_computed_when_read() -> None:
    specs = [SPEC, EvalSpec("forecast", V0), EvalSpec("oracle", V0)]
    jobs = Jobs(specs, [3, 0, 1_000_000], [5, 6, 7], (0,), None)
    assert len(jobs) == 3 + 1_000_000 // CHUNK_EPISODES
    eager = [
        (j, (specs[j], list(range(i, min(n, i + CHUNK_EPISODES))), s, (0,), None))
        for j, (n, s) in enumerate(zip([3, 0, 5], [5, 6, 7]))
        for i in range(0, n, CHUNK_EPISODES)
    ]  # what run_specs used to build up front (here the third spec cut at 5)
    assert [jobs[k] for k in range(8)] == eager
    assert jobs[-1] == (2, (specs[2], [999_999], 7, (0,), None))
    assert jobs[1:3] == eager[1:3]
    with pytest.raises(IndexError):
        jobs[len(jobs)]


def test_a_million_episodes_cost_nothing_before_the_first_result() -> None:
    """run_specs over 7 × 1,000,000 episodes (the envelope that reached 5.6 GB with
    0 episodes run) reads only the jobs the backend asks for."""
    import tracemalloc

    class FirstFew:
        name = "first few"
        read = 0

        def run(self, fn: Any, jobs: Any, take: Any) -> None:
            for n, (key, _) in enumerate(jobs):
                FirstFew.read += 1
                if n == 3:
                    raise KeyboardInterrupt
                take(key, [])

    tracemalloc.start()
    try:
        with pytest.raises(run_module.EvaluationInterrupted):
            run_specs([SPEC] * 7, 1_000_000, list(range(7)), FirstFew(), progress=False)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert FirstFew.read == 4
    assert peak < 5_000_000, f"{peak / 1e6:.1f} MB allocated"


def test_the_local_backend_holds_a_bounded_number_of_jobs() -> None:
    pulled = 0
    most = 0
    taken: list[int] = []

    def jobs() -> Any:
        nonlocal pulled
        for k in range(60):
            pulled += 1
            yield k, (k, 2)

    def take(key: int, out: int) -> None:
        nonlocal most
        most = max(most, pulled - len(taken))
        taken.append(key)
        assert out == key**2

    backend = LocalBackend(2, max_in_flight=3)
    backend.run(pow, jobs(), take)
    assert sorted(taken) == list(range(60))
    assert most <= 3
    assert LocalBackend(2).max_in_flight == 8  # the default: 4 per worker


# --- an episode that fails -------------------------------------------------------------


@pytest.mark.parametrize("workers", [1, 2])
def test_an_exception_in_a_worker_keeps_what_finished_and_names_the_episode(
    workers: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.syspath_prepend(str(HERE))  # spawn hands sys.path to the workers
    import _failing_worker as failing

    with pytest.raises(EvaluationFailed) as failed:
        evaluate_policy_episodes([SPEC], 8, 4, workers=workers, progress=False,
                                 worker_setup=failing.raise_at_episode)  # fmt: skip
    message = str(failed.value)
    seed = episode_seed(4, failing.FAIL_AT)
    assert message == (
        f"policy naive on {V0}: episode {failing.FAIL_AT} (seed {seed}) failed: "
        "RuntimeError: boom in the worker"
    )
    ((results, _),) = failed.value.partial
    done = [r.episode for r in results]
    assert failing.FAIL_AT not in done and done == sorted(done)
    if workers == 1:
        assert done == [0, 1, 2]


def test_a_worker_that_dies_ends_the_run_with_what_finished(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.syspath_prepend(str(HERE))
    import _failing_worker as failing

    with pytest.raises(EvaluationFailed) as failed:
        evaluate_policy_episodes([SPEC], 8, 4, workers=2, progress=False,
                                 worker_setup=failing.die_at_episode)  # fmt: skip
    message = str(failed.value)
    assert message.startswith("a worker process died") and "\n" not in message
    assert f"episode {failing.FAIL_AT} (seed {episode_seed(4, failing.FAIL_AT)})" in message
    ((results, _),) = failed.value.partial
    assert failing.FAIL_AT not in [r.episode for r in results]


def test_evaluate_writes_the_partial_json_and_exits_1_when_an_episode_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    real = run_module.run_episode

    def flaky(env: Any, policy: Any, episode: int, seed: int, trace: Any = None) -> Any:
        if episode == 2:
            raise FloatingPointError("overflow in the inflow model")
        return real(env, policy, episode, seed, trace)

    monkeypatch.setattr(run_module, "run_episode", flaky)
    out = tmp_path / "partial.json"
    argv = ["evaluate", "--policy", "naive", "--env", V0, "--episodes", "5", "--workers", "1"]
    argv += ["--episode-seconds", "5", "--seed", "9", "--quiet", "--json", str(out)]
    assert main(argv) == 1
    captured = capsys.readouterr()
    doc = json.loads(out.read_text())
    assert doc["complete"] is False and doc["results"][0]["episodes"] == 2
    assert [r["episode"] for r in doc["episodes"][0]["records"]] == [0, 1]
    err = captured.err
    assert (
        f"ship-landing: error: policy naive on {V0}: episode 2 (seed {episode_seed(9, 2)}) "
        "failed: FloatingPointError: overflow in the inflow model"
    ) in err
    assert "Traceback" not in err
    assert "Stopped by a failed episode: 2 of 5 episodes finished" in captured.out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["partial.json"]  # no temp file


def test_envelope_writes_the_partial_json_and_exits_1_when_an_episode_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    real = run_module.run_episode
    calls = 0

    def flaky(env: Any, policy: Any, episode: int, seed: int, trace: Any = None) -> Any:
        nonlocal calls
        calls += 1
        if calls == 3:  # the first episode of the second cell
            raise RuntimeError("sea state 5 broke")
        return real(env, policy, episode, seed, trace)

    monkeypatch.setattr(run_module, "run_episode", flaky)
    out = tmp_path / "envelope.json"
    argv = ["envelope", "--policy", "naive", "--env", "ShipLanding/TimingIrregular-v1",
            "--sea-states", "4", "5", "--episodes", "2", "--episode-seconds", "6",
            "--workers", "1", "--quiet", "--json", str(out)]  # fmt: skip
    assert main(argv) == 1
    captured = capsys.readouterr()
    doc = json.loads(out.read_text())
    assert doc["complete"] is False
    first, second = doc["cells"]
    assert first["results"]["naive"]["complete"] and second["results"] == {}
    assert "policy naive on ShipLanding/TimingIrregular-v1: episode 0 (seed " in captured.err
    assert "failed: RuntimeError: sea state 5 broke" in captured.err
    assert "Stopped by a failed episode after 2 episodes" in captured.out


# --- a lost Ray node -------------------------------------------------------------------


def _named(name: str, base: type[BaseException] = Exception) -> type[BaseException]:
    return type(name, (base,), {})


def test_ray_failures_are_told_apart_by_class() -> None:
    died = _named("LocalRayletDiedError")("The task's local raylet died. Check raylet.out")
    lost = ray_failure(died)
    assert isinstance(lost, BackendLost)
    assert str(lost) == (
        "--backend ray: the Ray node running the episodes was lost (LocalRayletDiedError: "
        "The task's local raylet died. Check raylet.out)"
    )
    task_error = _named("RayTaskError")("ray traceback ...")
    task_error.cause = ZeroDivisionError("division by zero")  # type: ignore[attr-defined]
    failed = ray_failure(task_error, "k", ("a",))
    assert isinstance(failed, JobFailed) and failed.detail == "ZeroDivisionError: division by zero"
    crashed = ray_failure(_named("WorkerCrashedError")("gone"), "k", ("a",))
    assert isinstance(crashed, JobFailed) and "Ray worker running it died" in crashed.detail
    assert ray_failure(ValueError("mine")) is None


class _Ref:
    """An object ref of the fake Ray (hashable, as Ray's are)."""

    def __init__(self, fn: Any, args: tuple[Any, ...]) -> None:
        self.fn, self.args = fn, args


class _FakeRay:
    """Enough of ``ray`` for RayBackend.run: two tasks finish, then the raylet dies."""

    def __init__(self) -> None:
        self.calls = 0
        self.cancelled = 0

    def remote(self, **options: Any) -> Any:
        class Task:
            def __init__(self, fn: Any) -> None:
                self.fn = fn

            def remote(self, fn: Any, *args: Any) -> Any:
                return _Ref(fn, args)

        return Task

    def wait(self, refs: list[Any], num_returns: int = 1) -> Any:
        self.calls += 1
        if self.calls > 2:
            raise _named("LocalRayletDiedError")("The task's local raylet died.")
        return refs[:1], refs[1:]

    def get(self, ref: Any) -> Any:
        return ref.fn(*ref.args)

    def cancel(self, ref: Any, force: bool = False) -> None:
        self.cancelled += 1


@pytest.mark.skipif(not ray_available(), reason="needs Ray (the [ray] extra)")
def test_a_lost_ray_node_gives_the_partial_results_and_one_line() -> None:
    backend = RayBackend()
    fake = _FakeRay()
    backend._ray = fake
    backend._connect = lambda: fake  # type: ignore[method-assign]
    backend._cpus = 1
    with pytest.raises(EvaluationFailed) as failed:
        run_specs([SPEC], 6, [3], backend, progress=False)
    assert str(failed.value).startswith("--backend ray: the Ray node running the episodes was lost")
    assert "\n" not in str(failed.value)
    ((results, _),) = failed.value.partial
    assert [r.episode for r in results] == [0, 1]
    assert fake.cancelled == 0  # nothing to cancel on a lost node


# --- SIGTERM and SIGKILL of the real command --------------------------------------------


def _survivors(pids: list[int], within_s: float) -> list[int]:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        alive = [p for p in pids if _running(p)]
        if not alive:
            return []
        time.sleep(0.1)
    return [p for p in pids if _running(p)]


def _start(
    tmp_path: Path, popen: Callable[..., subprocess.Popen[bytes]]
) -> tuple[subprocess.Popen[bytes], _Progress, list[int], Path]:
    out = tmp_path / "partial.json"
    cmd = [
        sys.executable, "-m", "agents.cli", "evaluate", "--policy", "forecast", "--env", V0,
        "--episodes", str(EPISODES), "--workers", "2", "--seed", "5", "--json", str(out),
    ]  # fmt: skip
    proc = popen(cmd, ROOT)
    progress = _Progress(proc)
    assert progress.first.wait(180), "no episode finished"
    kids = _children(proc.pid)
    workers = [pid for pid, cmdline in kids.items() if "spawn_main" in cmdline]
    tracker = [pid for pid, cmdline in kids.items() if "resource_tracker" in cmdline]
    assert len(workers) == 2 and len(tracker) == 1, kids
    return proc, progress, workers + tracker, out


@pytest.mark.slow
@linux
@pytest.mark.parametrize("target", ["command only", "process group"])
def test_sigterm_writes_the_partial_json_exits_143_and_leaves_no_process(
    target: str, tmp_path: Path, popen_interruptible: Callable[..., subprocess.Popen[bytes]]
) -> None:
    """``kill PID`` reaches the command alone; ``kill -- -PGID`` (a batch scheduler,
    a terminal closing) its workers too, which then die at once: still 143."""
    proc, progress, children, out = _start(tmp_path, popen_interruptible)
    try:
        seen = progress.done
        t0 = time.monotonic()
        if target == "process group":
            os.killpg(proc.pid, signal.SIGTERM)
        else:
            os.kill(proc.pid, signal.SIGTERM)
        stdout = progress.wait(60)
        exit_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    stderr = progress.stderr()
    assert proc.returncode == 143, stderr
    assert exit_s < 3.0, f"exited {exit_s:.2f} s after SIGTERM"
    assert not _survivors(children, 5.0), "a worker or the resource tracker survived"
    assert "Traceback" not in stderr and "terminated by SIGTERM after" in stderr
    doc = json.loads(out.read_text())
    assert doc["complete"] is False
    (entry,) = doc["results"]
    assert seen <= entry["episodes"] < EPISODES
    assert "Terminated (SIGTERM):" in stdout.decode()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["partial.json"]  # no temp file


@pytest.mark.slow
@linux
def test_no_worker_outlives_a_parent_killed_by_sigkill(
    tmp_path: Path, popen_interruptible: Callable[..., subprocess.Popen[bytes]]
) -> None:
    proc, _, children, _ = _start(tmp_path, popen_interruptible)
    try:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        survivors = _survivors(children, 5.0)
    finally:
        for pid in children:  # do not leave them to the rest of the suite
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert not survivors, f"{len(survivors)} of {len(children)} children outlived the parent"
