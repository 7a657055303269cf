"""The trust boundary of saved-agent files (agents.policies.trust): members only
beside a manifest, a warning before anything not shipped is unpickled, bounded
sizes, and a clear error (never a traceback) for every damaged file."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
import warnings
import zipfile
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import ship_landing_env  # noqa: F401
from agents.cli import main
from agents.policies import UntrustedFileWarning
from agents.policies import trust as trust_mod
from agents.policies.ensemble import ENSEMBLE_MEMBERS_MAX, read_manifest
from agents.policies.registry import make_policy
from agents.policies.sb3 import DECISION_INTERVAL_MAX_S, SB3Policy
from agents.policies.trust import TRUST_ENV, WARNED_ENV, ZIP_INFLATED_MAX_BYTES, warn_untrusted

SHIPPED = Path(str(resources.files("assets.policies")))
E2E = "e2e_bc_landing_v1"
TIMING = "ppo_timing"


@pytest.fixture(autouse=True)
def _fresh_trust(monkeypatch: pytest.MonkeyPatch) -> None:
    """No file warned about yet, nothing trusted by the environment; both restored after."""
    monkeypatch.setenv(WARNED_ENV, "")
    monkeypatch.delenv(TRUST_ENV, raising=False)


def _copy(name: str, folder: Path, pkl: bool = True, stem: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    stem = stem or name
    suffixes = [".zip", ".json"] + (["_vecnormalize.pkl"] if pkl else [])
    for suffix in suffixes:
        shutil.copy(SHIPPED / (name + suffix), folder / (stem + suffix))
    return folder / (stem + ".zip")


def _manifest(folder: Path, members: list[str]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "team.ensemble.json"
    path.write_text(json.dumps({"members": members, "env_id": "ShipLanding/Landing-v1"}))
    return path


def _landing() -> Any:
    return gym.make("ShipLanding/Landing-v1", episode_seconds=5.0)


def _timing() -> Any:
    return gym.make("ShipLanding/Timing-v0", episode_seconds=5.0)


# --- ensemble members: beside the manifest, no more than the limit ----------------------
@pytest.mark.parametrize("member", ["/etc/agent.zip", "../agent.zip", "m/../../agent.zip"])
def test_members_outside_the_manifests_folder_are_refused(tmp_path: Path, member: str) -> None:
    _copy(E2E, tmp_path)  # a real agent where ../agent.zip would point
    path = _manifest(tmp_path / "team", [member, E2E])
    with pytest.raises(ValueError) as err:
        make_policy(str(path), _landing())
    assert str(path) in str(err.value) and repr(member) in str(err.value)


def test_members_are_not_looked_up_in_the_current_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _copy(E2E, tmp_path / "cwd" / "m")
    monkeypatch.chdir(tmp_path / "cwd")  # m/e2e_bc_landing_v1.zip is here, not beside it
    path = _manifest(tmp_path / "team", [f"m/{E2E}.zip", E2E])
    with pytest.raises(ValueError, match="neither a file beside the manifest") as err:
        make_policy(str(path), _landing())
    assert str(path) in str(err.value) and f"m/{E2E}.zip" in str(err.value)


def test_members_below_the_manifest_and_shipped_names_load(tmp_path: Path) -> None:
    _copy(E2E, tmp_path / "team" / "m")
    path = _manifest(tmp_path / "team", [f"m/{E2E}.zip", E2E])
    with pytest.warns(UntrustedFileWarning):
        ens = make_policy(str(path), _landing())
    assert ens.members[0].path == tmp_path / "team" / "m" / f"{E2E}.zip"  # type: ignore[attr-defined]


def test_an_ensemble_of_too_many_members_is_refused_before_loading(tmp_path: Path) -> None:
    n = ENSEMBLE_MEMBERS_MAX + 1
    path = _manifest(tmp_path, [E2E] * n)
    with pytest.raises(ValueError) as err:
        read_manifest(path)
    text = str(err.value)
    assert str(path) in text and str(n) in text and str(ENSEMBLE_MEMBERS_MAX) in text
    assert len(text) < 300  # the members are not all listed
    assert isinstance(read_manifest(_manifest(tmp_path, [E2E] * ENSEMBLE_MEMBERS_MAX)), dict)


# --- the warning before anything that is not shipped is unpickled -----------------------
def test_a_zip_that_is_not_shipped_warns_that_it_can_run_code(tmp_path: Path) -> None:
    zip_path = _copy(TIMING, tmp_path, pkl=False)  # no .pkl: SB3 still unpickles the zip
    with pytest.warns(UntrustedFileWarning, match="can run code") as record:
        make_policy(str(zip_path), _timing())
    (w,) = [w for w in record if issubclass(w.category, UntrustedFileWarning)]
    text = str(w.message)
    assert str(zip_path) in text and "\n" not in text
    assert "trusted=True" in text and "--trust-agent-files" in text


def test_the_warning_names_the_pickle_too_and_is_given_once(tmp_path: Path) -> None:
    zip_path = _copy(TIMING, tmp_path)
    with pytest.warns(UntrustedFileWarning) as record:
        make_policy(str(zip_path), _timing())
    (w,) = [w for w in record if issubclass(w.category, UntrustedFileWarning)]
    assert f"{TIMING}_vecnormalize.pkl" in str(w.message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UntrustedFileWarning)
        make_policy(str(zip_path), _timing())  # warned in this process already
    assert str(zip_path) in trust_mod.os.environ[WARNED_ENV]  # what spawned workers inherit


def test_shipped_and_trusted_files_load_silently(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", UntrustedFileWarning)
        make_policy(TIMING, _timing())
        make_policy("e2e_bc_ensemble_landing_v1", _landing())
        make_policy(str(_copy(TIMING, tmp_path / "a")), _timing(), trusted=True)
        SB3Policy(_copy(TIMING, tmp_path / "b"), make_policy(TIMING, _timing()).facts, True)  # type: ignore[attr-defined]
        path = _manifest(tmp_path / "c", [f"m/{E2E}.zip", E2E])
        _copy(E2E, tmp_path / "c" / "m")
        make_policy(str(path), _landing(), trusted=True)
        monkeypatch.setenv(TRUST_ENV, "1")
        make_policy(str(_copy(TIMING, tmp_path / "d")), _timing())


def test_the_cli_warns_in_one_line_and_the_flag_silences_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["evaluate", "--env", "ShipLanding/Timing-v0", "--episodes", "1", "--workers", "1"]
    argv += ["--episode-seconds", "3", "--quiet"]
    assert main([*argv, "--policy", str(_copy(TIMING, tmp_path / "a"))]) == 0
    notes = [ln for ln in capsys.readouterr().err.splitlines() if "can run code" in ln]
    assert len(notes) == 1 and notes[0].startswith("ship-landing: note: loading ")
    assert main([*argv, "--policy", str(_copy(TIMING, tmp_path / "b")), "--trust-agent-files"]) == 0
    assert "can run code" not in capsys.readouterr().err
    assert TRUST_ENV not in trust_mod.os.environ  # restored after the command


def test_a_worker_started_after_the_warning_does_not_repeat_it(tmp_path: Path) -> None:
    warned, other = tmp_path / "warned.zip", tmp_path / "other.zip"
    with pytest.warns(UntrustedFileWarning):
        warn_untrusted([warned])
    code = (
        "import sys, warnings\n"
        "from agents.policies.trust import UntrustedFileWarning, warn_untrusted\n"
        "with warnings.catch_warnings(record=True) as seen:\n"
        "    warnings.simplefilter('always')\n"
        "    warn_untrusted([sys.argv[1]])\n"
        "    warn_untrusted([sys.argv[2]])\n"
        "print(len([w for w in seen if w.category is UntrustedFileWarning]))\n"
    )
    root = Path(__file__).resolve().parents[2]
    env = os.environ | {"PYTHONPATH": str(root)}  # the warned files are in os.environ
    out = subprocess.run(
        [sys.executable, "-c", code, str(warned), str(other)],
        env=env,
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "1"  # only the file the parent had not warned about


# --- sizes -------------------------------------------------------------------------------
def test_a_zip_that_inflates_past_the_limit_is_refused_before_loading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert ZIP_INFLATED_MAX_BYTES == 256 * 2**20
    zip_path = _copy(TIMING, tmp_path)
    with zipfile.ZipFile(zip_path) as zf:
        size = sum(i.file_size for i in zf.infolist())
    monkeypatch.setattr(trust_mod, "ZIP_INFLATED_MAX_BYTES", size - 1)
    with warnings.catch_warnings():
        # refused before the warning: nothing is loaded
        warnings.simplefilter("error", UntrustedFileWarning)
        with pytest.raises(ValueError) as err:
            make_policy(str(zip_path), _timing())
    assert str(zip_path) in str(err.value) and str(size) in str(err.value)
    assert str(size - 1) in str(err.value)


# --- damaged files: a ValueError naming the file ------------------------------------------
def _damage(tmp_path: Path, what: str) -> tuple[Path, Path]:
    """A copy of ppo_timing with one damage: the policy path and the file the error names."""
    zip_path = _copy(TIMING, tmp_path)
    pkl, side = tmp_path / f"{TIMING}_vecnormalize.pkl", tmp_path / f"{TIMING}.json"
    meta = json.loads(side.read_text())
    if what.startswith('"decision_interval_s"'):
        text = json.dumps(meta).replace('"decision_interval_s": 0.5', what)
        assert what in text
        side.write_text(text)
        return zip_path, zip_path
    damage = {
        "truncated pickle": (pkl, pkl.read_bytes()[:100]),
        "junk pickle": (pkl, b"not a pickle at all"),
        "pickle of another object": (pkl, pickle.dumps({"mean": 0})),
        "not a zip": (zip_path, b"PK\x03\x04 and then nothing"),
        "sidecar not JSON": (side, b"{not json"),
        "sidecar not text": (side, b"\xff\xfe\x00garbage"),
        "unknown flight key": (side, json.dumps(meta | {"flight": {"station_height": 3}})),
        "flight not a number": (side, json.dumps(meta | {"flight": {"lateral_gain": "x"}})),
    }
    target, content = damage[what]
    if isinstance(content, str):
        target.write_text(content)
    else:
        target.write_bytes(content)
    return zip_path, (zip_path if what.startswith(("unknown", "flight")) else target)


@pytest.mark.parametrize(
    ("what", "match"),
    [
        ("truncated pickle", "damaged pickle"),
        ("junk pickle", "damaged pickle"),
        ("pickle of another object", "not VecNormalize statistics"),
        ("not a zip", "not a zip archive"),
        ("sidecar not JSON", "not JSON"),
        ("sidecar not text", "not JSON"),
        ("unknown flight key", "flight has no key 'station_height'; allowed: station_height_m"),
        ("flight not a number", "flight.lateral_gain must be a finite number"),
        (
            '"decision_interval_s": 0',
            r"decision_interval_s must be a number of seconds in \(0, 60\]",
        ),
        ('"decision_interval_s": -1', "decision_interval_s must be"),
        ('"decision_interval_s": 1e300', "decision_interval_s must be"),
        ('"decision_interval_s": NaN', "decision_interval_s must be"),
        ('"decision_interval_s": "0.5"', "decision_interval_s must be"),
    ],
)
def test_damaged_agent_files_are_refused_naming_the_file(
    tmp_path: Path, what: str, match: str
) -> None:
    zip_path, named = _damage(tmp_path, what)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UntrustedFileWarning)
        with pytest.raises(ValueError, match=match) as err:
            make_policy(str(zip_path), _timing())
    assert str(named) in str(err.value)


def test_the_decision_interval_range_is_documented() -> None:
    assert DECISION_INTERVAL_MAX_S == 60.0
    assert "(0, 60]" in (SB3Policy.__doc__ or "")


@pytest.mark.parametrize("what", ["truncated pickle", "not a zip", '"decision_interval_s": 0'])
def test_the_cli_turns_a_damaged_file_into_one_line_and_status_2(
    tmp_path: Path, what: str, capsys: pytest.CaptureFixture[str]
) -> None:
    zip_path, named = _damage(tmp_path, what)
    argv = ["evaluate", "--policy", str(zip_path), "--env", "ShipLanding/Timing-v0"]
    assert main([*argv, "--episodes", "1", "--workers", "1", "--trust-agent-files"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err, err
    assert str(named) in err


def test_a_folder_where_a_file_belongs_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "team.ensemble.json").mkdir()
    (tmp_path / "agent.zip").mkdir()
    for bad in ("team.ensemble.json", "agent.zip"):
        argv = ["evaluate", "--policy", str(tmp_path / bad), "--env", "ShipLanding/Landing-v1"]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("ship-landing: error:") and "\n" not in err, err
        assert str(tmp_path / bad) in err
    with pytest.raises(ValueError, match="is a folder"):
        trust_mod.check_zip(tmp_path / "agent.zip")
    with pytest.raises(ValueError, match="is a folder"):
        trust_mod.load_pickle(tmp_path / "agent.zip")


@pytest.mark.parametrize("command", ["evaluate", "envelope", "replay"])
def test_every_subcommand_that_loads_agents_takes_the_flag(command: str) -> None:
    import argparse

    from agents.cli import _build_parser

    (sub,) = [a for a in _build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    options = {o for a in sub.choices[command]._actions for o in a.option_strings}
    assert "--trust-agent-files" in options
