"""The critic warm-up: PPO's actor stays fixed for the first steps, then learns."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import pytest
import torch
from stable_baselines3 import PPO

from agents.training.warmup import CriticWarmup, actor_parameters


def _snapshot(params: Sequence[torch.Tensor]) -> list[torch.Tensor]:
    return [p.detach().clone() for p in params]


def _changed(before: Sequence[torch.Tensor], params: Sequence[torch.Tensor]) -> bool:
    return any(not torch.equal(b, p.detach()) for b, p in zip(before, params, strict=True))


def _ppo() -> PPO:
    env = gym.make("Pendulum-v1")
    return PPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=2, seed=0, device="cpu")


def test_only_the_critic_learns_during_the_warmup_then_both() -> None:
    model = _ppo()
    actor = actor_parameters(model.policy)
    critic = list(model.policy.mlp_extractor.value_net.parameters())
    critic += list(model.policy.value_net.parameters())
    a0, c0 = _snapshot(actor), _snapshot(critic)
    warm = CriticWarmup(1000)
    model.learn(192, callback=warm)  # 3 rollouts, all inside the warm-up
    assert not _changed(a0, actor)
    assert _changed(c0, critic)
    assert warm.released  # given back at the end of learn
    assert all(p.requires_grad for p in actor)
    warm = CriticWarmup(64)
    a1 = _snapshot(actor)
    model.learn(192, callback=warm, reset_num_timesteps=False)
    assert warm.released and _changed(a1, actor)


def test_the_observation_statistics_are_held_during_the_warmup() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(make_vec_env("Pendulum-v1", n_envs=2, seed=0))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(128)  # some statistics to start from
    rms: Any = venv.obs_rms  # one Box observation: one RunningMeanStd
    mean0, count0 = rms.mean.copy(), rms.count
    states: list[bool] = []

    class Recording(CriticWarmup):
        def _on_step(self) -> bool:
            states.append(venv.training)
            return True

    warm = Recording(10_000)
    model.learn(256, callback=warm, reset_num_timesteps=False)
    assert states and not any(states)
    assert rms.count == count0 and (rms.mean == mean0).all()
    assert venv.training  # restored when the actor is released
    model.learn(128, reset_num_timesteps=False)
    assert rms.count > count0


def test_the_actor_parameters_are_the_actors_own() -> None:
    policy = _ppo().policy
    ids = {id(p) for p in actor_parameters(policy)}
    assert id(policy.log_std) in ids
    assert not ids & {id(p) for p in policy.value_net.parameters()}
    assert not ids & {id(p) for p in policy.mlp_extractor.value_net.parameters()}
    n_actor = sum(1 for _ in policy.mlp_extractor.policy_net.parameters()) + 2 + 1
    assert len(ids) == n_actor


@pytest.mark.parametrize("steps", [0, -5, 2.5, True, "10"])
def test_bad_warmup_lengths_are_refused_by_name(steps: object) -> None:
    with pytest.raises(ValueError, match="critic_warmup_steps"):
        CriticWarmup(steps)  # type: ignore[arg-type]
