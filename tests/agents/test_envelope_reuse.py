"""The envelope builds a fresh env for every episode; ``evaluate``'s workers reuse
one env per policy. Since the pad filter's state leak was fixed (commit 64e1484),
both give the same episodes on the ``-v1`` ids (docs/envelope/README.md)."""

from __future__ import annotations

import pytest

import agents.evaluation.run as run_module
from agents.evaluation.envelope import Cell, cell_seed, cell_spec, run_cell_chunk

ENV = "ShipLanding/TimingIrregular-v1"


@pytest.mark.parametrize(
    ("policy", "cell"),
    [("naive", Cell(0, 5, 20.0, 90.0)), ("forecast", Cell(0, 4, 0.0, 0.0))],
)  # cells where the episodes end in touchdowns, so their statistics are compared
def test_fresh_envs_and_a_reused_env_give_the_same_episodes(
    policy: str, cell: Cell, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(run_module, "_WORKER_CACHE", {})
    spec = cell_spec(ENV, policy, cell, 20.0)
    seed = cell_seed(2026, cell)
    fresh = run_cell_chunk(spec, [0, 1, 2], seed)  # one env per episode
    reused = [r for r, _ in run_module._run_chunk(spec, [0, 1, 2], seed, ())]  # one env
    assert fresh == reused  # every field but the wall time
    assert all(r.touchdown for r in fresh)
    assert len(run_module._WORKER_CACHE) == 1
