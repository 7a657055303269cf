"""Gymnasium / SB3 conformance of both environments."""

from __future__ import annotations

import pickle
import re
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import ship_landing_env  # noqa: F401  (registers the ids)


@pytest.mark.filterwarnings("ignore:.*infinity")
def test_gymnasium_check_env(env_id: str) -> None:
    env = gym.make(env_id)
    try:
        gym_check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_sb3_check_env(env_id: str) -> None:
    env = gym.make(env_id)
    try:
        sb3_check_env(env, warn=False)
    finally:
        env.close()


def rollout(env_id: str, seed: int, n: int = 200) -> np.ndarray:
    env = gym.make(env_id)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    env.close()
    return np.array(out)


def test_same_seed_same_observations(env_id: str) -> None:
    a, b = rollout(env_id, 7), rollout(env_id, 7)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, rollout(env_id, 8))


def test_seeded_resets_of_one_env_repeat(env_id: str) -> None:
    env = gym.make(env_id)
    o1, _ = env.reset(seed=3)
    env.step(env.action_space.sample())
    o2, _ = env.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    env.close()


def _episode(env: gym.Env, seed: int, n: int) -> np.ndarray:
    env.action_space.seed(seed)
    out = [env.reset(seed=seed)[0]]
    for _ in range(n):
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        if term or trunc:
            break
    return np.array(out)


def test_a_reused_env_matches_a_fresh_one(env_id: str) -> None:
    """Nothing of an episode leaks into the next: a seeded episode on an env that has
    already run one is bit-identical to the same episode on a new env (evaluation
    reuses envs, so results must not depend on which worker ran what before)."""
    reused, fresh = gym.make(env_id), gym.make(env_id)
    try:
        _episode(reused, 101, 300)
        np.testing.assert_array_equal(_episode(reused, 102, 300), _episode(fresh, 102, 300))
    finally:
        reused.close()
        fresh.close()


def test_pickle_roundtrip(env_id: str) -> None:
    env = gym.make(env_id, sensor_noise="none", episode_seconds=60.0)
    clone = pickle.loads(pickle.dumps(env))
    o1, _ = env.reset(seed=1)
    o2, _ = clone.reset(seed=1)
    np.testing.assert_array_equal(o1, o2)
    assert clone.unwrapped.episode_seconds == 60.0
    env.close()
    clone.close()


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gym_make_vec(env_id: str, mode: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode)
    try:
        obs, _ = envs.reset(seed=0)
        assert obs.shape == (2, *envs.single_observation_space.shape)
        for _ in range(5):
            obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
        assert np.all(np.isfinite(obs)) and rew.shape == (2,)
    finally:
        envs.close()


@pytest.mark.slow
def test_sb3_subproc_vec_env(env_id: str) -> None:
    # subprocesses start fresh (forkserver): the module prefix imports the package there
    venv = make_vec_env(f"ship_landing_env:{env_id}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    try:
        obs = venv.reset()
        for _ in range(5):
            obs, rew, done, info = venv.step(
                np.array([venv.action_space.sample() for _ in range(2)])
            )
        assert obs.shape[0] == 2 and np.all(np.isfinite(obs))
    finally:
        venv.close()


FRESH = """
import sys, gymnasium as gym
env = gym.make("ship_landing_env:ShipLanding/Landing-v0")
env.reset(seed=0)
for _ in range(40):
    env.step(env.action_space.sample())
env.unwrapped.__class__.__name__
print("torch" in sys.modules)
"""


def test_make_with_module_prefix_in_fresh_process_without_torch() -> None:
    out = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"  # the run path imports no torch


def table_rows(doc: str) -> list[int]:
    section = doc.split("## Observation Space")[1].split("## Rewards")[0]
    return [int(m) for m in re.findall(r"^\s*\| (\d+) \|", section, flags=re.M)]


def test_docstring_table_documents_every_entry(env_id: str) -> None:
    env = gym.make(env_id)
    rows = table_rows(type(env.unwrapped).__doc__ or "")
    n = env.observation_space.shape[0]
    # the table ends with the three anemometer entries, present only with ``wind``
    assert rows == list(range(n if env.unwrapped.layout.wind else n + 3))
    env.close()
