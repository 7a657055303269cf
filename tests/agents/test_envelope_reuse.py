"""``evaluate`` and the envelope share one runner, whose workers keep one env per
spec and reuse it for the spec's episodes. A reused env gives the episodes a
fresh env per episode gives (the pad filter's state leak was fixed in commit
64e1484), so results do not depend on which worker ran what before."""

from __future__ import annotations

import pytest

import agents.evaluation.run as run_module
from agents.evaluation.envelope import Cell, cell_seed, cell_spec
from agents.policies.registry import make_policy

ENV = "ShipLanding/TimingIrregular-v1"


@pytest.mark.parametrize(
    ("policy", "cell"),
    [("naive", Cell(0, 5, 20.0, 90.0)), ("forecast", Cell(0, 4, 0.0, 0.0))],
)  # cells where the episodes end in touchdowns, so their statistics are compared
def test_fresh_envs_and_a_reused_env_give_the_same_episodes(
    policy: str, cell: Cell, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(run_module, "_WORKER_CACHE", run_module.OrderedDict())
    spec = cell_spec(ENV, policy, cell, 20.0)
    seed = cell_seed(2026, cell)
    fresh = []
    for i in range(3):  # one env per episode
        env = run_module.make_eval_env(spec)
        try:
            ep_seed = run_module.episode_seed(seed, i)
            fresh.append(run_module.run_episode(env, make_policy(policy, env), i, ep_seed))
        finally:
            env.close()
    reused = [r for r, _ in run_module.run_chunk(spec, [0, 1, 2], seed)]  # one env
    assert fresh == reused  # every field but the wall time
    assert all(r.touchdown for r in fresh)
    assert len(run_module._WORKER_CACHE) == 1


def test_the_worker_cache_is_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    """A run of many specs (an envelope's cells) keeps at most WORKER_CACHE_SIZE
    envs in a worker, closing the least recently used."""
    monkeypatch.setattr(run_module, "_WORKER_CACHE", run_module.OrderedDict())
    monkeypatch.setattr(run_module, "WORKER_CACHE_SIZE", 2)
    specs = [cell_spec("ShipLanding/Timing-v0", "naive", Cell(0, s), 0.1) for s in (3, 4, 5)]
    envs = [run_module._env_and_policy(s)[0] for s in specs]
    assert list(run_module._WORKER_CACHE) == [specs[1].key(), specs[2].key()]
    assert run_module._env_and_policy(specs[1])[0] is envs[1]  # reused, now the newest
    run_module._env_and_policy(specs[0])
    assert list(run_module._WORKER_CACHE) == [specs[1].key(), specs[0].key()]
