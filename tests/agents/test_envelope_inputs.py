"""``ship-landing envelope``'s bad inputs on the command line: empty wind axes,
speeds outside [0, 60] kn, directions outside [0, 360), an unreachable Ray address and a
saved agent on an id it was not trained on. Each is one ``ship-landing: error:``
line naming the flag, exit status 2, before any episode runs."""

from __future__ import annotations

import socket
import time
from typing import Any

import pytest

import agents.evaluation.envelope as envelope_module
from agents.cli import main

ENV = "ShipLanding/TimingIrregular-v1"


@pytest.fixture(autouse=True)
def no_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    """None of these commands may get as far as running an episode."""

    def refuse(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("an episode was run")

    monkeypatch.setattr(envelope_module, "run_envelope", refuse)
    monkeypatch.setattr(envelope_module, "run_specs", refuse)


def _error(argv: list[str], capsys: pytest.CaptureFixture) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err, err
    return err


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


BASE = ["envelope", "--policy", "naive", "--env", ENV, "--episodes", "1", "--quiet"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--wind-speeds-kn", "--wind-directions-deg", "0"],
         "--wind-speeds-kn: expected at least one argument"),
        (["--wind-speeds-kn", "10", "--wind-directions-deg"],
         "--wind-directions-deg: expected at least one argument"),
        (["--wind-speeds-kn", "10", "-0.5", "--wind-directions-deg", "0"],
         "--wind-speeds-kn: must be a true wind speed in [0, 60] kn, got '-0.5'"),
        (["--wind-speeds-kn", "70", "--wind-directions-deg", "0"],
         "--wind-speeds-kn: must be a true wind speed in [0, 60] kn, got '70'"),
        (["--wind-speeds-kn", "nan", "--wind-directions-deg", "0"],
         "--wind-speeds-kn: must be a number, got 'nan'"),
        (["--wind-speeds-kn", "10", "--wind-directions-deg", "0", "360"],
         "--wind-directions-deg: must be in [0, 360) ° relative to the bow, got 360"),
        (["--wind-speeds-kn", "10", "--wind-directions-deg", "-30"],
         "--wind-directions-deg: must be in [0, 360) ° relative to the bow, got -30"),
        (["--wind-speeds-kn", "10", "--wind-directions-deg", "nan"],
         "--wind-directions-deg: must be a number, got 'nan'"),
        (["--sea-states", "4", "4"], "--sea-states: each sea state once"),
    ],
)  # fmt: skip
def test_bad_grids_on_the_command_line(
    extra: list[str], message: str, capsys: pytest.CaptureFixture
) -> None:
    assert message in _error([*BASE, *extra], capsys)


@pytest.mark.parametrize("command", ["envelope", "evaluate"])
def test_an_unreachable_ray_address_fails_at_once(
    command: str, capsys: pytest.CaptureFixture
) -> None:
    pytest.importorskip("ray")
    import ray

    address = f"127.0.0.1:{_closed_port()}"
    argv = [command, "--policy", "naive", "--env", ENV, "--episodes", "1", "--quiet"]
    t0 = time.monotonic()
    err = _error([*argv, "--backend", "ray", "--address", address], capsys)
    assert time.monotonic() - t0 < 30.0  # Ray itself would retry for minutes
    assert f"--address: cannot reach a Ray head node at {address}" in err
    assert "ray start --head" in err
    assert not ray.is_initialized()


def test_a_malformed_ray_address_names_the_flag(capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("ray")
    err = _error([*BASE, "--backend", "ray", "--address", "head-node"], capsys)
    assert "--address: 'head-node' is not 'auto' or HOST:PORT" in err


@pytest.mark.parametrize(
    ("policy", "trained"),
    [("ppo_timing", "ShipLanding/Timing-v0"), ("ppo_landing", "ShipLanding/Landing-v0")],
)
def test_a_shipped_agent_is_refused_off_its_training_id(
    policy: str, trained: str, capsys: pytest.CaptureFixture
) -> None:
    """The shipped PPO agents were trained on -v0 ids; the envelope, like
    ``evaluate``, runs a saved agent on its training id only."""
    argv = ["envelope", "--policy", "forecast", "--policy", policy, "--env", ENV,
            "--sea-states", "5", "--wind-speeds-kn", "10", "--wind-directions-deg", "0",
            "--episodes", "1", "--quiet"]  # fmt: skip
    err = _error(argv, capsys)
    assert f"--policy {policy}: trained on {trained}, not on --env {ENV}" in err


def test_the_wind_help_says_true_wind_and_its_range(capsys: pytest.CaptureFixture) -> None:
    """The wind axes are the env's ``wind`` option: the true wind (at 20 ft on -v1, at
    19.5 m on -v2) and where it comes from; the speed's help states the 60-kn maximum."""
    with pytest.raises(SystemExit):
        main(["envelope", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "true wind speeds in kn, in [0, 60]" in text
    assert "at 20 ft (6.1 m) on the -v1 ids, sustained at 19.5 m on the -v2 ids" in text
    assert "where the true wind comes from, in degrees relative to the bow" in text
    assert "wind speeds over the deck" not in text
