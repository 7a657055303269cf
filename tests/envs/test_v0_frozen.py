"""The ``-v0`` ids stay exactly the first release's behaviour.

The digests below were computed by this same script on the first release
(commit 294821a, before the refactor into DeckObserver, SensingPipeline, SeaSource
and the v1 ids): every observation and reward of a few scripted episodes, bit
for bit. Any change to the v0 dynamics, sensor stream, random draws or
observation layout changes them.

The last bits depend on the CPU: the controller's allocation pseudo-inverse
(LAPACK through OpenBLAS) takes another kernel on another kind of x86-64 CPU.
So each case has the first release's digest on two kinds of machine: the one
it was recorded on, and an AVX2-only AMD EPYC (no AVX-512), each computed by
running 294821a's own code there (a git worktree of it,
``PYTHONPATH`` pointing at it, this module's ``_digest``). A digest that matches
neither is a change of behaviour, or a third kind of machine: re-pin only from
294821a's code run on that machine."""

from __future__ import annotations

import hashlib
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401

CASES: list[tuple[str, dict[str, Any], tuple[str, str]]] = [
    # (env id, kwargs, (first release's machine, AVX2-only AMD EPYC)), both from 294821a
    ("ShipLanding/Timing-v0", {}, ("35cd5254a07404e4", "fbf51c080d7afbc0")),
    ("ShipLanding/Landing-v0", {}, ("1fe969173c386401", "32ef3889d84b0c12")),
    ("ShipLanding/Timing-v0", {"forecaster": "oracle"}, ("f360ed0607f9a615", "deb2bf9171fadac0")),
    ("ShipLanding/Landing-v0", {"sea": "knox", "lever_arm": (-20.0, 2.0)},
     ("abef52042f32c0a7", "7bbd5b2bf6760c89")),
]  # fmt: skip


def _digest(env_id: str, kwargs: dict[str, Any]) -> str:
    env = gym.make(env_id, **kwargs)
    h = hashlib.sha256()
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        h.update(obs.tobytes())
        for k in range(400):
            if "Timing" in env_id:
                a: Any = 1 if k == 200 else 0
            else:
                vz = -0.5 if k > 100 else 0.0
                a = np.array([0.1, -0.1, vz, 0.2], dtype=np.float32)
            obs, r, te, tr, info = env.step(a)
            h.update(obs.tobytes())
            h.update(np.float64(r).tobytes())
            if te or tr:
                h.update(info["outcome"].encode())
                break
    env.close()
    return h.hexdigest()[:16]


@pytest.mark.parametrize(("env_id", "kwargs", "digests"), CASES)
def test_v0_episodes_are_bit_identical_to_the_first_release(
    env_id: str, kwargs: dict[str, Any], digests: tuple[str, str]
) -> None:
    assert _digest(env_id, kwargs) in digests
