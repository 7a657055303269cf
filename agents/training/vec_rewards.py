"""Rewards as float32 from every SB3 vector-env backend.

SB3's ``DummyVecEnv`` writes the envs' rewards into a float32 buffer, while its
``SubprocVecEnv`` stacks the workers' Python floats into a float64 array.
``VecNormalize`` sums its discounted returns in the rewards' precision, so the same
seeds trained different agents on the two backends (the observations, episode ends
and infos are the same). :class:`Float32Rewards` casts the subprocess backend's
rewards to float32, and the two train the same agent bit for bit
(``tests/scripts/test_train_agent.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

__all__ = ["Float32Rewards"]


class Float32Rewards(VecEnvWrapper):
    """``venv`` with its rewards cast to float32 (everything else passed through)."""

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        return obs, np.asarray(rewards, dtype=np.float32), dones, infos
