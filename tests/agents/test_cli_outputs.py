"""Output paths (``--json``, ``--markdown``, ``--plot``, an envelope's checkpoint):
only a regular file is ever replaced, the folder is probed before the first
episode, and no temporary file outlives a write (issue 40, items 2 and 4)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest

import agents.evaluation.run as run_module
from agents.cli import main
from agents.jsontext import NotReplaceable, write_text_replacing

EVALUATE = ["evaluate", "--policy", "naive", "--env", "ShipLanding/Timing-v0", "--episodes", "2"]
EVALUATE += ["--workers", "1", "--quiet"]
ENVELOPE = ["envelope", "--policy", "naive", "--env", "ShipLanding/TimingIrregular-v1"]
ENVELOPE += ["--sea-states", "4", "--episodes", "1", "--workers", "1", "--quiet"]


@pytest.fixture
def no_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if any episode is run."""

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an episode ran")

    monkeypatch.setattr(run_module, "evaluate_policy_episodes", refuse)
    monkeypatch.setattr(run_module, "run_episode", refuse)
    monkeypatch.setattr(run_module, "run_specs", refuse)


def _special(tmp_path: Path, kind: str) -> Path:
    target = tmp_path / "scores.json"
    if kind == "symlink":
        (tmp_path / "elsewhere.json").write_text("keep me\n")
        target.symlink_to(tmp_path / "elsewhere.json")
    elif kind == "dangling symlink":
        target.symlink_to(tmp_path / "nowhere.json")
    elif kind == "fifo":
        os.mkfifo(target)
    else:
        target.mkdir()
    return target


@pytest.mark.parametrize(
    ("kind", "says"),
    [
        ("symlink", "is a symbolic link"),
        ("dangling symlink", "is a symbolic link"),
        ("fifo", "is a FIFO"),
        ("folder", "is a folder"),
    ],
)
@pytest.mark.parametrize("flag", ["--json", "--markdown"])
def test_evaluate_refuses_to_replace_a_special_file(
    kind: str, says: str, flag: str, tmp_path: Path, capsys: pytest.CaptureFixture,
    no_episodes: None,
) -> None:  # fmt: skip
    target = _special(tmp_path, kind)
    before = os.lstat(target)
    assert main([*EVALUATE, flag, str(target)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"ship-landing: error: {flag}: {target} {says}") and "\n" not in err
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)  # left as it was
    if kind == "symlink":
        assert (tmp_path / "elsewhere.json").read_text() == "keep me\n"


def test_a_device_node_is_never_replaced(capsys: pytest.CaptureFixture, no_episodes: None) -> None:
    before = os.stat("/dev/null")
    assert main([*EVALUATE, "--json", "/dev/null"]) == 2
    assert "--json: /dev/null is a device node" in capsys.readouterr().err
    assert os.stat("/dev/null").st_rdev == before.st_rdev


def test_envelope_refuses_a_symlink_before_any_episode(
    tmp_path: Path, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    target = _special(tmp_path, "symlink")
    assert main([*ENVELOPE, "--json", str(target)]) == 2
    assert f"--json: {target} is a symbolic link" in capsys.readouterr().err
    assert target.is_symlink()


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc")
def test_a_folder_that_takes_no_files_fails_at_argument_time(
    capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    """``/proc`` passes ``os.access`` for root; the probe file finds it out."""
    assert main([*EVALUATE, "--json", "/proc/x.json"]) == 2
    err = capsys.readouterr().err
    assert "ship-landing: error: --json: cannot " in err and "/proc/x.json" in err
    assert main([*ENVELOPE, "--json", "/proc/x.json"]) == 2
    assert "--json: cannot " in capsys.readouterr().err


def test_a_writable_file_in_a_folder_that_refuses_new_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture,
    no_episodes: None,
) -> None:  # fmt: skip
    """The file itself is writable, but the write goes through a temporary file
    beside it: a folder that refuses new files fails before the first episode
    (a read-only folder, simulated: the suite may run as root)."""
    import tempfile

    target = tmp_path / "scores.json"
    target.write_text("{}\n")
    real = tempfile.mkstemp

    def refuse(*args: Any, dir: Any = None, **kwargs: Any) -> Any:
        if dir is not None and Path(dir) == tmp_path:
            raise PermissionError(13, "Permission denied")
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    assert main([*EVALUATE, "--json", str(target)]) == 2
    err = capsys.readouterr().err
    assert f"--json: cannot write {target}: cannot create a file in {tmp_path}" in err


def test_a_symlinked_png_in_the_plot_folder_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    plots = tmp_path / "plots"
    plots.mkdir()
    (plots / "summary.png").symlink_to(tmp_path / "other.png")
    assert main([*EVALUATE, "--plot", str(plots)]) == 2
    assert f"--plot: {plots / 'summary.png'} is a symbolic link" in capsys.readouterr().err


def test_the_probe_leaves_nothing_behind(tmp_path: Path, no_episodes: None) -> None:
    assert main([*EVALUATE, "--json", str(tmp_path / "a" / "b.json"), "--env", "Nope"]) == 2
    from agents.cli._args import check_output, prepare_output

    check_output("--json", str(tmp_path / "a" / "b.json"))
    assert list(tmp_path.iterdir()) == []
    prepare_output("--json", str(tmp_path / "a" / "b.json"))
    assert [p.name for p in tmp_path.rglob("*")] == ["a"]


def test_write_text_replacing_replaces_only_regular_files(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    write_text_replacing(target, "one\n")
    target.chmod(0o640)
    write_text_replacing(target, "two\n")
    assert target.read_text() == "two\n" and (target.stat().st_mode & 0o777) == 0o640
    link = tmp_path / "link.json"
    link.symlink_to(target)
    with pytest.raises(NotReplaceable, match="symbolic link") as err:
        write_text_replacing(link, "three\n")
    assert err.value.filename == str(link)
    assert link.is_symlink() and target.read_text() == "two\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "out.json"]


@pytest.mark.parametrize("stop", [KeyboardInterrupt, OSError, SystemExit])
def test_no_temporary_file_outlives_an_interrupted_write(
    stop: type[BaseException], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(src: Any, dst: Any) -> None:
        raise stop()

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(stop):
        write_text_replacing(tmp_path / "out.json", "text\n")
    assert list(tmp_path.iterdir()) == []
