"""Worker setups for tests/agents/test_run_ends.py (importable in a spawned worker
once this folder is on ``sys.path``, which ``spawn`` hands to its children).

Each is a ``worker_setup`` of :func:`agents.evaluation.run.evaluate_policy_episodes`:
it runs in the worker before each chunk and swaps the worker's ``run_episode``
for one that fails at episode :data:`FAIL_AT`."""

from __future__ import annotations

import os
from typing import Any

FAIL_AT = 3


def _wrap(fail: Any) -> None:
    import agents.evaluation.run as run

    real = getattr(run, "_real_run_episode", run.run_episode)
    run._real_run_episode = real  # type: ignore[attr-defined]

    def run_episode(env: Any, policy: Any, episode: int, seed: int, trace: Any = None) -> Any:
        if episode == FAIL_AT:
            fail()
        return real(env, policy, episode, seed, trace)

    run.run_episode = run_episode


def _raise() -> None:
    raise RuntimeError("boom in the worker")


def raise_at_episode() -> None:
    """Episode FAIL_AT raises ``RuntimeError``."""
    _wrap(_raise)


def die_at_episode() -> None:
    """The worker running episode FAIL_AT dies at once (as if killed)."""
    _wrap(lambda: os._exit(3))
