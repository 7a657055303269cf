"""Backends: local processes and Ray tasks give identical episodes for the same
seeds (on a 2-CPU local Ray instance started here), and bad backend arguments
give one-line errors before any episode."""

from __future__ import annotations

import json
import socket
from pathlib import Path
from typing import Any

import pytest

import agents.evaluation.backends as backends
from agents.cli import main
from agents.evaluation.backends import LocalBackend, RayBackend, check_ray_address, make_backend
from agents.evaluation.envelope import EnvelopeConfig, Grid, run_envelope
from agents.evaluation.run import EvalSpec, evaluate_policy_episodes

ENV = "ShipLanding/TimingIrregular-v1"
SECONDS = 6.0


def _collect(backend: Any, fn: Any, jobs: list) -> dict:
    out: dict = {}
    backend.run(fn, jobs, lambda key, value: out.setdefault(key, []).append(value))
    return out


def test_local_backend_hands_every_output_to_take() -> None:
    """One worker here; the process pool is exercised by the Ctrl-C tests and
    test_cli_evaluate's two-worker comparison."""
    jobs = [((k,), (k, 2)) for k in range(5)]
    assert _collect(LocalBackend(1), pow, jobs) == {(k,): [k * k] for k in range(5)}


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(
    ("backend", "address", "message"),
    [
        ("local", "auto", "--address: only with --backend ray"),
        ("cloud", None, "--backend: must be one of local, ray"),
        ("ray", " ", "--address: empty"),
        ("ray", "10.0.0.5", "--address: '10.0.0.5' is not 'auto' or HOST:PORT"),
        ("ray", "CLOSED", "--address: cannot reach a Ray head node at 127.0.0.1:"),
    ],
)
def test_bad_backend_arguments(backend: str, address: str | None, message: str) -> None:
    pytest.importorskip("ray")
    if address == "CLOSED":
        address = f"127.0.0.1:{_closed_port()}"
    with pytest.raises(ValueError, match="^" + message.replace("(", r"\(")):
        make_backend(backend, address, 1)


def test_auto_without_a_cluster_says_how_to_start_one(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("ray")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    import ray._private.services as services

    monkeypatch.setattr(services, "canonicalize_bootstrap_address", lambda *a, **k: None)
    with pytest.raises(ValueError, match="no Ray cluster is running .* `ray start --head`"):
        check_ray_address("auto")


def test_a_missing_ray_names_the_extra(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setattr(backends, "ray_available", lambda: False)
    with pytest.raises(ValueError, match=r"pip install 'ship-landing-env\[ray\]'"):
        make_backend("ray", None, 2)
    for command in ("evaluate", "envelope"):
        argv = [command, "--policy", "naive", "--episodes", "1", "--backend", "ray", "--quiet"]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "[ray] extra" in err and "\n" not in err


@pytest.mark.slow
def test_local_and_ray_give_identical_episodes(
    local_ray: Any, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """One test, so that a single Ray instance serves every comparison."""
    # the envelope's episodes, one by one (each cell-policy pair's per-episode records)
    cfg = EnvelopeConfig(ENV, ("naive", "forecast"), Grid((4, 6)), 2, 5, episode_seconds=SECONDS)

    def episodes(backend: Any) -> dict:
        env = run_envelope(cfg, backend, progress=False)
        return {k: v["records"] for k, v in env.scores.items()}

    local = episodes(LocalBackend(1))
    ray_backend = RayBackend()
    on_ray = episodes(ray_backend)
    assert on_ray == local and len(local) == 4
    assert "local Ray instance" not in ray_backend.describe()  # it used the running one
    ray_backend.close()
    assert local_ray.is_initialized()  # close() left the fixture's Ray alone
    outcomes = {r["outcome"] for records in local.values() for r in records}
    assert len(outcomes) > 1  # not only timeouts: touchdowns and their statistics compared
    # the evaluate routing, on Timing-v0: evaluate's workers reuse their envs, and a
    # reused env matches a fresh one (tests/envs/test_api.py)
    specs = [EvalSpec("naive", "ShipLanding/Timing-v0", env_kwargs={"episode_seconds": SECONDS})]
    one = evaluate_policy_episodes(specs, 3, seed=2, progress=False)
    two = evaluate_policy_episodes(specs, 3, seed=2, progress=False, backend=RayBackend())
    assert one[0][0] == two[0][0]
    # the commands: the same JSON, byte for byte but for the provenance (evaluate's
    # records its arguments, --backend and --json included, and its wall time)
    for command, extra in (
        ("evaluate", ["--env", "ShipLanding/Timing-v0"]),
        ("envelope", ["--sea-states", "4", "--policy", "forecast"]),
    ):
        argv = [command, "--policy", "naive", "--episodes", "2", "--seed", "1", "--quiet",
                "--episode-seconds", str(SECONDS), *extra]  # fmt: skip
        paths = []
        for backend in ("local", "ray"):
            path = tmp_path / f"{command}_{backend}.json"
            assert main([*argv, "--backend", backend, "--json", str(path)]) == 0
            paths.append(path)
        local, ray = (json.loads(p.read_text()) for p in paths)
        assert local.pop("provenance")["commit"] == ray.pop("provenance")["commit"]
        assert json.dumps(local) == json.dumps(ray)
        assert local["complete"] is True
    capsys.readouterr()
