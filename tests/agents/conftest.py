"""Fixtures shared by the agents tests."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import pytest

if str(Path(__file__).parent) not in sys.path:  # the tests' helper modules (_*.py)
    sys.path.insert(0, str(Path(__file__).parent))


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _popen_interruptible(cmd: Sequence[str], cwd: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        list(cmd),
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=_default_sigint,  # runs in the child only, before exec
    )


@pytest.fixture
def popen_interruptible() -> Callable[[Sequence[str], Path], subprocess.Popen[bytes]]:
    """``popen_interruptible(cmd, cwd)`` starts ``cmd`` in its own session with pipes,
    as a terminal's foreground job would run it: with SIGINT at its default
    disposition. A shell that runs the suite in the background (``cmd &``,
    ``nohup``) starts it with SIGINT ignored, and every child inherits that across
    ``exec``: a Ctrl-C test would then time out on a command that cannot be
    interrupted at all."""
    return _popen_interruptible


@pytest.fixture(scope="module")
def local_ray() -> Iterator[Any]:
    """A private 2-CPU Ray instance for one test module (the code under test uses it
    as it is: Ray is already initialised)."""
    import ray

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(address="local", num_cpus=2, include_dashboard=False,
             logging_level=logging.WARNING, log_to_driver=False)  # fmt: skip
    try:
        yield ray
    finally:
        ray.shutdown()


@pytest.fixture
def tiny_e2e_args(tmp_path: Path) -> Callable[..., Any]:
    """``scripts.train_agent.Args`` for a tiny end-to-end PPO run on Landing-v1 (4-s
    episodes, one epoch, no evaluations or checkpoints) writing under ``tmp_path``;
    keyword arguments override any field."""
    from scripts.train_agent import Args

    def make(**overrides: Any) -> Any:
        fields: dict[str, Any] = dict(
            env_id="ShipLanding/Landing-v1",
            wrapper="end_to_end",
            decision_hz=5.0,
            vec_env="dummy",
            n_steps=32,
            batch_size=32,
            n_epochs=1,
            episode_seconds=4.0,
            env_kwargs={"episode_seconds": 4.0},
            eval_freq=0,
            checkpoint_freq=0,
            tensorboard=False,
            progress=False,
            out=str(tmp_path / "run"),
        )
        return Args(**{**fields, **overrides})

    return make
