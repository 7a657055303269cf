"""Fixtures shared by the agents tests."""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest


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
